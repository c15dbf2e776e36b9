# Issue 19: experiments/teaching-2d-standin-paper-split-iwae-canvas-revive-redundant.yaml
# with the inference network drawn afresh at iteration 15,000
# (`train.reinit_inference`; docs/model.md, "Re-initialising the inference
# network"). Why: in seeds 0 and 1 of that spec the library is near the floor
# on the true cuts (1.3 times it, no skill missed, label accuracy 0.86), yet
# 5-move demonstrations are cut into 3 (799 and 815 of 1,000) from about
# iteration 10,000, when the library still held mixtures, to the end; 64 more
# posterior draws find no better cuts. A fresh inference network that learns
# against the better library asks whether that segmentation is a local
# optimum. 15,000 is half the run: by then (seed 0) the label accuracy is 0.66-0.70 and
# the revivals have split the mixed slots; the temperature is still falling.
# Not in the paper. 5 runs.
description: 2-D teaching stand-in, test set from the training demonstrations, IWAE over the canvas term, unused and redundant skills revived every 1,000 iterations, the inference network drawn afresh at iteration 15,000, Table I hyperparameters, 5 runs (issue 19).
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
  reinit_inference: 15000
