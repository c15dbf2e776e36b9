# Issue 19: experiments/teaching-2d-standin-paper-split-iwae-canvas-revive-redundant.yaml
# with the duration prior's mean mu_d = -1.4 instead of Table I's -0.5. Why:
# with the library at the floor (5 of 5 runs of that spec), 5-move
# demonstrations are still cut into 3, also by an inference network drawn
# afresh at iteration 15,000 (`-revive-redundant-reinit`, seed 1: 995 of
# 1,000). Under Table I's prior the median duration is sigmoid(-0.5) = 0.378
# of the trajectory, so prior-median durations give exactly 3 segments
# (0.378, 0.756, then past t_eps = 0.85). sigmoid(-1.4) = 0.198 gives 5,
# the most a teaching demonstration has; 1- and 3-move demonstrations then
# need longer durations than the prior's, as 5-move ones need shorter ones
# under Table I's. Not the paper's value. 5 runs.
description: 2-D teaching stand-in, test set from the training demonstrations, IWAE over the canvas term, unused and redundant skills revived every 1,000 iterations, duration prior mean -1.4 (Table I -0.5), 5 runs (issue 19).
dataset: teaching-2d-standin
seeds: 5
eval_every: 500
data:
  source:
    test_demonstrations: 0
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  iwae: canvas
  revive_every: 1000
  revive_redundant: 0.1
  mu_d: -1.4
