# Issue 19: experiments/teaching-2d-standin-paper-split-iwae-canvas-revive-redundant-t-eps-95.yaml
# with the duration prior's sigma_d 2 (Table I gives 1). Why: at t_eps 0.95
# the 5-move demonstrations are cut into 5 in every seed, but every 1-move
# demonstration is cut in two. One segment over a whole single move needs
# z_d >= 0.95 and, to leave no empty canvas tail, near 1 (at t_eps 0.85 the
# runs end it at 0.96): a logit near 3-4, whose KL under N(-0.5, 1) is
# 6-10 nats, each weighed by gamma_d = 3 above the capacity; a cut at 2/3
# costs about 1. Under N(-0.5, 2) the long segment's KL is a quarter of
# that, so the canvas and the library term decide the count more. Not in
# the paper. 5 runs.
description: 2-D teaching stand-in, test set from the training demonstrations, IWAE over the canvas term, unused and redundant slots revived, t_eps 0.95 (Table I gives 0.85), duration prior sigma_d 2 (Table I gives 1), 5 runs (issue 19).
dataset: teaching-2d-standin
seeds: 5
eval_every: 500
data:
  source:
    test_demonstrations: 0
model:
  t_eps: 0.95
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  iwae: canvas
  revive_every: 1000
  revive_redundant: 0.1
  sigma_d: 2.0
