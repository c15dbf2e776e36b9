//! The harness end to end through the real `skid` binary on experiments/smoke.yaml:
//! run, collect, verify, skip, SIGKILL + resume, a kill while publishing, 1 vs 2
//! workers, two concurrent runs.
//! Every test works in its own temporary folder; one reference run is shared.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

const SKID: &str = env!("CARGO_BIN_EXE_skid");

fn smoke() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/smoke.yaml")
}

fn skid(args: &[&str], results: &Path) -> Command {
    let mut c = Command::new(SKID);
    c.args(args)
        .arg("--results")
        .arg(results)
        .current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

fn ok(mut c: Command) -> Output {
    let out = c.output().expect("skid starts");
    assert!(
        out.status.success(),
        "skid failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn run(results: &Path, extra: &[&str]) -> Output {
    let smoke = smoke();
    let mut args = vec!["run", smoke.to_str().unwrap()];
    args.extend_from_slice(extra);
    ok(skid(&args, results))
}

fn sums(results: &Path) -> String {
    fs::read_to_string(results.join("SHA256SUMS")).expect("SHA256SUMS exists")
}

fn job_dirs(results: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = fs::read_dir(results.join("smoke"))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.is_dir())
        .collect();
    v.sort();
    v
}

/// One uninterrupted `--jobs 2` run of the smoke spec, shared by the tests.
fn reference() -> &'static (tempfile::TempDir, PathBuf, Duration) {
    static REF: OnceLock<(tempfile::TempDir, PathBuf, Duration)> = OnceLock::new();
    REF.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let results = dir.path().join("results");
        let start = Instant::now();
        run(&results, &["--jobs", "2"]);
        let wall = start.elapsed();
        (dir, results, wall)
    })
}

#[test]
fn run_collect_and_verify_then_a_rerun_runs_nothing() {
    let (_d, results, _) = reference();
    let dirs = job_dirs(results);
    assert_eq!(dirs.len(), 3, "3 seeds give 3 jobs");
    for d in &dirs {
        for f in [
            "curve.csv",
            "summary.json",
            "segments.csv.gz",
            "library.csv.gz",
            "job.yaml",
        ] {
            assert!(d.join(f).is_file(), "{} lacks {f}", d.display());
        }
    }
    // Collect and verify on a copy, so the shared reference stays as it was.
    let copy = tempfile::tempdir().unwrap();
    let results = copy.path().join("results");
    copy_tree(reference().1.as_path(), &results);
    let before = sums(&results);
    let again = run(&results, &["--jobs", "2"]);
    assert!(
        String::from_utf8_lossy(&again.stderr).contains("0 ran, 3 already done, 0 failed"),
        "{}",
        String::from_utf8_lossy(&again.stderr)
    );
    assert_eq!(sums(&results), before);
    ok(skid(&["collect", smoke().to_str().unwrap()], &results));
    let runs = fs::read_to_string(results.join("smoke/runs.csv")).unwrap();
    assert_eq!(runs.lines().count(), 1 + 3);
    assert!(runs.starts_with("job_id,seed_index,seed,"), "{runs}");
    let gz = fs::read(results.join("smoke/curves.csv.gz")).unwrap();
    let curves = String::from_utf8(skid::harness::gzip::decompress(&gz).unwrap()).unwrap();
    assert!(!results.join("smoke/curves.csv").exists(), "only the gzip");
    assert_eq!(curves.lines().count(), 1 + 3 * 4, "4 evaluations per job");
    let v = ok(skid(&["verify"], &results));
    assert!(String::from_utf8_lossy(&v.stdout).contains("files match"));
}

#[test]
fn a_sigkilled_run_resumes_to_the_hashes_of_an_uninterrupted_run() {
    let (_d, reference, wall) = reference();
    let dir = tempfile::tempdir().unwrap();
    let results = dir.path().join("results");
    let smoke = smoke();
    // A "random" point between 20 % and 80 % of an uninterrupted run.
    let frac = 0.2
        + 0.6
            * f64::from(
                std::time::SystemTime::now()
                    .duration_since(std::time::UNIX_EPOCH)
                    .unwrap()
                    .subsec_nanos()
                    % 1000,
            )
            / 1000.0;
    let mut child = skid(
        &[
            "run",
            smoke.to_str().unwrap(),
            "--jobs",
            "2",
            "--checkpoint-every",
            "20",
        ],
        &results,
    )
    .stdout(Stdio::null())
    .stderr(Stdio::null())
    .spawn()
    .unwrap();
    std::thread::sleep(wall.mul_f64(frac));
    child.kill().unwrap(); // SIGKILL on Unix
    child.wait().unwrap();
    run(&results, &["--jobs", "2", "--checkpoint-every", "20"]);
    assert_eq!(
        sums(&results),
        sums(reference),
        "killed at {:.0} % of the run",
        frac * 100.0
    );
}

