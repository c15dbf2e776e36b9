# Issue 18 with issue 19's finding: experiments/mocap6.yaml with the Gumbel
# temperature held at 0.2 from the first iteration (the preset: a cosine from 1
# to 0.2 over 30k). On the HRI stand-in the hot early temperature lets one
# segment mix skills and the segmentation falls while the temperature is still
# 0.6-1.0; holding it at 0.2 stopped that (docs/reproduction.md, "Human-motion
# claims"). mocap6 seed 0's cut-test segment-count accuracy also falls in the
# first 6,000 iterations (0.52 -> 0.37) and its library has one generic skill
# over a third of the frames. Everything else as the mocap6 spec. 10 runs.
description: CMU mocap6, Gumbel temperature 0.2 throughout instead of (1, 0.2, 30k), S = 12, 10 runs (issues 18 and 19).
dataset: mocap6
seeds: 10
eval_every: 500
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  temperature: {start: 0.2, end: 0.2, iterations: 30000}
