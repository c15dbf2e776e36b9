# Issue 19, question 5 (continuous learning): experiments/continuous-iwae-canvas-revive-redundant.yaml
# plus train.validation (question 3's model selection without labels). Why:
# with revive_redundant 14 of 15 seeds learn all 6 skills, but the cuts are
# counted right in mid-run (seed 0: segment-count accuracy 0.999 at iterations
# 9,000-13,000) and lost as the temperature falls. 1,000 training
# trajectories, spread over the whole training set (all three phases' skills),
# leave the gradient steps and score the test model at every evaluation; the
# run reports the best-scoring evaluation as `selected`. Early phases cannot
# draw the later skills, so in effect the choice is among the models of
# phase 3. Not in the paper (docs/model.md, "Selected model").
description: Continuous learning on 1-D synthetic data, canvas IWAE, revival of unused and cheapest-to-remove slots, model selected on 1,000 held-out training trajectories (issue 19).
dataset: synthetic-1d
seeds: 15
eval_every: 500
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  iwae: canvas
  revive_every: 500
  revive_redundant: 0.25
  validation: 1000
  phases:
    - {start: 0, skills: [0, 2]}
    - {start: 3000, skills: [0, 2, 3, 5]}
    - {start: 6000, skills: [0, 1, 2, 3, 4, 5]}
