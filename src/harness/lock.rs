//! Job locks: an exclusive advisory lock (flock) on a file per job, so two
//! `skid run` processes on one results folder never run the same job at once.
//! The lock dies with its process, so a SIGKILLed run never leaves a job locked.

use std::fs::{self, File, OpenOptions, TryLockError};
use std::io;
use std::path::{Path, PathBuf};

/// Holds a job's lock until dropped.
#[derive(Debug)]
pub struct JobLock {
    _file: File,
    path: PathBuf,
}

fn open(path: &Path) -> io::Result<File> {
    if let Some(dir) = path.parent() {
        fs::create_dir_all(dir)?;
    }
    OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(path)
}

impl JobLock {
    /// Takes the lock, or `None` if another process (or handle) holds it.
    pub fn try_acquire(path: &Path) -> io::Result<Option<JobLock>> {
        let file = open(path)?;
        match file.try_lock() {
            Ok(()) => Ok(Some(JobLock {
                _file: file,
                path: path.to_path_buf(),
            })),
            Err(TryLockError::WouldBlock) => Ok(None),
            Err(TryLockError::Error(e)) => Err(e),
        }
    }

    /// Waits for the lock.
    pub fn acquire(path: &Path) -> io::Result<JobLock> {
        let file = open(path)?;
        file.lock()?;
        Ok(JobLock {
            _file: file,
            path: path.to_path_buf(),
        })
    }

    /// Waits for the lock, polling, until `stop` says to give up (`None`):
    /// a blocking `flock` would not notice a stop signal. Like [`Self::acquire`]
    /// it opens the file once, so a lock file the holder deletes when it
    /// finishes is not created again.
    pub fn acquire_unless(path: &Path, stop: &dyn Fn() -> bool) -> io::Result<Option<JobLock>> {
        let file = open(path)?;
        loop {
            match file.try_lock() {
                Ok(()) => {
                    return Ok(Some(JobLock {
                        _file: file,
                        path: path.to_path_buf(),
                    }))
                }
                Err(TryLockError::WouldBlock) if stop() => return Ok(None),
                Err(TryLockError::WouldBlock) => {
                    std::thread::sleep(std::time::Duration::from_millis(50))
                }
                Err(TryLockError::Error(e)) => return Err(e),
            }
        }
    }

    /// Releases the lock and deletes its file. Only for a finished job: anyone
    /// who takes a lock checks for the finished folder first, so a waiter on the
    /// deleted file and a newcomer on a fresh one both skip the job.
    pub fn remove(self) -> io::Result<()> {
        fs::remove_file(&self.path)
    }
}

#[cfg(test)]
mod tests {
    use std::process::{Command, Stdio};
    use std::time::Duration;

    use super::*;

    const CHILD_ENV: &str = "SKID_LOCK_TEST_HOLD";

    /// Not a test on its own: the child process of
    /// `a_lock_held_by_another_process_is_seen_and_released_when_it_dies`.
    #[test]
    fn lock_child_process() {
        let Ok(path) = std::env::var(CHILD_ENV) else {
            return;
        };
        let _lock = JobLock::try_acquire(Path::new(&path))
            .unwrap()
            .expect("the child takes the free lock");
        println!("locked");
        std::thread::sleep(Duration::from_secs(30));
    }

    fn wait_for_line(child: &mut std::process::Child) {
        use std::io::BufRead;
        let out = io::BufReader::new(child.stdout.as_mut().unwrap());
        for line in out.lines() {
            if line.unwrap().contains("locked") {
                return;
            }
        }
        panic!("the child exited without taking the lock");
    }

    #[test]
    fn a_lock_held_by_another_process_is_seen_and_released_when_it_dies() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("locks").join("job.lock");
        let mut child = Command::new(std::env::current_exe().unwrap())
            .args([
                "--exact",
                "harness::lock::tests::lock_child_process",
                "--nocapture",
                "--test-threads",
                "1",
            ])
            .env(CHILD_ENV, &path)
            .stdout(Stdio::piped())
            .spawn()
            .unwrap();
        wait_for_line(&mut child);
        assert!(
            JobLock::try_acquire(&path).unwrap().is_none(),
            "the child's lock is visible here"
        );
        child.kill().unwrap();
        child.wait().unwrap();
        let lock = JobLock::try_acquire(&path)
            .unwrap()
            .expect("a killed holder frees the lock");
        lock.remove().unwrap();
        assert!(!path.exists());
    }

    #[test]
    fn two_handles_in_one_process_exclude_each_other() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("j.lock");
        let held = JobLock::acquire(&path).unwrap();
        assert!(JobLock::try_acquire(&path).unwrap().is_none());
        drop(held);
        assert!(JobLock::try_acquire(&path).unwrap().is_some());
    }
}
