//! The fast part of the fault campaign (docs/reliability.md), on the real
//! `skid` binary and experiments/smoke.yaml: stop signals, a second Ctrl-C, a
//! NaN in a job, a file-size limit during a checkpoint and a result write, and
//! a read-only results folder. After each fault, what was stored is checked
//! with `skid verify` and the finished run with the hashes of an undisturbed
//! one. `scripts/faults.sh` runs the full campaign.

use std::fs;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

const SKID: &str = env!("CARGO_BIN_EXE_skid");

fn smoke() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("experiments/smoke.yaml")
        .display()
        .to_string()
}

/// `skid run smoke.yaml --jobs 2 --checkpoint-every 20 --results R ...extra`.
fn run_cmd(results: &Path, extra: &[&str]) -> Command {
    let mut c = Command::new(SKID);
    c.args(["run", &smoke(), "--jobs", "2"]);
    if !extra.contains(&"--checkpoint-every") {
        c.args(["--checkpoint-every", "20"]);
    }
    c.args(extra)
        .arg("--results")
        .arg(results)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env_remove("SKID_TEST_INJECT_NAN_AT");
    c
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn finish(results: &Path) -> Output {
    let out = run_cmd(results, &[]).output().unwrap();
    assert!(out.status.success(), "resume failed: {}", text(&out.stderr));
    out
}

fn sums(results: &Path) -> String {
    fs::read_to_string(results.join("SHA256SUMS")).unwrap_or_default()
}

/// `skid verify` passes on what is stored.
fn assert_valid(results: &Path) {
    if !results.join("SHA256SUMS").exists() {
        return; // nothing stored yet
    }
    let out = Command::new(SKID)
        .args(["verify", "--results"])
        .arg(results)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "stored files are not valid:\n{}{}",
        text(&out.stdout),
        text(&out.stderr)
    );
}

/// After a fault: what is stored is valid, and resuming ends with the
/// undisturbed run's files.
fn assert_recovers(results: &Path) {
    assert_valid(results);
    finish(results);
    assert_eq!(sums(results), reference());
}

/// The SHA256SUMS of one undisturbed run, shared by the tests.
fn reference() -> &'static str {
    static REF: OnceLock<(tempfile::TempDir, String)> = OnceLock::new();
    &REF.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let results = dir.path().join("results");
        finish(&results);
        let s = sums(&results);
        (dir, s)
    })
    .1
}

/// Waits until some job of a run into `results` has written a checkpoint.
fn wait_for_checkpoint(results: &Path, child: &mut Child) {
    let scratch = results.parent().unwrap().join("scratch/results/smoke");
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(60) {
        let found = fs::read_dir(&scratch)
            .into_iter()
            .flatten()
            .flatten()
            .any(|j| {
                j.path().join("ckpt/checkpoint.json").exists()
                    || j.path().join("ckpt/checkpoint.prev.json").exists()
            });
        if found {
            return;
        }
        assert!(child.try_wait().unwrap().is_none(), "the run ended first");
        std::thread::sleep(Duration::from_millis(2));
    }
    panic!("no checkpoint after 60 s");
}

fn signal(child: &Child, sig: i32) {
    // SAFETY: kill(2) on our own child's pid.
    assert_eq!(unsafe { libc::kill(child.id() as i32, sig) }, 0);
}

/// Starts a run, sends `signals` once it has a checkpoint, and returns its output.
fn interrupt(results: &Path, signals: &[i32]) -> Output {
    let mut child = run_cmd(results, &[])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    wait_for_checkpoint(results, &mut child);
    for &s in signals {
        signal(&child, s);
    }
    child.wait_with_output().unwrap()
}

#[test]
fn each_stop_signal_checkpoints_says_how_to_resume_and_exits_128_plus_its_number() {
    for (sig, code, name) in [
        (libc::SIGTERM, 143, "SIGTERM"),
        (libc::SIGINT, 130, "SIGINT"),
        (libc::SIGUSR1, 138, "SIGUSR1"),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let results = dir.path().join("results");
        let out = interrupt(&results, &[sig]);
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{name}: {err}");
        assert!(
            err.contains(&format!("interrupted by {name}: "))
                && err.contains("interrupted: resume with `skid run "),
            "{err}"
        );
        let interrupted = err.matches("STOPPED ").count();
        assert!(interrupted >= 1, "a running job was checkpointed: {err}");
        assert_valid(&results);
        let collect = Command::new(SKID)
            .args(["collect", &smoke(), "--results"])
            .arg(&results)
            .output()
            .unwrap();
        let cerr = text(&collect.stderr);
        // With no job finished collect fails, and says why in the same words.
        assert!(
            cerr.contains(&format!("{interrupted} interrupted")),
            "collect counts the interrupted jobs: {cerr}"
        );
        finish(&results);
        assert_eq!(sums(&results), reference(), "{name}");
    }
}

