# Issue 19, question 2 (test split): the HRI stand-in of
# experiments/hri-2d-standin.yaml with the test set cut from the 10 training
# executions (`test_executions: 0`: new random cuts of the same recordings,
# augmented with the test set's own noise) instead of 2 held-out executions,
# everything else unchanged, 5 runs. The paper does not say where its test
# trajectories came from; most likely from the same augmented cuts, which this
# reads as. The held-out split of the paper-figure spec is the honest
# generalisation number; this one is the paper's reading
# (docs/reproduction.md, "Human-motion claims").
description: 2-D HRI stand-in, test cuts from the training executions (the paper's likely reading), Table I hyperparameters, 5 runs (issue 19, test split).
dataset: hri-2d-standin
seeds: 5
eval_every: 500
data:
  source:
    test_executions: 0
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
