# Figs. 5 and 6 (1-D synthetic): train/test log-likelihood bands and missed
# skills over 10 runs, all hyperparameters from Table I.
description: 1-D synthetic data set, Table I hyperparameters, 10 runs (Figs. 5, 6).
dataset: synthetic-1d
seeds: 10
eval_every: 500
