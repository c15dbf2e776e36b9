# Issue 19: experiments/teaching-2d-standin-paper-split-iwae-canvas-revive-redundant.yaml
# with train.t_eps_late: Table I's t_eps 0.85 for the first 20,000
# iterations, 0.95 from then on. Why: the hard stop (iteration n active only
# while c_{n-1} < t_eps) gives the segment count no gradient. At 0.85 the
# library learns the 12 moves (at the floor in 5 of 5 runs) but every run
# cuts the 5-move demonstrations into 3, though the true cuts fit 2.6-2.8
# times better; at 0.95 from the start (-t-eps-95, seeds 0-1) nearly all
# trajectories are cut into 5 and the library learns pieces. Raised at
# 20,000 (the revive-redundant runs' counts had settled by 10,500-18,500,
# their libraries by about 20,000), a 5-move demonstration can gain a
# segment across a narrower empty tail while the skills are whole moves.
# docs/model.md, "Raising t_eps late". Not in the paper. 5 runs.
description: 2-D teaching stand-in, test set from the training demonstrations, IWAE over the canvas term, unused and redundant slots revived, t_eps 0.85 (Table I) for 20,000 iterations and 0.95 from then on, 5 runs (issue 19).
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
  t_eps_late: {from: 20000, t_eps: 0.95}
