# Issue 19: experiments/teaching-2d-standin-paper-split-iwae-canvas.yaml (test
# set from the training demonstrations, IWAE over the canvas term, Table I's
# schedule) with the inference RNN of the other three data sets (H = 64
# instead of Table I's 32 for teaching). Seed 0 of the spec without it cuts
# 841 of 1,000 five-segment test demonstrations into 3 and none into 5, while
# velocity minima of the same speed profile count 0.75 of all test
# demonstrations right: the boundaries are in p(tau), the RNN does not place
# them. The RNN reads the whole T-vector p(tau) at every iteration and must
# give the next boundary after c; with 5 segments that is the hardest
# counting task of the four data sets on the smallest RNN. This asks whether
# the RNN's size is what keeps teaching below 5 segments. 5 runs.
description: 2-D teaching stand-in, test set from the training demonstrations, IWAE over the canvas term, RNN size 64 (Table I gives 32), Table I hyperparameters otherwise, 5 runs (issue 19).
dataset: teaching-2d-standin
seeds: 5
eval_every: 500
data:
  source:
    test_demonstrations: 0
model:
  hidden: 64
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  iwae: canvas
