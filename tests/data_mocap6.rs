//! The mocap6 conversion (issue 18, "The data"): the committed CSV holds the 6 CMU
//! sequences of bnpy's copy frame for frame, with 38 segments of 12 exercises.
//!
//! The checks of the committed file need nothing outside the repository. When
//! bnpy's original files are present (`../shared/data/mocap6/` beside the
//! repository, or `$SKID_MOCAP6_SRC`), their SHA-256 sums and every value are
//! checked against the committed file too; without them that part says so and
//! is skipped (a clean clone in CI has no `../shared`).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use sha2::{Digest, Sha256};
use skid::data::recordings::load_csv;
use skid::data::{generate, DataConfig, DataSource};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// SHA-256 of the committed conversion (`scripts/convert_mocap6.py` writes it).
const CONVERTED_SHA256: &str = "cb74e27c0cadf3a143de37013998cb235791eda6eec4922233d523813d2e48bd";
/// SHA-256 of bnpy's files at commit ffc2242427451aa6a61dcac1473c47577a5ade6f.
const SENSOR_SHA256: &str = "d5c3feaa8898dd673ddca1878afef25fde9b0c5fa628c0dc8abbb7834a617568";
const ACTIONS_SHA256: &str = "7dc8c35237ccc3b45d86ce976f5a38edddedc1fd88eab3957832e0a9be8410d8";

/// Exercise name → skill id, as `scripts/convert_mocap6.py` and docs/data.md
/// say; the figure names them from the same list.
const SKILLS: [&str; 12] = skid::figures::mocap6::EXERCISES;

/// bnpy's sequences in order: CMU trial and number of frames.
const SEQUENCES: [(&str, usize); 6] = [
    ("13_29", 382),
    ("13_30", 205),
    ("13_31", 251),
    ("14_06", 446),
    ("14_14", 387),
    ("14_20", 387),
];

fn converted() -> PathBuf {
    Path::new(ROOT).join("experiments/data/mocap6/mocap6.csv")
}

fn sha256(path: &Path) -> String {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    format!("{:x}", Sha256::digest(bytes))
}

/// bnpy's folder, if it is on this machine.
fn original() -> Option<PathBuf> {
    let candidates = [
        std::env::var_os("SKID_MOCAP6_SRC").map(PathBuf::from),
        Some(Path::new(ROOT).join("../shared/data/mocap6")),
        Some(Path::new(ROOT).join("../../shared/data/mocap6")),
    ];
    candidates
        .into_iter()
        .flatten()
        .find(|p| p.join("sensor_data_per_tstep.csv").is_file())
}

#[test]
fn the_committed_file_holds_six_sequences_38_segments_12_exercises() {
    assert_eq!(sha256(&converted()), CONVERTED_SHA256, "the committed mocap6.csv changed: rerun scripts/convert_mocap6.py and update the sum only if the change is intended");
    let loaded = load_csv(&converted()).unwrap();
    let got: Vec<(&str, usize)> = loaded
        .iter()
        .map(|l| (l.recording.id.as_str(), l.recording.times.len()))
        .collect();
    assert_eq!(got, SEQUENCES);
    assert_eq!(got.iter().map(|g| g.1).sum::<usize>(), 2_058);
    let mut segments = 0;
    let mut skills = BTreeSet::new();
    for l in &loaded {
        let r = &l.recording;
        assert_eq!(r.dim, 12);
        // 10 frames per second from t = 0.
        for (j, &t) in r.times.iter().enumerate() {
            assert!(
                (t - j as f64 / 10.0).abs() < 1e-9,
                "{} frame {j}: t = {t}",
                r.id
            );
        }
        let truth = r.truth.as_ref().expect("ground truth columns");
        assert!((5..=8).contains(&truth.skills.len()), "{}", r.id);
        segments += truth.skills.len();
        skills.extend(truth.skills.iter().copied());
    }
    assert_eq!(segments, 38);
    assert_eq!(skills, (0..12).collect());
}

