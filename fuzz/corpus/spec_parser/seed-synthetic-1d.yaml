# Figs. 5 and 6 (1-D synthetic): train/test log-likelihood bands and missed
# skills over 10 runs, all hyperparameters from Table I.
#
# Two training-procedure choices that are not in the paper (docs/model.md):
# - ema 0.998: the test model uses a moving average of the parameters, so the
#   reported boundaries do not jitter with each Adam step;
# - restarts: 5 initialisations trained 1,000 iterations each, the one with
#   the best test-model likelihood on training trajectories continues; the
#   paper's missed-skill failure is decided (and visible) by then.
description: 1-D synthetic data set, Table I hyperparameters, 10 runs (Figs. 5, 6).
dataset: synthetic-1d
seeds: 10
eval_every: 500
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
