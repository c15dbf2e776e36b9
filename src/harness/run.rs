//! `skid run`: execute a plan's jobs on a rayon pool of N workers, one job per
//! worker, skipping finished jobs and resuming interrupted ones.
//!
//! A job is finished exactly when `results/<spec>/<job-id>/` exists: its
//! outputs are written into a scratch folder and renamed into place at the
//! end. A per-job lock keeps two processes from running one job at once.

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use anyhow::Context;

use super::atomic::{publish_dir, temp_sibling};
use super::diagnose;
use super::executor::Executor;
use super::hashes;
use super::interrupt::{self, Interrupted};
use super::journal;
use super::lock::JobLock;
use super::plan::{Job, Plan};
use super::progress::{label, Display};
use super::record::JobRecord;
use super::status::{JobStatus, State};

/// Where results, scratch work, checkpoints and locks live.
#[derive(Clone, Debug)]
pub struct Layout {
    pub results: PathBuf,
    /// Partial outputs, checkpoints and locks; never inside `results`.
    pub scratch: PathBuf,
}

impl Layout {
    /// The default scratch folder is `scratch/<results name>` beside `results`.
    pub fn new(results: &Path, scratch: Option<&Path>) -> Self {
        let scratch = scratch.map(Path::to_path_buf).unwrap_or_else(|| {
            let parent = results
                .parent()
                .filter(|p| !p.as_os_str().is_empty())
                .unwrap_or(Path::new("."));
            let name = results
                .file_name()
                .map_or("results".into(), |n| n.to_string_lossy().into_owned());
            parent.join("scratch").join(name)
        });
        Self {
            results: results.to_path_buf(),
            scratch,
        }
    }

    pub fn spec_dir(&self, spec: &str) -> PathBuf {
        self.results.join(spec)
    }

    /// The finished folder of a job.
    pub fn job_dir(&self, job: &Job) -> PathBuf {
        self.spec_dir(&job.spec).join(&job.id)
    }

    /// The scratch folder of a job: partial outputs, checkpoints, lock, status.
    pub fn work_dir(&self, job: &Job) -> PathBuf {
        self.scratch.join(&job.spec).join(&job.id)
    }

    pub fn lock_file(&self, job: &Job) -> PathBuf {
        self.work_dir(job).join("lock")
    }

    pub fn sums_lock(&self) -> PathBuf {
        self.scratch.join("SHA256SUMS.lock")
    }
}

/// How to run a plan.
#[derive(Clone, Debug)]
pub struct Settings {
    pub threads: usize,
    pub show_progress: bool,
}

/// What happened to the jobs of one `skid run`.
#[derive(Debug, Default)]
pub struct Report {
    pub ran: Vec<String>,
    /// Finished before (by this or another process).
    pub skipped: Vec<String>,
    /// (job id, error chain).
    pub failed: Vec<(String, String)>,
    /// Stopped by a signal after writing a checkpoint.
    pub interrupted: Vec<String>,
    /// Left alone because a stop signal came first.
    pub not_started: Vec<String>,
    /// The stop signal, if one arrived (`interrupt`).
    pub signal: Option<i32>,
}

enum Outcome {
    Ran,
    Skipped,
    /// Another process holds the lock; try again, waiting, after the free jobs.
    Busy,
    Failed(String),
    Interrupted,
    /// A stop signal came before the job started.
    NotStarted,
}

/// Runs every unfinished job of `plan`. Fails only if the pool cannot start;
/// a failed job is reported in [`Report::failed`] and the others go on.
pub fn run_plan(
    plan: &Plan,
    layout: &Layout,
    exec: &dyn Executor,
    settings: &Settings,
) -> anyhow::Result<Report> {
    ensure_writable(&layout.spec_dir(&plan.spec))?;
    ensure_writable(&layout.scratch.join(&plan.spec))?;
    for r in journal::recover(&layout.results).context("recovering interrupted publishes")? {
        eprintln!("{}", journal::describe(&r));
    }
    let todo: Vec<&Job> = plan
        .jobs
        .iter()
        .filter(|j| !layout.job_dir(j).exists())
        .collect();
    let iterations = todo.iter().map(|j| j.config.train.iterations).sum();
    let display = Display::new(
        iterations,
        plan.jobs.len(),
        plan.jobs.len() - todo.len(),
        settings.show_progress,
    );
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(settings.threads.max(1))
        .build()
        .context("starting the worker pool")?;
    let all: Vec<&Job> = plan.jobs.iter().collect();
    // Set by a stop signal, or by a job that saw one: no new job starts.
    let stopping = AtomicBool::new(false);
    let stop = || stopping.load(Ordering::SeqCst) || interrupt::requested().is_some();
    let run = |j: &Job, wait: bool| {
        let outcome = attempt(j, layout, exec, &display, wait, &stop);
        if matches!(outcome, Outcome::Interrupted) {
            stopping.store(true, Ordering::SeqCst);
        }
        outcome
    };
    let first = on_workers(&pool, &all, &stop, |j| run(j, false));
    let busy: Vec<&Job> = plan
        .jobs
        .iter()
        .zip(&first)
        .filter(|(_, o)| matches!(o, Outcome::Busy))
        .map(|(j, _)| j)
        .collect();
    if !busy.is_empty() && !stop() {
        display.println(&format!(
            "waiting for {} job(s) running in another process",
            busy.len()
        ));
    }
    let second = on_workers(&pool, &busy, &stop, |j| run(j, true));
    display.finish();
    let mut report = Report {
        signal: interrupt::requested(),
        ..Report::default()
    };
    let outcomes = plan
        .jobs
        .iter()
        .zip(first)
        .filter(|(_, o)| !matches!(o, Outcome::Busy))
        .chain(busy.into_iter().zip(second));
    for (job, outcome) in outcomes {
        match outcome {
            Outcome::Ran => report.ran.push(job.id.clone()),
            Outcome::Skipped | Outcome::Busy => report.skipped.push(job.id.clone()),
            Outcome::Failed(e) => report.failed.push((job.id.clone(), e)),
            Outcome::Interrupted => report.interrupted.push(job.id.clone()),
            Outcome::NotStarted => report.not_started.push(job.id.clone()),
        }
    }
    Ok(report)
}

