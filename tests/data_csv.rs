//! Real recordings from CSV (issue 5, item 3): every malformed case is rejected with
//! its row and column and a fix; the shipped example file round-trips; `--data-csv`
//! and a spec's `data.source` both load recordings.

use std::path::{Path, PathBuf};
use std::process::Command;

use skid::data::recordings::{parse_csv, write_csv, CsvError};
use skid::data::teaching::{example_recordings, TeachingConfig};
use skid::data::{generate, DataConfig, DataSource};

const SKID: &str = env!("CARGO_BIN_EXE_skid");

fn example() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/data/teaching-2d-standin-example.csv")
}

fn reject(text: &str) -> CsvError {
    parse_csv(text, "bad.csv").expect_err("a malformed file was accepted")
}

/// The error's row, column name and full message.
fn place(e: &CsvError) -> (Option<usize>, Option<String>, String) {
    (e.row, e.column.as_ref().map(|c| c.1.clone()), e.to_string())
}

#[test]
fn nan_and_inf_are_rejected_with_row_and_column() {
    let (row, col, msg) = place(&reject("demo,t,x,y\na,0,0.0,0.0\na,1,NaN,0.0\n"));
    assert_eq!((row, col.as_deref()), (Some(3), Some("x")));
    assert_eq!(msg, "bad.csv: row 3, column 3 (`x`): `NaN` is not a finite number (NaN or infinite); write a finite decimal number, or drop the sample");
    let (row, col, msg) = place(&reject("demo,t,x,y\na,0,0.0,0.0\na,1,0.5,inf\n"));
    assert_eq!((row, col.as_deref()), (Some(3), Some("y")));
    assert!(msg.contains("`inf` is not a finite number"), "{msg}");
    let (row, col, _) = place(&reject("demo,t,x\na,0,1\na,-inf,2\n"));
    assert_eq!((row, col.as_deref()), (Some(3), Some("t")));
}

#[test]
fn ragged_rows_are_rejected_with_their_row() {
    let (row, col, msg) = place(&reject("demo,t,x,y\na,0,0.0,0.0\na,1,0.5\na,2,1,1\n"));
    assert_eq!((row, col), (Some(3), None));
    assert_eq!(msg, "bad.csv: row 3: the row has 3 field(s), the header has 4; give every row one value per header column, separated by commas");
    let msg = reject("demo,t,x\na,0,1,2\n").to_string();
    assert!(
        msg.contains("row 2: the row has 4 field(s), the header has 3"),
        "{msg}"
    );
}

#[test]
fn a_demonstration_of_one_sample_is_rejected() {
    let (row, col, msg) = place(&reject("demo,t,x\na,0,0\na,1,1\nb,0,3\nc,0,1\nc,1,2\n"));
    assert_eq!((row, col.as_deref()), (Some(4), Some("demo")));
    assert_eq!(msg, "bad.csv: row 4, column 1 (`demo`): demonstration `b` has only 1 sample; give every demonstration at least 2 samples (a start and an end), or remove it");
}

#[test]
fn mixed_dimensions_are_rejected() {
    // Demonstration b was recorded in 2-D in a 3-D file: its `z` is empty throughout.
    let text = "demo,t,x,y,z\na,0,0,0,0\na,1,1,1,1\nb,0,0,0,\nb,1,1,1,\n";
    let (row, col, msg) = place(&reject(text));
    assert_eq!((row, col.as_deref()), (Some(4), Some("z")));
    assert!(msg.contains("demonstration `b` has 2 dimension(s) but the file has 3: column `z` is empty in all its rows (mixed dimensions)"), "{msg}");
    assert!(
        msg.contains("record every demonstration with the same dimensions"),
        "{msg}"
    );
    // One empty cell is a missing value, not another dimension.
    let (row, col, msg) = place(&reject("demo,t,x,y\na,0,0,0\na,1,,1\na,2,1,1\n"));
    assert_eq!((row, col.as_deref()), (Some(3), Some("x")));
    assert!(msg.contains("the value is empty"), "{msg}");
}

#[test]
fn an_empty_file_is_rejected() {
    for text in ["", "\n\n", "  \r\n"] {
        let e = reject(text);
        assert_eq!((e.row, e.column.clone()), (None, None));
        assert_eq!(e.to_string(), "bad.csv: the file is empty; write a header row such as `demo,t,x,y` and one row per sample");
    }
    let msg = reject("demo,t,x\n").to_string();
    assert_eq!(msg, "bad.csv: row 1: the file has a header but no samples; add one row per sample below the header");
}

