//! `skid train` end to end: bad input is refused before any work, and a run is
//! a pure function of its config.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn skid(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_skid"))
        .args(args)
        .output()
        .expect("skid runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The 1-D preset shrunk to run in about a second, written as a config file.
fn tiny_config(dir: &Path, edit: impl FnOnce(&mut serde_json::Value)) -> PathBuf {
    let out = skid(&["train", "--print-config"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let mut cfg: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    cfg["data"]["source"]["train_per_count"] = 40.into();
    cfg["data"]["source"]["test_per_count"] = 8.into();
    let t = &mut cfg["train"];
    t["iterations"] = 24.into();
    t["batch"] = 8.into();
    t["k_samples"] = 3.into();
    t["eval_every"] = 8.into();
    edit(&mut cfg);
    let path = dir.join("config.json");
    std::fs::write(&path, serde_json::to_vec_pretty(&cfg).unwrap()).unwrap();
    path
}

/// Trains `cfg` into `out`, failing the test with skid's stderr if that fails;
/// returns that stderr.
fn train_ok(cfg: &Path, out: &Path) -> String {
    let o = skid(&[
        "train",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    stderr(&o)
}

/// The `revived` records of a run's summary.json and the iteration of each.
fn revivals(dir: &Path) -> (Vec<serde_json::Value>, Vec<u64>) {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    let summary: serde_json::Value = serde_json::from_str(&text).unwrap();
    let records = summary["revived"].as_array().expect("revived").clone();
    let at = records
        .iter()
        .map(|r| r["iteration"].as_u64().unwrap())
        .collect();
    (records, at)
}

/// Two runs of one config wrote the same summary, curve and parameters.
fn assert_same_outputs(a: &Path, b: &Path) {
    for f in ["summary.json", "curve.csv", "params.safetensors"] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f}"
        );
    }
}

/// The iteration column of `dir`'s curve.csv.
fn curve_iterations(dir: &Path) -> Vec<String> {
    let curve = std::fs::read_to_string(dir.join("curve.csv")).unwrap();
    curve
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().to_string())
        .collect()
}

fn assert_refused(args: &[&str], needle: &str, out_dir: &Path) {
    let o = skid(args);
    assert!(!o.status.success(), "{args:?} should fail");
    let msg = stderr(&o);
    assert!(
        msg.contains(needle),
        "{args:?}: expected `{needle}` in: {msg}"
    );
    assert!(
        !out_dir.join("summary.json").exists(),
        "{args:?} wrote results"
    );
}

#[test]
fn bad_input_is_refused_before_training_with_the_field_named() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let o = out.to_str().unwrap();
    assert_refused(
        &["train", "--dataset", "synthetic-9d", "--out", o],
        "data.name",
        &out,
    );
    assert_refused(
        &["train", "--iterations", "0", "--out", o],
        "--iterations",
        &out,
    );
    assert_refused(
        &["train", "--iterations=-5", "--out", o],
        "--iterations",
        &out,
    );
    let s1 = tiny_config(tmp.path(), |c| c["model"]["skills"] = 1.into());
    assert_refused(
        &["train", "--config", s1.to_str().unwrap(), "--out", o],
        "model.skills",
        &out,
    );
    let n0 = tiny_config(tmp.path(), |c| c["model"]["n_max"] = 0.into());
    assert_refused(
        &["train", "--config", n0.to_str().unwrap(), "--out", o],
        "model.n_max",
        &out,
    );
    let typo = tiny_config(tmp.path(), |c| c["train"]["learning_rate"] = 0.1.into());
    assert_refused(
        &["train", "--config", typo.to_str().unwrap(), "--out", o],
        "learning_rate",
        &out,
    );
    // An output folder below a regular file cannot be created.
    let file = tmp.path().join("a-file");
    std::fs::write(&file, b"x").unwrap();
    let under = file.join("out");
    assert_refused(
        &["train", "--out", under.to_str().unwrap()],
        "output folder",
        &under,
    );
}

