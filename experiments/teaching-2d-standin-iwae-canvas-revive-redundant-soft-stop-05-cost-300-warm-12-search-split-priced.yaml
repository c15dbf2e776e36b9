# Issue 19, question 2 (the test split) for the whole teaching stack:
# experiments/teaching-2d-standin-paper-split-iwae-canvas-revive-redundant-soft-stop-05-cost-300-warm-12-search-split-priced.yaml
# with teaching's default test set, the 30 simulated demonstrations never
# augmented for training (the held-out split), instead of test cuts from
# the training demonstrations. Why: the issue asks, under the held-out
# split, for the number and the cause of the rest of the gap; the only
# held-out teaching run with revivals so far is
# teaching-2d-standin-iwae-canvas-revive-redundant (rest-aware F1 0.546,
# count 0.667), which has none of the later changes (soft stop, segment
# cost, warm temperature, the search, directed splits, the price). Nothing
# else differs from the paper-split spec. Not in the paper.
description: 2-D teaching stand-in, held-out test demonstrations (teaching's default), IWAE over the canvas term, unused and redundant slots revived as copies tilted toward the far half of their source's segments, soft stop tau 0.05, a cost of 300 nats per segment, the Gumbel temperature 2 -> 1.2 and posterior search with 64 draws priced 300 nats per segment in every evaluation (not the paper's), 10 runs (issue 19).
dataset: teaching-2d-standin
seeds: 10
eval_every: 500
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
