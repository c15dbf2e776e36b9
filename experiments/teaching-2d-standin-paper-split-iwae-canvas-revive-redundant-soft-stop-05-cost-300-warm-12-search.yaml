# Issue 19: experiments/teaching-2d-standin-paper-split-iwae-canvas-revive-redundant-soft-stop-05-cost-300-warm-12.yaml
# (the same training runs, to the bit: seeds_of) with every evaluation by posterior search:
# per test demonstration the best-fitting of the test model's cut and 64 cuts
# drawn from q(z_d) (model.search: 64; no label is read). Why: on the five
# stored -warm-12 models the single moves are split by the mean of q(z_d)
# (c_1 median 0.46-0.85) while the true single segment reconstructs them
# 2.5-5x better, and examples/search_cuts with 64 draws raises the
# segment-count accuracy from 0.574-0.824 to 0.750-0.868 (median 0.818): the
# posterior holds the whole moves, its mean does not (IWAE rewards the best
# of K = 20 draws, the paper's test model uses the mean). Not in the paper.
# 10 runs (seeds 5-9 train models -warm-12 has not stored; their mean-cut
# scores come from examples/search_cuts with K = 0).
description: 2-D teaching stand-in, test set from the training demonstrations, IWAE over the canvas term, unused and redundant slots revived, soft stop tau 0.05, a cost of 300 nats per segment, the Gumbel temperature 2 -> 1.2 and posterior search with 64 draws in every evaluation (not the paper's), 10 runs (issue 19).
dataset: teaching-2d-standin
seeds: 10
seeds_of: teaching-2d-standin-paper-split-iwae-canvas-revive-redundant-soft-stop-05-cost-300-warm-12
eval_every: 500
data:
  source:
    test_demonstrations: 0
model:
  soft_stop: 0.05
  search: 64
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  iwae: canvas
  revive_every: 1000
  revive_redundant: 0.1
  segment_cost: 300
  temperature: {start: 2.0, end: 1.2, iterations: 30000}
