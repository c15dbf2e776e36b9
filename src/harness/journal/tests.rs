use std::fs;
use std::path::{Path, PathBuf};

use super::*;

/// A results folder with one job's outputs still in scratch, hashes recorded
/// and the marker written: the state a kill between hashing and renaming leaves.
struct HalfPublished {
    _dir: tempfile::TempDir,
    results: PathBuf,
    out: PathBuf,
    done: PathBuf,
    job_lock: PathBuf,
    sums_lock: PathBuf,
}

fn half_published() -> HalfPublished {
    let dir = tempfile::tempdir().unwrap();
    let results = dir.path().join("results");
    let scratch = dir.path().join("scratch");
    let out = scratch.join("smoke/abc/out");
    fs::create_dir_all(&out).unwrap();
    fs::create_dir_all(results.join("smoke")).unwrap();
    fs::write(out.join("curve.csv"), "iteration,test_ll\n1,-3.5\n").unwrap();
    fs::write(out.join("summary.json"), "{}").unwrap();
    let done = results.join("smoke/abc");
    let (job_lock, sums_lock) = (scratch.join("smoke/abc/lock"), scratch.join("sums.lock"));
    let files: Vec<(PathBuf, PathBuf)> = hashes::covered_files(&out)
        .unwrap()
        .into_iter()
        .map(|f| (done.join(f.file_name().unwrap()), f))
        .collect();
    let stored: Vec<PathBuf> = files.iter().map(|(s, _)| s.clone()).collect();
    begin(&results, "smoke", "abc", &job_lock, &sums_lock, &stored).unwrap();
    hashes::record_as(&results, &sums_lock, &files).unwrap();
    HalfPublished {
        _dir: dir,
        results,
        out,
        done,
        job_lock,
        sums_lock,
    }
}

fn marker(results: &Path) -> PathBuf {
    results.join("smoke/.publishing-abc")
}

#[test]
fn a_publish_killed_before_the_rename_is_rolled_back_and_verify_passes() {
    let h = half_published();
    let v = hashes::verify(&h.results).unwrap();
    assert_eq!(v.missing.len(), 2, "the defect this fixes: {v:?}");
    assert!(
        v.unlisted.is_empty(),
        "the marker is hidden from verify: {v:?}"
    );
    let r = recover(&h.results).unwrap();
    assert_eq!(
        r,
        [Recovered::RolledBack {
            job: "abc".into(),
            entries: 2
        }]
    );
    assert!(hashes::verify(&h.results).unwrap().passed());
    assert!(hashes::read_sums(&h.results).unwrap().is_empty());
    assert!(!marker(&h.results).exists());
    assert!(
        recover(&h.results).unwrap().is_empty(),
        "nothing left to do"
    );
}

#[test]
fn a_publish_killed_after_the_rename_keeps_its_entries_and_drops_the_marker() {
    let h = half_published();
    fs::rename(&h.out, &h.done).unwrap();
    assert_eq!(
        recover(&h.results).unwrap(),
        [Recovered::Published("abc".into())]
    );
    let v = hashes::verify(&h.results).unwrap();
    assert!(v.passed() && v.ok == 2, "{v:?}");
    assert!(!marker(&h.results).exists());
}

#[test]
fn a_publish_whose_job_lock_is_held_is_left_alone() {
    let h = half_published();
    let held = JobLock::acquire(&h.job_lock).unwrap();
    assert_eq!(
        recover(&h.results).unwrap(),
        [Recovered::Busy("abc".into())]
    );
    assert_eq!(hashes::read_sums(&h.results).unwrap().len(), 2);
    assert!(marker(&h.results).exists());
    drop(held);
    assert!(matches!(
        recover(&h.results).unwrap()[..],
        [Recovered::RolledBack { .. }]
    ));
}

#[test]
fn rolling_back_leaves_other_jobs_entries_alone() {
    let h = half_published();
    let other = h.results.join("smoke/def");
    fs::create_dir_all(&other).unwrap();
    fs::write(other.join("summary.json"), "{\"f1\": 1}").unwrap();
    hashes::record(&h.results, &h.sums_lock, &[other.join("summary.json")]).unwrap();
    recover(&h.results).unwrap();
    let sums = hashes::read_sums(&h.results).unwrap();
    assert_eq!(sums.keys().collect::<Vec<_>>(), ["smoke/def/summary.json"]);
}

#[test]
fn a_malformed_marker_is_an_error_naming_it_and_the_fix() {
    let h = half_published();
    fs::write(marker(&h.results), "job-lock\t/x\nbogus line\n").unwrap();
    let e = recover(&h.results).unwrap_err().to_string();
    assert!(
        e.contains(".publishing-abc: unknown line `bogus line`; delete it"),
        "{e}"
    );
}
