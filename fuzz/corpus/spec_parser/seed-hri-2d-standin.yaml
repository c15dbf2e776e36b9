# Figs. 5 and 6 (2-D HRI): train/test log-likelihood bands and missed skills over
# 10 runs. The data are a SIMULATED STAND-IN: the recordings of Koert et al. 2019
# are not public, so src/data/hri.rs follows the paper's recipe (10 task
# executions of a hand among 4 goals, 1,000 cuts of 2-5 goals, augmented to
# 30,000) with a simulated person; docs/data.md lists every parameter. All
# hyperparameters are Table I's 2D HRI column (preset `hri-2d-standin`), so the
# spec changes only the run count and the two procedure choices below.
# As in synthetic-1d.yaml: averaged test model and 5 restarts of 1,000
# iterations (docs/model.md, "Restarts", "Averaged test model").
description: 2-D HRI stand-in (simulated, not the paper's recordings), Table I hyperparameters, 10 runs (Figs. 5, 6).
dataset: hri-2d-standin
seeds: 10
eval_every: 500
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