#[test]
fn two_runs_with_the_same_seed_are_byte_identical() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tiny_config(tmp.path(), |_| {});
    let run = |name: &str, seed: &str| {
        let out = tmp.path().join(name);
        let o = skid(&[
            "train",
            "--config",
            cfg.to_str().unwrap(),
            "--seed",
            seed,
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        out
    };
    let (a, b, c) = (run("a", "3"), run("b", "3"), run("c", "4"));
    for f in [
        "curve.csv",
        "params.safetensors",
        "segments.csv.gz",
        "library.csv.gz",
        "conditioning.csv",
        "summary.json",
    ] {
        let (fa, fb) = (
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
        );
        assert!(fa == fb, "{f} differs between two runs with the same seed");
    }
    let (pa, pc) = (
        std::fs::read(a.join("params.safetensors")).unwrap(),
        std::fs::read(c.join("params.safetensors")).unwrap(),
    );
    assert_ne!(pa, pc, "a different seed must give different parameters");
}

#[test]
fn restarts_keep_the_best_candidate_and_repeat_exactly() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tiny_config(tmp.path(), |c| {
        c["train"]["ema"] = 0.9.into();
        c["train"]["restarts"] = serde_json::json!({"candidates": 3, "iterations": 8});
    });
    let run = |name: &str| {
        let out = tmp.path().join(name);
        let log = train_ok(&cfg, &out);
        assert!(log.contains("restarts: candidate"), "{log}");
        out
    };
    let (a, b) = (run("a"), run("b"));
    for f in ["curve.csv", "params.safetensors", "summary.json"] {
        assert!(
            std::fs::read(a.join(f)).unwrap() == std::fs::read(b.join(f)).unwrap(),
            "{f} differs between two runs with restarts"
        );
    }
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(a.join("summary.json")).unwrap()).unwrap();
    let scores: Vec<f64> = summary["restarts"]["scores"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(scores.len(), 3);
    assert!(
        scores[0] != scores[1] && scores[1] != scores[2],
        "candidates must differ: {scores:?}"
    );
    let chosen = summary["restarts"]["chosen"].as_u64().unwrap() as usize;
    let best = scores.iter().cloned().fold(f64::MIN, f64::max);
    assert_eq!(scores[chosen], best, "{scores:?}");
    // The kept candidate's curve runs from its first evaluation to the end: 24 / 8 rows.
    assert_eq!(curve_iterations(&a), ["8", "16", "24"]);
}

#[test]
fn continuous_learning_switches_the_data_and_stores_each_phase() {
    let tmp = tempfile::tempdir().unwrap();
    let phases = serde_json::json!([
        {"start": 0, "skills": [0, 2]},
        {"start": 8, "skills": [0, 2, 3, 5]},
        {"start": 16, "skills": [0, 1, 2, 3, 4, 5]}
    ]);
    let cfg = tiny_config(tmp.path(), |c| {
        c["train"]["phases"] = phases.clone();
        c["train"]["temperature"]["iterations"] = 24.into();
    });
    let out = tmp.path().join("out");
    train_ok(&cfg, &out);
    let curve = std::fs::read_to_string(out.join("curve.csv")).unwrap();
    let header: Vec<&str> = curve.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<&str>> = curve
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let shown: Vec<&str> = rows.iter().map(|r| r[col("shown_skills")]).collect();
    assert_eq!(shown, ["2", "4", "6"]);
    // Each row is 7 iterations into its phase, so the restarted temperature repeats.
    let temps: Vec<&str> = rows.iter().map(|r| r[col("temperature")]).collect();
    assert!(temps[0] == temps[1] && temps[1] == temps[2], "{temps:?}");
    assert!(temps[0].parse::<f64>().unwrap() < 1.0);
    for k in 1..=3 {
        for f in ["segments.csv.gz", "library.csv.gz", "conditioning.csv"] {
            assert!(
                out.join(format!("phase-{k}")).join(f).exists(),
                "phase-{k}/{f}"
            );
        }
    }
    // The last phase's snapshot is the final model.
    assert_eq!(
        std::fs::read(out.join("phase-3/library.csv.gz")).unwrap(),
        std::fs::read(out.join("library.csv.gz")).unwrap()
    );
    assert_ne!(
        std::fs::read(out.join("phase-1/library.csv.gz")).unwrap(),
        std::fs::read(out.join("library.csv.gz")).unwrap()
    );

    let bad = tiny_config(tmp.path(), |c| {
        c["train"]["phases"] = serde_json::json!([{"start": 0, "skills": [0, 9]}]);
    });
    let out2 = tmp.path().join("out2");
    assert_refused(
        &[
            "train",
            "--config",
            bad.to_str().unwrap(),
            "--out",
            out2.to_str().unwrap(),
        ],
        "train.phases[0].skills",
        &out2,
    );
}

