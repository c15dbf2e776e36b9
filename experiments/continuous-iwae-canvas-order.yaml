# Issue 19, question 5 (continuous learning): both changes that each removed
# one cause of the stored continuous runs' failure, together.
# `experiments/continuous-iwae-canvas.yaml` (the IWAE over the canvas term)
# removed the composites but left phase 3's new skills on slots that hold
# other skills; `experiments/continuous-order.yaml` shows a first phase with
# no chains (-1 -> 0 and +1 -> 0, ids 0 and 5), so no round-trip skill is
# learned there; phase 2 adds the moves out of 0 (ids 2, 3), phase 3 the long
# ones (1, 4). Everything else as continuous.yaml, 15 runs.
description: Continuous learning on 1-D synthetic data with the canvas IWAE and a first phase without chains (issue 19).
dataset: synthetic-1d
seeds: 15
eval_every: 500
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  iwae: canvas
  phases:
    - {start: 0, skills: [0, 5]}
    - {start: 3000, skills: [0, 2, 3, 5]}
    - {start: 6000, skills: [0, 1, 2, 3, 4, 5]}
