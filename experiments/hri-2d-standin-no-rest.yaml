# Issue 19, question 4 (rests): the HRI stand-in of experiments/hri-2d-standin.yaml
# with the rest at every goal removed (`dwell: [0, 0]`: the hand leaves a goal as
# soon as it arrives), everything else unchanged, 5 runs. The stand-in's true
# boundary is the middle of a 0.3-0.9 s rest, where any cut is as right as
# another; without rests the boundary is a single instant, so the gap between
# this spec and the paper-reading spec measures how much of the poor ±5-step
# boundary F1 the rests cause (docs/reproduction.md, "Human-motion claims").
description: 2-D HRI stand-in without rests at the goals (dwell 0), Table I hyperparameters, 5 runs (issue 19, rests).
dataset: hri-2d-standin
seeds: 5
eval_every: 500
data:
  source:
    human:
      dwell: [0.0, 0.0]
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
