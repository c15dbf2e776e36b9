//! `results/SHA256SUMS`: the SHA-256 of every stored CSV and JSON file, in
//! `sha256sum -c` format (run it from inside the results folder).
//!
//! Entries are only ever added or replaced for files the harness has just
//! written, never recomputed from what is on disk: re-hashing everything would
//! bless a tampered file.

use std::collections::BTreeMap;
use std::fs;
use std::io::{self, Read};
use std::path::{Path, PathBuf};

use sha2::{Digest, Sha256};

use super::atomic::write_atomic;
use super::lock::JobLock;
use super::plan::hex;

pub const SUMS_FILE: &str = "SHA256SUMS";

/// True for the files SHA256SUMS covers: CSV (also gzip-compressed, `.csv.gz`) and JSON.
pub fn covered(path: &Path) -> bool {
    match path.extension().and_then(|e| e.to_str()) {
        Some("csv" | "json") => true,
        Some("gz") => path
            .file_stem()
            .is_some_and(|s| s.to_string_lossy().ends_with(".csv")),
        _ => false,
    }
}

pub fn hash_file(path: &Path) -> io::Result<String> {
    let mut f = fs::File::open(path)?;
    let mut h = Sha256::new();
    let mut buf = vec![0u8; 1 << 16];
    loop {
        let n = f.read(&mut buf)?;
        if n == 0 {
            return Ok(hex(&h.finalize()));
        }
        h.update(&buf[..n]);
    }
}

/// `path` relative to `results`, with `/` separators, as SHA256SUMS names it.
pub fn relative(results: &Path, path: &Path) -> String {
    let rel = path.strip_prefix(results).unwrap_or(path);
    rel.components()
        .map(|c| c.as_os_str().to_string_lossy())
        .collect::<Vec<_>>()
        .join("/")
}

/// The entries of `results/SHA256SUMS` (relative path → hex digest); empty if there is none.
pub fn read_sums(results: &Path) -> io::Result<BTreeMap<String, String>> {
    let text = match fs::read_to_string(results.join(SUMS_FILE)) {
        Ok(t) => t,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(BTreeMap::new()),
        Err(e) => return Err(e),
    };
    let mut sums = BTreeMap::new();
    for (i, line) in text.lines().enumerate() {
        let bad = || {
            io::Error::new(
                io::ErrorKind::InvalidData,
                format!(
                    "{}: line {} is not `<sha256>  <path>`",
                    results.join(SUMS_FILE).display(),
                    i + 1
                ),
            )
        };
        let (digest, name) = line.split_once("  ").ok_or_else(bad)?;
        if digest.len() != 64 || !digest.bytes().all(|b| b.is_ascii_hexdigit()) {
            return Err(bad());
        }
        sums.insert(name.to_string(), digest.to_string());
    }
    Ok(sums)
}

/// Adds or replaces the entries of `files` (CSV and JSON only), under a lock so
/// concurrent runs do not lose each other's entries.
pub fn record(results: &Path, lock: &Path, files: &[PathBuf]) -> io::Result<()> {
    let pairs: Vec<(PathBuf, PathBuf)> = files.iter().map(|f| (f.clone(), f.clone())).collect();
    record_as(results, lock, &pairs)
}

/// Like [`record`], for files hashed now at one path and stored soon at another:
/// each pair is (stored path under `results`, file to hash).
pub fn record_as(results: &Path, lock: &Path, files: &[(PathBuf, PathBuf)]) -> io::Result<()> {
    let _held = JobLock::acquire(lock)?;
    let mut sums = read_sums(results)?;
    for (stored, now) in files.iter().filter(|(s, _)| covered(s)) {
        sums.insert(relative(results, stored), hash_file(now)?);
    }
    write_sums(results, &sums)
}

/// Removes the entries of `files` (stored paths under `results`): the undo of
/// [`record_as`] for a job whose folder could not be published after all.
pub fn forget(results: &Path, lock: &Path, files: &[PathBuf]) -> io::Result<()> {
    let _held = JobLock::acquire(lock)?;
    let mut sums = read_sums(results)?;
    for f in files {
        sums.remove(&relative(results, f));
    }
    write_sums(results, &sums)
}

