# Issue 19: the HRI stand-in under the paper's reading of the test split
# (experiments/hri-2d-standin-paper-split.yaml) with the IWAE over the canvas
# term only (`train.iwae: canvas`; docs/model.md, "IWAE on the canvas") and
# Table I's temperature schedule: whether the reading of the objective alone,
# without the held temperature, makes the HRI stand-in segment. 10 runs.
description: 2-D HRI stand-in, test cuts from the training executions, IWAE over the canvas term, Table I hyperparameters, 10 runs (issue 19).
dataset: hri-2d-standin
seeds: 10
eval_every: 500
data:
  source:
    test_executions: 0
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  iwae: canvas
