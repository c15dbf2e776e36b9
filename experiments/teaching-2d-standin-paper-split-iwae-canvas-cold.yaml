# Issue 19: experiments/teaching-2d-standin-paper-split-iwae-canvas.yaml
# with the Gumbel temperature schedule of Table I's other three columns
# (1 -> 0.2 by a cosine over 30k) instead of teaching's (2 -> 0.5). Seed 0 of
# the spec with teaching's schedule reconstructs its test set at -5,610 with
# one-hot skills (the test model) and at -782 with relaxed skills at 0.5,
# best of 20: its skills are mixed. The held temperatures were tried with
# the joint IWAE (teaching-2d-standin-cool, -cooler) and did not help; this
# asks whether a colder schedule does once the IWAE compares canvases only.
# 5 runs.
description: 2-D teaching stand-in, test set from the training demonstrations, IWAE over the canvas term, temperature (1, 0.2, 30k), 5 runs (issue 19).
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
  temperature: {start: 1.0, end: 0.2, iterations: 30000}
