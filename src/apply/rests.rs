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
    score_params(cfg, run_dir, "params.safetensors", stored_f1)
}

/// [`score_run`] for the test model in `params_file` of `run_dir` (the final
/// `params.safetensors`, or `params-selected.safetensors`); `stored_f1` is
/// the ±5-step F1 the run recorded for those parameters.
pub fn score_params(
    cfg: &RunConfig,
    run_dir: &Path,
    params_file: &str,
    stored_f1: Option<f64>,
) -> Result<Option<BoundaryScore>> {
    if !has_rests(cfg) {
        return Ok(None);
    }
    let run = TrainedRun::open_with(run_dir, params_file)?;
    let segs = run.segment_inputs(&run.test);
    let again = evaluation::boundary_score(&segs, &run.data, BOUNDARY_TOLERANCE)
        .context("a stand-in's test set has ground truth")?
        .f1;
    if stored_f1 != Some(again) {
        bail!(
            "{}: the test model of {params_file} gives boundary F1 {again}, the run stored {stored_f1:?}: not scored",
            run_dir.display()
        );
    }
    Ok(evaluation::rest_aware(&segs, &run.data))
}
