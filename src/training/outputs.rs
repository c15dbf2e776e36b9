//! The files a run leaves in its output folder; the harness, tables and
//! figures read exactly these.
//!
//! - `curve.csv`: one row per evaluation ([`CurveRow`]);
//! - `summary.json`: resolved config, provenance, and the `final` and `best`
//!   (highest test LL) evaluations ([`Summary`]);
//! - `params.safetensors`: the learned parameters (`params.json.gz` for a peer method);
//! - `segments.csv.gz`: the test trajectories with segmentation, skills and reconstruction;
//! - `library.csv.gz`: each skill decoded from its one-hot, in data units;
//! - `conditioning.csv`: the conditioning layer's matrix beside the empirical
//!   transition frequencies of the test segmentations.
//!
//! Every file is written to a temporary name and renamed, so none is ever half-written.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};

use super::digits::four_digits;
use super::{best_and_final, Setup, State};
use crate::config::RunConfig;
use crate::data::{Dataset, Standardizer};
use crate::evaluation::{step_labels, true_step_labels, Evaluation};

/// Trajectories shown in `segments.csv`: evenly spaced over the test set, which is
/// ordered by skill count, so every count appears.
pub const SHOWN_TRAJECTORIES: usize = 8;

/// One evaluation during training.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CurveRow {
    pub iteration: u64,
    /// Mean over the iterations since the last row of the IWAE estimate of
    /// log p(tau | z) on training batches (continuous z_s), with constants.
    pub train_ll: f64,
    /// Test log-likelihood of the test model (hard z_s, z_d at its mean).
    pub test_ll: f64,
    pub kl_d: f64,
    pub kl_s: f64,
    pub temperature: f64,
    pub missed_skills: Option<usize>,
    pub boundary_f1: Option<f64>,
    pub segment_accuracy: Option<f64>,
    pub label_accuracy: Option<f64>,
    pub conditioning_error: Option<f64>,
    /// Continuous learning: how many true skills the training data showed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shown_skills: Option<usize>,
    /// With `train.validation`: the test model's log-likelihood on the
    /// held-out training trajectories.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub validation_ll: Option<f64>,
}

/// The metrics reported for one point of the run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Point {
    pub iteration: u64,
    pub test_ll: f64,
    pub train_ll: f64,
    pub missed_skills: Option<usize>,
    pub boundary_f1: Option<f64>,
    pub segment_accuracy: Option<f64>,
    pub label_accuracy: Option<f64>,
    pub conditioning_error: Option<f64>,
    /// With `train.validation`: the test model's log-likelihood on the
    /// held-out training trajectories.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub validation_ll: Option<f64>,
}

impl From<&CurveRow> for Point {
    fn from(r: &CurveRow) -> Self {
        Self {
            iteration: r.iteration,
            test_ll: r.test_ll,
            train_ll: r.train_ll,
            missed_skills: r.missed_skills,
            boundary_f1: r.boundary_f1,
            segment_accuracy: r.segment_accuracy,
            label_accuracy: r.label_accuracy,
            conditioning_error: r.conditioning_error,
            validation_ll: r.validation_ll,
        }
    }
}

/// `summary.json`. Deterministic: no timestamps (wall time lives in the harness's job.yaml).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub config: RunConfig,
    pub provenance: Provenance,
    #[serde(rename = "final")]
    pub last: Point,
    pub best: Point,
    /// With `train.restarts`: each candidate's score and the one kept.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub restarts: Option<super::RestartRecord>,
    /// Trained on cuts of recordings with ground truth: the scores of the
    /// whole recordings, segmented by streaming (`crate::apply::whole`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub whole: Option<crate::apply::score::Scores>,
    /// On data with rests between movements (the stand-ins): the rest-aware
    /// boundary score of the final test model on the test set
    /// (`crate::apply::rests`, issue 19).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rest_aware: Option<crate::evaluation::metrics::BoundaryScore>,
    /// With `train.validation` on data with rests: the rest-aware score of
    /// the selected model (`params-selected.safetensors`), as `rest_aware` is
    /// of the final one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub selected_rest_aware: Option<crate::evaluation::metrics::BoundaryScore>,
    /// With `train.validation`: the evaluation whose validation
    /// log-likelihood was highest, the model chosen without labels (issue 19).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub selected: Option<Point>,
    /// With `train.restarts.at_phases`: each phase change's candidates' scores
    /// and the one kept.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub phase_restarts: Vec<super::RestartRecord>,
    /// With `train.revive_unused`: the library slots each phase change revived.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub revived: Vec<super::revive::Revival>,
}

/// Adds the whole-recording scores to the `summary.json` of `dir`.
pub fn add_whole(dir: &Path, scores: crate::apply::score::Scores) -> Result<()> {
    update_summary(dir, |s| s.whole = Some(scores))
}

/// Adds the rest-aware boundary score to the `summary.json` of `dir`.
pub fn add_rest_aware(dir: &Path, score: crate::evaluation::metrics::BoundaryScore) -> Result<()> {
    update_summary(dir, |s| s.rest_aware = Some(score))
}

