# mocap6 (issue 18): six real CMU motion-capture exercise sequences, 12 joint
# angles at 10 frames/s, every frame labelled with one of 12 exercises
# (experiments/data/mocap6/SOURCE.md). Table I has no column for it; the preset
# `mocap6` (src/config.rs, src/data/presets.rs) and docs/mocap6.md give each
# value and why: training on 2,000 random cuts of 5-10 s from the 6 sequences
# (1-4 exercise segments each), augmented to 10,000; S = 12, N_max = 4, the
# rest from Table I's 3D synthetic column (the other 12-skill set). The test
# set is 200 cuts of the same 6 sequences: the literature fits and scores the
# same sequences (unsupervised); whole sequences are scored by streaming
# `skid segment`. Same procedure choices as the other specs.
description: CMU mocap6 (real recordings, 6 sequences, 12 exercises), cuts of 5-10 s, S = 12, 10 runs.
dataset: mocap6
seeds: 10
eval_every: 500
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
