//! Using a trained model (issue 17): load a run folder, segment new and long
//! recordings with the test model (Sec. III-B: hard one-hot `z_s`, `z_d` at its
//! mean), compose learned skills into a path (Sec. III-D, "Robot Skill
//! Execution", Fig. 8), and tabulate the skill library.
//!
//! Sits above `model`, `data` and `evaluation` and below `cli`:
//! - `load`: a run folder back into a model, its standardisation and its data;
//! - `segment`: demonstrations (of any length) into segments and labels;
//! - `stream`: the windowing rule for recordings longer than one demonstration;
//! - `score`: metrics against ground truth in the file's samples;
//! - `compose`: skills chained into one path;
//! - `library`: the library as a table;
//! - `whole`: whole recordings of a run trained on their cuts, scored as the
//!   HMM segmentation literature does (issue 18);
//! - `rests`: the rest-aware boundary score of a run on the stand-ins (issue 19).
//!
//! The rules and their failure modes are in docs/apply.md.

pub mod chain;
pub mod compose;
pub mod library;
pub mod load;
pub mod outputs;
pub mod rests;
pub mod scales;
pub mod score;
pub mod segment;
pub mod stream;
pub mod whole;

pub use load::{ApplyError, TrainedRun};

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};

use crate::data::recordings;
use crate::data::resample::Recording;
pub use scales::Scales;
use score::Scores;

/// Boundary tolerance of `skid segment`, in samples of the file (the ±5 steps
/// of the paper's data sets).
pub const DEFAULT_TOLERANCE: f64 = 5.0;

/// What `skid segment` is asked to do.
#[derive(Clone, Debug)]
pub struct SegmentRequest {
    pub run: PathBuf,
    pub csv: PathBuf,
    pub out: PathBuf,
    /// Streaming window in the file's time units; default: the run's median
    /// training demonstration.
    pub window: Option<f64>,
    pub tolerance: f64,
}

/// What `skid segment` did.
#[derive(Clone, Debug)]
pub struct SegmentReport {
    pub demonstrations: usize,
    /// Demonstrations segmented in more than one window.
    pub streamed: usize,
    pub segments: usize,
    pub window: f64,
    pub unit: &'static str,
    pub scores: Option<Scores>,
    pub files: Vec<PathBuf>,
}

/// Reads the recordings of `csv`: checked, with the run's dimensions.
fn recordings_for(run: &TrainedRun, csv: &Path) -> Result<Vec<Recording>, ApplyError> {
    let recs: Vec<Recording> = recordings::load_csv(csv)?
        .into_iter()
        .map(|l| l.recording)
        .collect();
    run.check_dimensions(&csv.display().to_string(), &recs)?;
    Ok(recs)
}

/// `skid segment`: every check first, then the work, then the files.
pub fn segment_file(req: &SegmentRequest) -> Result<SegmentReport> {
    let run = TrainedRun::open(&req.run)?;
    let recs = recordings_for(&run, &req.csv)?;
    let scales = Scales::of(&run, &run.segment_inputs(&run.test));
    let window = match req.window {
        Some(w) => check_window(w, &scales)?,
        None => scales.demo,
    };
    if !(req.tolerance >= 0.0 && req.tolerance.is_finite()) {
        return Err(argument(
            "--tolerance",
            format!("{} is not a number of samples >= 0", req.tolerance),
            "give the boundary tolerance in samples, e.g. 5",
        )
        .into());
    }
    let segmented = segment::segment_recordings(&run, &recs, window);
    let scores = score::score(&recs, &segmented, run.skills(), req.tolerance);
    std::fs::create_dir_all(&req.out).with_context(|| format!("creating {}", req.out.display()))?;
    let mut files = vec![req.out.join("segments.csv"), req.out.join("labels.csv")];
    outputs::write(
        &req.out,
        "segments.csv",
        outputs::segments_csv(&segmented).as_bytes(),
    )?;
    outputs::write(
        &req.out,
        "labels.csv",
        outputs::labels_csv(&recs, &segmented).as_bytes(),
    )?;
    if let Some(s) = &scores {
        outputs::write(
            &req.out,
            "metrics.json",
            outputs::metrics_json(s)?.as_bytes(),
        )?;
        files.push(req.out.join("metrics.json"));
    }
    let caption = format!(
        "run {} · {} · window {window:.4} {}",
        req.run.display(),
        req.csv.display(),
        scales.unit
    );
    let png = req.out.join("segments.png");
    outputs::segments_png(&png, &recs, &segmented, run.skills(), &caption)?;
    files.push(png);
    Ok(SegmentReport {
        demonstrations: recs.len(),
        streamed: segmented.iter().filter(|s| s.windows > 1).count(),
        segments: segmented.iter().map(|s| s.segments.len()).sum(),
        window,
        unit: scales.unit,
        scores,
        files,
    })
}

