# Issue 19, the held-out split: experiments/hri-2d-standin.yaml (test set
# from 2 executions the model never sees) with the IWAE over the canvas term
# (`train.iwae: canvas`; docs/model.md, "IWAE on the canvas") and the model
# selected without labels on 1,000 held-out training trajectories
# (`train.validation`). Its twin under the paper's reading of the test split,
# experiments/hri-2d-standin-paper-split-iwae-canvas-selected.yaml, meets the
# issue's goals in its first seeds; this measures what is left of the gap on
# executions the model has not seen, the honest generalisation number.
# 10 runs.
description: 2-D HRI stand-in, test set from 2 held-out executions, IWAE over the canvas term, model selected on 1,000 held-out training trajectories, Table I hyperparameters, 10 runs (issue 19).
dataset: hri-2d-standin
seeds: 10
eval_every: 500
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  iwae: canvas
  validation: 1000
