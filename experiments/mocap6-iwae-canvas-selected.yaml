# Issues 18 and 19: experiments/mocap6.yaml with the two changes that met
# issue 19's goals on the HRI stand-in
# (experiments/hri-2d-standin-paper-split-iwae-canvas-selected.yaml): the
# IWAE over the canvas term only (`train.iwae: canvas`; docs/model.md, "IWAE
# on the canvas") and the model selected without labels on 1,000 held-out
# training cuts (`train.validation`; docs/model.md, "Selected model"). mocap6
# seed 0's cut-test segment-count accuracy falls while its train LL rises
# and its test LL falls then recovers (docs/reproduction.md, mocap6), the
# HRI pattern these two changes fixed. Whether they help where the skill
# model itself is the limit (a stretched template on periodic exercises is
# near a constant pose) is what this asks. Everything else as the mocap6
# spec. 10 runs.
description: CMU mocap6, IWAE over the canvas term, model selected on 1,000 held-out training cuts, S = 12, 10 runs (issues 18 and 19).
dataset: mocap6
seeds: 10
eval_every: 500
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  iwae: canvas
  validation: 1000