/// The window a SIGKILL hit once in 20 trials (docs/reliability.md): hashes
/// recorded, folder not yet renamed. The test hook aborts exactly there.
#[test]
fn a_run_killed_between_hashing_and_publishing_verifies_and_resumes_identically() {
    let (_d, reference, _) = reference();
    let dir = tempfile::tempdir().unwrap();
    let results = dir.path().join("results");
    let smoke = smoke();
    let mut c = skid(&["run", smoke.to_str().unwrap(), "--jobs", "1"], &results);
    let killed = c
        .env("SKID_TEST_ABORT_AT", "before-publish")
        .output()
        .unwrap();
    assert!(!killed.status.success(), "the hook aborts the run");
    assert!(job_dirs(&results).is_empty(), "no job was published");
    let listed = sums(&results).lines().count();
    assert!(listed > 0, "the hashes were recorded before the abort");

    let v = ok(skid(&["verify"], &results));
    let note = String::from_utf8_lossy(&v.stderr);
    assert!(
        note.contains(&format!(
            "took its {listed} entries out of SHA256SUMS again"
        )),
        "{note}"
    );
    assert!(String::from_utf8_lossy(&v.stdout).contains("0 files match"));
    run(&results, &["--jobs", "1"]);
    assert_eq!(sums(&results), sums(reference));
    assert!(!results
        .join("smoke")
        .read_dir()
        .unwrap()
        .flatten()
        .any(|e| e.file_name().to_string_lossy().starts_with(".publishing-")));
}

#[test]
fn one_and_two_workers_give_the_same_hashes() {
    let (_d, reference, _) = reference();
    let dir = tempfile::tempdir().unwrap();
    let results = dir.path().join("results");
    run(&results, &["--jobs", "1"]);
    assert_eq!(sums(&results), sums(reference));
}

#[test]
fn two_concurrent_runs_do_every_job_once() {
    let dir = tempfile::tempdir().unwrap();
    let results = dir.path().join("results");
    let smoke = smoke();
    let spawn = || {
        skid(&["run", smoke.to_str().unwrap(), "--jobs", "1"], &results)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (a, b) = (spawn(), spawn());
    let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
    let mut ran = 0;
    for out in [&a, &b] {
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{err}");
        let line = err
            .lines()
            .find(|l| l.contains(" ran, "))
            .expect("a summary line");
        ran += line
            .split(": ")
            .nth(1)
            .and_then(|s| s.split(' ').next())
            .and_then(|n| n.parse::<usize>().ok())
            .expect("a count");
    }
    assert_eq!(ran, 3, "the two runs ran each of the 3 jobs once");
    assert_eq!(job_dirs(&results).len(), 3);
    assert_eq!(sums(&results), sums(&reference().1));
    ok(skid(&["verify"], &results));
}

#[test]
fn verify_names_a_tampered_file() {
    let dir = tempfile::tempdir().unwrap();
    let results = dir.path().join("results");
    copy_tree(&reference().1, &results);
    let victim = job_dirs(&results)[1].join("curve.csv");
    let mut text = fs::read_to_string(&victim).unwrap();
    text.push('\n');
    fs::write(&victim, text).unwrap();
    let out = skid(&["verify"], &results).output().unwrap();
    assert!(!out.status.success());
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains(&format!("CHANGED  {}", victim.display())),
        "{stdout}"
    );
    assert_eq!(
        stdout.lines().filter(|l| l.starts_with("CHANGED")).count(),
        1
    );
}

#[test]
fn verify_rerun_reproduces_a_stored_job_bit_for_bit() {
    let (_d, reference, _) = reference();
    let out = ok(skid(
        &[
            "verify",
            "--rerun",
            smoke().to_str().unwrap(),
            "--seeds",
            "1",
        ],
        reference,
    ));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("IDENTICAL") && stdout.contains("1 jobs reproduced"),
        "{stdout}"
    );
}

#[test]
fn malformed_specs_fail_before_anything_is_written() {
    let cases: [(&[u8], &str); 5] = [
        (
            b"dataset: synthetic-1d\nseeds: 3\nmodel:\n  skils: 4\n",
            "bad.yaml:4:3: `model.skils`: unknown key",
        ),
        (
            b"dataset: synthetic-1d\nseeds: 3\nseeds: 4\n",
            "bad.yaml:3:1: `seeds`: is given twice",
        ),
        (
            b"dataset: synthetic-1d\nseeds: 3\nsweep:\n  model.skills: [6, 1]\n",
            "bad.yaml:4:21: `model.skills`: 1 is not allowed",
        ),
        (
            b"dataset: synthetic-1d\nseeds: 0\n",
            "bad.yaml:2:8: `seeds`: 0 is not allowed",
        ),
        (
            b"dataset: synthetic-1d\nseeds: 3\ndescription: caf\xe9\n",
            "bad.yaml:3:17: `(encoding)`",
        ),
    ];
    for (text, want) in cases {
        let dir = tempfile::tempdir().unwrap();
        let spec = dir.path().join("bad.yaml");
        fs::write(&spec, text).unwrap();
        let results = dir.path().join("results");
        let out = skid(&["run", spec.to_str().unwrap()], &results)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{err}");
        assert!(err.contains(want), "want `{want}` in\n{err}");
        assert!(
            !results.exists() && !dir.path().join("scratch").exists(),
            "nothing was created"
        );
    }
}

fn copy_tree(from: &Path, to: &Path) {
    fs::create_dir_all(to).unwrap();
    for e in fs::read_dir(from).unwrap().flatten() {
        let target = to.join(e.file_name());
        if e.path().is_dir() {
            copy_tree(&e.path(), &target);
        } else {
            fs::copy(e.path(), target).unwrap();
        }
    }
}
