# Issue 19: experiments/synthetic-1d.yaml with the Gumbel temperature held at
# Table I's final 0.2 from the first iteration, as
# experiments/hri-2d-standin-cool.yaml does for HRI: does the change that keeps
# the HRI stand-in from mixing skills cost anything where the paper's cosine
# from 1 to 0.2 works? Everything else unchanged. 5 runs.
description: 1-D synthetic, Gumbel temperature 0.2 throughout instead of (1, 0.2, 30k), 5 runs (issue 19, control for the held temperature).
dataset: synthetic-1d
seeds: 5
eval_every: 500
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  temperature: {start: 0.2, end: 0.2, iterations: 30000}