/// Creates `dir` and proves a file can be written in it, so that a read-only
/// or full folder fails the run before any training, not after hours of it.
fn ensure_writable(dir: &Path) -> anyhow::Result<()> {
    let probe = || -> std::io::Result<()> {
        fs::create_dir_all(dir)?;
        // A name of this process's own: two runs may probe at once.
        let path = temp_sibling(&dir.join("write-probe"));
        let written = fs::write(&path, b"skid").and_then(|()| fs::File::open(&path)?.sync_all());
        let _ = fs::remove_file(&path);
        written
    };
    probe().map_err(|e| anyhow::Error::new(e).context(format!("{} is not writable", dir.display())))
}

/// Runs `f` on every job, one job at a time per pool thread, in plan order.
///
/// Each thread runs one broadcast loop that takes the next job. Nothing is left
/// for rayon to steal, so a worker waiting on the trainer's own 1-thread pool
/// (`ThreadPool::install` from inside a pool steals work while it waits) can
/// never start a second job: at most N jobs run at once.
fn on_workers<F: Fn(&Job) -> Outcome + Sync>(
    pool: &rayon::ThreadPool,
    jobs: &[&Job],
    stop: &(dyn Fn() -> bool + Sync),
    f: F,
) -> Vec<Outcome> {
    let next = AtomicUsize::new(0);
    let slots: Vec<Mutex<Option<Outcome>>> = jobs.iter().map(|_| Mutex::new(None)).collect();
    pool.broadcast(|_| loop {
        let i = next.fetch_add(1, Ordering::SeqCst);
        let Some(job) = jobs.get(i) else { break };
        let outcome = if stop() { Outcome::NotStarted } else { f(job) };
        *slots[i].lock().expect("no worker panicked holding a slot") = Some(outcome);
    });
    slots
        .into_iter()
        .map(|s| {
            s.into_inner()
                .expect("no worker panicked")
                .expect("every job was taken")
        })
        .collect()
}

fn attempt(
    job: &Job,
    layout: &Layout,
    exec: &dyn Executor,
    display: &Display,
    wait: bool,
    stop: &(dyn Fn() -> bool + Sync),
) -> Outcome {
    let done = layout.job_dir(job);
    let iterations = job.config.train.iterations;
    if done.exists() {
        return Outcome::Skipped;
    }
    let lock_path = layout.lock_file(job);
    let lock = match if wait {
        JobLock::acquire_unless(&lock_path, stop)
    } else {
        JobLock::try_acquire(&lock_path)
    } {
        Ok(Some(l)) => l,
        Ok(None) if wait => return Outcome::NotStarted,
        Ok(None) => return Outcome::Busy,
        Err(e) => return Outcome::Failed(format!("cannot lock {}: {e}", lock_path.display())),
    };
    // Another process may have finished the job between the check and the lock.
    if done.exists() {
        display.forget(iterations);
        display.count(true);
        return Outcome::Skipped;
    }
    let start = Instant::now();
    match execute(job, layout, exec, display, lock) {
        Ok(()) => {
            display.count(true);
            display.println(&format!(
                "done    {} in {:.1} s",
                label(job),
                start.elapsed().as_secs_f64()
            ));
            Outcome::Ran
        }
        Err(e) => stopped(job, layout, display, &e),
    }
}

