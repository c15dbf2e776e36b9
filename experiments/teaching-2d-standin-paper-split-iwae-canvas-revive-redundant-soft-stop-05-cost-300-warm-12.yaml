# Issue 19: experiments/teaching-2d-standin-paper-split-iwae-canvas-revive-redundant-soft-stop-05-cost-300.yaml
# with the Gumbel temperature ending at 1.2 instead of Table I's 0.5 (a cosine
# from 2 over 30k). Why: -cost-300 seeds 0-2 counted 0.85-0.97 of the test
# demonstrations right from iteration 7,000-9,000 on, while the temperature
# was 1.8-1.0, and each lost it within 500 iterations as it fell to 0.84,
# 0.98 and 1.02 (the single moves gained a cut). 1.2 stays above all
# three. Not in the paper. 5 runs.
description: 2-D teaching stand-in, test set from the training demonstrations, IWAE over the canvas term, unused and redundant slots revived, soft stop tau 0.05, a cost of 300 nats per segment and the Gumbel temperature 2 -> 1.2 (not the paper's), 5 runs (issue 19).
dataset: teaching-2d-standin
seeds: 5
eval_every: 500
data:
  source:
    test_demonstrations: 0
model:
  soft_stop: 0.05
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  iwae: canvas
  revive_every: 1000
  revive_redundant: 0.1
  segment_cost: 300
  temperature: {start: 2.0, end: 1.2, iterations: 30000}
