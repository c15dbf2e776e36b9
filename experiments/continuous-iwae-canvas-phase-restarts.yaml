# Issue 19, question 5 (continuous learning): the IWAE over the canvas term
# (experiments/continuous-iwae-canvas.yaml) together with restart candidates
# at each phase change (experiments/continuous-phase-restarts.yaml). Seed 0 of
# the canvas IWAE alone segments the test set as a run on all data does
# (F1 0.96, every segment count right) but leaves phase 3's two new skills
# without a library slot of their own (2 missed, label accuracy 0.67);
# candidates with a freshly drawn library at the change may free one.
# Same phase order as the paper-figure spec, 15 runs.
description: Continuous learning on 1-D synthetic data with the IWAE over the canvas term and restart candidates at each phase change (issue 19).
dataset: synthetic-1d
seeds: 15
eval_every: 500
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000, at_phases: true}
  iwae: canvas
  phases:
    - {start: 0, skills: [0, 2]}
    - {start: 3000, skills: [0, 2, 3, 5]}
    - {start: 6000, skills: [0, 1, 2, 3, 4, 5]}
