# Issue 19: experiments/teaching-2d-standin-paper-split-iwae-canvas-revive-redundant.yaml
# with t_eps 0.9, between Table I's 0.85 and -t-eps-95's 0.95. Why: the
# hard stop (iteration n active only while c_{n-1} < t_eps) gives no
# gradient toward a change of the segment count; at 0.85 every run cuts the
# 5-move demonstrations into 3, and at 0.95 (-t-eps-95, seed 0) 989 of 1,000
# of them into 5 but every 1-move one into 2 and 881 of the 3-move ones into
# 5, with a library of pieces. This asks whether the count follows t_eps
# alone. Not in the paper. 5 runs.
description: 2-D teaching stand-in, test set from the training demonstrations, IWAE over the canvas term, unused and redundant slots revived, t_eps 0.9 (Table I gives 0.85), 5 runs (issue 19).
dataset: teaching-2d-standin
seeds: 5
eval_every: 500
data:
  source:
    test_demonstrations: 0
model:
  t_eps: 0.9
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  iwae: canvas
  revive_every: 1000
  revive_redundant: 0.1
