//! Whole recordings scored as the HMM segmentation literature scores them
//! (issue 18; docs/mocap6.md, "Evaluation"): a run that trained on cuts of
//! recordings with ground truth segments each whole recording by streaming
//! (`segment`, docs/apply.md) with its default window, the median training
//! cut, and is scored over all of them together: per-sample label accuracy
//! after one Hungarian matching (1 − normalised Hamming distance), boundary
//! F1 within ±5 samples, segments found against the true count.
//!
//! SKID (the test model, reopened from the run folder as `skid segment` does)
//! and every peer go through the same windows and the same scores, and a
//! harness job stores them in `whole/` beside its other outputs and as
//! `whole` in `summary.json` (so `runs.csv` has `whole.label_accuracy`, ...).

use std::path::Path;

use anyhow::{Context, Result};

use super::score::{self, Scores};
use super::segment::{segment_recordings, Segmenter};
use super::{outputs, TrainedRun, DEFAULT_TOLERANCE};
use crate::config::RunConfig;
use crate::data::recordings::whole_recordings;
use crate::data::resample::Recording;
use crate::data::{DataSource, Dataset};

/// The folder of a run's whole-recording outputs.
pub const DIR: &str = "whole";

/// The recordings `cfg` is scored on whole, if any (CSV data with cuts and
/// ground truth).
pub fn recordings_of(cfg: &RunConfig) -> Result<Option<Vec<Recording>>> {
    match &cfg.data.source {
        DataSource::Csv(c) => {
            whole_recordings(&cfg.data, c).with_context(|| format!("reading {}", c.path))
        }
        _ => Ok(None),
    }
}

/// Segments `recs` whole with `model` and writes `whole/segments.csv`,
/// `whole/labels.csv` and `whole/metrics.json` into `run_dir`.
pub fn score_recordings(
    model: &dyn Segmenter,
    data: &Dataset,
    skills: usize,
    recs: &[Recording],
    run_dir: &Path,
) -> Result<Scores> {
    let window = data
        .demo_duration
        .context("a data set of cuts records their median duration")?;
    let segmented = segment_recordings(model, recs, window);
    let scores = score::score(recs, &segmented, skills, DEFAULT_TOLERANCE)
        .context("every whole recording has ground truth")?;
    let dir = run_dir.join(DIR);
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    outputs::write(
        &dir,
        "segments.csv",
        outputs::segments_csv(&segmented).as_bytes(),
    )?;
    outputs::write(
        &dir,
        "labels.csv",
        outputs::labels_csv(recs, &segmented).as_bytes(),
    )?;
    outputs::write(
        &dir,
        "metrics.json",
        outputs::metrics_json(&scores)?.as_bytes(),
    )?;
    Ok(scores)
}

/// A finished SKID run of `cfg` in `run_dir`: its whole-recording scores, if
/// its data has any (reopens the run as `skid segment` does, so both agree;
/// other runs are not reopened, which would regenerate their data).
pub fn score_run(cfg: &RunConfig, run_dir: &Path) -> Result<Option<Scores>> {
    let Some(recs) = recordings_of(cfg)? else {
        return Ok(None);
    };
    let run = TrainedRun::open(run_dir)?;
    let skills = run.skills();
    score_recordings(&run, &run.data, skills, &recs, run_dir).map(Some)
}
