# Issue 19, question 5 (continuous learning): experiments/continuous-iwae-canvas-revive-redundant.yaml
# with the Gumbel temperature ending at 0.8 instead of Table I's 0.2 (a cosine
# from 1 over 30k, restarted at each phase). Why: seed 0 of -revive-redundant
# counted 0.999 of the test trajectories right at iterations 9,000-13,000 and
# lost it as the temperature fell below about 0.85 (single moves cut in two);
# on teaching, the temperature kept above 1.2 held the count the same way
# (experiments/teaching-2d-standin-paper-split-iwae-canvas-revive-redundant-soft-stop-05-cost-300-warm-12.yaml).
# Not in the paper.
description: Continuous learning on 1-D synthetic data, canvas IWAE, revival every 500 iterations of unused slots and of the cheapest-to-remove used one, the Gumbel temperature 1 -> 0.8 (not the paper's) (issue 19).
dataset: synthetic-1d
seeds: 15
eval_every: 500
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  iwae: canvas
  revive_every: 500
  revive_redundant: 0.25
  temperature: {start: 1.0, end: 0.8, iterations: 30000}
  phases:
    - {start: 0, skills: [0, 2]}
    - {start: 3000, skills: [0, 2, 3, 5]}
    - {start: 6000, skills: [0, 1, 2, 3, 4, 5]}