/// Adds the selected model's rest-aware score to `dir`'s summary.json.
pub fn add_selected_rest_aware(
    dir: &Path,
    score: crate::evaluation::metrics::BoundaryScore,
) -> Result<()> {
    update_summary(dir, |s| s.selected_rest_aware = Some(score))
}

/// The `summary.json` of `dir`, parsed.
pub fn read_summary(dir: &Path) -> Result<Summary> {
    let path = dir.join("summary.json");
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))
}

fn update_summary(dir: &Path, change: impl FnOnce(&mut Summary)) -> Result<()> {
    let mut summary = read_summary(dir)?;
    change(&mut summary);
    write_atomic(
        &dir.join("summary.json"),
        serde_json::to_string_pretty(&summary)?.as_bytes(),
    )
}

/// Where a result came from: the compact part of [`crate::provenance::Provenance`]
/// (job.yaml holds the full record).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    pub crate_version: String,
    pub git_commit: String,
    pub rustc: String,
    pub cpu: String,
    /// Numeric-platform fingerprint: results are bit-comparable when it matches.
    pub fingerprint: String,
}

impl Provenance {
    pub fn collect() -> Self {
        let p = crate::provenance::Provenance::detect();
        Self {
            crate_version: p.crate_version,
            git_commit: p.git_commit,
            rustc: p.rustc,
            cpu: p.cpu_model,
            fingerprint: p.fingerprint,
        }
    }
}

/// Writes `bytes` to `path` through a temporary file and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    crate::harness::atomic::write_atomic(path, bytes)
        .with_context(|| format!("writing {}", path.display()))
}

pub fn write_all(dir: &Path, setup: &Setup, state: &State, eval: &Evaluation) -> Result<()> {
    // Before summary.json, whose presence marks a complete run.
    if let Some(params) = &state.selected {
        write_atomic(&dir.join(SELECTED_PARAMS), &params.to_safetensors())?;
    }
    write_run(
        dir,
        &setup.cfg,
        (&setup.data, &setup.stdz),
        &state.curve,
        ("params.safetensors", &state.test_params().to_safetensors()),
        state.restarts.clone(),
        eval,
    )?;
    if state.phase_restarts.is_empty() && state.revived.is_empty() {
        return Ok(());
    }
    update_summary(dir, |s| {
        s.phase_restarts = state.phase_restarts.clone();
        s.revived = state.revived.clone();
    })
}

/// With `train.validation`: the test model of the evaluation reported as
/// `selected` (docs/model.md, "Selected model"); `params.safetensors` stays the final one.
pub const SELECTED_PARAMS: &str = "params-selected.safetensors";

/// The outputs of a run of a peer method (`crate::peers`): the same files as
/// SKID's, with the peer's fitted parameters in `params.json.gz` and a curve of
/// one row (docs/peers.md, "Outputs").
pub fn write_peer(dir: &Path, cfg: &RunConfig, run: &crate::peers::PeerRun) -> Result<()> {
    let m = &run.eval.metrics;
    // One row: the training LL as a window of one, no KL terms, no temperature.
    let row = CurveRow::new(run.iterations, &[run.train_ll, 0.0, 0.0, 1.0], 0.0, m);
    let params = serde_json::to_string_pretty(&run.params)?;
    write_run(
        dir,
        cfg,
        (&run.data, &run.stdz),
        &[row],
        (
            PEER_PARAMS,
            &crate::harness::gzip::compress(params.as_bytes()),
        ),
        Some(super::RestartRecord {
            scores: run.restart_scores.clone(),
            chosen: run.chosen,
        }),
        &run.eval,
    )
}

/// Every output file of a run; `params` is (file name, bytes).
fn write_run(
    dir: &Path,
    cfg: &RunConfig,
    data: (&Dataset, &Standardizer),
    curve: &[CurveRow],
    params: (&str, &[u8]),
    restarts: Option<super::RestartRecord>,
    eval: &Evaluation,
) -> Result<()> {
    let (best, last) = best_and_final(curve).context("the run has no evaluation")?;
    let summary = Summary {
        config: cfg.clone(),
        provenance: Provenance::collect(),
        last: last.into(),
        best: best.into(),
        restarts,
        whole: None,
        rest_aware: None,
        selected_rest_aware: None,
        selected: super::selected(curve).map(Point::from),
        phase_restarts: Vec::new(),
        revived: Vec::new(),
    };
    write_atomic(&dir.join("curve.csv"), curve_csv(curve).as_bytes())?;
    write_atomic(&dir.join(params.0), params.1)?;
    write_snapshot(dir, data, eval)?;
    // summary.json last: its presence marks a complete run.
    write_atomic(
        &dir.join("summary.json"),
        serde_json::to_string_pretty(&summary)?.as_bytes(),
    )
}

/// The test model's segmentations, gzip-compressed: the largest table of a
/// run (docs/harness.md, "Compressed segments").
pub const SEGMENTS: &str = "segments.csv.gz";

/// The decoded skill library, gzip-compressed as the segments are (the next
/// largest table: 125 kB plain for a mocap6 run).
pub const LIBRARY: &str = "library.csv.gz";

