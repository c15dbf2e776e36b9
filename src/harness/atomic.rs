//! Writes that never leave a file or folder that looks finished but is not:
//! write a temporary sibling, flush it to disk, then rename it into place.

use std::fs::{self, File};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// A sibling of `path` that no other process or thread picks: `.name.PID.N.tmp`.
pub fn temp_sibling(path: &Path) -> PathBuf {
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("file");
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    path.with_file_name(format!(".{name}.{}.{n}.tmp", std::process::id()))
}

/// Writes `bytes` to `path` atomically: readers see the old file or the new one.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let tmp = temp_sibling(path);
    let result = (|| {
        let mut f = File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        fs::rename(&tmp, path)?;
        sync_parent(path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// Flushes a folder's entries (a rename is durable only once its folder is).
pub fn sync_dir(dir: &Path) -> io::Result<()> {
    File::open(dir)?.sync_all()
}

fn sync_parent(path: &Path) -> io::Result<()> {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => sync_dir(p),
        _ => Ok(()),
    }
}

/// Moves the complete folder `src` to `dst` (which must not exist) in one rename.
/// Every file is flushed first. Across file systems the folder is copied to a
/// temporary sibling of `dst` and that is renamed, so `dst` still appears whole.
pub fn publish_dir(src: &Path, dst: &Path) -> io::Result<()> {
    for entry in fs::read_dir(src)? {
        let path = entry?.path();
        if path.is_file() {
            File::open(&path)?.sync_all()?;
        }
    }
    sync_dir(src)?;
    if dst.exists() {
        return Err(io::Error::new(
            io::ErrorKind::AlreadyExists,
            format!("{} already exists", dst.display()),
        ));
    }
    match fs::rename(src, dst) {
        Err(e) if e.kind() == io::ErrorKind::CrossesDevices => {
            let staging = temp_sibling(dst);
            // A copy that fails (a full disk) must not leave its part behind.
            if let Err(e) = copy_dir(src, &staging).and_then(|()| fs::rename(&staging, dst)) {
                let _ = fs::remove_dir_all(&staging);
                return Err(e);
            }
            fs::remove_dir_all(src)?;
        }
        other => other?,
    }
    sync_parent(dst)
}

/// Copies the files of `src` and its subfolders (a job folder's `phase-<k>/`) into a new folder `dst`.
pub fn copy_dir(src: &Path, dst: &Path) -> io::Result<()> {
    fs::create_dir_all(dst)?;
    for entry in fs::read_dir(src)? {
        let entry = entry?;
        let to = dst.join(entry.file_name());
        if entry.file_type()?.is_dir() {
            copy_dir(&entry.path(), &to)?;
        } else if entry.file_type()?.is_file() {
            fs::copy(entry.path(), &to)?;
            File::open(&to)?.sync_all()?;
        }
    }
    sync_dir(dst)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn copy_dir_copies_subfolders() {
        let dir = tempfile::tempdir().unwrap();
        let src = dir.path().join("job");
        fs::create_dir_all(src.join("phase-1")).unwrap();
        fs::write(src.join("curve.csv"), "a\n").unwrap();
        fs::write(src.join("phase-1/library.csv"), "b\n").unwrap();
        copy_dir(&src, &dir.path().join("copy")).unwrap();
        assert_eq!(fs::read(dir.path().join("copy/curve.csv")).unwrap(), b"a\n");
        let nested = fs::read(dir.path().join("copy/phase-1/library.csv")).unwrap();
        assert_eq!(nested, b"b\n");
    }

    #[test]
    fn an_atomic_write_replaces_the_file_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.json");
        write_atomic(&p, b"old").unwrap();
        write_atomic(&p, b"new").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"new");
        let names: Vec<_> = fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, ["a.json"]);
    }

    #[test]
    fn a_failed_atomic_write_keeps_the_old_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.csv");
        write_atomic(&p, b"old").unwrap();
        // A folder in the way of the rename makes the last step fail.
        let blocked = dir.path().join("sub");
        fs::create_dir_all(blocked.join("x")).unwrap();
        assert!(write_atomic(&blocked, b"new").is_err());
        assert_eq!(fs::read(&p).unwrap(), b"old");
        assert_eq!(
            fs::read_dir(dir.path()).unwrap().count(),
            2,
            "the temporary file was removed"
        );
    }

    #[test]
    fn publishing_a_folder_refuses_to_overwrite_a_finished_one() {
        let dir = tempfile::tempdir().unwrap();
        let (src, dst) = (dir.path().join("partial"), dir.path().join("done"));
        fs::create_dir_all(&src).unwrap();
        fs::write(src.join("curve.csv"), "x\n1\n").unwrap();
        publish_dir(&src, &dst).unwrap();
        assert!(!src.exists() && dst.join("curve.csv").exists());
        fs::create_dir_all(&src).unwrap();
        assert_eq!(
            publish_dir(&src, &dst).unwrap_err().kind(),
            io::ErrorKind::AlreadyExists
        );
    }
}
