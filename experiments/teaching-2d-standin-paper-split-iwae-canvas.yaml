# Issue 19: the teaching stand-in under the paper's reading of the test split
# (experiments/teaching-2d-standin-paper-split.yaml: test set from the
# training demonstrations) with the IWAE over the canvas term only
# (`train.iwae: canvas`; docs/model.md, "IWAE on the canvas") and Table I's
# temperature schedule (2 to 0.5). 10 runs.
description: 2-D teaching stand-in, test set from the training demonstrations, IWAE over the canvas term, Table I hyperparameters, 10 runs (issue 19).
dataset: teaching-2d-standin
seeds: 10
eval_every: 500
data:
  source:
    test_demonstrations: 0
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  iwae: canvas
