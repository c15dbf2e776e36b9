# Issue 19: experiments/teaching-2d-standin-paper-split-iwae-canvas.yaml
# with straight-through skill samples in training (`model.skill_sample:
# straight-through`: the decoder reads the one-hot of the Gumbel-softmax
# sample's argmax, the gradient is the relaxed sample's; docs/model.md,
# "Straight-through skills"). On teaching the learned library, not the cuts,
# is what fails: the best learned skill on the true cuts fits 3-4 times worse
# than each true skill's mean path, and its decoded skills are mixtures that
# only the relaxed z_s of training makes work (docs/reproduction.md,
# "Inference or library?"). This spec trains the decoder on single skills.
# Not the paper's method. 5 runs.
description: 2-D teaching stand-in, test set from the training demonstrations, IWAE over the canvas term, straight-through Gumbel-softmax skills in training (not the paper's), 5 runs (issue 19).
dataset: teaching-2d-standin
seeds: 5
eval_every: 500
data:
  source:
    test_demonstrations: 0
model:
  skill_sample: straight-through
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  iwae: canvas
