# Issue 19: experiments/teaching-2d-standin-paper-split-iwae-canvas-revive-redundant-soft-stop-05-cost-300-warm-12-search-split.yaml
# with model.search_cost: 300 (docs/model.md, "A price per segment"). Why:
# its runs cut too often at test time (6,546 predicted boundaries for 6,000
# true ones in seed 0; segment-count accuracy 0.790, goal 0.8): the search
# keeps the draw with the least squared error, and a draw with one more
# segment almost always fits a little better. Training already prices each
# segment at train.segment_cost = 300 nats (a geometric prior on the count);
# the search now scores its candidates by the same objective,
# log p(tau | z) - 300 N. The price is train.segment_cost's, chosen before
# any run and not tuned on the test labels. Training does not read the
# search, so each run's parameters are the -split run's of the same seed
# (seeds_of as -split's); only the evaluation differs. Not in the paper.
description: 2-D teaching stand-in, test set from the training demonstrations, IWAE over the canvas term, unused and redundant slots revived as copies tilted toward the far half of their source's segments, soft stop tau 0.05, a cost of 300 nats per segment, the Gumbel temperature 2 -> 1.2 and posterior search with 64 draws priced 300 nats per segment in every evaluation (not the paper's), 10 runs (issue 19).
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
  search_cost: 300
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  iwae: canvas
  revive_every: 1000
  revive_redundant: 0.1
  segment_cost: 300
  temperature: {start: 2.0, end: 1.2, iterations: 30000}
  revive_split: 2.0
