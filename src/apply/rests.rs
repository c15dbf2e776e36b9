//! The rest-aware boundary score of a finished run (issue 19, "the metric";
//! [`crate::evaluation::rest_aware`]): on data whose ground truth knows the
//! rests between movements (the human-motion stand-ins), a harness job stores
//! it as `rest_aware` in `summary.json`, so `runs.csv` has `rest_aware.f1`
//! beside `final.boundary_f1`. It scores the final test model, reopened from
//! the run folder as `skid segment` does; the same function adds it to runs
//! that finished before the score existed (`skid rescore`), and checks that the
//! reopened model reproduces the stored ±5-step F1 first.

use std::path::Path;

use anyhow::{bail, Context, Result};

use super::TrainedRun;
use crate::config::RunConfig;
use crate::data::DataSource;
use crate::evaluation::{self, metrics::BoundaryScore, BOUNDARY_TOLERANCE};

/// True if `cfg`'s data know their rests, decided from the config alone (so
/// other runs are not reopened, which would regenerate their data).
pub fn has_rests(cfg: &RunConfig) -> bool {
    matches!(
        cfg.data.source,
        DataSource::HriStandin(_) | DataSource::TeachingStandin(_)
    )
}

/// The rest-aware score of the SKID run in `run_dir` on its test set, if its
/// data know their rests. `stored_f1` is the run's final ±5-step F1: the
/// reopened model must give it again, to the bit, or nothing is scored.
pub fn score_run(
    cfg: &RunConfig,
    run_dir: &Path,
    stored_f1: Option<f64>,
) -> Result<Option<BoundaryScore>> {
    if !has_rests(cfg) {
        return Ok(None);
    }
    let run = TrainedRun::open(run_dir)?;
    let segs = run.segment_inputs(&run.test);
    let again = evaluation::boundary_score(&segs, &run.data, BOUNDARY_TOLERANCE)
        .context("a stand-in's test set has ground truth")?
        .f1;
    if stored_f1 != Some(again) {
        bail!(
            "{}: the reopened test model gives boundary F1 {again}, the run stored {stored_f1:?}: not scored",
            run_dir.display()
        );
    }
    Ok(evaluation::rest_aware(&segs, &run.data))
}
