# Issue 19: the teaching stand-in with the Gumbel temperature held at 0.2 from
# the first iteration, the value HRI's held-temperature runs use
# (experiments/hri-2d-standin-cool.yaml). Held at Table I's final 0.5
# (experiments/teaching-2d-standin-cool.yaml) seed 0 stayed at teaching's
# plateau (segment-count accuracy 0.57, 2 skills missed): this asks whether a
# colder hold helps there or whether the cause on teaching is another one.
# Everything else unchanged. 5 runs.
description: 2-D teaching stand-in, Gumbel temperature 0.2 throughout instead of (2, 0.5, 30k), 5 runs (issue 19).
dataset: teaching-2d-standin
seeds: 5
eval_every: 500
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  temperature: {start: 0.2, end: 0.2, iterations: 30000}
