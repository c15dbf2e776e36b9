# Issue 19, question 3 (overfitting, model selection): the HRI stand-in of
# experiments/hri-2d-standin.yaml with 1,000 training trajectories held out of
# the gradient steps (`train.validation: 1000`); every evaluation also scores
# the test model on them, and the run reports the evaluation where that
# log-likelihood was highest as `selected` beside `final` (chosen without
# labels, never on the test set). The stored runs' test LL peaks at
# iteration 1,000-3,000 and then falls while the train LL rises; this spec
# asks what a model chosen that way segments. 5 runs.
description: 2-D HRI stand-in, model selected on 1,000 held-out training trajectories (not in the paper), Table I hyperparameters, 5 runs (issue 19, selection).
dataset: hri-2d-standin
seeds: 5
eval_every: 500
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  validation: 1000
