# Issue 19: experiments/teaching-2d-standin-paper-split-iwae-canvas-revive-redundant-soft-stop-05-cost-300-warm-12-search-redundant-30.yaml
# with train.revive_grace: 3000 as well. Why: in the -redundant-30 runs the
# cheapest slot at nearly every late check is the previous check's fresh copy
# (removal cost 0.000-0.021: a copy and its source draw each other's
# segments), so the one redundant slot a check frees is that copy again, and
# the no-move pieces (0.12-0.16 at the same checks) are rarely reached; 3 of
# its 4 runs end with one. The grace holds fresh copies, so the cheapest slot
# left is a piece, and the 0.3 share lets it be freed (the grace alone, with
# the 0.1 share, froze the pieces in place and did worse). Seeds as the
# -warm-12 spec's (seeds_of). Not in the paper.
description: 2-D teaching stand-in, test set from the training demonstrations, IWAE over the canvas term, unused and redundant slots (removal cost under 0.3) revived with a grace of 3,000 iterations per copy, soft stop tau 0.05, a cost of 300 nats per segment, the Gumbel temperature 2 -> 1.2 and posterior search with 64 draws in every evaluation (not the paper's), 10 runs (issue 19).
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
  revive_grace: 3000
  segment_cost: 300
  temperature: {start: 2.0, end: 1.2, iterations: 30000}
