# Issue 19, question 5 (continuous learning): experiments/continuous-iwae-canvas-revive-every.yaml
# (canvas IWAE, a revival check every 500 iterations) plus train.revive_redundant:
# at each check the *used* slot that is cheapest to remove (its segments redrawn
# by the best other skill) is revived too when that adds under 25 % to the
# squared error of all segments. Why: in the revive-every runs what holds the
# slots of phase 3's long moves are used pieces of moves (2-5 % of segments,
# above any line of use). `examples/removal_cost` on the stored final models:
# those pieces cost 0.04-0.14, every real skill 0.53-2.9 (17 in a run that
# learned all 6), so 0.25 lies between them (docs/model.md, "Reviving unused
# skills"). Not in the paper.
description: Continuous learning on 1-D synthetic data, canvas IWAE, revival every 500 iterations of unused slots and of the cheapest-to-remove used one (issue 19).
dataset: synthetic-1d
seeds: 15
eval_every: 500
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  iwae: canvas
  revive_every: 500
  revive_redundant: 0.25
  phases:
    - {start: 0, skills: [0, 2]}
    - {start: 3000, skills: [0, 2, 3, 5]}
    - {start: 6000, skills: [0, 1, 2, 3, 4, 5]}
