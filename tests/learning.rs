//! The model learns: a reduced 1-D setting, fixed seed, must segment the test
//! set with boundary F1 >= 0.8 (±5 steps) at some evaluation. About a minute and a half in release
//! mode on one core. The setting and the margin seen over 5 seeds are in
//! docs/model.md ("CI learning check").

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
    // Reduced setting: 6,000 training trajectories, batch 32, K = 10, and the
    // Table I schedules compressed to the run length.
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
    // "Reach": the best boundary F1 over the evaluations (it swings from one
    // evaluation to the next because boundaries sit on flat stretches at the goals).
    let curve = std::fs::read_to_string(run.join("curve.csv")).unwrap();
    let header: Vec<&str> = curve.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (f1_col, missed_col) = (col("boundary_f1"), col("missed_skills"));
    let rows: Vec<Vec<&str>> = curve
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let best = rows
        .iter()
        .map(|r| r[f1_col].parse::<f64>().unwrap())
        .fold(0.0, f64::max);
    let missed = rows.last().unwrap()[missed_col];
    eprintln!("reduced 1-D, seed 0: best boundary F1 {best:.3}, missed skills at the end {missed}");
    assert!(
        best >= 0.8,
        "boundary F1 never reached 0.8 (best {best:.3}); curve:\n{curve}"
    );
}
