# Issue 19: the velocity-minima peer on the teaching stand-in with the test set
# cut from the training demonstrations (test_demonstrations: 0), the split of
# every teaching spec of question 5, so SKID's numbers there stand beside a
# peer's on the same test set (experiments/peers-teaching-2d-standin.yaml is
# the held-out split). Method parameters are the defaults of docs/peers.md.
description: Peer velocity-minima on teaching-2d-standin, test set from the training demonstrations, 10 seeds (issue 19).
dataset: teaching-2d-standin
seeds: 10
method: velocity-minima
data:
  source:
    test_demonstrations: 0
