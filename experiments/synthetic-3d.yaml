# Figs. 5 and 6 (3-D synthetic): as synthetic-1d, with the 3-D column of Table I.
description: 3-D synthetic data set, Table I hyperparameters, 10 runs (Figs. 5, 6).
dataset: synthetic-3d
seeds: 10
eval_every: 500
