//! `skid run`, `skid collect` and `skid verify`: glue between the command line
//! and `crate::harness` / `crate::tables`.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context};

use super::slurm;
use crate::harness::executor::Trainer;
use crate::harness::rerun::{compare, rerun, Comparison, Tolerances, Verdict};
use crate::harness::{
    hashes, load_plan, progress::label, run::run_plan, Layout, Plan, PlanOptions, SeedRange,
    Settings, Shard,
};
use crate::harness::{interrupt, journal};
use crate::tables;

#[derive(clap::Subcommand, Debug)]
pub enum HarnessCommand {
    /// Run every unfinished job of an experiment spec.
    Run(RunArgs),
    /// Collect a spec's finished jobs into results/<spec>/runs.csv and curves.csv.
    Collect(CollectArgs),
    /// Check results/SHA256SUMS, rerun stored jobs and compare (--rerun SPEC), or
    /// compare a finished rerun folder with the stored jobs (--against DIR SPEC).
    Verify(VerifyArgs),
    /// Plan a spec's unfinished jobs as Slurm job arrays and print the sbatch commands.
    Slurm(SlurmArgs),
    /// Run the job on line I of a `skid slurm` manifest (what each array task runs).
    RunOne(RunOneArgs),
    /// Add scores introduced after a spec's jobs finished (the rest-aware
    /// boundary F1 on the stand-ins) to their summary.json and SHA256SUMS.
    Rescore(RescoreArgs),
    /// Print the median [IQR] over seeds of runs.csv columns as markdown rows
    /// (the tables of docs/reproduction.md).
    Summarize(SummarizeArgs),
}

#[derive(clap::Args, Debug)]
pub struct SummarizeArgs {
    /// The experiment spec whose results/<spec>/runs.csv is read (collect it first).
    pub spec: PathBuf,
    /// The runs.csv columns, comma-separated, e.g. final.boundary_f1,rest_aware.f1.
    #[arg(long, value_delimiter = ',', required = true)]
    pub columns: Vec<String>,
    /// One row per value of this column (e.g. method, model.skills) instead of one for all.
    #[arg(long, value_name = "COLUMN")]
    pub by: Option<String>,
    /// The results folder.
    #[arg(long, value_name = "DIR", default_value = "results")]
    pub results: PathBuf,
}

#[derive(clap::Args, Debug)]
pub struct RescoreArgs {
    /// The experiment spec, e.g. experiments/hri-2d-standin.yaml.
    pub spec: PathBuf,
    #[command(flatten)]
    pub select: Selection,
    #[command(flatten)]
    pub place: Place,
}

/// Which jobs of a spec, as `skid run`, `collect` and `verify --rerun`/`--against` share them.
#[derive(clap::Args, Debug)]
pub struct Selection {
    /// Only the seed indices in A..B (B excluded), or one index A.
    #[arg(long, value_name = "A..B")]
    pub seeds: Option<SeedRange>,
    /// Train this many iterations instead (schedules shortened to match); part of the job id.
    #[arg(long, value_name = "I", value_parser = clap::value_parser!(u64).range(1..))]
    pub iterations: Option<u64>,
}

#[derive(clap::Args, Debug)]
pub struct Place {
    /// The results folder.
    #[arg(long, value_name = "DIR", default_value = "results")]
    pub results: PathBuf,
    /// Partial outputs, checkpoints and locks [default: scratch/<results name> beside the results].
    #[arg(long, value_name = "DIR")]
    pub scratch: Option<PathBuf>,
}

#[derive(clap::Args, Debug)]
pub struct RunArgs {
    /// The experiment spec, e.g. experiments/smoke.yaml.
    pub spec: PathBuf,
    /// Jobs run at once, one per worker [default: all cores].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    pub jobs: Option<u64>,
    #[command(flatten)]
    pub select: Selection,
    /// Run only the I-th of N disjoint slices of the jobs (1 <= I <= N).
    #[arg(long, value_name = "I/N")]
    pub shard: Option<Shard>,
    /// Iterations between checkpoints.
    #[arg(long, value_name = "N", default_value_t = 2000)]
    pub checkpoint_every: u64,
    #[command(flatten)]
    pub place: Place,
}

