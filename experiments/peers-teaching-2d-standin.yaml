# Issue 18: the two classical peers on teaching-2d-standin, 10 seeds each, on the same data
# (preset data config, same test trajectories) and S as experiments/teaching-2d-standin.yaml.
# Method parameters are the defaults of docs/peers.md; nothing is tuned here.
# Another data set is this file with its `dataset:` line changed.
description: Peers velocity-minima and ar-hmm on teaching-2d-standin, S of Table I, 10 seeds each (issue 18).
dataset: teaching-2d-standin
seeds: 10
sweep:
  method: [velocity-minima, ar-hmm]