#[test]
fn the_committed_file_matches_bnpys_files_value_for_value() {
    let Some(src) = original() else {
        eprintln!("SKIPPED: bnpy's mocap6 files are not at ../shared/data/mocap6 (or $SKID_MOCAP6_SRC); only the committed file was checked");
        return;
    };
    assert_eq!(
        sha256(&src.join("sensor_data_per_tstep.csv")),
        SENSOR_SHA256
    );
    assert_eq!(sha256(&src.join("actions_per_tstep.csv")), ACTIONS_SHA256);
    let read = |name: &str| std::fs::read_to_string(src.join(name)).unwrap();
    let (sensor, actions, ours) = (
        read("sensor_data_per_tstep.csv"),
        read("actions_per_tstep.csv"),
        std::fs::read_to_string(converted()).unwrap(),
    );
    let split = |text: &str| -> Vec<Vec<String>> {
        text.lines()
            .map(|l| l.split(',').map(str::to_string).collect())
            .collect()
    };
    let (sensor, actions, ours) = (split(&sensor), split(&actions), split(&ours));
    assert_eq!(sensor[0][2..], ours[0][2..14], "channel names");
    assert_eq!(
        (sensor.len(), actions.len(), ours.len()),
        (2_059, 2_059, 2_059)
    );
    let (mut segment, mut previous) = (0usize, None::<(String, String)>);
    for ((s, a), o) in sensor.iter().zip(&actions).zip(&ours).skip(1) {
        let seq: usize = s[0].parse().unwrap();
        assert_eq!(o[0], SEQUENCES[seq].0, "frame {s:?}");
        assert_eq!(o[1], format!("{:.1}", s[1].parse::<f64>().unwrap() / 10.0));
        // Every channel value is the original text, unchanged.
        assert_eq!(o[2..14], s[2..14], "frame {s:?}");
        assert_eq!(a[..2], s[..2]);
        match &previous {
            Some((q, act)) if *q == s[0] => segment += usize::from(*act != a[2]),
            _ => segment = 0,
        }
        previous = Some((s[0].clone(), a[2].clone()));
        assert_eq!(o[14], segment.to_string(), "segment of frame {s:?}");
        let skill = SKILLS.iter().position(|&n| n == a[2]).unwrap();
        assert_eq!(o[15], skill.to_string(), "skill of frame {s:?}");
    }
}

#[test]
fn the_mocap6_preset_cuts_all_six_sequences_for_training_and_testing() {
    // The preset's path is relative to the repository root, where cargo runs tests.
    let cfg = DataConfig::preset("mocap6").unwrap();
    let DataSource::Csv(csv) = &cfg.source else {
        panic!("mocap6 is recordings")
    };
    let cuts = csv.cuts.as_ref().unwrap();
    let data = generate(&cfg).unwrap();
    assert_eq!((data.dim, data.steps), (12, 200));
    assert_eq!(data.train.len(), 10_000);
    assert_eq!(data.test.len(), cuts.test_count.unwrap());
    assert_eq!((data.true_skills, data.task_skills.len()), (12, 12));
    // The streaming window: the median cut lasts about the middle of [5, 10] s.
    let median = data.demo_duration.unwrap();
    assert!((7.0..=8.0).contains(&median), "{median}");
    let segments = |t: &skid::data::Trajectory| t.truth.as_ref().unwrap().skills.len();
    assert!(data.train.iter().all(|t| (1..=5).contains(&segments(t))));
    assert!(data.test.iter().any(|t| segments(t) >= 3));
}

#[test]
fn the_mocap6_spec_plans_ten_seeds_of_the_preset() {
    let spec = Path::new(ROOT).join("experiments/mocap6.yaml");
    let plan = skid::harness::load_plan(&spec, &Default::default()).unwrap();
    assert_eq!(plan.jobs.len(), 10);
    let preset = skid::config::RunConfig::preset("mocap6").unwrap();
    for job in &plan.jobs {
        let c = &job.config;
        assert_eq!((&c.data, &c.model), (&preset.data, &preset.model));
        assert_eq!((c.train.ema, c.train.restarts.candidates), (0.998, 5));
    }
    let ids: BTreeSet<&str> = plan.jobs.iter().map(|j| j.id.as_str()).collect();
    assert_eq!(ids.len(), 10);
}