#[test]
fn outputs_have_the_documented_columns_and_keys() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tiny_config(tmp.path(), |_| {});
    let out = tmp.path().join("run");
    train_ok(&cfg, &out);
    let curve = std::fs::read_to_string(out.join("curve.csv")).unwrap();
    assert!(curve
        .starts_with("iteration,train_ll,test_ll,kl_d,kl_s,temperature,missed_skills,boundary_f1"));
    assert_eq!(curve.lines().count(), 1 + 3, "24 iterations, eval every 8");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for part in ["final", "best"] {
        for key in [
            "iteration",
            "test_ll",
            "train_ll",
            "missed_skills",
            "boundary_f1",
            "segment_accuracy",
            "label_accuracy",
        ] {
            assert!(
                summary[part].get(key).is_some(),
                "summary.{part}.{key} missing"
            );
        }
    }
    assert_eq!(summary["final"]["iteration"], 24);
    assert!(summary["provenance"]["crate_version"].is_string());
    let library = skid::harness::gzip::read(&out.join("library.csv.gz")).unwrap();
    let library = String::from_utf8(library).unwrap();
    assert_eq!(
        library.lines().count(),
        1 + 6 * 50,
        "6 skills x 50 steps x 1 dim"
    );
}

/// `train.validation` (issue 19): held-out training trajectories are scored at
/// every evaluation (`validation_ll` in curve.csv), `selected` in summary.json
/// is the evaluation where that was highest, and the split changes the run;
/// a split that leaves nothing to train on, or one with `train.phases`, is
/// refused before training.
#[test]
fn a_validation_split_selects_the_evaluation_with_the_best_held_out_likelihood() {
    let dir = tempfile::tempdir().unwrap();
    let plain_cfg = tiny_config(dir.path(), |_| {});
    let plain = dir.path().join("plain");
    train_ok(&plain_cfg, &plain);
    let cfg = tiny_config(dir.path(), |c| c["train"]["validation"] = 60.into());
    let out = dir.path().join("validated");
    train_ok(&cfg, &out);
    let curve = std::fs::read_to_string(out.join("curve.csv")).unwrap();
    let header: Vec<&str> = curve.lines().next().unwrap().split(',').collect();
    let col = header
        .iter()
        .position(|&h| h == "validation_ll")
        .expect("validation_ll column");
    let rows: Vec<(u64, f64)> = curve
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[0].parse().unwrap(), f[col].parse().unwrap())
        })
        .collect();
    assert_eq!(rows.len(), 3, "{curve}");
    let best = rows
        .iter()
        .fold(rows[0], |b, &r| if r.1 > b.1 { r } else { b });
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["selected"]["iteration"], best.0);
    assert_eq!(summary["selected"]["validation_ll"].as_f64(), Some(best.1));
    // The selected model's parameters are kept, and reopened they segment the
    // test set as the selected evaluation recorded (the final ones as the last).
    for (file, point) in [
        ("params-selected.safetensors", "selected"),
        ("params.safetensors", "final"),
    ] {
        let run = skid::apply::load::TrainedRun::open_with(&out, file).unwrap();
        let segs = run.segment_inputs(&run.test);
        let f1 = skid::evaluation::boundary_score(
            &segs,
            &run.data,
            skid::evaluation::BOUNDARY_TOLERANCE,
        )
        .unwrap()
        .f1;
        assert_eq!(Some(f1), summary[point]["boundary_f1"].as_f64(), "{file}");
    }
    let (sel, fin) = (
        std::fs::read(out.join("params-selected.safetensors")).unwrap(),
        std::fs::read(out.join("params.safetensors")).unwrap(),
    );
    assert_eq!(
        sel == fin,
        best.0 == rows.last().unwrap().0,
        "selected iteration {}",
        best.0
    );
    assert!(!plain.join("params-selected.safetensors").exists());
    // Without the split: no column, no `selected`, and other training batches.
    let plain_curve = std::fs::read_to_string(plain.join("curve.csv")).unwrap();
    assert!(!plain_curve.contains("validation_ll"));
    let plain_summary = std::fs::read_to_string(plain.join("summary.json")).unwrap();
    assert!(!plain_summary.contains("\"selected\""));
    assert_ne!(
        plain_summary,
        std::fs::read_to_string(out.join("summary.json")).unwrap()
    );

    let too_many = tiny_config(dir.path(), |c| c["train"]["validation"] = 100_000.into());
    let refused = dir.path().join("refused");
    assert_refused(
        &[
            "train",
            "--config",
            too_many.to_str().unwrap(),
            "--out",
            refused.to_str().unwrap(),
        ],
        "train.validation",
        &refused,
    );
}

