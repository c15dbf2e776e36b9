//! `make reproduce`'s comparison through the real `skid` binary on
//! experiments/smoke.yaml: `skid verify --against DIR SPEC` judges a folder
//! that `skid run` has just filled, without running a job again.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const SKID: &str = env!("CARGO_BIN_EXE_skid");
const SEEDS: &str = "0..2";

fn smoke() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("experiments/smoke.yaml")
        .to_string_lossy()
        .into_owned()
}

fn skid(args: &[&str]) -> Output {
    Command::new(SKID)
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("skid starts")
}

fn text(out: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn ok(args: &[&str]) -> String {
    let out = skid(args);
    let (stdout, stderr) = text(&out);
    assert!(out.status.success(), "skid failed:\n{stdout}\n{stderr}");
    stdout
}

fn run_smoke(results: &Path) {
    let stderr = {
        let out = skid(&[
            "run",
            &smoke(),
            "--seeds",
            SEEDS,
            "--jobs",
            "2",
            "--results",
            results.to_str().unwrap(),
        ]);
        assert!(out.status.success(), "{:?}", text(&out));
        text(&out).1
    };
    assert!(stderr.contains("2 ran, 0 already done"), "{stderr}");
}

/// `skid verify --against RERUN smoke.yaml --seeds 0..2 [extra] --results STORED`.
fn against(rerun: &Path, stored: &Path, extra: &[&str]) -> Output {
    let spec = smoke();
    let mut args = vec![
        "verify",
        "--against",
        rerun.to_str().unwrap(),
        &spec,
        "--seeds",
        SEEDS,
        "--results",
        stored.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    skid(&args)
}

/// Every file under `dir` with its bytes.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for e in fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                todo.push(p);
            } else {
                out.insert(p.clone(), fs::read(&p).unwrap());
            }
        }
    }
    out
}

#[test]
fn a_just_rerun_folder_is_identical_without_a_job_running_and_one_changed_byte_is_a_defect() {
    let dir = tempfile::tempdir().unwrap();
    let (stored, rerun) = (dir.path().join("stored"), dir.path().join("rerun"));
    run_smoke(&stored);
    run_smoke(&rerun);
    let before = snapshot(dir.path());

    let out = against(&rerun, &stored, &[]);
    let (stdout, stderr) = text(&out);
    assert!(out.status.success(), "{stdout}\n{stderr}");
    assert_eq!(
        stdout
            .lines()
            .filter(|l| l.starts_with("IDENTICAL"))
            .count(),
        2,
        "{stdout}"
    );
    assert!(stdout.contains("2 jobs reproduced"), "{stdout}");
    assert!(
        stdout.contains(" s)"),
        "each job shows its rerun time: {stdout}"
    );
    // No job ran: not a byte was written or removed anywhere, the scratch folders included.
    assert!(
        snapshot(dir.path()) == before,
        "verify --against changed files"
    );

    let params = before
        .keys()
        .find(|p| p.starts_with(&rerun) && p.ends_with("params.safetensors"))
        .expect("a rerun job has params.safetensors");
    let mut bytes = fs::read(params).unwrap();
    bytes[100] ^= 0x01;
    fs::write(params, bytes).unwrap();
    let out = against(&rerun, &stored, &[]);
    let (stdout, stderr) = text(&out);
    assert!(!out.status.success(), "{stdout}");
    let defects: Vec<&str> = stdout.lines().filter(|l| l.starts_with("DEFECT")).collect();
    assert_eq!(defects.len(), 1, "{stdout}");
    assert!(
        defects[0].ends_with("different: params.safetensors"),
        "{stdout}"
    );
    assert!(
        stderr.contains("1 of 2 compared jobs did not reproduce"),
        "{stderr}"
    );
}

#[test]
fn a_shortened_profile_says_it_compared_nothing_and_bad_folders_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let (stored, rerun) = (dir.path().join("stored"), dir.path().join("rerun"));
    fs::create_dir_all(rerun.join("smoke")).unwrap();
    fs::create_dir_all(&stored).unwrap();

    let stdout = ok(&[
        "verify",
        "--against",
        rerun.to_str().unwrap(),
        &smoke(),
        "--iterations",
        "100",
        "--results",
        stored.to_str().unwrap(),
    ]);
    assert!(
        stdout.starts_with("NOT COMPARED: shortened profile (--iterations 100)"),
        "{stdout}"
    );

    let out = against(&rerun, &stored, &[]);
    let (_, stderr) = text(&out);
    assert!(!out.status.success());
    assert!(
        stderr.contains("none of the 2 planned jobs of `smoke` is stored"),
        "{stderr}"
    );

    let missing = dir.path().join("nowhere");
    let out = against(&missing, &stored, &[]);
    let (_, stderr) = text(&out);
    assert!(!out.status.success());
    assert!(
        stderr.contains(&format!(
            "{} does not exist",
            missing.join("smoke").display()
        )),
        "{stderr}"
    );
}
