# Fig. 7 B and D (continuous learning, paper Sec. III-C): 1-D synthetic data
# whose demonstrated skills grow 2 -> 4 -> 6 every 3,000 iterations; 15 runs.
# "The same parameters and settings as in the previous experiments were used,
# except the temperature decay is reset when the data distribution changes":
# Table I for 1-D, with the Gumbel temperature schedule restarting at each
# phase (train.phases; docs/model.md, "Continuous learning").
#
# Skill ids: goal a -> goal b is a*(G-1) + b - [b > a], goals 0 = -1, 1 = 0,
# 2 = +1. Phase 1 shows -1 <-> 0 (ids 0, 2), phase 2 adds 0 <-> +1 (3, 5),
# phase 3 adds -1 <-> +1 (1, 4).
#
# As in synthetic-1d.yaml: averaged test model and 5 restarts of 1,000
# iterations (inside the first phase).
description: Continuous learning on 1-D synthetic data, skills shown 2 -> 4 -> 6 (Fig. 7 B, D).
dataset: synthetic-1d
seeds: 15
eval_every: 500
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  phases:
    - {start: 0, skills: [0, 2]}
    - {start: 3000, skills: [0, 2, 3, 5]}
    - {start: 6000, skills: [0, 1, 2, 3, 4, 5]}