fn argument(what: &str, problem: String, fix: &str) -> ApplyError {
    ApplyError::Argument {
        what: what.into(),
        problem,
        fix: fix.into(),
    }
}

/// A window must hold one skill at least: shorter, every cut is forced.
fn check_window(w: f64, scales: &Scales) -> Result<f64, ApplyError> {
    if !(w.is_finite() && w > 0.0) {
        return Err(argument(
            "--window",
            format!("{w} is not a positive duration"),
            "give the window in the file's time units",
        ));
    }
    if w < scales.skill {
        return Err(argument(
            "--window",
            format!("{w} is shorter than one skill: the run's median skill lasts {:.4} {}", scales.skill, scales.unit),
            &format!("give a window of at least {:.4} (the default is a median training demonstration, {:.4})", scales.skill, scales.demo),
        ));
    }
    Ok(w)
}

/// What `skid compose` is asked to do; skills numbered from 1.
#[derive(Clone, Debug)]
pub struct ComposeRequest {
    pub run: PathBuf,
    pub skills: Vec<usize>,
    pub out: PathBuf,
    pub rate: Option<f64>,
    pub per_skill: Option<f64>,
    pub start: Option<Vec<f64>>,
    pub png: Option<PathBuf>,
}

/// What `skid compose` did.
#[derive(Clone, Debug)]
pub struct ComposeReport {
    pub path: compose::Path,
    pub rate: f64,
    pub per_skill: f64,
    pub unit: &'static str,
    pub files: Vec<PathBuf>,
}

/// `skid compose`: the named skills decoded and chained into `path.csv`, the
/// jumps between them into `<stem>-jumps.csv`.
pub fn compose_run(req: &ComposeRequest) -> Result<ComposeReport> {
    let run = TrainedRun::open(&req.run)?;
    if req.skills.is_empty() {
        return Err(argument(
            "--skills",
            "no skill given".into(),
            "name the skills to chain, e.g. --skills 3,1,4 (`skid library` lists them)",
        )
        .into());
    }
    let skills = req
        .skills
        .iter()
        .map(|&k| run.skill_index(k))
        .collect::<Result<Vec<usize>, _>>()?;
    let scales = Scales::of(&run, &run.segment_inputs(&run.test));
    let rate = positive("--rate", req.rate.unwrap_or(scales.rate))?;
    let per_skill = positive("--seconds-per-skill", req.per_skill.unwrap_or(scales.skill))?;
    if let Some(s) = &req.start {
        if s.len() != run.dim() {
            return Err(argument(
                "--start",
                format!(
                    "{} coordinate(s) given, the run has {} dimension(s)",
                    s.len(),
                    run.dim()
                ),
                "give one number per dimension, comma-separated",
            )
            .into());
        }
    }
    let plan = compose::Plan {
        skills,
        rate,
        per_skill,
        start: req.start.clone(),
    };
    let path = compose::compose(&run.library(), run.dim(), &run.model.conditioning(), &plan);
    let names = run.dim_names();
    let jumps_path = sibling(&req.out, "-jumps.csv");
    if let Some(dir) = req.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    write_file(
        &req.out,
        outputs::path_csv(&path, &plan.skills, &names).as_bytes(),
    )?;
    write_file(&jumps_path, outputs::jumps_csv(&path.jumps).as_bytes())?;
    let mut files = vec![req.out.clone(), jumps_path];
    if let Some(png) = &req.png {
        let caption = format!(
            "run {} · {} skills · {rate} samples and {per_skill:.4} per skill ({})",
            req.run.display(),
            plan.skills.len(),
            scales.unit
        );
        outputs::path_png(png, &path, &plan.skills, run.skills(), &caption)?;
        files.push(png.clone());
    }
    Ok(ComposeReport {
        path,
        rate,
        per_skill,
        unit: scales.unit,
        files,
    })
}

fn positive(what: &str, v: f64) -> Result<f64, ApplyError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(argument(
            what,
            format!("{v} is not a positive number"),
            "give a positive number (the default comes from the training data)",
        ))
    }
}

/// `path` with its extension replaced by `suffix` (`path.csv` → `path-jumps.csv`).
fn sibling(path: &Path, suffix: &str) -> PathBuf {
    let stem = path
        .file_stem()
        .map_or("path".into(), |s| s.to_string_lossy().into_owned());
    path.with_file_name(format!("{stem}{suffix}"))
}

fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    crate::harness::atomic::write_atomic(path, bytes)
        .with_context(|| format!("writing {}", path.display()))
}

/// `skid library`: the table's rows, computed on the run's test set.
pub fn library_rows(run: &TrainedRun) -> Vec<library::SkillRow> {
    let test = run.segment_inputs(&run.test);
    library::table(&run.library(), run.dim(), &run.model.conditioning(), &test)
}
