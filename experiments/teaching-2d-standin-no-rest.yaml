# Issue 19, question 4 (rests): the teaching stand-in of
# experiments/teaching-2d-standin.yaml with the rests at the stacking places
# removed (`dwell: [0, 0]`, and the first and last rest `edge_dwell: [0, 0]`),
# everything else unchanged, 5 runs; as experiments/hri-2d-standin-no-rest.yaml.
description: 2-D teaching stand-in without rests at the places (dwell 0), Table I hyperparameters, 5 runs (issue 19, rests).
dataset: teaching-2d-standin
seeds: 5
eval_every: 500
data:
  source:
    edge_dwell: [0.0, 0.0]
    human:
      dwell: [0.0, 0.0]
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
