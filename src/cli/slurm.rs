//! `skid slurm`, `skid run-one` and the Slurm part of `skid collect`: glue
//! between the command line and `crate::harness::slurm`.
//!
//! `skid slurm` prints only the `sbatch` commands on stdout (everything else on
//! stderr), so `skid slurm SPEC ... | sh` submits the plan.

use std::path::{Path, PathBuf};

use anyhow::Context;

use super::harness::{layout, plan_options, run_and_report, RunOneArgs, SlurmArgs};
use crate::harness::slurm::{
    self, cluster_max_array_size, latest_plan, missing, queued, sbatch_commands, write_plan,
    BatchOptions, Manifest, PlanFiles, Unfinished, DEFAULT_MAX_ARRAY_SIZE,
};
use crate::harness::{load_plan, Layout, Plan, Settings};

/// Writes the plan of the spec's unfinished jobs and prints its `sbatch` commands.
pub fn plan(a: &SlurmArgs) -> anyhow::Result<()> {
    let plan = load_plan(&a.spec, &plan_options(&a.select, None))?;
    let layout = absolute_layout(&layout(&a.place))?;
    let ids: Vec<String> = plan
        .jobs
        .iter()
        .filter(|j| !layout.job_dir(j).exists())
        .map(|j| j.id.clone())
        .collect();
    if ids.is_empty() {
        eprintln!(
            "{}: nothing to submit: all {} jobs are finished in {}",
            plan.spec,
            plan.jobs.len(),
            layout.spec_dir(&plan.spec).display()
        );
        return Ok(());
    }
    let manifest = Manifest {
        spec: absolute(&a.spec)?,
        seeds: a.select.seeds,
        iterations: a.select.iterations,
        checkpoint_every: a.checkpoint_every,
        results: layout.results.clone(),
        scratch: layout.scratch.clone(),
        parallelism: a.array_parallelism,
        max_array_size: max_array_size(a.max_array_size)?,
        ids,
    };
    let batch = BatchOptions {
        partition: a.partition.clone(),
        time: a.time.clone(),
        cpus_per_task: a.cpus_per_task,
        skid: match &a.skid {
            Some(p) => absolute(p)?,
            None => std::env::current_exe().context("finding the path of this skid binary")?,
        },
    };
    let files = write_plan(&manifest, &plan.spec, &batch)?;
    let commands = sbatch_commands(&manifest, &files, &all(&manifest));
    eprintln!(
        "{}: {} of {} jobs to run as {} array(s) of at most {} tasks; plan in {}",
        plan.spec,
        manifest.ids.len(),
        plan.jobs.len(),
        commands.len(),
        manifest.max_array_size,
        files.dir.display()
    );
    eprintln!("submit with:");
    for c in &commands {
        println!("{c}");
    }
    Ok(())
}

fn all(m: &Manifest) -> Vec<usize> {
    (0..m.ids.len()).collect()
}

/// `--max-array-size`, else the cluster's, else Slurm's default (said so on stderr).
fn max_array_size(given: Option<u64>) -> anyhow::Result<usize> {
    let cluster = cluster_max_array_size();
    match (given, cluster) {
        (Some(n), Some(c)) if n as usize > c => anyhow::bail!(
            "--max-array-size {n} is larger than this cluster's MaxArraySize {c} \
             (`scontrol show config`); give at most {c}"
        ),
        (Some(n), _) => Ok(n as usize),
        (None, Some(c)) => Ok(c),
        (None, None) => {
            eprintln!(
                "note: `scontrol show config` did not answer here, so MaxArraySize is taken as \
                 Slurm's default {DEFAULT_MAX_ARRAY_SIZE}; pass --max-array-size for your cluster"
            );
            Ok(DEFAULT_MAX_ARRAY_SIZE)
        }
    }
}

fn absolute(p: &Path) -> anyhow::Result<PathBuf> {
    std::path::absolute(p).with_context(|| format!("making {} absolute", p.display()))
}

/// Array tasks start in whatever folder Slurm gives them: every path they read is absolute.
fn absolute_layout(l: &Layout) -> anyhow::Result<Layout> {
    Ok(Layout {
        results: absolute(&l.results)?,
        scratch: absolute(&l.scratch)?,
    })
}

