# CI-sized check of the harness end to end (run, skip, resume, collect,
# verify). It is too short to learn anything; it only has to run fast.
description: Tiny 1-D synthetic run for CI and the harness tests.
dataset: synthetic-1d
seeds: 3
eval_every: 50                  # 4 points per curve
data:
  source:
    train_per_count: 100        # 300 training trajectories instead of 30,000
    test_per_count: 20          # 60 test trajectories
train:
  iterations: 200
  batch: 16
  k_samples: 4
  c_d: {iterations: 200}        # Table I schedules span the whole run
  c_s: {iterations: 200}
  temperature: {iterations: 200}
