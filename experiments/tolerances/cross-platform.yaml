# `skid verify --rerun`: how far a rerun on another numeric platform (no FMA,
# another C library, compiler or crate versions; docs/reproducibility.md) may
# drift from the stored result, as the largest relative difference
# |a - b| / max(|a|, |b|) over all values of a metric. On the same numeric
# platform any difference fails. One chaotic run can exceed these without
# anything being wrong; `skid verify --distribution` compares seeds instead.
# Keys: `file:column` for CSV, `summary.json:dotted.key` for JSON,
# `file:*` for every column of a file, a bare file name for a binary file.
default: 0.1
metrics:
  # Training is chaotic: other float rounding gives another trajectory of the
  # optimiser, so only the summary statistics are held close.
  summary.json:final.test_ll: 0.1
  summary.json:best.test_ll: 0.05
  summary.json:final.boundary_f1: 0.15
  summary.json:best.boundary_f1: 0.1
  # Counts and iteration numbers may move by a step or a skill.
  summary.json:final.missed_skills: 1.0
  summary.json:best.missed_skills: 1.0
  summary.json:best.iteration: 1.0
  # Per-step values and parameters follow the trajectory, not the metric.
  curve.csv:*: .inf
  segments.csv.gz:*: .inf
  library.csv.gz:*: .inf
  library.csv:*: .inf
  conditioning.csv:*: .inf
  params.safetensors: .inf
