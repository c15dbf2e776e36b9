# Issue 19: experiments/teaching-2d-standin-paper-split-iwae-canvas-revive-redundant.yaml
# with t_eps 0.95 (Table I and the design note give 0.85). Why: its library is
# at the floor and, on the 5-move test demonstrations, the true cuts with the
# best learned skill fit 2.6-2.8 times better than the model's own cuts
# (examples/oracle_cuts: MSE 0.062-0.067 against 0.160-0.176, 5 of 5 runs),
# yet 776-905 of 1,000 are cut into 3. Iteration n is active only while
# c_{n-1} < t_eps, a hard threshold without gradient: a last window that ends
# short of 1 leaves the canvas at 0 there, and the only gradient is to stretch
# it, i.e. to merge the last move into it, while the other way out (the next
# iteration turning on) has none. The 5-move demonstrations' last true
# boundary lies at 0.75-0.85 of their length (past 0.85 in 81 of 1,000), so
# at 0.85 a fifth segment turns on only if the first four stay short. Not in
# the paper. 5 runs.
description: 2-D teaching stand-in, test set from the training demonstrations, IWAE over the canvas term, unused and redundant slots revived, t_eps 0.95 (Table I gives 0.85), 5 runs (issue 19).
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
