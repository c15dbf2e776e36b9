//! The peers through the real `skid` binary: a spec with `method:` runs like a
//! SKID spec and its `runs.csv` has the columns of SKID's stored paper runs.

use std::fs;
use std::path::Path;
use std::process::Command;

const SKID: &str = env!("CARGO_BIN_EXE_skid");

fn skid(args: &[&str], results: &Path) {
    let out = Command::new(SKID)
        .args(args)
        .arg("--results")
        .arg(results)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("skid starts");
    assert!(
        out.status.success(),
        "skid {args:?} failed:\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

fn header(path: &Path) -> String {
    let text = fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines().next().unwrap_or_default().to_string()
}

#[test]
fn a_velocity_minima_spec_runs_and_its_runs_table_has_skids_columns() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("peer.yaml");
    fs::write(
        &spec,
        "dataset: synthetic-1d\nseeds: 2\nmethod: velocity-minima\n\
         data:\n  source: {train_per_count: 100, test_per_count: 20}\n",
    )
    .unwrap();
    let results = dir.path().join("results");
    let spec = spec.to_str().unwrap();
    skid(&["run", spec, "--jobs", "1"], &results);
    skid(&["collect", spec], &results);
    skid(&["verify"], &results);
    let ours = header(&results.join("peer/runs.csv"));
    let stored = Path::new(env!("CARGO_MANIFEST_DIR")).join("results/synthetic-1d/runs.csv");
    assert_eq!(ours, header(&stored));
    let jobs: Vec<_> = fs::read_dir(results.join("peer"))
        .unwrap()
        .flatten()
        .filter(|e| e.path().is_dir())
        .collect();
    assert_eq!(jobs.len(), 2);
    for job in jobs {
        for f in [
            "summary.json",
            "curve.csv",
            "segments.csv",
            "library.csv",
            "conditioning.csv",
            "params.json",
        ] {
            assert!(
                job.path().join(f).is_file(),
                "{f} missing in {}",
                job.path().display()
            );
        }
        let summary = fs::read_to_string(job.path().join("summary.json")).unwrap();
        let v: serde_json::Value = serde_json::from_str(&summary).unwrap();
        assert_eq!(v["config"]["method"], "velocity-minima");
        let f1 = v["final"]["boundary_f1"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&f1), "{f1}");
    }
}
