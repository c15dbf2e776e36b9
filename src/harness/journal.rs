//! The publish journal. A finished job's hashes go into SHA256SUMS *before* its
//! folder is renamed into `results/`, so a finished job is never uncovered; a
//! kill between the two steps would leave SHA256SUMS listing files that are not
//! there, and `skid verify` failing until the job is rerun.
//!
//! So the harness first writes a hidden marker, `results/<spec>/.publishing-<job
//! id>`, naming those entries and the locks involved, and removes it after the
//! rename. [`recover`] (run by `skid run` and `skid verify`) finds markers
//! left by a killed process: where the job's folder arrived it only removes the
//! marker; where it did not, and no live process holds the job's lock, it takes
//! the entries out of SHA256SUMS again. The job then counts as unfinished, and
//! the next `skid run` resumes it from its checkpoint to the same files.
//! docs/reliability.md, "Publishing a job".

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use super::atomic::write_atomic;
use super::hashes;
use super::lock::JobLock;

const PREFIX: &str = ".publishing-";
/// Test-only hook: `SKID_TEST_ABORT_AT=before-publish` aborts the process (as a
/// SIGKILL would stop it) after the hashes are recorded and before the rename.
pub const ABORT_ENV: &str = "SKID_TEST_ABORT_AT";

/// A written marker; [`Marker::end`] removes it once the job is published.
#[derive(Debug)]
pub struct Marker(PathBuf);

/// What [`recover`] did with one marker.
#[derive(Debug, PartialEq)]
pub enum Recovered {
    /// The folder was published before the process died; the marker is gone.
    Published(String),
    /// The folder never arrived: this many entries left SHA256SUMS again.
    RolledBack { job: String, entries: usize },
    /// A live process holds the job's lock: it is publishing right now.
    Busy(String),
}

/// Writes the marker of job `id` of `spec`: `stored` are the files as they will
/// be stored under `results`, `job_lock` and `sums_lock` the locks of the run.
pub fn begin(
    results: &Path,
    spec: &str,
    id: &str,
    job_lock: &Path,
    sums_lock: &Path,
    stored: &[PathBuf],
) -> io::Result<Marker> {
    let path = results.join(spec).join(format!("{PREFIX}{id}"));
    let mut text =
        String::from("# skid publish journal: removed once the job folder is in place\n");
    text += &format!("job-lock\t{}\n", std::path::absolute(job_lock)?.display());
    text += &format!("sums-lock\t{}\n", std::path::absolute(sums_lock)?.display());
    for f in stored {
        text += &format!("entry\t{}\n", hashes::relative(results, f));
    }
    write_atomic(&path, text.as_bytes())?;
    Ok(Marker(path))
}

impl Marker {
    pub fn end(self) -> io::Result<()> {
        fs::remove_file(&self.0)
    }
}

/// Aborts here if the test hook names `point` (see [`ABORT_ENV`]).
pub fn test_abort_point(point: &str) {
    if std::env::var(ABORT_ENV).as_deref() == Ok(point) {
        eprintln!("{ABORT_ENV}={point}: aborting");
        std::process::abort();
    }
}

/// A parsed marker.
struct Entry {
    job_lock: PathBuf,
    sums_lock: PathBuf,
    stored: Vec<PathBuf>,
}

fn parse(results: &Path, path: &Path) -> io::Result<Entry> {
    let text = fs::read_to_string(path)?;
    let (mut job_lock, mut sums_lock, mut stored) = (None, None, Vec::new());
    for line in text.lines().filter(|l| !l.starts_with('#')) {
        match line.split_once('\t') {
            Some(("job-lock", p)) => job_lock = Some(PathBuf::from(p)),
            Some(("sums-lock", p)) => sums_lock = Some(PathBuf::from(p)),
            Some(("entry", f)) => stored.push(results.join(f)),
            _ => return Err(bad(path, &format!("unknown line `{line}`"))),
        }
    }
    match (job_lock, sums_lock) {
        (Some(job_lock), Some(sums_lock)) => Ok(Entry {
            job_lock,
            sums_lock,
            stored,
        }),
        _ => Err(bad(path, "no job-lock or sums-lock line")),
    }
}

fn bad(path: &Path, why: &str) -> io::Error {
    io::Error::new(
        io::ErrorKind::InvalidData,
        format!(
            "{}: {why}; delete it and run `skid run` again",
            path.display()
        ),
    )
}

/// Finishes or undoes every publish a killed process left half done (module docs).
pub fn recover(results: &Path) -> io::Result<Vec<Recovered>> {
    let mut done = Vec::new();
    for marker in markers(results)? {
        let name = marker.file_name().and_then(|n| n.to_str()).unwrap_or("");
        let id = name.trim_start_matches(PREFIX).to_string();
        let folder = marker.with_file_name(&id);
        if folder.exists() {
            fs::remove_file(&marker)?;
            done.push(Recovered::Published(id));
            continue;
        }
        let entry = parse(results, &marker)?;
        // Held while undoing, so no run can start publishing this job meanwhile.
        let Some(_held) = JobLock::try_acquire(&entry.job_lock)? else {
            done.push(Recovered::Busy(id));
            continue;
        };
        if folder.exists() {
            fs::remove_file(&marker)?; // published between the two checks
            done.push(Recovered::Published(id));
            continue;
        }
        hashes::forget(results, &entry.sums_lock, &entry.stored)?;
        fs::remove_file(&marker)?;
        done.push(Recovered::RolledBack {
            job: id,
            entries: entry.stored.len(),
        });
    }
    Ok(done)
}

/// The markers under `results/<spec>/`, sorted.
fn markers(results: &Path) -> io::Result<Vec<PathBuf>> {
    let mut found = Vec::new();
    let specs = match fs::read_dir(results) {
        Ok(d) => d,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(found),
        Err(e) => return Err(e),
    };
    for spec in specs {
        let spec = spec?;
        if !spec.file_type()?.is_dir() {
            continue;
        }
        for f in fs::read_dir(spec.path())? {
            let f = f?;
            if f.file_name().to_string_lossy().starts_with(PREFIX) {
                found.push(f.path());
            }
        }
    }
    found.sort();
    Ok(found)
}

/// One line per marker [`recover`] acted on, for the user.
pub fn describe(r: &Recovered) -> String {
    match r {
        Recovered::Published(id) => format!("note: job {id} was published before its run stopped; removed its journal marker"),
        Recovered::RolledBack { job, entries } => format!(
            "note: job {job}'s run was killed while publishing: took its {entries} entries out of SHA256SUMS again; `skid run` resumes it from its checkpoint"
        ),
        Recovered::Busy(id) => format!("note: job {id} is being published by a running process; left alone"),
    }
}

#[cfg(test)]
mod tests;
