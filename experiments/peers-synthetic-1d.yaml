# Issue 18: the two classical peers on synthetic-1d, 10 seeds each, on the same data
# (preset data config, same test trajectories) and S as experiments/synthetic-1d.yaml.
# Method parameters are the defaults of docs/peers.md; nothing is tuned here.
# Another data set is this file with its `dataset:` line changed.
description: Peers velocity-minima and ar-hmm on synthetic-1d, S of Table I, 10 seeds each (issue 18).
dataset: synthetic-1d
seeds: 10
sweep:
  method: [velocity-minima, ar-hmm]