/// A peer's fitted parameters (JSON), gzip-compressed as the segments are.
pub const PEER_PARAMS: &str = "params.json.gz";

/// The test model's segmentations, library and conditioning.
fn write_snapshot(dir: &Path, data: (&Dataset, &Standardizer), eval: &Evaluation) -> Result<()> {
    write_atomic(
        &dir.join(SEGMENTS),
        &crate::harness::gzip::compress(segments_csv(data, eval).as_bytes()),
    )?;
    write_atomic(
        &dir.join(LIBRARY),
        &crate::harness::gzip::compress(library_csv(data.0, eval).as_bytes()),
    )?;
    write_atomic(
        &dir.join("conditioning.csv"),
        conditioning_csv(eval).as_bytes(),
    )
}

/// Continuous learning: the model at the end of phase `phase` (0-based) in
/// `phase-<phase + 1>/` (docs/figures.md, the Fig. 7 B contract).
pub fn write_phase(dir: &Path, phase: usize, setup: &Setup, eval: &Evaluation) -> Result<()> {
    let sub = dir.join(format!("phase-{}", phase + 1));
    std::fs::create_dir_all(&sub).with_context(|| format!("creating {}", sub.display()))?;
    write_snapshot(&sub, (&setup.data, &setup.stdz), eval)
}

fn opt<T: std::fmt::Display>(v: &Option<T>) -> String {
    v.as_ref().map_or(String::new(), |v| v.to_string())
}

/// `curve.csv`; the `shown_skills` column appears only for continuous-learning runs.
pub fn curve_csv(curve: &[CurveRow]) -> String {
    let phased = curve.iter().any(|r| r.shown_skills.is_some());
    let validated = curve.iter().any(|r| r.validation_ll.is_some());
    let mut s = String::from("iteration,train_ll,test_ll,kl_d,kl_s,temperature,missed_skills,boundary_f1,segment_accuracy,label_accuracy,conditioning_error");
    s.push_str(if phased { ",shown_skills" } else { "" });
    s.push_str(if validated { ",validation_ll\n" } else { "\n" });
    for r in curve {
        let _ = write!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{}",
            r.iteration,
            r.train_ll,
            r.test_ll,
            r.kl_d,
            r.kl_s,
            r.temperature,
            opt(&r.missed_skills),
            opt(&r.boundary_f1),
            opt(&r.segment_accuracy),
            opt(&r.label_accuracy),
            opt(&r.conditioning_error)
        );
        if phased {
            let _ = write!(s, ",{}", opt(&r.shown_skills));
        }
        if validated {
            let _ = write!(s, ",{}", opt(&r.validation_ll));
        }
        s.push('\n');
    }
    s
}

/// Long format: one row per (trajectory, step, dimension), data units, values
/// and reconstructions to four significant digits (`super::digits`).
fn segments_csv((data, stdz): (&Dataset, &Standardizer), eval: &Evaluation) -> String {
    let (steps, dim) = (data.steps, data.dim);
    let mut s = String::from(
        "trajectory,test_index,step,dim,value,reconstruction,segment,skill,true_skill\n",
    );
    let n = eval.segmentations.len();
    for i in 0..SHOWN_TRAJECTORIES.min(n) {
        let idx = i * n / SHOWN_TRAJECTORIES.min(n);
        let seg = &eval.segmentations[idx];
        let raw = &data.test[idx];
        let recon = stdz.invert(&seg.canvas);
        let labels = step_labels(seg, steps);
        let truth = raw.truth.as_ref().map(|g| true_step_labels(g, steps));
        let scale = (steps - 1) as f32;
        for t in 0..steps {
            let segment = seg
                .segments
                .iter()
                .position(|g| (t as f32) < g.1 * scale)
                .unwrap_or(seg.segments.len().saturating_sub(1));
            let true_skill = truth.as_ref().map(|l| l[t].to_string()).unwrap_or_default();
            for d in 0..dim {
                let _ = writeln!(
                    s,
                    "{i},{idx},{t},{d},{},{},{segment},{},{true_skill}",
                    four_digits(raw.values[t * dim + d]),
                    four_digits(recon[t * dim + d]),
                    labels[t]
                );
            }
        }
    }
    s
}

/// Each skill's decoded points, to four significant digits (`super::digits`).
fn library_csv(data: &Dataset, eval: &Evaluation) -> String {
    let dim = data.dim;
    let mut s = String::from("skill,step,dim,value\n");
    for (k, skill) in eval.library.iter().enumerate() {
        for (j, point) in skill.chunks(dim).enumerate() {
            for (d, v) in point.iter().enumerate() {
                let _ = writeln!(s, "{k},{j},{d},{}", four_digits(*v));
            }
        }
    }
    s
}

fn conditioning_csv(eval: &Evaluation) -> String {
    let mut s = String::from("previous,next,layer,empirical\n");
    for (i, row) in eval.conditioning.iter().enumerate() {
        for (j, p) in row.iter().enumerate() {
            let _ = writeln!(s, "{i},{j},{p},{}", eval.empirical_transitions[i][j]);
        }
    }
    s
}
