# Issue 19, question 5 (continuous learning), one cause at a time:
# experiments/synthetic-1d-iwae-canvas-revive-redundant-warm-08.yaml at
# Table I's temperature schedule (no `train.temperature`). Why: that control
# (no phases) shifts the cuts by a run-wide constant in 4 of 5 seeds
# (median F1 0.395), while the plain synthetic-1d runs
# (experiments/synthetic-1d.yaml) cut at 0.933. Of the three procedures that
# control adds to synthetic-1d (revivals, canvas IWAE, the warm end of the
# temperature), this run removes the warm end and keeps the revivals.
# Sibling: synthetic-1d-iwae-canvas-warm-08 (no revival). Not in the paper.
description: 1-D synthetic without phases, canvas IWAE, revival every 500 iterations of unused slots and of the cheapest-to-remove used one (not the paper's), Table I temperature, 5 runs (issue 19, control for continuous learning).
dataset: synthetic-1d
seeds: 5
eval_every: 500
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  iwae: canvas
  revive_every: 500
  revive_redundant: 0.25
