//! `skid train`: one run from a data-set preset or a full config file.
use std::path::PathBuf;

use anyhow::{bail, Context, Result};
use indicatif::{ProgressBar, ProgressStyle};

use crate::config::RunConfig;
use crate::data::{recordings, DataConfig, DataSource};
use crate::training::{self, Progress, RunOptions};

#[derive(clap::Args, Debug)]
pub struct TrainArgs {
    /// Data set preset with its Table I hyperparameters: synthetic-1d, synthetic-3d,
    /// hri-2d-standin, teaching-2d-standin (the last two are simulated stand-ins),
    /// mocap6 (real CMU recordings; no Table I column: docs/mocap6.md).
    #[arg(long, default_value = "synthetic-1d")]
    dataset: String,
    /// Train on recorded demonstrations from this CSV file (long layout, see
    /// docs/data.md) instead of the preset's data; hyperparameters stay the preset's.
    #[arg(long, value_name = "FILE")]
    data_csv: Option<PathBuf>,
    /// With --data-csv: train on this many augmented copies of the training
    /// demonstrations (Eq. augmentation), each demonstration used equally often.
    #[arg(long, value_name = "N", requires = "data_csv")]
    augment: Option<usize>,
    /// With --augment: the largest marginal std of the augmentation, in the file's units.
    #[arg(long, value_name = "STD", requires = "augment")]
    augmentation_std: Option<f64>,
    /// A JSON or YAML file with a full RunConfig (replaces --dataset).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Run seed (parameter init, batching and latent noise).
    #[arg(long)]
    seed: Option<u64>,
    /// Training iterations (Table I: 30000); the capacity and temperature
    /// schedules are shortened in proportion, as `skid run --iterations` does.
    #[arg(long)]
    iterations: Option<i64>,
    /// Evaluate on the test set every this many iterations.
    #[arg(long)]
    eval_every: Option<u64>,
    /// Output folder.
    #[arg(long, default_value = "runs/train")]
    out: PathBuf,
    /// Checkpoint folder; a run resumes from a checkpoint found there.
    #[arg(long)]
    checkpoint_dir: Option<PathBuf>,
    /// Checkpoint every this many iterations.
    #[arg(long, default_value_t = 2000)]
    checkpoint_every: u64,
    /// Print the resolved config and exit.
    #[arg(long)]
    print_config: bool,
}

pub fn run(args: TrainArgs) -> Result<()> {
    let mut cfg = match &args.config {
        Some(path) => load_config(path)?,
        None => RunConfig::preset(&args.dataset)?,
    };
    if let Some(path) = &args.data_csv {
        cfg.data = DataConfig::recordings(&path.to_string_lossy());
        if let DataSource::Csv(csv) = &mut cfg.data.source {
            csv.train_trajectories = args.augment;
            csv.augmentation_std = args.augmentation_std.unwrap_or(0.0);
        }
    }
    if let Some(seed) = args.seed {
        cfg.train.seed = seed;
    }
    if let Some(it) = args.iterations {
        if it <= 0 {
            bail!("--iterations {it}: train for at least 1 iteration");
        }
        cfg.shorten(it as u64);
    }
    if let Some(e) = args.eval_every {
        cfg.train.eval_every = e;
    }
    cfg.validate()?;
    if let DataSource::Csv(csv) = &cfg.data.source {
        // A malformed file is rejected here, with its row and column, before any work.
        recordings::load_csv(std::path::Path::new(&csv.path))?;
    }
    if args.print_config {
        println!("{}", serde_json::to_string_pretty(&cfg)?);
        return Ok(());
    }
    check_writable(&args.out)?;
    let bar = ProgressBar::new(cfg.train.iterations);
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} it  {per_sec}  ETA {eta}  {msg}")
            .expect("valid template"),
    );
    let tty = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let report = |p: Progress| {
        // Restart candidates add iterations beyond train.iterations.
        bar.set_length(p.total);
        bar.set_position(p.iteration);
        if let Some(ll) = p.test_ll {
            bar.set_message(format!("test LL {ll:.1}"));
            if !tty {
                // No bar when logging to a file: one line per evaluation instead.
                eprintln!("iteration {}/{}: test LL {ll:.1}", p.iteration, p.total);
            }
        }
    };
    let opts = RunOptions {
        out_dir: &args.out,
        checkpoint_dir: args.checkpoint_dir.as_deref(),
        checkpoint_every: args.checkpoint_every,
        progress: Some(&report),
    };
    crate::harness::interrupt::install().context("installing the signal handlers")?;
    training::train(&cfg, &opts).map_err(
        |e| match crate::harness::interrupt::Interrupted::find(&e) {
            Some(_) if opts.checkpoint_dir.is_some() => e.context(
                "stopped; resume with the same command (it continues from the checkpoint)",
            ),
            Some(_) => e.context("stopped; give --checkpoint-dir to be able to resume"),
            None => e,
        },
    )?;
    bar.finish();
    eprintln!("wrote {}", args.out.display());
    Ok(())
}

fn load_config(path: &std::path::Path) -> Result<RunConfig> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("reading config {}", path.display()))?;
    let cfg = if path.extension().is_some_and(|e| e == "json") {
        serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))?
    } else {
        serde_saphyr::from_str(&text).with_context(|| format!("parsing {}", path.display()))?
    };
    Ok(cfg)
}

/// Fails before training if the output folder cannot be created or written.
fn check_writable(dir: &std::path::Path) -> Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create output folder {}", dir.display()))?;
    let probe = dir.join(".skid-write-test");
    std::fs::write(&probe, b"")
        .with_context(|| format!("output folder {} is not writable", dir.display()))?;
    std::fs::remove_file(&probe).ok();
    Ok(())
}
