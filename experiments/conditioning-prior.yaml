# Not a figure of the paper: the 1-D runs of synthetic-1d.yaml with the
# conditioning layer read as the conditional prior p(z_s^n | z_s^{n-1}) of the
# paper's Eq. (1), fitted to the posterior's skill transitions, instead of as
# logits added to the encoder (Sec. II-B's text). With the paper's reading the
# layer stays near uniform in every run (docs/reproduction.md, Fig. 4 claim);
# docs/model.md, "Conditional prior", has the reasons and the reduced runs.
# Everything else, including the two procedure choices, is synthetic-1d.yaml.
description: 1-D synthetic data set, Table I, conditioning layer as the conditional prior of Eq. (1), 10 runs (Fig. 4 claim).
dataset: synthetic-1d
seeds: 10
eval_every: 500
model:
  conditioning: prior
train:
  ema: 0.998
  restarts: {candidates: 5, iterations: 1000}
