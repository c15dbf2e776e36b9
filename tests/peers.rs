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
            "segments.csv.gz",
            "library.csv.gz",
            "conditioning.csv",
            "params.json.gz",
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

/// Issue 18: a run trained on cuts of recordings with ground truth is scored on
/// the whole recordings, streamed (`skid::apply::whole`), as mocap6 is: here the
/// two long takes of the teaching stand-in, 15 reaches each between rests.
#[test]
fn peers_trained_on_cuts_are_scored_on_the_whole_recordings() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("takes.yaml");
    fs::write(
        &spec,
        "dataset: mocap6\nseeds: 1\nmethod: velocity-minima\n\
         data:\n  source:\n    path: experiments/data/teaching-2d-standin-take.csv\n    \
         train_trajectories: 120\n    \
         cuts: {count: 60, test_count: 20, length: [4, 8], unit: time}\n",
    )
    .unwrap();
    let results = dir.path().join("results");
    let spec = spec.to_str().unwrap();
    skid(&["run", spec], &results);
    skid(&["collect", spec], &results);
    skid(&["verify"], &results);
    let runs = header(&results.join("takes/runs.csv"));
    for col in [
        "whole.label_accuracy",
        "whole.boundary_f1",
        "whole.segments_found",
    ] {
        assert!(runs.split(',').any(|c| c == col), "{col} not in {runs}");
    }
    let job = fs::read_dir(results.join("takes"))
        .unwrap()
        .flatten()
        .find(|e| e.path().is_dir())
        .unwrap()
        .path();
    let mut metrics: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(job.join("whole/metrics.json")).unwrap()).unwrap();
    // Each skill's match from 1, for people; the summary keeps `mapping` only.
    metrics
        .as_object_mut()
        .unwrap()
        .remove("matched_true_skill");
    let summary: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(job.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["whole"], metrics);
    // Every sample of both takes labelled, every true segment counted.
    let labels = fs::read_to_string(job.join("whole/labels.csv")).unwrap();
    assert_eq!(labels.lines().count() - 1, 3447);
    assert_eq!(metrics["samples"], 3447);
    assert_eq!(metrics["segments_true"], 30);
    // Reaches separated by rests: speed minima find them (0.815 when written;
    // a broken stitching or label matching falls far below).
    let acc = metrics["label_accuracy"].as_f64().unwrap();
    assert!(acc > 0.7, "whole-take label accuracy {acc}");
}

/// Issue 19: on a stand-in, whose ground truth knows the rests between moves,
/// a job stores the rest-aware boundary score (`rest_aware` in summary.json,
/// `rest_aware.*` in runs.csv); `skid rescore` adds it to a job that lacks it,
/// byte for byte as the run wrote it, and keeps SHA256SUMS right.
#[test]
fn a_stand_in_job_stores_the_rest_aware_score_and_rescore_restores_it() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("rests.yaml");
    fs::write(
        &spec,
        "dataset: hri-2d-standin\nseeds: 1\nmethod: velocity-minima\n\
         data:\n  source: {cuts: 100, train_trajectories: 300, test_cuts: 30, test_trajectories: 60}\n",
    )
    .unwrap();
    let results = dir.path().join("results");
    let spec = spec.to_str().unwrap();
    skid(&["run", spec, "--jobs", "1"], &results);
    skid(&["collect", spec], &results);
    assert!(header(&results.join("rests/runs.csv")).contains("rest_aware.f1"));
    let job = fs::read_dir(results.join("rests"))
        .unwrap()
        .flatten()
        .find(|e| e.path().is_dir())
        .unwrap()
        .path();
    let path = job.join("summary.json");
    let written = fs::read_to_string(&path).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&written).unwrap();
    let rest = v["rest_aware"]["f1"].as_f64().expect("rest_aware.f1");
    let plain = v["final"]["boundary_f1"].as_f64().unwrap();
    // A hit within ±5 steps of a boundary is inside its widened rest too.
    assert!(rest >= plain, "rest-aware F1 {rest} < ±5 F1 {plain}");
    v.as_object_mut().unwrap().remove("rest_aware");
    fs::write(&path, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    let broken = Command::new(SKID)
        .args(["verify", "--results"])
        .arg(&results)
        .output()
        .unwrap();
    assert!(!broken.status.success(), "verify sees the edited summary");
    skid(&["rescore", spec], &results);
    assert_eq!(fs::read_to_string(&path).unwrap(), written);
    skid(&["verify"], &results);
}
