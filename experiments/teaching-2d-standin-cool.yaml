# Issue 19: the teaching stand-in of experiments/teaching-2d-standin.yaml with
# the Gumbel temperature held at Table I's final 0.5 from the first iteration
# (Table I: a cosine from 2 to 0.5 over 30k, so above 1.6 for the first 10,000
# iterations). As experiments/hri-2d-standin-cool.yaml for HRI: the stored runs
# place about half the true boundaries from iteration 3,000 on, and a hot
# relaxed z_s lets one segment mix skills (docs/reproduction.md, "Human-motion
# claims"). Everything else unchanged. 5 runs.
description: 2-D teaching stand-in, Gumbel temperature 0.5 throughout instead of (2, 0.5, 30k), 5 runs (issue 19, mixed skills).
dataset: teaching-2d-standin
seeds: 5
eval_every: 500
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  temperature: {start: 0.5, end: 0.5, iterations: 30000}
