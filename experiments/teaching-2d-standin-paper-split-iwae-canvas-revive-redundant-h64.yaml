# Issue 19: experiments/teaching-2d-standin-paper-split-iwae-canvas-revive-redundant.yaml
# with RNN size 64 (Table I gives 32). Why: its library is at the floor and
# the true cuts fit the 5-move test demonstrations 2.6-2.8 times better than
# the model's (examples/oracle_cuts), and a fresh inference network trained
# against that library (`-reinit`) cuts them into 3 again; the RNN must find
# four rests from one linear read of the whole trajectory. `-h64` tested the
# size before the library was right (its library was 2-4 times the floor), so
# it could not tell. Not in the paper. 5 runs.
description: 2-D teaching stand-in, test set from the training demonstrations, IWAE over the canvas term, unused and redundant slots revived, RNN size 64 (Table I gives 32), 5 runs (issue 19).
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
  revive_every: 1000
  revive_redundant: 0.1
