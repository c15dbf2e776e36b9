# Issue 19, question 5 (continuous learning): experiments/continuous.yaml (the
# paper's IWAE over the whole ELBO) with the revivals of
# experiments/continuous-iwae-canvas-revive-redundant.yaml (`revive_every:
# 500`, `revive_redundant: 0.25`; docs/model.md, "Reviving unused skills").
# Why: the three stored `continuous` seeds that learn all 6 skills cut at
# boundary F1 0.957-0.965 (count 1.000), and the plain synthetic-1d runs,
# also with the paper's IWAE, at 0.933 with none missed; the canvas IWAE
# runs learn the library with revivals (14 of 15) but their cuts lie off by
# a run-wide constant, and without revivals (synthetic-1d-iwae-canvas-warm-08)
# the canvas IWAE misses the two long moves from the first iterations. So this
# run asks whether the revivals complete the library under the paper's own
# objective without moving the cuts. Not in the paper.
description: Continuous learning on 1-D synthetic data, the paper's IWAE, revival every 500 iterations of unused slots and of the cheapest-to-remove used one (not the paper's), 15 runs (issue 19).
dataset: synthetic-1d
seeds: 15
eval_every: 500
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  revive_every: 500
  revive_redundant: 0.25
  phases:
    - {start: 0, skills: [0, 2]}
    - {start: 3000, skills: [0, 2, 3, 5]}
    - {start: 6000, skills: [0, 1, 2, 3, 4, 5]}
