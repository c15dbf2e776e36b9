# Issue 19: experiments/teaching-2d-standin-paper-split-iwae-canvas-revive-redundant-soft-stop-05-cost-300-warm-12-search.yaml
# with train.revive_split: 2 (docs/model.md, "Directed splits"). Why: its
# runs miss 1, 0, 1, 1, 0, 2, 2, 0, 2, 0 skills (seeds 0-9), and every run
# that misses some copies slots to the last checks: at nearly every late
# check the cheapest slot is the previous check's copy (removal cost
# 0.000-0.021), still drawing what its source draws, so it is freed and
# copied again, and the last copies end as duplicates. An exact copy has
# its source's logit for every window, and only the Gumbel noise sends a
# segment to one or the other. With the split, each copy's encoder logit is
# tilted toward the far cluster of its source's segment windows (2-means
# from the source's skill and the window it fits worst), +2 at that
# cluster's mean and -2 at the near one's, so the copy takes the segments
# its source draws worst from the first step. The gap of 2 (odds of e^2,
# about 7:1) was chosen before any run. Seeds as the -warm-12 spec's
# (seeds_of), so each run pairs with the same seed of -warm-12-search up to
# its first copy. Not in the paper.
description: 2-D teaching stand-in, test set from the training demonstrations, IWAE over the canvas term, unused and redundant slots revived as copies tilted toward the far half of their source's segments, soft stop tau 0.05, a cost of 300 nats per segment, the Gumbel temperature 2 -> 1.2 and posterior search with 64 draws in every evaluation (not the paper's), 10 runs (issue 19).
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
  revive_redundant: 0.1
  segment_cost: 300
  temperature: {start: 2.0, end: 1.2, iterations: 30000}
  revive_split: 2.0
