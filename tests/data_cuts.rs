//! Random cuts of CSV recordings (issue 17, item 3) through the whole loader:
//! counts, test cuts from the training recordings, the median duration, bad
//! configs named before work, and job ids of configs without cuts unchanged.

use std::path::{Path, PathBuf};

use skid::config::RunConfig;
use skid::data::{generate, CsvConfig, CutUnit, CutsConfig, DataConfig, DataError, DataSource};

/// 3 recordings of 1-D x = t at 10 Hz of 200, 300 and 400 samples (19.9, 29.9
/// and 39.9 s), a new skill every 4 s.
fn takes(dir: &Path) -> PathBuf {
    let mut s = String::from("demo,t,x,segment,skill\n");
    for (d, end) in [("a", 20), ("b", 30), ("c", 40)] {
        for j in 0..end * 10 {
            let t = j as f64 / 10.0;
            let seg = j / 40;
            s.push_str(&format!("{d},{t:.1},{t:.1},{seg},{}\n", seg % 3));
        }
    }
    let path = dir.join("takes.csv");
    std::fs::write(&path, s).unwrap();
    path
}

fn config(path: &Path, cuts: CutsConfig, test_fraction: f64) -> DataConfig {
    let mut cfg = DataConfig::recordings(path.to_str().unwrap());
    cfg.steps = 50;
    let DataSource::Csv(c) = &mut cfg.source else {
        unreachable!()
    };
    c.test_fraction = test_fraction;
    c.cuts = Some(cuts);
    cfg
}

fn cuts(length: [f64; 2], test_count: Option<usize>) -> CutsConfig {
    CutsConfig {
        count: 40,
        test_count,
        length,
        unit: CutUnit::Time,
    }
}

#[test]
fn cuts_replace_the_training_demonstrations_and_set_the_median_duration() {
    let dir = tempfile::tempdir().unwrap();
    let path = takes(dir.path());
    // One of 3 recordings held out and tested whole; 40 training cuts of 6–10 s.
    let data = generate(&config(&path, cuts([6.0, 10.0], None), 0.1)).unwrap();
    assert_eq!((data.train.len(), data.test.len()), (40, 1));
    let median = data.demo_duration.unwrap();
    assert!((6.0..=10.0).contains(&median), "{median}");
    for t in &data.train {
        let gt = t.truth.as_ref().unwrap();
        // 6–10 s with a skill every 4 s: 2 to 4 segments.
        assert!((2..=4).contains(&gt.skills.len()), "{gt:?}");
        // x = t rises through the cut by its duration, 6–10.
        let rise = t.values[49] - t.values[0];
        assert!((6.0 - 1e-4..=10.0 + 1e-4).contains(&rise), "{rise}");
    }
    // The whole held-out recording lasts 19.9, 29.9 or 39.9 s.
    let whole = data.test[0].values[49] - data.test[0].values[0];
    assert!([19.9, 29.9, 39.9].iter().any(|d| (whole - d).abs() < 1e-4));
    // Without cuts: the median of the training demonstrations' durations.
    let mut plain = DataConfig::recordings(path.to_str().unwrap());
    plain.steps = 50;
    let data = generate(&plain).unwrap();
    let median = data.demo_duration.unwrap();
    assert!(
        [24.9, 29.9, 34.9].iter().any(|d| (median - d).abs() < 1e-9),
        "{median}"
    );
}

#[test]
fn test_cuts_come_from_the_training_recordings_when_none_is_held_out() {
    let dir = tempfile::tempdir().unwrap();
    let path = takes(dir.path());
    let cfg = config(&path, cuts([6.0, 10.0], Some(15)), 0.0);
    let data = generate(&cfg).unwrap();
    assert_eq!((data.train.len(), data.test.len()), (40, 15));
    // Other windows than the training cuts (another stream), same seed same data.
    assert_ne!(data.train[..15], data.test[..]);
    assert_eq!(generate(&cfg).unwrap().test, data.test);
    let mut other = cfg.clone();
    other.seed = 1;
    assert_ne!(generate(&other).unwrap().train, data.train);
}

#[test]
fn impossible_cut_configs_are_named_before_work() {
    let dir = tempfile::tempdir().unwrap();
    let path = takes(dir.path());
    let field = |cfg: DataConfig| match generate(&cfg) {
        Err(DataError::Config(e)) => e.field,
        other => panic!(
            "accepted or wrong error: {:?}",
            other.map(|d| d.train.len())
        ),
    };
    // No held-out recording and no test cuts: no test set.
    assert_eq!(
        field(config(&path, cuts([6.0, 10.0], None), 0.0)),
        "data.source.test_fraction"
    );
    assert_eq!(
        field(config(&path, cuts([10.0, 6.0], None), 0.1)),
        "data.source.cuts.length"
    );
    // Longer than the shortest recording (a, 19.9 s, starting on row 2).
    let err = generate(&config(&path, cuts([6.0, 25.0], Some(5)), 0.0)).unwrap_err();
    let DataError::Csv(e) = &err else {
        panic!("{err}")
    };
    assert_eq!(e.row, Some(2));
    let msg = err.to_string();
    assert!(msg.contains("takes.csv: row 2"), "{msg}");
    assert!(
        msg.contains("data.source.cuts.length: the longest cut (25 time units) is longer than demonstration `a` (19.9 time units)"),
        "{msg}"
    );
    assert!(
        msg.contains("lower cuts.length's hi to at most 19.9"),
        "{msg}"
    );
}

#[test]
fn configs_without_cuts_serialise_as_before() {
    // Job ids hash the serialised config: an absent `cuts` must leave no key.
    let plain = serde_json::to_value(CsvConfig::new("x.csv")).unwrap();
    assert!(plain.get("cuts").is_none(), "{plain}");
    let mut run = RunConfig::preset("teaching-2d-standin").unwrap();
    run.data = DataConfig::recordings("x.csv");
    let json = serde_json::to_string(&run).unwrap();
    assert!(!json.contains("cuts"), "{json}");
    // `seconds` is read as `time`, and cuts round-trip.
    let c: CutsConfig =
        serde_saphyr::from_str("{count: 3, length: [1, 2], unit: seconds}").unwrap();
    assert_eq!((c.unit, c.test_count), (CutUnit::Time, None));
    let back: CutsConfig = serde_json::from_value(serde_json::to_value(&c).unwrap()).unwrap();
    assert_eq!(back, c);
}
