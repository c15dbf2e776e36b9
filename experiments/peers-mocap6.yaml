# Issue 18: the two classical peers on mocap6, 10 seeds each, on the same data
# (preset data config, same test trajectories) and S as experiments/mocap6.yaml.
# Method parameters are the defaults of docs/peers.md; nothing is tuned here.
# The whole 6 sequences are scored by streaming (src/apply/whole.rs) as SKID's runs.
description: Peers velocity-minima and ar-hmm on mocap6, S = 12 as SKID, 10 seeds each (issue 18).
dataset: mocap6
seeds: 10
sweep:
  method: [velocity-minima, ar-hmm]