/// `train.restarts.at_phases` (issue 19, continuous learning): at each phase
/// change the candidates (one as it was, the others with a fresh skill
/// library) train on the new phase's data and the best continues; the record
/// of each change is in summary.json, and the run repeats byte for byte.
#[test]
fn restarts_at_phase_changes_pick_a_candidate_per_change_and_repeat_exactly() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tiny_config(tmp.path(), |c| {
        c["train"]["phases"] = serde_json::json!([
            {"start": 0, "skills": [0, 2]},
            {"start": 8, "skills": [0, 2, 3, 5]},
            {"start": 16, "skills": [0, 1, 2, 3, 4, 5]}
        ]);
        c["train"]["temperature"]["iterations"] = 24.into();
        c["train"]["restarts"] =
            serde_json::json!({"candidates": 3, "iterations": 4, "at_phases": true});
    });
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let log = train_ok(&cfg, &a);
    train_ok(&cfg, &b);
    assert!(
        log.contains("phase 1 restarts: candidate") && log.contains("phase 2 restarts"),
        "{log}"
    );
    let text = std::fs::read_to_string(a.join("summary.json")).unwrap();
    let summary: serde_json::Value = serde_json::from_str(&text).unwrap();
    let records = summary["phase_restarts"]
        .as_array()
        .expect("phase_restarts");
    assert_eq!(records.len(), 2);
    for r in records {
        assert_eq!(r["scores"].as_array().unwrap().len(), 3);
        assert!(r["chosen"].as_u64().unwrap() < 3);
    }
    // The curve keeps one row per evaluation of the kept candidates: 8, 16, 24.
    assert_eq!(curve_iterations(&a), ["8", "16", "24"]);
    for f in [
        "summary.json",
        "curve.csv",
        "params.safetensors",
        "library.csv.gz",
    ] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f}"
        );
    }
}

