# Fig. 7 A and C: the skill library size S on 1-D synthetic data, 15 runs per
# setting. The paper does not list its values of S; these bracket the 6 true
# skills from too small to twice too large.
description: Skill library size S on 1-D synthetic data, 15 runs per S (Fig. 7 A, C).
dataset: synthetic-1d
seeds: 15
eval_every: 500
sweep:
  model.skills: [4, 6, 8, 12]
