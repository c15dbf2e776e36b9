# Issue 18: experiments/mocap6.yaml with the RNN reading the standardised
# 12-channel trajectory (`model.preprocess: identity`, the paper's other
# preprocessing, Sec. II-A) instead of its mean absolute velocity over the
# channels. The speed alone cannot tell one periodic exercise from another of
# similar tempo; docs/reproduction.md ("mocap6") finds SKID's seed 0 with one
# generic skill over a third of the frames and boundaries near the AR-HMM's
# in F1. Everything else as the mocap6 spec; docs/model.md, "Preprocessing
# p(tau)". 10 runs.
description: CMU mocap6 with p(tau) the identity (the standardised trajectory) instead of the mean velocity, S = 12, 10 runs (issue 18).
dataset: mocap6
seeds: 10
eval_every: 500
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
model:
  preprocess: identity