#[derive(clap::Args, Debug)]
pub struct SlurmArgs {
    /// The experiment spec, e.g. experiments/smoke.yaml.
    pub spec: PathBuf,
    #[command(flatten)]
    pub select: Selection,
    /// At most P tasks of an array run at once (`--array=...%P`) [default: no limit].
    #[arg(long, value_name = "P", value_parser = clap::value_parser!(u64).range(1..))]
    pub array_parallelism: Option<u64>,
    /// The Slurm partition (`#SBATCH --partition`) [default: the cluster's default].
    #[arg(long, value_name = "NAME")]
    pub partition: Option<String>,
    /// Time limit per task, in Slurm's format (`#SBATCH --time`, e.g. 2:00:00).
    #[arg(long, value_name = "TIME")]
    pub time: Option<String>,
    /// CPUs per task; each job trains on one thread.
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    pub cpus_per_task: u64,
    /// Tasks per array [default: MaxArraySize from `scontrol show config`, else 1001].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    pub max_array_size: Option<u64>,
    /// Iterations between checkpoints.
    #[arg(long, value_name = "N", default_value_t = 2000)]
    pub checkpoint_every: u64,
    /// The skid binary the tasks run; every node must reach it [default: this one].
    #[arg(long, value_name = "PATH")]
    pub skid: Option<PathBuf>,
    #[command(flatten)]
    pub place: Place,
}

#[derive(clap::Args, Debug)]
pub struct RunOneArgs {
    /// The manifest written by `skid slurm`.
    pub manifest: PathBuf,
    /// The job's line among the manifest's job ids, from 0 (the array task's index).
    #[arg(long, value_name = "I")]
    pub index: usize,
}

#[derive(clap::Args, Debug)]
pub struct CollectArgs {
    pub spec: PathBuf,
    #[command(flatten)]
    pub select: Selection,
    /// Another results folder (e.g. from another machine's shard) to merge in first; repeatable.
    #[arg(long, value_name = "DIR")]
    pub from: Vec<PathBuf>,
    #[command(flatten)]
    pub place: Place,
}

#[derive(clap::Args, Debug)]
pub struct VerifyArgs {
    /// Rerun this spec's stored jobs from scratch and compare them with the stored ones.
    #[arg(long, value_name = "SPEC", conflicts_with_all = ["against", "spec"])]
    pub rerun: Option<PathBuf>,
    /// Compare the finished jobs of SPEC in this results folder (as `skid run
    /// SPEC --results DIR` filled it) with the stored ones; runs no job.
    #[arg(long, value_name = "DIR", requires = "spec")]
    pub against: Option<PathBuf>,
    /// The experiment spec of `--against`.
    #[arg(value_name = "SPEC", requires = "against")]
    pub spec: Option<PathBuf>,
    /// With --against: compare the seeds by their distribution instead of bit
    /// for bit (results from another numeric platform; docs/reproducibility.md).
    #[arg(long, requires = "against")]
    pub distribution: bool,
    #[command(flatten)]
    pub select: Selection,
    /// Jobs rerun at once [default: all cores].
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    pub jobs: Option<u64>,
    /// Tolerances for results from another numeric platform.
    #[arg(
        long,
        value_name = "FILE",
        default_value = "experiments/tolerances/cross-platform.yaml"
    )]
    pub tolerances: PathBuf,
    #[command(flatten)]
    pub place: Place,
}

pub fn run(cmd: HarnessCommand) -> anyhow::Result<()> {
    match cmd {
        HarnessCommand::Run(a) => run_spec(&a),
        HarnessCommand::Collect(a) => collect(&a),
        HarnessCommand::Verify(a) => match (&a.rerun, &a.against, &a.spec) {
            (Some(spec), _, _) => verify_rerun(spec, &a),
            (None, Some(dir), Some(spec)) if a.distribution => verify_distribution(spec, dir, &a),
            (None, Some(dir), Some(spec)) => verify_against(dir, spec, &a),
            _ => verify(&a.place.results),
        },
        HarnessCommand::Slurm(a) => slurm::plan(&a),
        HarnessCommand::RunOne(a) => slurm::run_one(&a),
        HarnessCommand::Rescore(a) => rescore(&a),
        HarnessCommand::Summarize(a) => summarize(&a),
    }
}

pub(super) fn layout(place: &Place) -> Layout {
    Layout::new(&place.results, place.scratch.as_deref())
}

fn settings(jobs: Option<u64>) -> Settings {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    Settings {
        threads: jobs.map_or(cores, |j| j as usize),
        show_progress: std::io::stderr().is_terminal(),
    }
}

pub(super) fn plan_options(select: &Selection, shard: Option<Shard>) -> PlanOptions {
    PlanOptions {
        seeds: select.seeds,
        iterations: select.iterations,
        shard,
    }
}