/// `train.revive_unused` (issue 19, continuous learning): at each phase
/// change the slots the test model leaves unused (under 1 % of the new
/// phase's segments) become copies of used ones; summary.json records the
/// segment counts and the copies, the run repeats byte for byte, and it
/// differs from the run without revivals.
#[test]
fn unused_skills_are_revived_at_phase_changes_and_the_run_repeats_exactly() {
    let tmp = tempfile::tempdir().unwrap();
    let phased = |revive: bool| {
        move |c: &mut serde_json::Value| {
            c["train"]["phases"] = serde_json::json!([
                {"start": 0, "skills": [0, 2]},
                {"start": 8, "skills": [0, 2, 3, 5]},
                {"start": 16, "skills": [0, 1, 2, 3, 4, 5]}
            ]);
            c["train"]["temperature"]["iterations"] = 24.into();
            if revive {
                c["train"]["revive_unused"] = true.into();
            }
        }
    };
    for d in ["on", "off"] {
        std::fs::create_dir_all(tmp.path().join(d)).unwrap();
    }
    let on = tiny_config(&tmp.path().join("on"), phased(true));
    let off = tiny_config(&tmp.path().join("off"), phased(false));
    let (a, b, c) = (
        tmp.path().join("a"),
        tmp.path().join("b"),
        tmp.path().join("c"),
    );
    let log = train_ok(&on, &a);
    train_ok(&on, &b);
    train_ok(&off, &c);
    assert!(
        log.contains("start of phase 2: segments per skill"),
        "{log}"
    );
    let text = std::fs::read_to_string(a.join("summary.json")).unwrap();
    let summary: serde_json::Value = serde_json::from_str(&text).unwrap();
    let records = summary["revived"].as_array().expect("revived");
    assert_eq!(records.len(), 2);
    let mut copied = 0;
    for (r, phase) in records.iter().zip([1, 2]) {
        assert_eq!(r["phase"], phase);
        let uses: Vec<u64> = serde_json::from_value(r["uses"].clone()).unwrap();
        let total: u64 = uses.iter().sum();
        assert_eq!(uses.len(), 6);
        assert!(total > 0);
        for pair in r["copies"].as_array().unwrap() {
            let (to, from) = (
                pair[0].as_u64().unwrap() as usize,
                pair[1].as_u64().unwrap() as usize,
            );
            assert!((uses[to] as f64) < 0.01 * total as f64, "{r}");
            assert!((uses[from] as f64) >= 0.01 * total as f64, "{r}");
            copied += 1;
        }
    }
    assert!(copied > 0, "no slot was unused in {records:?}");
    assert_same_outputs(&a, &b);
    assert_ne!(
        std::fs::read(a.join("params.safetensors")).unwrap(),
        std::fs::read(c.join("params.safetensors")).unwrap()
    );
}

/// `train.revive_every` checks every N iterations without phases, says so,
/// records the iteration, and repeats exactly.
#[test]
fn revive_every_checks_at_its_iterations_and_the_run_repeats_exactly() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tiny_config(tmp.path(), |c| {
        c["train"]["revive_every"] = 8.into();
    });
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let log = train_ok(&cfg, &a);
    train_ok(&cfg, &b);
    assert!(log.contains("iteration 8: segments per skill"), "{log}");
    assert!(log.contains("iteration 16: segments per skill"), "{log}");
    let (records, at) = revivals(&a);
    let records = &records;
    assert_eq!(at, vec![8, 16], "{records:?}");
    let mut copied = 0;
    for r in records {
        assert_eq!(r["phase"], 0);
        let uses: Vec<u64> = serde_json::from_value(r["uses"].clone()).unwrap();
        let total: u64 = uses.iter().sum();
        for pair in r["copies"].as_array().unwrap() {
            let to = pair[0].as_u64().unwrap() as usize;
            assert!((uses[to] as f64) < 0.01 * total as f64, "{r}");
            copied += 1;
        }
    }
    assert!(copied > 0, "no slot was unused in {records:?}");
    assert_same_outputs(&a, &b);
}

