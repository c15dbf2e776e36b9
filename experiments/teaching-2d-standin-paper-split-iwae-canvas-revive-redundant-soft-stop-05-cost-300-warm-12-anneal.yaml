# Issue 19: experiments/teaching-2d-standin-paper-split-iwae-canvas-revive-redundant-soft-stop-05-cost-300-warm-12.yaml
# with the soft stop's tau lowered linearly from 0.05 at iteration 22,000 to 0
# at 28,000 and the hard stop from there (train.soft_stop_anneal). Why: -warm-12
# seeds 0 and 2 ended with single moves at c_1 = 0.84-0.85, just below t_eps
# 0.85, which count half a segment in soft training and a whole one in the
# hard test; the anneal ends training on the rule the test uses. Not in the
# paper. 5 runs.
description: 2-D teaching stand-in, test set from the training demonstrations, IWAE over the canvas term, unused and redundant slots revived, soft stop tau 0.05 lowered to the hard stop from 22k to 28k, a cost of 300 nats per segment and the Gumbel temperature 2 -> 1.2 (not the paper's), 5 runs (issue 19).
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
  soft_stop_anneal: {from: 22000, until: 28000}
  temperature: {start: 2.0, end: 1.2, iterations: 30000}
