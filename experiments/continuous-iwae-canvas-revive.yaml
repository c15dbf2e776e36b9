# Issue 19, question 5 (continuous learning): experiments/continuous-iwae-canvas.yaml
# with unused library slots revived at each phase change (`train.revive_unused`;
# docs/model.md, "Reviving unused skills"): a slot the test model gives to
# fewer than 1 % of the new phase's segments becomes a copy of the slot whose
# segments fit worst, so the two can split it. Seed 0 of the canvas IWAE alone
# segments every test trajectory right but ends with 2 of its 6 slots unused
# (0 test segments each) and 2 skills missed: phase 3's new skills are drawn
# by slots that hold others. Same phase order as the paper-figure spec,
# 15 runs.
description: Continuous learning on 1-D synthetic data with the IWAE over the canvas term and unused skills revived at each phase change (issue 19).
dataset: synthetic-1d
seeds: 15
eval_every: 500
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  iwae: canvas
  revive_unused: true
  phases:
    - {start: 0, skills: [0, 2]}
    - {start: 3000, skills: [0, 2, 3, 5]}
    - {start: 6000, skills: [0, 1, 2, 3, 4, 5]}