/// `train.revive_redundant`: at each check the used slot cheapest to remove
/// is revived too when its cost is under the share (here any share below
/// 0.99, so it acts at every check), the costs are recorded per slot, and
/// the run still repeats exactly.
#[test]
fn revive_redundant_frees_the_cheapest_used_slot_and_the_run_repeats_exactly() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tiny_config(tmp.path(), |c| {
        c["train"]["revive_every"] = 8.into();
        c["train"]["revive_redundant"] = 0.99.into();
    });
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let log = train_ok(&cfg, &a);
    train_ok(&cfg, &b);
    assert!(log.contains("removal cost ["), "{log}");
    let text = std::fs::read_to_string(a.join("summary.json")).unwrap();
    let summary: serde_json::Value = serde_json::from_str(&text).unwrap();
    let records = summary["revived"].as_array().expect("revived");
    assert_eq!(records.len(), 2, "{records:?}");
    let mut acted = 0;
    for r in records {
        let uses: Vec<u64> = serde_json::from_value(r["uses"].clone()).unwrap();
        let cost: Vec<f64> = serde_json::from_value(r["removal_cost"].clone()).unwrap();
        assert_eq!(cost.len(), uses.len(), "{r}");
        let total: u64 = uses.iter().sum();
        let used = |k: usize| uses[k] as f64 >= 0.01 * total as f64;
        let cheapest = (0..uses.len())
            .filter(|&k| used(k))
            .min_by(|&x, &y| cost[x].total_cmp(&cost[y]))
            .unwrap();
        let revived: Vec<usize> = r["copies"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p[0].as_u64().unwrap() as usize)
            .collect();
        if cost[cheapest] < 0.99 {
            assert!(revived.contains(&cheapest), "{r}");
            acted += 1;
        }
    }
    assert!(acted > 0, "no used slot was cheap enough in {records:?}");
    assert_same_outputs(&a, &b);
}

/// `train.revive_grace`: no check in the last `grace` iterations, and a slot
/// copied from or into within the grace is not freed by a later check; the run
/// still repeats exactly.
#[test]
fn revive_grace_holds_fresh_copies_and_skips_the_last_checks() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tiny_config(tmp.path(), |c| {
        c["train"]["revive_every"] = 4.into();
        c["train"]["revive_redundant"] = 0.99.into();
        c["train"]["revive_grace"] = 8.into();
    });
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    train_ok(&cfg, &a);
    train_ok(&cfg, &b);
    let (records, at) = revivals(&a);
    let records = &records;
    assert_eq!(at, vec![4, 8, 12, 16], "20 + 8 is past the 24 iterations");
    let copies = |r: &serde_json::Value| -> Vec<(u64, u64)> {
        serde_json::from_value(r["copies"].clone()).unwrap()
    };
    let mut freed = 0;
    for (j, r) in records.iter().enumerate() {
        for (to, _) in copies(r) {
            freed += 1;
            for earlier in records[..j]
                .iter()
                .filter(|e| at[j] < e["iteration"].as_u64().unwrap() + 8)
            {
                let held: Vec<u64> = copies(earlier).iter().flat_map(|&(t, f)| [t, f]).collect();
                assert!(
                    !held.contains(&to),
                    "slot {to} freed in its grace: {records:?}"
                );
            }
        }
    }
    assert!(freed > 0, "no check copied anything: {records:?}");
    assert_same_outputs(&a, &b);
    let late = tiny_config(tmp.path(), |c| {
        c["train"]["revive_every"] = 4.into();
        c["train"]["revive_grace"] = 24.into();
    });
    let o = skid(&[
        "train",
        "--config",
        late.to_str().unwrap(),
        "--out",
        tmp.path().join("late").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("train.revive_grace"), "{}", stderr(&o));
}