fn write_sums(results: &Path, sums: &BTreeMap<String, String>) -> io::Result<()> {
    let text: String = sums
        .iter()
        .map(|(name, digest)| format!("{digest}  {name}\n"))
        .collect();
    write_atomic(&results.join(SUMS_FILE), text.as_bytes())
}

/// The CSV and JSON files of a job folder and its subfolders (a continuous-learning
/// run's `phase-<k>/`), sorted.
pub fn covered_files(dir: &Path) -> io::Result<Vec<PathBuf>> {
    fs::metadata(dir)?;
    let mut files = Vec::new();
    walk(dir, &mut files)?;
    files.sort();
    Ok(files)
}

/// The files of `dir` (one level) that do not match `results/SHA256SUMS`, each
/// with what is wrong: a truncated or changed file, or one SHA256SUMS lacks.
/// `skid collect` reads no job that has one.
pub fn mismatches(results: &Path, dir: &Path) -> io::Result<Vec<(String, &'static str)>> {
    let sums = read_sums(results)?;
    let mut bad = Vec::new();
    for file in covered_files(dir)? {
        let name = relative(results, &file);
        match sums.get(&name) {
            None => bad.push((name, "not listed in SHA256SUMS")),
            Some(d) if *d != hash_file(&file)? => {
                bad.push((name, "differs from SHA256SUMS (truncated or changed)"))
            }
            Some(_) => {}
        }
    }
    Ok(bad)
}

/// What `skid verify` found.
#[derive(Debug, Default, PartialEq)]
pub struct Verification {
    pub ok: usize,
    /// Listed files whose content changed.
    pub changed: Vec<String>,
    /// Listed files that are gone.
    pub missing: Vec<String>,
    /// Stored CSV and JSON files that SHA256SUMS does not list.
    pub unlisted: Vec<String>,
}

impl Verification {
    pub fn passed(&self) -> bool {
        self.changed.is_empty() && self.missing.is_empty() && self.unlisted.is_empty()
    }
}

/// Checks every entry of SHA256SUMS and looks for CSV and JSON files it misses.
pub fn verify(results: &Path) -> io::Result<Verification> {
    let sums = read_sums(results)?;
    let mut v = Verification::default();
    for (name, digest) in &sums {
        match hash_file(&results.join(name)) {
            Ok(d) if &d == digest => v.ok += 1,
            Ok(_) => v.changed.push(name.clone()),
            Err(e) if e.kind() == io::ErrorKind::NotFound => v.missing.push(name.clone()),
            Err(e) => return Err(e),
        }
    }
    let mut stored = Vec::new();
    walk(results, &mut stored)?;
    v.unlisted = stored
        .iter()
        .map(|p| relative(results, p))
        .filter(|n| !sums.contains_key(n))
        .collect();
    v.unlisted.sort();
    Ok(v)
}

