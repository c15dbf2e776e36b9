//! Scores introduced after a job finished, added to its stored outputs
//! (`skid rescore`): today the rest-aware boundary score of issue 19
//! (`crate::apply::rests`), as `rest_aware` in `summary.json`. A job gets
//! exactly what a rerun of it would write: a SKID run is reopened from its
//! stored parameters, a peer (seconds to fit, its parameters not reloadable)
//! is fitted again; either must reproduce the stored ±5-step boundary F1 to
//! the bit before anything is written. Only `summary.json` changes, and its
//! entry in `SHA256SUMS` with it.

use anyhow::{bail, Context, Result};

use super::{hashes, Job, Layout, Plan};
use crate::apply::rests;
use crate::config::Method;
use crate::training::outputs;

/// What became of each job of a plan.
#[derive(Debug, Default, PartialEq)]
pub struct Rescored {
    /// Scores added.
    pub added: usize,
    /// Jobs that had the scores already.
    pub present: usize,
    /// Jobs whose data have nothing to add (no rests).
    pub not_applicable: usize,
    /// Planned jobs without a finished folder.
    pub unfinished: usize,
}

/// Adds the missing scores to every finished job of `plan`; `report` hears of
/// each job as it is done ("added", "present", "n/a").
pub fn rescore(
    plan: &Plan,
    layout: &Layout,
    mut report: impl FnMut(&Job, &str),
) -> Result<Rescored> {
    let mut done = Rescored::default();
    for job in &plan.jobs {
        let dir = layout.job_dir(job);
        if !dir.join("summary.json").is_file() {
            done.unfinished += 1;
            continue;
        }
        let summary = outputs::read_summary(&dir)?;
        let what = if summary.rest_aware.is_some() {
            done.present += 1;
            "present"
        } else if !rests::has_rests(&job.config) {
            done.not_applicable += 1;
            "n/a"
        } else {
            add_rest_aware(job, &dir, summary.last.boundary_f1)?;
            hashes::record(
                &layout.results,
                &layout.sums_lock(),
                &[dir.join("summary.json")],
            )
            .with_context(|| format!("recording the hash of {}", dir.display()))?;
            done.added += 1;
            "added"
        };
        report(job, what);
    }
    Ok(done)
}

fn add_rest_aware(job: &Job, dir: &std::path::Path, stored_f1: Option<f64>) -> Result<()> {
    let cfg = &job.config;
    let score = match cfg.method {
        Method::Skid => rests::score_run(cfg, dir, stored_f1)?,
        Method::VelocityMinima | Method::ArHmm => {
            let run = crate::peers::run(cfg)?;
            let again = run.eval.metrics.boundary_f1;
            if again != stored_f1 {
                bail!(
                    "{}: fitted again, {:?} gives boundary F1 {again:?}, the job stored {stored_f1:?}: not scored",
                    dir.display(),
                    cfg.method
                );
            }
            crate::evaluation::rest_aware(&run.eval.segmentations, &run.data)
        }
    };
    let score = score.context("data with rests give a rest-aware score")?;
    outputs::add_rest_aware(dir, score)
}