/// `train.revive_split`: every copy records how many of its source's segments
/// it was tilted toward (logged), the tilt changes the run from the exact
/// copies' at the same checks, and the run still repeats exactly.
#[test]
fn revive_split_tilts_each_copy_and_the_run_repeats_exactly() {
    let tmp = tempfile::tempdir().unwrap();
    let with = |gap: f64| {
        move |c: &mut serde_json::Value| {
            c["train"]["revive_every"] = 4.into();
            c["train"]["revive_redundant"] = 0.99.into();
            if gap > 0.0 {
                c["train"]["revive_split"] = gap.into();
            }
        }
    };
    let split = tiny_config(tmp.path(), with(2.0));
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let log = train_ok(&split, &a);
    train_ok(&split, &b);
    assert_same_outputs(&a, &b);
    let (records, _) = revivals(&a);
    let first = &records[0];
    let copies = first["copies"].as_array().unwrap().len();
    let far: Vec<u64> = serde_json::from_value(first["far"].clone()).unwrap();
    assert!(copies > 0 && far.len() == copies, "{records:?}");
    assert!(far.iter().any(|&n| n > 0), "no copy tilted: {records:?}");
    assert!(log.contains("(split toward "), "{log}");
    let plain_dir = tmp.path().join("plain");
    std::fs::create_dir(&plain_dir).unwrap();
    let plain = tiny_config(&plain_dir, with(0.0));
    let c = tmp.path().join("c");
    train_ok(&plain, &c);
    let (plain_records, _) = revivals(&c);
    assert_eq!(
        plain_records[0]["copies"], first["copies"],
        "same first check"
    );
    assert!(plain_records[0].get("far").is_none());
    assert_ne!(
        std::fs::read(a.join("params.safetensors")).unwrap(),
        std::fs::read(c.join("params.safetensors")).unwrap(),
        "the tilt changed nothing"
    );
}

/// `train.reinit_inference` redraws the inference network once, at its
/// iteration (logged), so the run parts from the one without; it still repeats
/// exactly, and an iteration at or past the end is refused before training.
#[test]
fn reinit_inference_acts_once_and_the_run_repeats_exactly() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tiny_config(tmp.path(), |c| c["train"]["reinit_inference"] = 16.into());
    let (a, b, off) = (
        tmp.path().join("a"),
        tmp.path().join("b"),
        tmp.path().join("off"),
    );
    let log = train_ok(&cfg, &a);
    train_ok(&cfg, &b);
    assert_eq!(
        log.matches("inference network drawn afresh").count(),
        1,
        "{log}"
    );
    assert!(
        log.contains("iteration 16: inference network drawn afresh (rnn.w_x"),
        "{log}"
    );
    assert_same_outputs(&a, &b);
    std::fs::create_dir_all(tmp.path().join("x")).unwrap();
    let plain = tiny_config(&tmp.path().join("x"), |_| {});
    train_ok(&plain, &off);
    let params = |d: &Path| std::fs::read(d.join("params.safetensors")).unwrap();
    assert_ne!(params(&a), params(&off));
    let late = tiny_config(tmp.path(), |c| c["train"]["reinit_inference"] = 24.into());
    let o = tmp.path().join("late");
    assert_refused(
        &[
            "train",
            "--config",
            late.to_str().unwrap(),
            "--out",
            o.to_str().unwrap(),
        ],
        "train.reinit_inference",
        &o,
    );
}

