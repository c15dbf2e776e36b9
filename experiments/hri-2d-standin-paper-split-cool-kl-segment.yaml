# Issue 19: experiments/hri-2d-standin-paper-split-cool.yaml (test cuts from
# the training executions, Gumbel temperature held at 0.2) with the duration
# KL taken per segment (`train.kl_d: per-segment`; docs/model.md, "KL_d per
# segment"): the held temperature stops the early fall, and the per-segment
# KL stops penalising the 4-segment cuts that the held-temperature runs
# still cut in 2 or 3. 10 runs.
description: 2-D HRI stand-in, test cuts from the training executions, Gumbel temperature 0.2 throughout, duration KL per segment, 10 runs (issue 19).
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
  kl_d: per-segment
