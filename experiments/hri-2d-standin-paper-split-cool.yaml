# Issue 19, the goal run for HRI: the paper's reading of the test split
# (experiments/hri-2d-standin-paper-split.yaml: test cuts from the 10 training
# executions) with the Gumbel temperature held at 0.2 from the first iteration
# (experiments/hri-2d-standin-cool.yaml), 10 runs, as the issue's goals are
# medians of 10 seeds. Not the paper's schedule (Table I: a cosine from 1 to
# 0.2 over 30k); docs/reproduction.md, "Human-motion claims", says why.
description: 2-D HRI stand-in, test cuts from the training executions, Gumbel temperature 0.2 throughout, 10 runs (issue 19, goals).
dataset: hri-2d-standin
seeds: 10
eval_every: 500
data:
  source:
    test_executions: 0
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  temperature: {start: 0.2, end: 0.2, iterations: 30000}