/// `train.t_eps_late` changes the stop threshold from its iteration on: with
/// an evaluation after every step, the curve is the plain run's up to the
/// evaluation before that iteration and differs from it there; the run
/// repeats exactly, and a threshold outside (0, 1] is refused before training.
#[test]
fn t_eps_late_acts_from_its_iteration_and_the_run_repeats_exactly() {
    let tmp = tempfile::tempdir().unwrap();
    let run = |name: &str, late: Option<f64>| {
        let dir = tmp.path().join(name);
        std::fs::create_dir_all(&dir).unwrap();
        let cfg = tiny_config(&dir, |c| {
            c["train"]["eval_every"] = 1.into();
            if let Some(t_eps) = late {
                c["train"]["t_eps_late"] = serde_json::json!({"from": 12, "t_eps": t_eps});
            }
        });
        (cfg, dir.join("out"))
    };
    let curve_rows = |out: &Path| -> Vec<String> {
        let text = std::fs::read_to_string(out.join("curve.csv")).unwrap();
        text.lines().skip(1).map(str::to_string).collect()
    };
    let (plain_cfg, plain) = run("plain", None);
    let (late_cfg, late) = run("late", Some(0.2));
    train_ok(&plain_cfg, &plain);
    train_ok(&late_cfg, &late);
    let (p, l) = (curve_rows(&plain), curve_rows(&late));
    assert_eq!(p.len(), 24);
    assert_eq!(p[..11], l[..11], "evaluations after iterations 1-11");
    assert_ne!(p[11], l[11], "the evaluation after iteration 12");
    let again = tmp.path().join("again");
    train_ok(&late_cfg, &again);
    assert_same_outputs(&late, &again);
    let (bad_cfg, bad) = run("bad", Some(1.5));
    assert_refused(
        &[
            "train",
            "--config",
            bad_cfg.to_str().unwrap(),
            "--out",
            bad.to_str().unwrap(),
        ],
        "train.t_eps_late.t_eps",
        &bad,
    );
}

/// curve.csv of a tiny run of `iterations` steps, evaluated after each, with
/// `train.<key>: value`, trained in `root/<value>`.
fn tiny_step_curve(root: &Path, iterations: u64, key: &str, value: &str) -> String {
    let dir = root.join(value);
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = tiny_config(&dir, |c| {
        c["train"]["iterations"] = iterations.into();
        c["train"]["eval_every"] = 1.into();
        c["train"][key] = value.into();
    });
    train_ok(&cfg, &dir.join("out"));
    std::fs::read_to_string(dir.join("out/curve.csv")).unwrap()
}

/// `train.kl_d: per-segment` divides each trajectory's duration KL by its
/// active iterations: from the same first forward pass (same seed, same
/// parameters), the first step's KL_d lies between the sum's KL_d / N_max
/// and the sum's, below it as soon as one trajectory has two segments.
#[test]
fn the_per_segment_duration_kl_is_the_sum_over_the_active_iterations() {
    let tmp = tempfile::tempdir().unwrap();
    let first_kl_d = |reduction: &str| {
        let curve = tiny_step_curve(tmp.path(), 1, "kl_d", reduction);
        let mut lines = curve.lines();
        let col = lines
            .next()
            .unwrap()
            .split(',')
            .position(|h| h == "kl_d")
            .expect("curve.csv has kl_d");
        let v: f64 = lines
            .next()
            .unwrap()
            .split(',')
            .nth(col)
            .unwrap()
            .parse()
            .unwrap();
        v
    };
    let (sum, per) = (first_kl_d("sum"), first_kl_d("per-segment"));
    let n_max = 3.0; // the 1-D preset
    assert!(per < sum, "per-segment {per} vs sum {sum}");
    assert!(
        per >= sum / n_max - 1e-6,
        "per-segment {per} vs sum {sum} / {n_max}"
    );
}

/// `train.iwae: canvas` changes the objective, not the forward pass: from
/// the same seed the first step's terms are those of `joint` to the bit, the
/// next step's (after a different update) are not.
#[test]
fn the_canvas_iwae_changes_the_update_and_not_the_first_pass() {
    let tmp = tempfile::tempdir().unwrap();
    let rows = |mode: &str| {
        let curve = tiny_step_curve(tmp.path(), 2, "iwae", mode);
        // train_ll and kl_d of each row (columns 2 and 4 of curve.csv).
        curve
            .lines()
            .skip(1)
            .map(|l| {
                let f: Vec<&str> = l.split(',').collect();
                (f[1].to_string(), f[3].to_string())
            })
            .collect::<Vec<_>>()
    };
    let (joint, canvas) = (rows("joint"), rows("canvas"));
    assert_eq!(joint.len(), 2);
    assert_eq!(joint[0], canvas[0], "the first pass is the same");
    assert_ne!(joint[1], canvas[1], "the update differs");
}
