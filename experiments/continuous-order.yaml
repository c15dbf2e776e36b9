# Issue 19, question 5 (continuous learning): experiments/continuous.yaml with
# another phase order, everything else unchanged, 15 runs. The stored order
# shows -1 <-> 0 first (ids 0, 2): every demonstration alternates between the
# two, so a round-trip skill explains a two-skill demonstration as well as two
# single moves, and such composites occupy slots the later skills need
# (docs/reproduction.md, "In continuous learning ..."). Here phase 1 shows
# -1 -> 0 and +1 -> 0 (ids 0, 5): both end at 0, so no demonstration chains
# them and every phase-1 demonstration is one skill; phase 2 adds the moves
# out of 0 (0 -> -1, 0 -> +1: ids 2, 3), phase 3 the long ones (1, 4). The
# paper does not say which skills each phase shows.
description: Continuous learning on 1-D synthetic data, skills shown 2 -> 4 -> 6 in an order whose first phase has no chains (issue 19).
dataset: synthetic-1d
seeds: 15
eval_every: 500
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
  phases:
    - {start: 0, skills: [0, 5]}
    - {start: 3000, skills: [0, 2, 3, 5]}
    - {start: 6000, skills: [0, 1, 2, 3, 4, 5]}
