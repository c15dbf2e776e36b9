# Issue 19, question 5 (continuous learning): experiments/continuous.yaml with
# restart candidates at each phase change as well (`restarts.at_phases`):
# candidate 0 continues as it is, candidates 1-4 with a freshly drawn skill
# library, each trained 1,000 steps on the new phase's data; the one whose test
# model explains the new phase's training trajectories best continues. The
# stored runs' phase-1 composites occupy the library slots that phase 3's new
# skills would need, and restarts inside phase 1 cannot free them
# (docs/reproduction.md, "In continuous learning ..."). Not in the paper.
# 15 runs, same phase order as the paper-figure spec.
description: Continuous learning on 1-D synthetic data with restart candidates at each phase change (issue 19, not in the paper).
dataset: synthetic-1d
seeds: 15
eval_every: 500
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000, at_phases: true}
  phases:
    - {start: 0, skills: [0, 2]}
    - {start: 3000, skills: [0, 2, 3, 5]}
    - {start: 6000, skills: [0, 1, 2, 3, 4, 5]}
