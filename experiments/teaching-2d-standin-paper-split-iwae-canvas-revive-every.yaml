# Issue 19: experiments/teaching-2d-standin-paper-split-iwae-canvas.yaml (test
# set from the training demonstrations, IWAE over the canvas term, Table I's
# schedule) with unused library slots revived every 1,000 iterations
# (`train.revive_every`; docs/model.md, "Reviving unused skills"). S = 12 is
# exactly the number of moves, and 5 of the 10 stored teaching runs end with a
# slot under 1 % of the time while their learned skills are 3-4 times the
# floor on the true cuts ("Inference or library?"): with a slot missing, some
# slot must draw two moves. This asks whether filling dead slots lets the
# library learn the 12 moves. 5 runs.
description: 2-D teaching stand-in, test set from the training demonstrations, IWAE over the canvas term, unused skills revived every 1,000 iterations, Table I hyperparameters, 5 runs (issue 19).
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
  revive_every: 1000