/// Every covered file under `dir`, skipping hidden names (temporaries).
fn walk(dir: &Path, out: &mut Vec<PathBuf>) -> io::Result<()> {
    let entries = match fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(e),
    };
    for entry in entries {
        let entry = entry?;
        if entry.file_name().to_string_lossy().starts_with('.') {
            continue;
        }
        let path = entry.path();
        if entry.file_type()?.is_dir() {
            walk(&path, out)?;
        } else if covered(&path) {
            out.push(path);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn covers_csv_json_and_gzip_csv_only() {
        for (name, yes) in [
            ("a/curve.csv", true),
            ("a/summary.json", true),
            ("a/segments.csv.gz", true),
            ("a/params.safetensors", false),
            ("a/notes.tar.gz", false),
            ("a/figure.png", false),
        ] {
            assert_eq!(covered(Path::new(name)), yes, "{name}");
        }
    }

    fn setup() -> (tempfile::TempDir, PathBuf, PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let results = dir.path().join("results");
        fs::create_dir_all(results.join("smoke/abc")).unwrap();
        fs::write(
            results.join("smoke/abc/curve.csv"),
            "iteration,test_ll\n1,-3.5\n",
        )
        .unwrap();
        fs::write(results.join("smoke/abc/summary.json"), "{}").unwrap();
        fs::write(results.join("smoke/abc/job.yaml"), "id: abc\n").unwrap();
        let lock = dir.path().join("scratch/sums.lock");
        (dir, results, lock)
    }

    /// A continuous-learning job keeps per-phase snapshots in subfolders: they are
    /// covered, hashed under their relative path, and verified like the rest.
    #[test]
    fn files_in_a_job_subfolder_are_covered_and_verified() {
        let (_d, results, lock) = setup();
        let phase = results.join("smoke/abc/phase-0");
        fs::create_dir_all(&phase).unwrap();
        fs::write(phase.join("library.csv"), "skill,step\n0,0\n").unwrap();
        let files = covered_files(&results.join("smoke/abc")).unwrap();
        assert!(files.contains(&phase.join("library.csv")), "{files:?}");
        record(&results, &lock, &files).unwrap();
        let sums = read_sums(&results).unwrap();
        assert!(
            sums.contains_key("smoke/abc/phase-0/library.csv"),
            "{sums:?}"
        );
        assert!(verify(&results).unwrap().passed());
        fs::write(phase.join("library.csv"), "skill,step\n0,1\n").unwrap();
        assert_eq!(
            verify(&results).unwrap().changed,
            ["smoke/abc/phase-0/library.csv"]
        );
    }

    #[test]
    fn sums_are_in_sha256sum_format_and_verify_clean() {
        let (_d, results, lock) = setup();
        record(
            &results,
            &lock,
            &covered_files(&results.join("smoke/abc")).unwrap(),
        )
        .unwrap();
        let text = fs::read_to_string(results.join(SUMS_FILE)).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 2, "job.yaml is not covered: {text}");
        assert!(lines[0].ends_with("  smoke/abc/curve.csv") && lines[0].len() == 64 + 2 + 19);
        assert_eq!(
            verify(&results).unwrap(),
            Verification {
                ok: 2,
                ..Default::default()
            }
        );
    }

    #[test]
    fn verify_names_a_tampered_a_missing_and_an_unlisted_file() {
        let (_d, results, lock) = setup();
        record(
            &results,
            &lock,
            &covered_files(&results.join("smoke/abc")).unwrap(),
        )
        .unwrap();
        fs::write(
            results.join("smoke/abc/curve.csv"),
            "iteration,test_ll\n1,-3.4\n",
        )
        .unwrap();
        fs::remove_file(results.join("smoke/abc/summary.json")).unwrap();
        fs::write(results.join("smoke/runs.csv"), "job_id\n").unwrap();
        fs::write(results.join("smoke/.runs.csv.1.0.tmp"), "partial").unwrap();
        let v = verify(&results).unwrap();
        assert_eq!(v.changed, ["smoke/abc/curve.csv"]);
        assert_eq!(v.missing, ["smoke/abc/summary.json"]);
        assert_eq!(v.unlisted, ["smoke/runs.csv"]);
        assert!(!v.passed());
    }

    #[test]
    fn recording_keeps_other_entries_and_never_rehashes_them() {
        let (_d, results, lock) = setup();
        record(&results, &lock, &[results.join("smoke/abc/curve.csv")]).unwrap();
        fs::write(results.join("smoke/abc/curve.csv"), "tampered").unwrap();
        record(&results, &lock, &[results.join("smoke/abc/summary.json")]).unwrap();
        let v = verify(&results).unwrap();
        assert_eq!(
            (v.ok, v.changed.clone()),
            (1, vec!["smoke/abc/curve.csv".to_string()])
        );
    }

    #[test]
    fn a_corrupt_sums_file_is_an_error_naming_the_line() {
        let (_d, results, _lock) = setup();
        fs::write(results.join(SUMS_FILE), "deadbeef  smoke/abc/curve.csv\n").unwrap();
        let e = verify(&results).unwrap_err().to_string();
        assert!(
            e.contains("SHA256SUMS: line 1 is not `<sha256>  <path>`"),
            "{e}"
        );
    }
}