#[test]
fn a_second_ctrl_c_exits_at_once_and_leaves_every_stored_file_valid() {
    let dir = tempfile::tempdir().unwrap();
    let results = dir.path().join("results");
    let out = interrupt(&results, &[libc::SIGINT, libc::SIGINT]);
    assert_eq!(out.status.code(), Some(130), "{}", text(&out.stderr));
    assert_recovers(&results);
}

#[test]
fn a_nan_stops_the_job_with_its_id_iteration_and_term_and_nothing_is_collected() {
    let dir = tempfile::tempdir().unwrap();
    let results = dir.path().join("results");
    let out = run_cmd(&results, &[])
        .env("SKID_TEST_INJECT_NAN_AT", "120:kl_d")
        .output()
        .unwrap();
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    let line = err
        .lines()
        .find(|l| l.starts_with("FAILED "))
        .expect("a FAILED line");
    assert!(
        line.contains("training job ")
            && line.contains("training iteration 120: the KL_d term became NaN"),
        "{line}"
    );
    let smoke_dir = results.join("smoke");
    assert_eq!(
        fs::read_dir(&smoke_dir).unwrap().count(),
        0,
        "no job folder in results"
    );
    let collect = Command::new(SKID)
        .args(["collect", &smoke(), "--results"])
        .arg(&results)
        .output()
        .unwrap();
    let cerr = text(&collect.stderr);
    assert!(
        !collect.status.success() && cerr.contains("3 failed"),
        "{cerr}"
    );
    assert!(!smoke_dir.join("runs.csv").exists());
}

/// Runs with a file-size limit of `bytes` (as `ulimit -f`), after seed 0 finished.
fn run_limited(results: &Path, bytes: u64, extra: &[&str]) -> Output {
    let first = run_cmd(results, &["--seeds", "0"]).output().unwrap();
    assert!(first.status.success(), "{}", text(&first.stderr));
    let mut c = run_cmd(results, extra);
    // SAFETY: setrlimit is async-signal-safe; it runs in the child before exec.
    unsafe {
        c.pre_exec(move || {
            let lim = libc::rlimit {
                rlim_cur: bytes,
                rlim_max: libc::RLIM_INFINITY,
            };
            match libc::setrlimit(libc::RLIMIT_FSIZE, &lim) {
                0 => Ok(()),
                _ => Err(std::io::Error::last_os_error()),
            }
        });
    }
    c.output().unwrap()
}

fn assert_size_limit_reported(out: &Output, file: &str) {
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains(file)
            && err.contains("File too large")
            && err.contains("hint: a file grew past the file-size limit"),
        "{err}"
    );
}

#[test]
fn a_size_limit_during_a_checkpoint_write_fails_the_jobs_and_keeps_what_was_stored() {
    let dir = tempfile::tempdir().unwrap();
    let results = dir.path().join("results");
    // A checkpoint of the smoke jobs is ~760 kB, every output under 100 kB.
    let out = run_limited(&results, 200_000, &[]);
    assert_size_limit_reported(&out, "checkpoint.json");
    assert_recovers(&results);
}

#[test]
fn a_size_limit_during_a_result_write_fails_the_jobs_and_keeps_what_was_stored() {
    let dir = tempfile::tempdir().unwrap();
    let results = dir.path().join("results");
    // No checkpoints; params.safetensors (~93 kB) is the largest output.
    let out = run_limited(&results, 80_000, &["--checkpoint-every", "0"]);
    assert_size_limit_reported(&out, "params.safetensors");
    assert_recovers(&results);
}

/// Mounts `dir` read-only on itself; None where mounting is not allowed.
fn read_only_mount(dir: &Path) -> Option<ReadOnly> {
    let bind = Command::new("mount")
        .args(["--bind"])
        .arg(dir)
        .arg(dir)
        .output()
        .ok()?;
    if !bind.status.success() {
        return None;
    }
    let guard = ReadOnly(dir.to_path_buf());
    let ro = Command::new("mount")
        .args(["-o", "remount,bind,ro"])
        .arg(dir)
        .status()
        .ok()?;
    ro.success().then_some(guard)
}

