# Issue 19, question 5 (continuous learning):
# experiments/continuous-revive-redundant.yaml with restart candidates at each
# phase change as well (`restarts.at_phases`, as in
# experiments/continuous-phase-restarts.yaml). Why: in continuous-revive-redundant
# a run learns all 6 skills exactly when its segment count is right by the end
# of phase 2 (count >= 0.70 at iteration 6,000 in every run that ends with none
# missed, <= 0.40 in every one that does not); the failed runs keep composites
# (two moves as one segment) from then on, and the revivals, which act on the
# library, copy slots to the last check without splitting them. Candidates
# scored on the new phase's data give each phase change a choice of a
# composite-free start. Not in the paper.
description: Continuous learning on 1-D synthetic data, the paper's IWAE, revival every 500 iterations of unused slots and of the cheapest-to-remove used one, restart candidates at each phase change (not the paper's), 15 runs (issue 19).
dataset: synthetic-1d
seeds: 15
eval_every: 500
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000, at_phases: true}
  revive_every: 500
  revive_redundant: 0.25
  phases:
    - {start: 0, skills: [0, 2]}
    - {start: 3000, skills: [0, 2, 3, 5]}
    - {start: 6000, skills: [0, 1, 2, 3, 4, 5]}
