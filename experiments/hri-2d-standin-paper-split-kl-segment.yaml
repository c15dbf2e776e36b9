# Issue 19: the HRI stand-in under the paper's reading of the test split
# (experiments/hri-2d-standin-paper-split.yaml) with the duration KL taken per
# segment (`train.kl_d: per-segment`, the mean over a trajectory's active
# iterations) instead of summed: under the sum the KL stays above Table I's
# capacity for the whole run, so C_d does nothing and every extra segment is
# penalised (docs/model.md, "KL_d per segment"). Table I's temperature
# schedule, everything else unchanged, 10 runs.
description: 2-D HRI stand-in, test cuts from the training executions, duration KL per segment, Table I hyperparameters, 10 runs (issue 19).
dataset: hri-2d-standin
seeds: 10
eval_every: 500
data:
  source:
    test_executions: 0
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  kl_d: per-segment
