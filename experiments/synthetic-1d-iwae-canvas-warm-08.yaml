# Issue 19, question 5 (continuous learning), one cause at a time:
# experiments/synthetic-1d-iwae-canvas-revive-redundant-warm-08.yaml without
# its revivals (no `revive_every`, no `revive_redundant`). Why: that control
# (no phases) shifts the cuts by a run-wide constant in 4 of 5 seeds
# (median F1 0.395), while the plain synthetic-1d runs
# (experiments/synthetic-1d.yaml) cut at 0.933 and the one phased run
# without revival (continuous-iwae-canvas, seed 0) at 0.962. Of the three
# procedures that control adds to synthetic-1d (revivals, canvas IWAE, the
# warm end of the temperature), this run removes the revivals: if it cuts
# at about 0.93, the offset comes from the revivals; if not, from the canvas
# IWAE or the temperature. Sibling: synthetic-1d-iwae-canvas-revive-redundant
# (the revivals kept, Table I's temperature). Not in the paper.
description: 1-D synthetic without phases, canvas IWAE, the Gumbel temperature 1 -> 0.8 (not the paper's), no revival, 5 runs (issue 19, control for continuous learning).
dataset: synthetic-1d
seeds: 5
eval_every: 500
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  iwae: canvas
  temperature: {start: 1.0, end: 0.8, iterations: 30000}
