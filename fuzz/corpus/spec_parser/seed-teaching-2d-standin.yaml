# Figs. 5 and 6 (2-D teaching): train/test log-likelihood bands and missed skills
# over 10 runs. The data are a SIMULATED STAND-IN: the paper's 223 recorded
# demonstrations of moving 1-3 boxes among 4 stacking places are not public, so
# src/data/teaching.rs simulates 223 such demonstrations with a simulated person
# and augments them to 5,000 per box count; docs/data.md lists every parameter.
# All hyperparameters are Table I's 2D teaching column (preset
# `teaching-2d-standin`), so the spec changes only the run count and the two
# procedure choices below.
# As in synthetic-1d.yaml: averaged test model and 5 restarts of 1,000
# iterations (docs/model.md, "Restarts", "Averaged test model").
description: 2-D teaching stand-in (simulated, not the paper's recordings), Table I hyperparameters, 10 runs (Figs. 5, 6).
dataset: teaching-2d-standin
seeds: 10
eval_every: 500
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
