# Issue 19: the HRI stand-in of experiments/hri-2d-standin.yaml with
# straight-through skill samples in training (`model.skill_sample:
# straight-through`: the decoder reads the one-hot of the Gumbel-softmax
# sample's argmax, the gradient is the relaxed sample's), everything else
# unchanged, 5 runs. The stored runs' final models reconstruct their test set
# with log-likelihood about -170 when z_s is the relaxed sample at the final
# temperature 0.2 (the best of 20 draws), about -2,000 at temperature 0.01 and
# -3,400 with the test model's one-hot z_s: training mixes skills, as the
# paper's "Limitations" say, and one mixed segment covers several moves, so
# the test model under-segments (docs/reproduction.md, "Human-motion claims").
# This spec trains the decoder on single skills. Not the paper's method.
description: 2-D HRI stand-in, straight-through Gumbel-softmax skills in training (not the paper's), Table I hyperparameters, 5 runs (issue 19).
dataset: hri-2d-standin
seeds: 5
eval_every: 500
model:
  skill_sample: straight-through
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
