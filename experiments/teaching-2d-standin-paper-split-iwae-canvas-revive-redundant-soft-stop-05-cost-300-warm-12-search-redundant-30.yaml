# Issue 19: experiments/teaching-2d-standin-paper-split-iwae-canvas-revive-redundant-soft-stop-05-cost-300-warm-12-search.yaml
# with train.revive_redundant: 0.3 for 0.1. Why: the runs of -warm-12-search
# and -warm-12-search-grace that miss skills hold slots that decode a no-move
# piece (start and end at the same goal: a rest drawn as its own segment)
# while a move, most often a diagonal, has no slot. examples/removal_cost on
# the 12 final test models (-warm-12-search seeds 0-9, -grace seeds 0-1): in
# 5 of the 6 runs with such a slot it costs 0.09-0.28 to remove, the other
# slots (copies made at the last check aside) 0.32 or more but for one
# mixture of two moves at 0.23, so the 0.1 share (read off the hard-stop
# runs) rarely frees them. 0.3 is read off these final models, above the
# pieces, not tuned on the scores. Without train.revive_grace, which made
# seeds 0-3 worse. Seeds as the -warm-12 spec's (seeds_of). Not in the paper.
description: 2-D teaching stand-in, test set from the training demonstrations, IWAE over the canvas term, unused and redundant slots (removal cost under 0.3) revived, soft stop tau 0.05, a cost of 300 nats per segment, the Gumbel temperature 2 -> 1.2 and posterior search with 64 draws in every evaluation (not the paper's), 10 runs (issue 19).
dataset: teaching-2d-standin
seeds: 10
seeds_of: teaching-2d-standin-paper-split-iwae-canvas-revive-redundant-soft-stop-05-cost-300-warm-12
eval_every: 500
data:
  source:
    test_demonstrations: 0
model:
  soft_stop: 0.05
  search: 64
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  iwae: canvas
  revive_every: 1000
  revive_redundant: 0.3
  segment_cost: 300
  temperature: {start: 2.0, end: 1.2, iterations: 30000}
