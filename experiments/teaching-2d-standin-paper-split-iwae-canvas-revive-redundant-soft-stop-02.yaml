# Issue 19: experiments/teaching-2d-standin-paper-split-iwae-canvas-revive-redundant.yaml
# with the soft stop of width tau = 0.02 (model.soft_stop, docs/model.md,
# "Soft stop"), t_eps at Table I's 0.85. Why: with the hard stop the segment
# count gets no gradient; the -t-eps-* specs showed that the count follows
# t_eps (5-move demonstrations in 3 at 0.85, single moves split at 0.9-0.95),
# not the data. In training each iteration's terms are weighted by
# sigmoid((t_eps - c_{n-1}) / tau), so a segment can fade in or out; the test
# model stops hard. Not in the paper. 5 runs.
description: 2-D teaching stand-in, test set from the training demonstrations, IWAE over the canvas term, unused and redundant slots revived, soft stop tau 0.02 (not the paper's), 5 runs (issue 19).
dataset: teaching-2d-standin
seeds: 5
eval_every: 500
data:
  source:
    test_demonstrations: 0
model:
  soft_stop: 0.02
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  iwae: canvas
  revive_every: 1000
  revive_redundant: 0.1