#[test]
fn a_wrong_delimiter_is_named() {
    let msg = reject("demo;t;x;y\na;0;0;0\n").to_string();
    assert_eq!(msg, "bad.csv: row 1: the header is one column and contains `;`: the file is not comma-separated; separate the columns with commas (`demo,t,x,y`)");
    let msg = reject("demo\tt\tx\na\t0\t0\n").to_string();
    assert!(msg.contains("contains tabs"), "{msg}");
    // A comma header over semicolon rows: the rows are ragged, and the hint says why.
    let msg = reject("demo,t,x\na;0;1\n").to_string();
    assert!(
        msg.contains(
            "row 2: the row has 1 field(s), the header has 3 (it contains `;`: a wrong delimiter?)"
        ),
        "{msg}"
    );
}

#[test]
fn other_mistakes_are_placed_too() {
    let cases = [
        (
            "demo,t,x\na,0,0\na,0,1\n",
            Some(3),
            Some("t"),
            "time 0 does not increase",
        ),
        (
            "demo,t,x\na,0,0\na,1,1\nb,0,0\nb,1,1\na,2,2\na,3,3\n",
            Some(6),
            Some("demo"),
            "demonstration `a` continues here after other demonstrations (it started at row 2)",
        ),
        (
            "demo,t,x\na,0,zero\na,1,1\n",
            Some(2),
            Some("x"),
            "`zero` is not a number",
        ),
        (
            "demo,t,x,segment\na,0,0,0\na,1,1,0\n",
            Some(1),
            None,
            "there is a `segment` column but no `skill` column",
        ),
        (
            "demo,t,x,skill\na,0,0,1\na,1,1,x\n",
            Some(3),
            Some("skill"),
            "`x` is not an integer >= 0",
        ),
        (
            "demo,t,x,segment,skill\na,0,0,0,1\na,1,1,0,2\n",
            Some(3),
            Some("skill"),
            "skill 2 changes inside segment 0",
        ),
        ("demo,t\na,0\n", Some(1), None, "the header has 2 column(s)"),
        (
            "demo,t,x,x\na,0,0,0\n",
            Some(1),
            None,
            "column 4 is named `x`, empty or already used",
        ),
        (
            "demo,t,x\n,0,0\n",
            Some(2),
            Some("demo"),
            "the demonstration id is empty",
        ),
    ];
    for (text, row, col, want) in cases {
        let (r, c, msg) = place(&reject(text));
        assert_eq!((r, c.as_deref()), (row, col), "{msg}");
        assert!(msg.contains(want), "{msg} should say {want}");
    }
}

#[test]
fn the_shipped_example_is_what_the_stand_in_generator_writes() {
    let recs = example_recordings(&TeachingConfig::paper(), 6);
    let shipped = std::fs::read_to_string(example()).unwrap();
    assert_eq!(
        write_csv(&recs, &["x", "y"]),
        shipped,
        "regenerate it: cargo run --release --example standins"
    );
}

#[test]
fn the_shipped_example_round_trips() {
    let recs = example_recordings(&TeachingConfig::paper(), 6);
    let loaded = parse_csv(&std::fs::read_to_string(example()).unwrap(), "example").unwrap();
    assert_eq!(loaded.len(), 6);
    for (l, r) in loaded.iter().zip(&recs) {
        let got = &l.recording;
        assert_eq!(
            (&got.id, got.dim, got.times.len()),
            (&r.id, 2, r.times.len())
        );
        assert!(got
            .values
            .iter()
            .zip(&r.values)
            .all(|(a, b)| (a - b).abs() <= 5e-7));
        let (gt, want) = (got.truth.as_ref().unwrap(), r.truth.as_ref().unwrap());
        assert_eq!(gt.skills, want.skills);
        // A boundary is read back half way between the samples around it: within half a sample.
        for (a, b) in gt.boundaries.iter().zip(&want.boundaries) {
            assert!((a - b).abs() <= 0.5 / 50.0 + 1e-9, "boundary {a} vs {b}");
        }
    }
}

