# Issue 19: the HRI stand-in of experiments/hri-2d-standin.yaml with the Gumbel
# temperature falling to 0.05 instead of 0.2 (Table I: (1, 0.2, 30k)), 5 runs.
# The paper's "Limitations": "using lower temperatures for the gumbel-softmax
# during training can help" against mixed skills, "the lower temperatures
# create higher variance in the gradients". The stored runs reconstruct their
# test set at -171 with relaxed skills at 0.2 and at -1,962 at 0.01
# (docs/reproduction.md, "Human-motion claims"). Everything else unchanged.
description: 2-D HRI stand-in, Gumbel temperature (1, 0.05, 30k) instead of (1, 0.2, 30k), 5 runs (issue 19, mixed skills).
dataset: hri-2d-standin
seeds: 5
eval_every: 500
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  temperature: {start: 1.0, end: 0.05, iterations: 30000}
