# Issue 19, question 5 (continuous learning), one cause at a time:
# experiments/continuous-iwae-canvas-revive-redundant-warm-08.yaml without
# its phases, i.e. all 6 skills in the data from the first iteration. Why:
# on the final models of that spec the cuts lie off the true boundaries by
# a run-wide constant (cause 1, docs/reproduction.md), while the plain
# synthetic-1d runs (experiments/synthetic-1d.yaml) cut at F1 0.933 and the
# one phased run without revival (continuous-iwae-canvas) at 0.962. In
# seeds 1, 6 and 7 the last copy is made by iteration 7,000 and the F1 is
# still 0.24, 0.40 and 0.21 at 30,000, so the shift is not the late checks
# disturbing the cuts. This run asks whether the revivals and the rest of
# the procedure (canvas IWAE, the warm end of the temperature) shift the
# cuts without the phases (then the fix is in the revival), or only with
# them (then it is in what the first phases teach). Not in the paper.
description: 1-D synthetic without phases, canvas IWAE, revival every 500 iterations of unused slots and of the cheapest-to-remove used one, the Gumbel temperature 1 -> 0.8 (not the paper's), 5 runs (issue 19, control for continuous learning).
dataset: synthetic-1d
seeds: 5
eval_every: 500
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  iwae: canvas
  revive_every: 500
  revive_redundant: 0.25
  temperature: {start: 1.0, end: 0.8, iterations: 30000}
