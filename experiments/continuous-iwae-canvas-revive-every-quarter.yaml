# Issue 19, question 5 (continuous learning):
# experiments/continuous-iwae-canvas-revive-every.yaml with a slot counted as
# unused below 4 % of the segments (`train.revive_below: 0.04`, about a
# quarter of the even share 1/S = 1/6) instead of 1 %. Chosen after seed 0 of
# that spec, which learned +1 -> -1 from a slot revived at iteration 7,000
# but kept -1 -> +1 missed to the end, drawn by a partial skill (0.45 ->
# 0.97) that had 30 of 1,266 segments (2.4 %) at every check from 13,000 on,
# so the 1 % line never revived it. docs/model.md, "Reviving unused skills".
# 15 runs.
description: Continuous learning on 1-D synthetic data with the IWAE over the canvas term and skills under 4 % of the segments revived every 500 iterations (issue 19).
dataset: synthetic-1d
seeds: 15
eval_every: 500
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  iwae: canvas
  revive_every: 500
  revive_below: 0.04
  phases:
    - {start: 0, skills: [0, 2]}
    - {start: 3000, skills: [0, 2, 3, 5]}
    - {start: 6000, skills: [0, 1, 2, 3, 4, 5]}