/// Runs the one job on line `--index` of the manifest, through `run_plan` like `skid run`.
pub fn run_one(a: &RunOneArgs) -> anyhow::Result<()> {
    // SIGTERM (pre-emption, scancel) and USR1 (time limit) checkpoint and stop.
    crate::harness::interrupt::install().context("installing the signal handlers")?;
    let m = Manifest::load(&a.manifest)?;
    let job = m
        .job(a.index)
        .with_context(|| format!("task {} of {}", a.index, a.manifest.display()))?;
    eprintln!(
        "{}: job {} (index {}) into {}",
        job.spec,
        job.id,
        a.index,
        m.results.display()
    );
    let plan = Plan {
        spec: job.spec.clone(),
        jobs: vec![job],
    };
    let settings = Settings {
        threads: 1,
        show_progress: false,
    };
    run_and_report(
        &plan,
        &m.layout(),
        m.checkpoint_every,
        &settings,
        &requeue_on_time_limit,
    )
}

/// SIGUSR1 is the batch script's `--signal=B:USR1@60`: the time limit is near.
/// Slurm requeues a pre-empted task by itself, but one that stops for its time
/// limit only if asked, so the task asks for itself (after its checkpoint).
fn requeue_on_time_limit(signal: i32) {
    if signal != signal_hook::consts::SIGUSR1 {
        return;
    }
    let Ok(id) = std::env::var("SLURM_JOB_ID") else {
        return;
    };
    // Said first: the requeue makes Slurm signal this task again, and a second
    // signal ends it at once (the checkpoint is written by now).
    eprintln!("slurm: asking Slurm to requeue job {id}; it resumes from its checkpoint");
    match std::process::Command::new("scontrol")
        .args(["requeue", &id])
        .status()
    {
        Ok(s) if s.success() => {}
        Ok(s) => eprintln!("slurm: `scontrol requeue {id}` failed ({s}); resubmit with the command `skid collect` prints"),
        Err(e) => eprintln!("slurm: could not run `scontrol requeue {id}`: {e}; resubmit with the command `skid collect` prints"),
    }
}

/// After `skid collect`: the newest plan's tasks whose job did not finish, and
/// the `sbatch` commands that resubmit only those.
pub fn report_missing(plan: &Plan, layout: &Layout) -> anyhow::Result<()> {
    let Some(files) = latest_plan(&absolute_layout(layout)?, &plan.spec)? else {
        return Ok(());
    };
    let m = Manifest::load(&files.manifest)?;
    let gone = missing(&m, &plan.spec, &files);
    if gone.is_empty() {
        eprintln!(
            "slurm: all {} tasks of {} finished",
            m.ids.len(),
            files.dir.display()
        );
        return Ok(());
    }
    eprintln!(
        "slurm: {} of {} tasks of {} did not finish:",
        gone.len(),
        m.ids.len(),
        files.dir.display()
    );
    for g in &gone {
        let why = match g.why {
            Unfinished::NotStarted => "never started (pending or not submitted)",
            Unfinished::Failed => "FAILED (see its log)",
            Unfinished::Stopped => {
                "started, did not finish (cancelled, killed, timed out or running)"
            }
        };
        eprintln!(
            "  index {:>5}  job {}  {why}  {}",
            g.index,
            g.id,
            log(&files, &g.id)
        );
    }
    match queued(&plan.spec) {
        Some(q) if !q.is_empty() => eprintln!(
            "slurm: {} task(s) named {} are still queued or running: {}; resubmit after they end",
            q.len(),
            slurm::job_name(&plan.spec),
            q.join(", ")
        ),
        _ => {}
    }
    eprintln!("resubmit only those with:");
    let indices: Vec<usize> = gone.iter().map(|g| g.index).collect();
    for c in sbatch_commands(&m, &files, &indices) {
        println!("{c}");
    }
    Ok(())
}

fn log(files: &PlanFiles, id: &str) -> String {
    files.log(id).display().to_string()
}
