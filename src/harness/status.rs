//! `scratch/<spec>/<job-id>/status.json`: what happened to a job that is not
//! finished, so that `skid collect` can count failed and interrupted jobs
//! instead of treating them as never run. It lives in the scratch folder, next
//! to the checkpoints, so it never reaches `results/`; it goes when the job
//! finishes and its scratch folder is removed.

use std::path::Path;

use anyhow::Context;
use serde::{Deserialize, Serialize};

use super::atomic::write_atomic;
use super::lock::JobLock;

pub const STATUS_FILE: &str = "status.json";

/// The state of an unfinished job.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum State {
    /// A process is training it (or was, until it was killed).
    Running,
    /// Stopped by a signal after writing a checkpoint.
    Interrupted,
    /// Stopped by an error (a non-finite loss, a full disk, ...).
    Failed,
}

/// The schema of `status.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JobStatus {
    pub state: State,
    /// The error chain, or the signal and iteration.
    pub detail: String,
    /// The process that wrote it.
    pub pid: u32,
}

impl JobStatus {
    pub fn new(state: State, detail: impl Into<String>) -> Self {
        Self {
            state,
            detail: detail.into(),
            pid: std::process::id(),
        }
    }

    pub fn write(&self, work: &Path) -> anyhow::Result<()> {
        let path = work.join(STATUS_FILE);
        write_atomic(&path, &serde_json::to_vec_pretty(self)?)
            .with_context(|| format!("writing {}", path.display()))
    }

    /// The status in `work`, if the job has one (it has none before its first attempt).
    pub fn read(work: &Path) -> anyhow::Result<Option<Self>> {
        let path = work.join(STATUS_FILE);
        match std::fs::read(&path) {
            Ok(bytes) => serde_json::from_slice(&bytes)
                .map(Some)
                .with_context(|| format!("parsing {}", path.display())),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(e).with_context(|| format!("reading {}", path.display())),
        }
    }
}

/// Why a planned job is not in the results, as `skid collect` reports it.
#[derive(Clone, Debug, PartialEq)]
pub enum Unfinished {
    NotStarted,
    Running,
    /// Marked running, but no process holds its lock: it was killed (SIGKILL,
    /// power loss). `skid run` resumes it from its last checkpoint.
    Killed,
    Interrupted(String),
    Failed(String),
}

impl Unfinished {
    /// Reads the job's scratch folder `work`; `lock` is its lock file.
    pub fn of(work: &Path, lock: &Path) -> anyhow::Result<Self> {
        let Some(status) = JobStatus::read(work)? else {
            return Ok(Unfinished::NotStarted);
        };
        Ok(match status.state {
            State::Interrupted => Unfinished::Interrupted(status.detail),
            State::Failed => Unfinished::Failed(status.detail),
            State::Running => match JobLock::try_acquire(lock)? {
                Some(_free) => Unfinished::Killed,
                None => Unfinished::Running,
            },
        })
    }

    /// A short name for counts: `not started`, `running`, ...
    pub fn kind(&self) -> &'static str {
        match self {
            Unfinished::NotStarted => "not started",
            Unfinished::Running => "running",
            Unfinished::Killed => "killed",
            Unfinished::Interrupted(_) => "interrupted",
            Unfinished::Failed(_) => "failed",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_status_round_trips_and_is_read_back_as_the_reason() {
        let dir = tempfile::tempdir().unwrap();
        let lock = dir.path().join("lock");
        assert_eq!(
            Unfinished::of(dir.path(), &lock).unwrap(),
            Unfinished::NotStarted
        );
        JobStatus::new(State::Failed, "the KL_d term became NaN")
            .write(dir.path())
            .unwrap();
        assert_eq!(
            Unfinished::of(dir.path(), &lock).unwrap(),
            Unfinished::Failed("the KL_d term became NaN".into())
        );
        JobStatus::new(State::Running, "")
            .write(dir.path())
            .unwrap();
        assert_eq!(
            Unfinished::of(dir.path(), &lock).unwrap(),
            Unfinished::Killed,
            "nobody holds the lock"
        );
        let _held = JobLock::try_acquire(&lock).unwrap().unwrap();
        // flock locks belong to open files, so a second open in this process is refused too.
        assert_eq!(
            Unfinished::of(dir.path(), &lock).unwrap(),
            Unfinished::Running
        );
    }
}
