# Issue 19, question 5 (continuous learning):
# experiments/continuous-iwae-canvas-revive.yaml with the check for unused
# library slots every 500 iterations (`train.revive_every`; docs/model.md,
# "Reviving unused skills") instead of only at the phase changes. At the
# start of phase 3 the revive runs had every slot in use, yet
# continuous-iwae-canvas seed 0 ends with two slots unused and two others each
# drawing a short and a long move from the same goal: the slots fall out of
# use during the phase. Same phase order as the paper-figure spec, 15 runs.
description: Continuous learning on 1-D synthetic data with the IWAE over the canvas term and unused skills revived every 500 iterations (issue 19).
dataset: synthetic-1d
seeds: 15
eval_every: 500
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  iwae: canvas
  revive_every: 500
  phases:
    - {start: 0, skills: [0, 2]}
    - {start: 3000, skills: [0, 2, 3, 5]}
    - {start: 6000, skills: [0, 1, 2, 3, 4, 5]}
