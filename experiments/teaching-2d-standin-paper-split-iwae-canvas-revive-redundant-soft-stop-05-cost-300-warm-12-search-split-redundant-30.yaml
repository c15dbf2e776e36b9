# Issue 19: experiments/teaching-2d-standin-paper-split-iwae-canvas-revive-redundant-soft-stop-05-cost-300-warm-12-search-split.yaml
# with train.revive_redundant: 0.3. Why: with the split the copies part from
# their sources at once (no fresh copy is cheap to remove at the next
# check), the library stops changing at iterations 8,000-17,000 in 5 of its
# first 6 runs, and what the missed skills sit beside is a no-move piece (a
# slot drawing a rest, in 3 of those 6 runs) whose removal costs 0.17-0.20
# of the squared error, above the share of 0.1, so no check frees it. At
# 0.3 (the share of -warm-12-search-redundant-30, where the fresh copies
# took every check) a check can reach it; the freed slot is then split from
# the worst-fitting skill. Seeds as the -warm-12 spec's (seeds_of). Not in
# the paper.
description: 2-D teaching stand-in, test set from the training demonstrations, IWAE over the canvas term, unused slots and redundant ones (a share of 0.3) revived as copies tilted toward the far half of their source's segments, soft stop tau 0.05, a cost of 300 nats per segment, the Gumbel temperature 2 -> 1.2 and posterior search with 64 draws in every evaluation (not the paper's), 10 runs (issue 19).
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
  revive_split: 2.0
