# Issue 19, question 5 (continuous learning): experiments/continuous.yaml with
# the IWAE over the canvas term only (`train.iwae: canvas`; docs/model.md,
# "IWAE on the canvas"). The stored continuous runs fail by composites (too
# few segments, round trips as one skill), the failure that the library term
# inside the importance weights favours. Same phase order as the paper-figure
# spec, 15 runs.
description: Continuous learning on 1-D synthetic data with the IWAE over the canvas term (issue 19).
dataset: synthetic-1d
seeds: 15
eval_every: 500
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  iwae: canvas
  phases:
    - {start: 0, skills: [0, 2]}
    - {start: 3000, skills: [0, 2, 3, 5]}
    - {start: 6000, skills: [0, 1, 2, 3, 4, 5]}
