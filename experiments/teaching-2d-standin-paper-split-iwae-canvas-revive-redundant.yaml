# Issue 19: experiments/teaching-2d-standin-paper-split-iwae-canvas-revive-every.yaml
# (test set from the training demonstrations, IWAE over the canvas term, a
# revival check every 1,000 iterations) plus train.revive_redundant: at each
# check the *used* slot cheapest to remove (its segments redrawn by the best
# other skill) is freed and takes a copy of the worst-fitting slot when that
# adds under 10 % to the squared error of all segments. Why: the revive-every
# runs fired twice in 145 checks, because teaching's slots are used, but they
# hold mixtures (the learned skills are 2.4-3.7 times the floor on the true
# cuts). `examples/removal_cost` on the final models of revive-every seeds 0
# and 1: one or two slots per run cost 0.010-0.030 (redundant: another skill
# draws their segments as well), every other slot 0.15-0.46; 0.1 lies between
# them (continuous learning's 0.25 would free used moves here). The copy of
# the worst-fitting slot is the split step of k-means: a slot drawing two
# moves may part into one per move. Not in the paper. 5 runs.
description: 2-D teaching stand-in, test set from the training demonstrations, IWAE over the canvas term, every 1,000 iterations unused slots and the cheapest-to-remove used one (under 10 %) revived, Table I hyperparameters, 5 runs (issue 19).
dataset: teaching-2d-standin
seeds: 5
eval_every: 500
data:
  source:
    test_demonstrations: 0
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  iwae: canvas
  revive_every: 1000
  revive_redundant: 0.1
