# Issue 19: experiments/hri-2d-standin-paper-split-iwae-canvas.yaml (test
# cuts from the training executions, IWAE over the canvas term, Table I's
# schedule) with the model selected without labels on 1,000 held-out
# training trajectories (`train.validation`, question 3; docs/model.md,
# "Selected model"). Seed 0 of the spec without selection counts segments
# right on 0.95-0.97 of the test cuts from iteration 8,000 to 20,000 and on
# 0.79 at 30,000, cutting single moves in two once the temperature is below
# 0.35; its test LL peaks at 20,000. The run reports `selected` beside
# `final`. 10 runs.
description: 2-D HRI stand-in, test cuts from the training executions, IWAE over the canvas term, model selected on 1,000 held-out training trajectories, Table I hyperparameters, 10 runs (issue 19).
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
  validation: 1000
