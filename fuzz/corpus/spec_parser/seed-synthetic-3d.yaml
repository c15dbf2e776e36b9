# Figs. 5 and 6 (3-D synthetic): as synthetic-1d, with the 3-D column of Table I,
# and the same two procedure choices (averaged test model, 5 restarts of 1,000
# iterations; docs/model.md).
description: 3-D synthetic data set, Table I hyperparameters, 10 runs (Figs. 5, 6).
dataset: synthetic-3d
seeds: 10
eval_every: 500
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