/// Unmounts on drop.
struct ReadOnly(PathBuf);

impl Drop for ReadOnly {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

#[test]
fn a_read_only_results_folder_is_named_before_training_and_stays_valid() {
    let dir = tempfile::tempdir().unwrap();
    let results = dir.path().join("results");
    let first = run_cmd(&results, &["--seeds", "0"]).output().unwrap();
    assert!(first.status.success(), "{}", text(&first.stderr));
    let Some(_ro) = read_only_mount(&results) else {
        eprintln!(
            "SKIPPED: cannot mount read-only here (needs root); scripts/faults.sh says so too"
        );
        return;
    };
    let start = Instant::now();
    let out = run_cmd(&results, &[]).output().unwrap();
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains(&format!(
            "{} is not writable",
            results.join("smoke").display()
        )) && err.contains("Read-only file system")
            && err.contains("hint: the folder is on a read-only file system"),
        "{err}"
    );
    assert!(
        !err.contains("done ") && start.elapsed() < Duration::from_secs(5),
        "it failed before training: {err}"
    );
    assert_valid(&results);
}

/// A continuous-learning smoke spec: one job, two phases, the second from
/// iteration 150 of 300.
const PHASED: &str = r"description: two-phase smoke run
dataset: synthetic-1d
seeds: 1
eval_every: 50
data: {source: {train_per_count: 100, test_per_count: 20}}
train:
  iterations: 300
  batch: 16
  k_samples: 4
  c_d: {iterations: 300}
  c_s: {iterations: 300}
  temperature: {iterations: 150}
  phases:
    - {start: 0, skills: [0, 2]}
    - {start: 150, skills: [0, 1, 2, 3, 4, 5]}
";

/// Every file of the finished job folders under `results/phased` (subfolders
/// too) but `job.yaml`, with its bytes.
fn phased_files(results: &Path) -> Vec<(String, Vec<u8>)> {
    fn walk(dir: &Path, base: &Path, out: &mut Vec<(String, Vec<u8>)>) {
        for e in fs::read_dir(dir).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(&p, base, out);
            } else if e.file_name() != "job.yaml" {
                let name = p.strip_prefix(base).unwrap().display().to_string();
                out.push((name, fs::read(&p).unwrap()));
            }
        }
    }
    let mut out = Vec::new();
    walk(&results.join("phased"), results, &mut out);
    out.sort();
    out
}

/// The job is stopped (SIGTERM) once its first phase's snapshot is written;
/// the resumed job must store that snapshot like an unstopped run does.
#[test]
fn a_continuous_job_stopped_after_a_phase_change_keeps_the_finished_phase() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("phased.yaml");
    fs::write(&spec, PHASED).unwrap();
    let cmd = |results: &Path| {
        let mut c = Command::new(SKID);
        c.arg("run")
            .arg(&spec)
            .args(["--checkpoint-every", "10", "--results"])
            .arg(results)
            .env_remove("SKID_TEST_INJECT_NAN_AT");
        c
    };
    let (whole, stopped) = (dir.path().join("a/results"), dir.path().join("b/results"));
    let out = cmd(&whole).output().unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    let reference = phased_files(&whole);
    assert!(
        reference
            .iter()
            .any(|(n, _)| n.contains("/phase-1/library.csv.gz")),
        "the uninterrupted run stores phase 1: {:?}",
        reference.iter().map(|(n, _)| n).collect::<Vec<_>>()
    );

    let mut child = cmd(&stopped).stderr(Stdio::piped()).spawn().unwrap();
    let scratch = stopped.parent().unwrap().join("scratch/results/phased");
    let start = Instant::now();
    let snapshot = loop {
        let found = fs::read_dir(&scratch)
            .into_iter()
            .flatten()
            .flatten()
            .map(|j| j.path().join("out/phase-1/conditioning.csv"))
            .find(|p| p.exists());
        if let Some(p) = found {
            break p;
        }
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before phase 1 was stored"
        );
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "no phase-1 snapshot after 60 s"
        );
        std::thread::sleep(Duration::from_millis(2));
    };
    signal(&child, libc::SIGTERM);
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(143), "{}", text(&out.stderr));
    assert!(snapshot.exists(), "stopped after the snapshot");
    assert_valid(&stopped);
    assert!(cmd(&stopped).output().unwrap().status.success());
    let resumed = phased_files(&stopped);
    let names = |v: &[(String, Vec<u8>)]| v.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>();
    assert_eq!(names(&resumed), names(&reference));
    assert!(resumed == reference, "same files, different bytes");
}
