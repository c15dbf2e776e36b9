//! The model learns: a reduced 1-D setting, fixed seed, must end with every
//! skill found and the test set segmented with boundary F1 >= 0.75 (±5 steps).
//! About a minute in release mode on one core. The setting and the
//! margin seen over 5 seeds are in docs/model.md ("CI learning check").

use std::process::Command;

#[test]
fn reduced_1d_setting_learns_to_segment() {
    let skid = env!("CARGO_BIN_EXE_skid");
    let out = Command::new(skid)
        .args(["train", "--print-config"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let mut cfg: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // Reduced setting: 6,000 training trajectories, batch 32, K = 10, the
    // Table I schedules compressed to the run length, and the paper specs'
    // procedure scaled down: an averaged test model and 8 restarts of 300.
    let iterations = 9000;
    cfg["data"]["source"]["train_per_count"] = 2000.into();
    cfg["data"]["source"]["test_per_count"] = 100.into();
    let t = &mut cfg["train"];
    t["batch"] = 32.into();
    t["k_samples"] = 10.into();
    t["iterations"] = iterations.into();
    t["eval_every"] = 1000.into();
    t["seed"] = 0.into();
    for s in ["c_d", "c_s", "temperature"] {
        t[s]["iterations"] = iterations.into();
    }
    t["ema"] = 0.99.into();
    t["restarts"] = serde_json::json!({"candidates": 8, "iterations": 300});
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("reduced.json");
    std::fs::write(&path, serde_json::to_vec(&cfg).unwrap()).unwrap();
    let run = tmp.path().join("run");
    let o = Command::new(skid)
        .args([
            "train",
            "--config",
            path.to_str().unwrap(),
            "--out",
            run.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // The final evaluation: the averaged test model no longer jitters from one
    // evaluation to the next, so the end of the run is what is checked.
    let curve = std::fs::read_to_string(run.join("curve.csv")).unwrap();
    let header: Vec<&str> = curve.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let last: Vec<&str> = curve.lines().last().unwrap().split(',').collect();
    let f1: f64 = last[col("boundary_f1")].parse().unwrap();
    let missed = last[col("missed_skills")];
    eprintln!("reduced 1-D, seed 0: final boundary F1 {f1:.3}, missed skills {missed}");
    assert_eq!(missed, "0", "a skill was missed; curve:\n{curve}");
    assert!(
        f1 >= 0.75,
        "final boundary F1 {f1:.3} is below 0.75; curve:\n{curve}"
    );
}
