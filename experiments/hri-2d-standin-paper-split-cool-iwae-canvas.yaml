# Issue 19: experiments/hri-2d-standin-paper-split-cool.yaml (test cuts from
# the training executions, Gumbel temperature held at 0.2) with the IWAE over
# the canvas term only (`train.iwae: canvas`; docs/model.md, "IWAE on the
# canvas"): in the stored runs the skill library's term, one per active
# segment at sigma 0.02, sits inside the log-mean-exp, so the importance
# weights favour the samples with fewer segments; the held-temperature runs
# still cut the 4-segment test cuts in 2 or 3. 10 runs.
description: 2-D HRI stand-in, test cuts from the training executions, Gumbel temperature 0.2 throughout, IWAE over the canvas term, 10 runs (issue 19).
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
  iwae: canvas
