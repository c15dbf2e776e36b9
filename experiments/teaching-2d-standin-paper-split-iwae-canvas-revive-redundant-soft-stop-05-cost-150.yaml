# Issue 19: experiments/teaching-2d-standin-paper-split-iwae-canvas-revive-redundant-soft-stop-05.yaml
# with a prior on the segment count, p(N) ~ exp(-150 N) (train.segment_cost,
# docs/model.md, "Soft stop"). Why: with the soft stop alone the count has a
# gradient and every run cuts the 3- and 5-move demonstrations into N_max = 5
# and the single moves into 2 (seed 0 at tau 0.02 and 0.05): the canvas gains
# about 300-500 nats per trajectory from each extra segment and KL_d charges
# about 1.5. A cost between what a true cut and a cut inside one move gain
# should hold the count; 150 is a guess from those gains, not fitted. Not in
# the paper. 5 runs.
description: 2-D teaching stand-in, test set from the training demonstrations, IWAE over the canvas term, unused and redundant slots revived, soft stop tau 0.05 and a cost of 150 nats per segment (not the paper's), 5 runs (issue 19).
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
  segment_cost: 150
