# Fig. 7 A and C: the skill library size S on 1-D synthetic data, 15 runs per
# setting (design note: 15 runs for the S-sweep). The paper does not list its
# values of S; S in {4, 6, 8, 10, 12} brackets the 6 true skills from too small
# (4: some skills must be missed or merged) to twice too large (12: room for the
# composite and "holding" skills of the paper's Limitations). Everything else
# is Table I's 1-D column.
description: Skill library size S in {4, 6, 8, 10, 12} on 1-D synthetic data, 15 runs per S (Fig. 7 A, C).
dataset: synthetic-1d
seeds: 15
eval_every: 500
sweep:
  model.skills: [4, 6, 8, 10, 12]
