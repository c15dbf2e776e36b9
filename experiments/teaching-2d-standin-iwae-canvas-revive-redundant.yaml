# Issue 19: experiments/teaching-2d-standin-paper-split-iwae-canvas-revive-redundant.yaml
# (IWAE over the canvas term, a revival check every 1,000 iterations of unused
# slots and of the used slot cheapest to remove, under 10 %) under the
# held-out split: the test set comes from the 30 simulated demonstrations
# never augmented for training (the data set's default, no `data.source`
# override). The paper-split spec is the paper's likely reading; this one is
# the honest generalisation number beside it. Not in the paper. 5 runs.
description: 2-D teaching stand-in, held-out test demonstrations, IWAE over the canvas term, every 1,000 iterations unused slots and the cheapest-to-remove used one (under 10 %) revived, Table I hyperparameters, 5 runs (issue 19).
dataset: teaching-2d-standin
seeds: 5
eval_every: 500
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  iwae: canvas
  revive_every: 1000
  revive_redundant: 0.1
