# Issue 19, question 2 (test split): the teaching stand-in of
# experiments/teaching-2d-standin.yaml with the test set augmented from the 223
# training demonstrations (`test_demonstrations: 0`, with the test set's own
# augmentation noise) instead of 30 held-out ones, everything else unchanged,
# 5 runs; as experiments/hri-2d-standin-paper-split.yaml.
description: 2-D teaching stand-in, test set from the training demonstrations (the paper's likely reading), Table I hyperparameters, 5 runs (issue 19, test split).
dataset: teaching-2d-standin
seeds: 5
eval_every: 500
data:
  source:
    test_demonstrations: 0
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
