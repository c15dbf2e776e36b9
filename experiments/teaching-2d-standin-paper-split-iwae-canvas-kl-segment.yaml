# Issue 19: experiments/teaching-2d-standin-paper-split-iwae-canvas.yaml
# (test cuts from the training demonstrations, IWAE over the canvas term,
# Table I's schedule) with the duration KL taken per segment
# (`train.kl_d: per-segment`; docs/model.md, "KL_d per segment"). Seed 0 of
# the spec without it cuts every 5-segment test demonstration into 2-4
# pieces (0 of 1,000 right) while its summed training KL_d is 9-11 nats
# against C_d <= 2 (gamma_d 3): each extra segment then costs its own KL
# three times over. This asks whether that is what keeps teaching from 5
# segments. 5 runs.
description: 2-D teaching stand-in, test set from the training demonstrations, IWAE over the canvas term, duration KL per segment, Table I hyperparameters, 5 runs (issue 19).
dataset: teaching-2d-standin
seeds: 5
eval_every: 500
data:
  source:
    test_demonstrations: 0
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  iwae: canvas
  kl_d: per-segment
