# Issue 19: experiments/teaching-2d-standin-paper-split-iwae-canvas-revive-redundant.yaml
# with N_max 6 (Table I gives 5, the most segments in the data). Why: the
# 5-move test demonstrations are cut into 3 although the true cuts with the
# learned library fit 2.6-2.8 times better (examples/oracle_cuts); with
# N_max = 5 a model that cuts one move in two has no iteration left and must
# merge two later ones, so the way from too few segments to the right number
# may be closed. Not in the paper. 5 runs.
description: 2-D teaching stand-in, test set from the training demonstrations, IWAE over the canvas term, unused and redundant slots revived, N_max 6 (Table I gives 5), 5 runs (issue 19).
dataset: teaching-2d-standin
seeds: 5
eval_every: 500
data:
  source:
    test_demonstrations: 0
model:
  n_max: 6
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  iwae: canvas
  revive_every: 1000
  revive_redundant: 0.1
