# Issue 19: the HRI stand-in of experiments/hri-2d-standin.yaml with a larger
# skill library, S = 8 and 10 (Table I: 6 for the 5 true skills), 5 runs each.
# The paper's "Limitations": using more skills than required "was successful in
# some experiments (especially in the 2D HRI setting)", against the mixed skills
# the stored runs show (docs/reproduction.md, "Human-motion claims"), at the
# risk of composite or "holding" skills. Everything else unchanged.
description: "2-D HRI stand-in with S = 8 and 10 (Table I: 6), 5 runs each (issue 19, mixed skills)."
dataset: hri-2d-standin
seeds: 5
eval_every: 500
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
sweep:
  model.skills: [8, 10]
