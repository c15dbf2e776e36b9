# Fig. 7 A and C: the skill library size S on 1-D synthetic data, 15 runs per
# setting (design note: 15 runs for the S-sweep). The paper does not list its
# values of S; S in {4, 6, 8, 10, 12} brackets the 6 true skills from too small
# (4: some skills must be missed or merged) to twice too large (12: room for the
# composite and "holding" skills of the paper's Limitations). Everything else
# is Table I's 1-D column.
# As in synthetic-1d.yaml: averaged test model and 5 restarts of 1,000
# iterations (docs/model.md, "Restarts", "Averaged test model").
description: Skill library size S in {4, 6, 8, 10, 12} on 1-D synthetic data, 15 runs per S (Fig. 7 A, C).
dataset: synthetic-1d
seeds: 15
eval_every: 500
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
sweep:
  model.skills: [4, 6, 8, 10, 12]
