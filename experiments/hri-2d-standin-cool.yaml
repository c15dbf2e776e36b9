# Issue 19: the HRI stand-in of experiments/hri-2d-standin.yaml with the Gumbel
# temperature held at 0.2 from the first iteration (Table I: a cosine from 1 to
# 0.2 over 30k, so it is still above 0.8 for the first 10,000 iterations).
# Every stored run segments the test set well early (segment-count accuracy
# 0.66-0.78 at iteration 1,000-3,000) and then falls in steps to 0.59 and 0.22
# between iterations 2,000 and 15,000, while the temperature is 0.6-1.0: the
# relaxed skill codes are soft enough there for one segment to mix several
# skills (docs/reproduction.md, "Human-motion claims"). A lower final
# temperature (experiments/hri-2d-standin-cold.yaml) falls the same way.
# Here the skills are near one-hot from the start. Everything else unchanged.
description: 2-D HRI stand-in, Gumbel temperature 0.2 throughout instead of (1, 0.2, 30k), 5 runs (issue 19, mixed skills).
dataset: hri-2d-standin
seeds: 5
eval_every: 500
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  temperature: {start: 0.2, end: 0.2, iterations: 30000}
