//! `skid segment`, `skid compose`, `skid library`: a trained model used on
//! recordings (the library's `apply` module does the work; docs/apply.md).
use std::path::PathBuf;

use anyhow::{Context, Result};

use crate::apply::{self, library, ComposeRequest, SegmentRequest, TrainedRun};

#[derive(clap::Args, Debug)]
pub struct SegmentArgs {
    /// A run folder: written by `skid train --out`, or a job folder results/<spec>/<job id>/.
    #[arg(long)]
    run: PathBuf,
    /// Recordings to segment (the long CSV layout of `skid train --data-csv`,
    /// docs/data.md); with `segment`/`skill` columns, metrics.json scores them.
    #[arg(long, value_name = "FILE")]
    data_csv: PathBuf,
    /// Output folder: segments.csv, labels.csv, metrics.json, segments.png.
    #[arg(long, default_value = "runs/segment")]
    out: PathBuf,
    /// Streaming window for long recordings, in the file's time units
    /// [default: the run's median training demonstration].
    #[arg(long)]
    window: Option<f64>,
    /// Boundary tolerance of the F1 score, in samples.
    #[arg(long, default_value_t = apply::DEFAULT_TOLERANCE)]
    tolerance: f64,
}

#[derive(clap::Args, Debug)]
pub struct ComposeArgs {
    /// A run folder (as for `skid segment`).
    #[arg(long)]
    run: PathBuf,
    /// Skills to chain, numbered from 1 as `skid library` lists them, e.g. 3,1,4.
    #[arg(long, value_delimiter = ',', required = true)]
    skills: Vec<usize>,
    /// The path as CSV (`t`, one column per dimension, skill, slot); the jumps
    /// between skills go beside it into <stem>-jumps.csv.
    #[arg(long, default_value = "path.csv")]
    out: PathBuf,
    /// Samples per time unit [default: the training recordings' rate; 1 per step].
    #[arg(long)]
    rate: Option<f64>,
    /// Duration of each skill [default: the median skill duration on the test set].
    #[arg(long)]
    seconds_per_skill: Option<f64>,
    /// Shift the path so that it starts here, one number per dimension (e.g. 0.1,0.2).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    start: Option<Vec<f64>>,
    /// Draw the path into this PNG (Fig. 8 A's style for planar data).
    #[arg(long)]
    png: Option<PathBuf>,
}

#[derive(clap::Args, Debug)]
pub struct LibraryArgs {
    /// A run folder (as for `skid segment`).
    #[arg(long)]
    run: PathBuf,
    /// Draw the library (one panel per dimension) into this PNG.
    #[arg(long, default_value = "library.png")]
    png: PathBuf,
    /// Also write the table as CSV here.
    #[arg(long)]
    csv: Option<PathBuf>,
}

pub fn segment(a: SegmentArgs) -> Result<()> {
    let report = apply::segment_file(&SegmentRequest {
        run: a.run,
        csv: a.data_csv,
        out: a.out,
        window: a.window,
        tolerance: a.tolerance,
    })?;
    println!(
        "{} demonstration(s), {} streamed in windows of {:.4} {}: {} segments",
        report.demonstrations, report.streamed, report.window, report.unit, report.segments
    );
    if let Some(s) = &report.scores {
        println!(
            "boundary F1 (±{} samples) {:.3} · label accuracy {:.3} (normalised Hamming distance {:.3}) · segment-count accuracy {:.3} · {} segments found, {} true",
            s.tolerance_samples, s.boundary_f1, s.label_accuracy, s.normalized_hamming_distance, s.segment_count_accuracy, s.segments_found, s.segments_true
        );
    }
    for f in &report.files {
        println!("wrote {}", f.display());
    }
    Ok(())
}

pub fn compose(a: ComposeArgs) -> Result<()> {
    let report = apply::compose_run(&ComposeRequest {
        run: a.run,
        skills: a.skills,
        out: a.out,
        rate: a.rate,
        per_skill: a.seconds_per_skill,
        start: a.start,
        png: a.png,
    })?;
    println!(
        "{} samples at {} per unit, {:.4} {} per skill",
        report.path.times.len(),
        report.rate,
        report.per_skill,
        report.unit
    );
    for j in &report.path.jumps {
        let warn = if j.unlikely {
            "  warning: the conditioning layer finds this successor unlikely"
        } else {
            ""
        };
        println!(
            "skill {} -> {}: jump {:.4}, p(next) = {:.2}{warn}",
            j.from + 1,
            j.to + 1,
            j.distance,
            j.probability
        );
    }
    for f in &report.files {
        println!("wrote {}", f.display());
    }
    Ok(())
}

pub fn library(a: LibraryArgs) -> Result<()> {
    let run = TrainedRun::open(&a.run)?;
    let rows = apply::library_rows(&run);
    print!("{}", library::text(&rows));
    if let Some(csv) = &a.csv {
        crate::harness::atomic::write_atomic(csv, library::csv(&rows).as_bytes())
            .with_context(|| format!("writing {}", csv.display()))?;
        println!("wrote {}", csv.display());
    }
    let caption = format!(
        "run {} · {} skills decoded from their one-hots",
        a.run.display(),
        rows.len()
    );
    apply::outputs::library_png(&a.png, &run.library(), run.dim(), &caption)?;
    println!("wrote {}", a.png.display());
    Ok(())
}