fn run_spec(a: &RunArgs) -> anyhow::Result<()> {
    // First, so that even a signal during planning stops cleanly.
    interrupt::install().context("installing the signal handlers")?;
    let plan = load_plan(&a.spec, &plan_options(&a.select, a.shard))?;
    let layout = layout(&a.place);
    let settings = settings(a.jobs);
    let shard = a.shard.map_or(String::new(), |s| format!(" (shard {s})"));
    eprintln!(
        "{}: {} jobs{shard} on {} workers into {}",
        plan.spec,
        plan.jobs.len(),
        settings.threads,
        layout.spec_dir(&plan.spec).display()
    );
    run_and_report(&plan, &layout, a.checkpoint_every, &settings, &|_| {})
}

/// Runs a plan's jobs, prints what happened, and fails if any job failed.
/// `skid run` and `skid run-one` share it.
/// Runs the plan and reports; after a stop signal, calls `on_stop(signal)` once
/// every running job is checkpointed, then exits with 128 + signal.
pub(super) fn run_and_report(
    plan: &Plan,
    layout: &Layout,
    checkpoint_every: u64,
    settings: &Settings,
    on_stop: &dyn Fn(i32),
) -> anyhow::Result<()> {
    let start = Instant::now();
    let report = run_plan(plan, layout, &Trainer { checkpoint_every }, settings)?;
    eprintln!(
        "{}: {} ran, {} already done, {} failed{} in {:.1} s",
        plan.spec,
        report.ran.len(),
        report.skipped.len(),
        report.failed.len(),
        stop_counts(&report),
        start.elapsed().as_secs_f64()
    );
    for (id, e) in &report.failed {
        eprintln!("  failed {id}: {e}");
    }
    if let Some(sig) = report.signal {
        eprintln!(
            "interrupted by {}: {} running job(s) checkpointed and marked interrupted, {} not started",
            interrupt::name(sig),
            report.interrupted.len(),
            report.not_started.len()
        );
        eprintln!("interrupted: resume with `{}`", resume_command());
        on_stop(sig);
        std::process::exit(interrupt::exit_code(sig));
    }
    if !report.failed.is_empty() {
        bail!(
            "{} of {} jobs failed; rerun the same command to retry them (finished jobs are kept)",
            report.failed.len(),
            plan.jobs.len()
        );
    }
    Ok(())
}

/// ", 2 interrupted, 1 not started" after a stop signal, else nothing.
fn stop_counts(r: &crate::harness::Report) -> String {
    match r.signal {
        Some(_) => format!(
            ", {} interrupted, {} not started",
            r.interrupted.len(),
            r.not_started.len()
        ),
        None => String::new(),
    }
}

/// This command line again, as `skid ...`, to paste after an interruption.
fn resume_command() -> String {
    let words = std::env::args().skip(1).map(|a| {
        if a.is_empty() || a.contains(|c: char| c.is_whitespace() || "'\"$`\\".contains(c)) {
            format!("'{}'", a.replace('\'', "'\\''"))
        } else {
            a
        }
    });
    std::iter::once("skid".to_string())
        .chain(words)
        .collect::<Vec<_>>()
        .join(" ")
}

fn collect(a: &CollectArgs) -> anyhow::Result<()> {
    let plan = load_plan(&a.spec, &plan_options(&a.select, None))?;
    let layout = layout(&a.place);
    let start = Instant::now();
    if !a.from.is_empty() {
        let m = tables::merge_from(&plan, &layout, &a.from)?;
        eprintln!(
            "merged {} job(s) from {} folder(s)",
            m.copied.len(),
            a.from.len()
        );
        for (id, from) in &m.conflicts {
            eprintln!(
                "  warning: job {id} differs in {}; kept the copy in {}",
                from.display(),
                layout.results.display()
            );
        }
    }
    // The Slurm report comes even when no job is finished yet (then the tables fail).
    let written = write_tables(&plan, &layout, start);
    slurm::report_missing(&plan, &layout)?;
    written
}

/// `skid summarize`: markdown rows of median [IQR] from a collected runs.csv.
fn summarize(a: &SummarizeArgs) -> anyhow::Result<()> {
    let plan = load_plan(&a.spec, &PlanOptions::default())?;
    let path = a.results.join(&plan.spec).join("runs.csv");
    if !path.is_file() {
        bail!(
            "{} does not exist: run `skid collect {}` first",
            path.display(),
            a.spec.display()
        );
    }
    let df = tables::read_csv(&path)?;
    let columns: Vec<&str> = a.columns.iter().map(String::as_str).collect();
    let md = tables::summary::markdown(&df, a.by.as_deref(), &plan.spec, &columns)
        .with_context(|| format!("summarising {}", path.display()))?;
    print!("{md}");
    Ok(())
}