#[test]
fn recordings_become_a_data_set_with_ground_truth() {
    let mut cfg = DataConfig::recordings(example().to_str().unwrap());
    let data = generate(&cfg).unwrap();
    assert_eq!(
        (data.dim, data.steps, data.train.len(), data.test.len()),
        (2, 200, 5, 1)
    );
    assert!(data.name.starts_with("csv:"));
    assert!(
        data.goal_positions.is_empty(),
        "the goals of recordings are unknown"
    );
    for t in data.train.iter().chain(&data.test) {
        let gt = t.truth.as_ref().unwrap();
        assert_eq!(t.values.len(), 400);
        assert!([1, 3, 5].contains(&gt.skills.len()));
        assert!(gt.boundaries.iter().all(|&b| b > 0 && b < 199));
    }
    let DataSource::Csv(csv) = &mut cfg.source else {
        unreachable!()
    };
    (
        csv.train_trajectories,
        csv.test_trajectories,
        csv.augmentation_std,
    ) = (Some(40), Some(7), 0.05);
    let aug = generate(&cfg).unwrap();
    assert_eq!((aug.train.len(), aug.test.len()), (40, 7));
    assert_ne!(
        aug.train[0].values, aug.train[5].values,
        "copies of one demonstration differ"
    );
    assert_eq!(
        aug.train[0].values[..2],
        data.train[0].values[..2],
        "step 0 is not disturbed"
    );
}

#[test]
fn bad_csv_configs_name_their_field() {
    let field = |edit: &dyn Fn(&mut skid::data::CsvConfig)| {
        let mut cfg = DataConfig::recordings(example().to_str().unwrap());
        let DataSource::Csv(c) = &mut cfg.source else {
            unreachable!()
        };
        edit(c);
        cfg.validate().unwrap_err().field
    };
    assert_eq!(
        field(&|c| c.path = "no/such.csv".into()),
        "data.source.path"
    );
    assert_eq!(
        field(&|c| c.test_fraction = 1.0),
        "data.source.test_fraction"
    );
    assert_eq!(
        field(&|c| c.train_trajectories = Some(0)),
        "data.source.train_trajectories"
    );
    assert_eq!(
        field(&|c| c.augmentation_std = 0.1),
        "data.source.augmentation_std"
    );
}

fn skid(args: &[&str]) -> std::process::Output {
    Command::new(SKID)
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

#[test]
fn train_data_csv_loads_recordings_and_rejects_bad_files_before_work() {
    let out = skid(&[
        "train",
        "--dataset",
        "teaching-2d-standin",
        "--data-csv",
        example().to_str().unwrap(),
        "--print-config",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let cfg: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(cfg["data"]["source"]["kind"], "csv");
    assert_eq!(
        cfg["model"]["n_max"], 5,
        "hyperparameters stay the preset's"
    );
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "demo,t,x,y\na,0,0,0\na,1,1,nan\n").unwrap();
    let outdir = dir.path().join("run");
    let out = skid(&[
        "train",
        "--data-csv",
        bad.to_str().unwrap(),
        "--out",
        outdir.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("row 3, column 4 (`y`): `nan` is not a finite number"),
        "{err}"
    );
    assert!(
        !outdir.exists(),
        "nothing was written before the file was checked"
    );
}

#[test]
fn a_spec_switches_its_data_to_recordings() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("recorded.yaml");
    let yaml = format!("dataset: teaching-2d-standin\nseeds: 2\ndata:\n  source:\n    kind: csv\n    path: {}\n    train_trajectories: 100\n    augmentation_std: 0.02\n", example().display());
    std::fs::write(&spec, yaml).unwrap();
    let plan = skid::harness::load_plan(&spec, &Default::default()).unwrap();
    assert_eq!(plan.jobs.len(), 2);
    let DataSource::Csv(c) = &plan.jobs[0].config.data.source else {
        panic!("not csv")
    };
    assert_eq!(
        (c.train_trajectories, c.augmentation_std, c.test_fraction),
        (Some(100), 0.02, 0.1)
    );
    std::fs::write(
        &spec,
        "dataset: teaching-2d-standin\nseeds: 1\ndata:\n  source:\n    kind: csv\n    pth: x.csv\n",
    )
    .unwrap();
    let msg = skid::harness::load_plan(&spec, &Default::default())
        .unwrap_err()
        .to_string();
    assert!(msg.contains("data.source") && msg.contains("pth"), "{msg}");
}
