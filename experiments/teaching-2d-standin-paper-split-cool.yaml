# Issue 19, the goal run for teaching: the paper's reading of the test split
# (experiments/teaching-2d-standin-paper-split.yaml: test set from the
# training demonstrations) with the Gumbel temperature held at Table I's final
# 0.5 from the first iteration (experiments/teaching-2d-standin-cool.yaml), 10
# runs, as the issue's goals are medians of 10 seeds. Not the paper's schedule
# (Table I: a cosine from 2 to 0.5 over 30k).
description: 2-D teaching stand-in, test set from the training demonstrations, Gumbel temperature 0.5 throughout, 10 runs (issue 19, goals).
dataset: teaching-2d-standin
seeds: 10
eval_every: 500
data:
  source:
    test_demonstrations: 0
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  temperature: {start: 0.5, end: 0.5, iterations: 30000}