/// Marks a job that did not finish as interrupted or failed in its scratch
/// folder (for `skid collect`), and says so.
fn stopped(job: &Job, layout: &Layout, display: &Display, e: &anyhow::Error) -> Outcome {
    let (state, outcome, msg) = match Interrupted::find(e) {
        Some(i) => (State::Interrupted, Outcome::Interrupted, i.to_string()),
        None => {
            let msg = diagnose::describe(e);
            (State::Failed, Outcome::Failed(msg.clone()), msg)
        }
    };
    display.count(false);
    let word = if state == State::Interrupted {
        "STOPPED"
    } else {
        "FAILED "
    };
    display.println(&format!("{word} {} ({}): {msg}", label(job), job.id));
    if let Err(w) = JobStatus::new(state, msg).write(&layout.work_dir(job)) {
        display.println(&format!("warning: {}", diagnose::describe(&w)));
    }
    outcome
}

/// Trains one job in its scratch folder, then publishes it in one rename.
fn execute(
    job: &Job,
    layout: &Layout,
    exec: &dyn Executor,
    display: &Display,
    lock: JobLock,
) -> anyhow::Result<()> {
    let work = layout.work_dir(job);
    let (out, ckpt) = (work.join("out"), work.join("ckpt"));
    fs::create_dir_all(&ckpt).with_context(|| format!("creating {}", ckpt.display()))?;
    let resumed = fs::read_dir(&ckpt)?.next().is_some();
    clear_outputs(&out, resumed)?;
    JobStatus::new(State::Running, "").write(&work)?;
    let start = Instant::now();
    let bar = display.start(job);
    let result = exec.execute(&job.config, &out, &ckpt, &|p| bar.report(p));
    bar.done();
    result.with_context(|| format!("training job {}", job.id))?;
    JobRecord::new(job, start.elapsed().as_secs_f64(), resumed).write(&out)?;
    let done = layout.job_dir(job);
    anyhow::ensure!(
        !done.exists(),
        "{} already exists: a run with another scratch folder finished this job",
        done.display()
    );
    // Hashes first, so a finished job is never uncovered; the journal marker
    // lets `journal::recover` undo them if a kill stops us before the rename.
    let files: Vec<(PathBuf, PathBuf)> = hashes::covered_files(&out)?
        .into_iter()
        .map(|f| {
            (
                done.join(f.strip_prefix(&out).expect("a file under out")),
                f,
            )
        })
        .collect();
    let stored: Vec<PathBuf> = files.iter().map(|(s, _)| s.clone()).collect();
    let marker = journal::begin(
        &layout.results,
        &job.spec,
        &job.id,
        &layout.lock_file(job),
        &layout.sums_lock(),
        &stored,
    )
    .context("writing the publish journal marker")?;
    hashes::record_as(&layout.results, &layout.sums_lock(), &files)
        .context("updating SHA256SUMS")?;
    journal::test_abort_point("before-publish");
    if let Err(e) = publish_dir(&out, &done) {
        let e = anyhow::Error::new(e).context(format!(
            "moving {} to {}",
            out.display(),
            done.display()
        ));
        return Err(unlist_unpublished(layout, &done, &stored, marker, e));
    }
    marker
        .end()
        .context("removing the publish journal marker")?;
    lock.remove()
        .with_context(|| format!("removing the lock of {}", job.id))?;
    fs::remove_dir_all(&work)
        .with_context(|| format!("removing the checkpoints in {}", work.display()))
}

/// Empties a killed run's leftover `out` folder. Outputs are written at the end,
/// except a continuous-learning run's `phase-<k>/` snapshots, written at each
/// phase change and never rewritten once a later checkpoint exists: a resumed
/// job keeps them (it cannot redo them), a job starting afresh rewrites them.
fn clear_outputs(out: &Path, resumed: bool) -> anyhow::Result<()> {
    fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    for entry in fs::read_dir(out).with_context(|| format!("reading {}", out.display()))? {
        let path = entry?.path();
        let phase = path.is_dir()
            && path
                .file_name()
                .is_some_and(|n| n.to_string_lossy().starts_with("phase-"));
        if phase && resumed {
            continue;
        }
        let removed = if path.is_dir() {
            fs::remove_dir_all(&path)
        } else {
            fs::remove_file(&path)
        };
        removed.with_context(|| format!("clearing {}", path.display()))?;
    }
    Ok(())
}

/// After a failed publish (a full disk): takes the job's entries out of
/// SHA256SUMS again, so `skid verify` passes on what is stored. If even that
/// fails, the error says that the next run fixes it.
fn unlist_unpublished(
    layout: &Layout,
    done: &Path,
    stored: &[PathBuf],
    marker: journal::Marker,
    e: anyhow::Error,
) -> anyhow::Error {
    if done.exists() {
        return e; // it was published; only a later step failed (recover drops the marker)
    }
    match hashes::forget(&layout.results, &layout.sums_lock(), stored) {
        Ok(()) => {
            let _ = marker.end(); // if it stays, recover finds nothing left to undo
            e
        }
        Err(undo) => e.context(format!(
            "SHA256SUMS still lists this job's files ({undo}); the next `skid run` redoes the job and fixes it"
        )),
    }
}

#[cfg(test)]
mod tests;
