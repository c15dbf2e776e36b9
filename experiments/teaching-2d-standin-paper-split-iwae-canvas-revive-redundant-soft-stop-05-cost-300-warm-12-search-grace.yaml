# Issue 19: experiments/teaching-2d-standin-paper-split-iwae-canvas-revive-redundant-soft-stop-05-cost-300-warm-12-search.yaml
# with train.revive_grace: 3000. Why: its runs miss 0, 0, 0, 1, 1, 1, 2, 2
# skills (seeds 0-7), and the runs that miss some still copy slots at the
# last checks (iterations 27,000-29,000), while those that miss none stopped
# copying at 11,000-25,000. In the final libraries the pairs copied at
# 29,000 are the closest pairs (distance 1.8-5.1 where the nearest pair of a
# run that missed none is 6.8-7.5), one copy made at 27,000 is at 7.4: at
# the warm Gumbel temperature a copy needs more than the 1,000 iterations
# between checks to part from its source, and the next check frees one of
# the two again (the same slots churn for up to 15,000 iterations). With a
# grace of 3,000 iterations a slot copied from or into is not freed by the
# next three checks, and no check runs after iteration 27,000. 3,000 is
# three checks, chosen before any run. Seeds as the -warm-12 spec's
# (seeds_of), so each run pairs with the same seed of -warm-12-search.
# Not in the paper.
description: 2-D teaching stand-in, test set from the training demonstrations, IWAE over the canvas term, unused and redundant slots revived with a grace of 3,000 iterations per copy, soft stop tau 0.05, a cost of 300 nats per segment, the Gumbel temperature 2 -> 1.2 and posterior search with 64 draws in every evaluation (not the paper's), 10 runs (issue 19).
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
  revive_grace: 3000
  segment_cost: 300
  temperature: {start: 2.0, end: 1.2, iterations: 30000}