/// `skid rescore`: the missing scores added job by job, then the tables again.
fn rescore(a: &RescoreArgs) -> anyhow::Result<()> {
    let plan = load_plan(&a.spec, &plan_options(&a.select, None))?;
    let layout = layout(&a.place);
    let start = Instant::now();
    let done = crate::harness::rescore::rescore(&plan, &layout, |job, what| {
        eprintln!("{what:>8} {}", label(job))
    })?;
    eprintln!(
        "{}: {} added, {} had them, {} without rests, {} not finished ({:.1} s)",
        plan.spec,
        done.added,
        done.present,
        done.not_applicable,
        done.unfinished,
        start.elapsed().as_secs_f64()
    );
    if done.added > 0 {
        // The tables hold every seed, whichever were rescored.
        let all = PlanOptions {
            seeds: None,
            ..plan_options(&a.select, None)
        };
        write_tables(&load_plan(&a.spec, &all)?, &layout, start)?;
    }
    Ok(())
}

/// Collects a plan's finished jobs into runs.csv and curves.csv and says so.
fn write_tables(plan: &Plan, layout: &Layout, start: Instant) -> anyhow::Result<()> {
    let tables = tables::collect(plan, layout)?;
    let paths = tables::write_tables(&tables, &plan.spec, layout)?;
    eprintln!(
        "{}: {} runs, {} curve rows ({} planned jobs not finished, not collected) in {:.2} s -> {}",
        plan.spec,
        tables.runs.height(),
        tables.curves.height(),
        tables.missing.len(),
        start.elapsed().as_secs_f64(),
        paths
            .iter()
            .map(|p| p.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    report_unfinished(&tables.unfinished);
    Ok(())
}

/// The unfinished jobs by kind, and each failed or interrupted one with its reason.
fn report_unfinished(unfinished: &[(String, crate::harness::status::Unfinished)]) {
    use crate::harness::status::Unfinished as U;
    if unfinished.is_empty() {
        return;
    }
    eprintln!("  not collected: {}", tables::count_kinds(unfinished));
    for (id, u) in unfinished {
        if let U::Failed(why) | U::Interrupted(why) = u {
            eprintln!("  {} {id}: {why}", u.kind());
        }
    }
}

fn verify(results: &Path) -> anyhow::Result<()> {
    // A publish a kill cut short is undone first, so verify checks a consistent folder.
    let recovered = journal::recover(results)
        .with_context(|| format!("recovering interrupted publishes in {}", results.display()))?;
    for r in &recovered {
        eprintln!("{}", journal::describe(r));
    }
    let v = hashes::verify(results)
        .with_context(|| format!("verifying {}", results.join(hashes::SUMS_FILE).display()))?;
    for (what, files) in [
        ("CHANGED", &v.changed),
        ("MISSING", &v.missing),
        ("UNLISTED", &v.unlisted),
    ] {
        for f in files {
            println!("{what:<9}{}", results.join(f).display());
        }
    }
    if v.passed() {
        println!(
            "{} files match {}",
            v.ok,
            results.join(hashes::SUMS_FILE).display()
        );
        Ok(())
    } else {
        bail!(
            "{} changed, {} missing, {} not listed in {} ({} ok)",
            v.changed.len(),
            v.missing.len(),
            v.unlisted.len(),
            results.join(hashes::SUMS_FILE).display(),
            v.ok
        )
    }
}

impl HarnessCommand {
    /// Whether the command trains (and so depends on the numeric platform).
    pub fn trains(&self) -> bool {
        match self {
            HarnessCommand::Run(_) | HarnessCommand::RunOne(_) | HarnessCommand::Rescore(_) => true,
            HarnessCommand::Verify(a) => a.rerun.is_some(),
            HarnessCommand::Collect(_)
            | HarnessCommand::Slurm(_)
            | HarnessCommand::Summarize(_) => false,
        }
    }
}

fn verify_distribution(spec: &Path, fresh: &Path, a: &VerifyArgs) -> anyhow::Result<()> {
    use crate::harness::distribution::{compare, fires, FAMILY_ALPHA, METRICS};
    let plan = load_plan(spec, &plan_options(&a.select, None))?;
    let groups = compare(&plan, &layout(&a.place), &Layout::new(fresh, None))?;
    let mut fired = 0;
    for g in &groups {
        let verdict = if fires(&g.metrics) {
            "DIFFERS "
        } else {
            "SAME    "
        };
        fired += usize::from(fires(&g.metrics));
        println!(
            "{verdict}{}: {} fresh vs {} stored seeds",
            g.group, g.n_fresh, g.n_stored
        );
        for m in &g.metrics {
            println!("          {m}");
        }
    }
    if fired > 0 {
        bail!(
            "{fired} of {} sweep points differ in distribution (a metric's rank p-value ≤ {:.4}; \
             false alarms ≤ {FAMILY_ALPHA} per point)",
            groups.len(),
            FAMILY_ALPHA / METRICS.len() as f64
        );
    }
    println!("{} sweep points agree in distribution", groups.len());
    Ok(())
}

fn verify_rerun(spec: &Path, a: &VerifyArgs) -> anyhow::Result<()> {
    let plan = load_plan(spec, &plan_options(&a.select, None))?;
    let tol = Tolerances::load(&a.tolerances)?;
    let comparison = rerun(
        &plan,
        &layout(&a.place),
        &Trainer {
            checkpoint_every: 0,
        },
        &settings(a.jobs),
        &tol,
    )?;
    report_comparison(&comparison, false)
}

/// `skid verify --against DIR SPEC`: the comparison of `--rerun` on a rerun
/// that is already done (`make reproduce` runs each job once this way).
fn verify_against(dir: &Path, spec: &Path, a: &VerifyArgs) -> anyhow::Result<()> {
    let plan = load_plan(spec, &plan_options(&a.select, None))?;
    let rerun_layout = Layout::new(dir, None);
    let spec_dir = rerun_layout.spec_dir(&plan.spec);
    if !spec_dir.is_dir() {
        bail!(
            "`--against {}`: {} does not exist; fill it first with `skid run {} --results {}` \
             (with the same --seeds/--iterations)",
            dir.display(),
            spec_dir.display(),
            spec.display(),
            dir.display()
        );
    }
    let tol = Tolerances::load(&a.tolerances)?;
    let stored = layout(&a.place);
    let comparison = compare(&plan, &stored, &rerun_layout, &tol)?;
    if comparison.judged.is_empty() {
        let Some(iterations) = a.select.iterations else {
            bail!(
                "none of the {} planned jobs of `{}` is stored in {}; nothing to compare",
                plan.jobs.len(),
                plan.spec,
                stored.spec_dir(&plan.spec).display()
            );
        };
        println!(
            "NOT COMPARED: shortened profile (--iterations {iterations}). Its {} jobs have \
             their own ids and {} holds none of them (the stored runs are full length); \
             nothing was compared.",
            plan.jobs.len(),
            stored.spec_dir(&plan.spec).display()
        );
        return Ok(());
    }
    report_comparison(&comparison, true)
}

/// One line per job (and per metric for another platform); fails if any did not reproduce.
fn report_comparison(c: &Comparison, with_time: bool) -> anyhow::Result<()> {
    for j in &c.judged {
        let time = match j.rerun_wall_time_s {
            Some(t) if with_time => format!(" (rerun {t:.1} s)"),
            _ => String::new(),
        };
        let job = format!("{}{time}", label(&j.job));
        match &j.verdict {
            Verdict::Identical => println!("IDENTICAL {job}"),
            Verdict::Defect { files } => println!(
                "DEFECT    {job}: same numeric platform but different: {}",
                files.join(", ")
            ),
            Verdict::Failed(e) => println!("FAILED    {job}: {e}"),
            Verdict::OtherPlatform {
                stored,
                rerun,
                diffs,
            } => {
                println!(
                    "PLATFORM  {job}: another numeric platform (stored {stored}, rerun {rerun}); \
                     single runs may differ there, compare seeds with `skid verify --distribution`"
                );
                for d in diffs {
                    let mark = if d.passed() { "pass" } else { "FAIL" };
                    println!(
                        "          {mark} {:<40} max rel diff {:.3e} (tolerance {:.1e})",
                        d.metric, d.max_rel, d.tolerance
                    );
                }
            }
        }
    }
    for job in &c.not_stored {
        println!("NOT STORED {}: no stored job to compare with", label(job));
    }
    let not_stored = match c.not_stored.len() {
        0 => String::new(),
        n => format!(", {n} not stored (not compared)"),
    };
    let failed = c.failures();
    if failed > 0 {
        bail!(
            "{failed} of {} compared jobs did not reproduce{not_stored}",
            c.judged.len()
        );
    }
    println!("{} jobs reproduced{not_stored}", c.judged.len());
    Ok(())
}
