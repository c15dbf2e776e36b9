//! A researcher's path end to end (README, "Your own recordings"): train briefly
//! on the example recordings, segment held-out demonstrations and long takes,
//! compose skills into a path, print the library; and bad input refused before
//! anything is written.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

fn skid(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_skid"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .expect("skid runs")
}

fn text(o: &[u8]) -> String {
    String::from_utf8_lossy(o).into_owned()
}

fn ok(args: &[&str]) -> String {
    let o = skid(args);
    assert!(o.status.success(), "{args:?}: {}", text(&o.stderr));
    text(&o.stdout)
}

fn data(name: &str) -> String {
    format!("experiments/data/teaching-2d-standin-{name}.csv")
}

/// One briefly trained run shared by the tests (the example file, augmented).
fn run_dir() -> &'static Path {
    static RUN: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    let (_, dir) = RUN.get_or_init(|| {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("run");
        ok(&[
            "train",
            "--dataset",
            "teaching-2d-standin",
            "--data-csv",
            &data("example"),
            "--augment",
            "200",
            "--augmentation-std",
            "0.02",
            "--iterations",
            "40",
            "--eval-every",
            "20",
            "--out",
            dir.to_str().unwrap(),
        ]);
        (tmp, dir)
    });
    dir
}

/// A CSV file's rows as maps from column name to field.
fn rows(path: &Path) -> Vec<std::collections::HashMap<String, String>> {
    let t = std::fs::read_to_string(path).unwrap();
    let mut lines = t.lines();
    let head: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines
        .map(|l| {
            head.iter()
                .cloned()
                .zip(l.split(',').map(String::from))
                .collect()
        })
        .collect()
}

fn num(r: &std::collections::HashMap<String, String>, k: &str) -> f64 {
    r[k].parse().unwrap_or_else(|_| panic!("{k} = {}", r[k]))
}

/// Each demonstration's (first, last) sample time and sample count in a recordings file.
fn spans(file: &str) -> Vec<(String, f64, f64, usize)> {
    let mut out: Vec<(String, f64, f64, usize)> = Vec::new();
    for r in rows(&Path::new(env!("CARGO_MANIFEST_DIR")).join(file)) {
        let t = num(&r, "t");
        match out.last_mut() {
            Some(last) if last.0 == r["demo"] => {
                last.2 = t;
                last.3 += 1;
            }
            _ => out.push((r["demo"].clone(), t, t, 1)),
        }
    }
    out
}

/// Segments `file` into a fresh folder and checks every output against it:
/// segments cover each demonstration without gaps or overlaps, in its times.
/// Returns the highest window index (0: nothing was streamed).
fn segment_and_check(file: &str) -> usize {
    let out = tempfile::tempdir().unwrap();
    let o = out.path().join("seg");
    ok(&[
        "segment",
        "--run",
        run_dir().to_str().unwrap(),
        "--data-csv",
        file,
        "--out",
        o.to_str().unwrap(),
    ]);
    for f in ["segments.csv", "labels.csv", "metrics.json", "segments.png"] {
        assert!(o.join(f).is_file(), "{f} written");
    }
    let segs = rows(&o.join("segments.csv"));
    let spans = spans(file);
    let mut windows = 0;
    for (demo, t0, t1, _) in &spans {
        let mine: Vec<_> = segs.iter().filter(|r| &r["demo"] == demo).collect();
        assert!(!mine.is_empty(), "{demo} has segments");
        assert_eq!(
            num(mine[0], "start"),
            *t0,
            "{demo} starts at its first sample"
        );
        assert_eq!(
            num(mine[mine.len() - 1], "end"),
            *t1,
            "{demo} ends at its last sample"
        );
        for w in mine.windows(2) {
            assert_eq!(
                num(w[0], "end"),
                num(w[1], "start"),
                "{demo}: no gap, no overlap"
            );
            assert!(
                num(w[0], "start") < num(w[0], "end"),
                "{demo}: segments move forward"
            );
        }
        for r in &mine {
            let k = num(r, "skill");
            assert!((1.0..=12.0).contains(&k), "skills numbered 1..=S");
            assert!(num(r, "log_likelihood").is_finite());
            windows = windows.max(num(r, "window") as usize);
        }
    }
    let labels = rows(&o.join("labels.csv"));
    assert_eq!(
        labels.len(),
        spans.iter().map(|s| s.3).sum::<usize>(),
        "a label per sample"
    );
    let metrics: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(o.join("metrics.json")).unwrap()).unwrap();
    let acc = metrics["label_accuracy"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&acc));
    assert_eq!(
        metrics["demonstrations"].as_u64().unwrap() as usize,
        spans.len()
    );
    windows
}

#[test]
fn held_out_demonstrations_are_segmented_in_their_own_times() {
    segment_and_check(&data("heldout"));
}

#[test]
fn long_takes_are_streamed_and_stitched_without_gaps_or_overlaps() {
    let windows = segment_and_check(&data("take"));
    // A take lasts about 33 s, several times the median training demonstration.
    assert!(
        windows >= 2,
        "the takes were segmented in {} windows",
        windows + 1
    );
}

#[test]
fn skills_compose_into_a_path_at_the_rate_asked_with_its_jumps() {
    let out = tempfile::tempdir().unwrap();
    let path = out.path().join("path.csv");
    let png = out.path().join("path.png");
    let stdout = ok(&[
        "compose",
        "--run",
        run_dir().to_str().unwrap(),
        "--skills",
        "3,1,4",
        "--rate",
        "50",
        "--seconds-per-skill",
        "1.5",
        "--start",
        "0.5,-0.25",
        "--out",
        path.to_str().unwrap(),
        "--png",
        png.to_str().unwrap(),
    ]);
    let samples = rows(&path);
    assert_eq!(samples.len(), 3 * 75, "3 skills of 1.5 s at 50 Hz");
    assert_eq!(
        samples[0]
            .keys()
            .filter(|k| ["x", "y"].contains(&k.as_str()))
            .count(),
        2,
        "the training file's dimension names"
    );
    assert_eq!((num(&samples[0], "x"), num(&samples[0], "y")), (0.5, -0.25));
    let dt = num(&samples[1], "t") - num(&samples[0], "t");
    assert!((dt - 0.02).abs() < 1e-9);
    let seq: Vec<f64> = [0, 75, 150]
        .iter()
        .map(|&j| num(&samples[j], "skill"))
        .collect();
    assert_eq!(seq, vec![3.0, 1.0, 4.0]);
    let jumps = rows(&out.path().join("path-jumps.csv"));
    assert_eq!(jumps.len(), 2);
    assert!(stdout.contains("skill 3 -> 1: jump"), "{stdout}");
    assert!(png.is_file());
}

#[test]
fn the_library_is_printed_one_row_per_skill_and_drawn() {
    let out = tempfile::tempdir().unwrap();
    let png = out.path().join("library.png");
    let csv = out.path().join("library.csv");
    let stdout = ok(&[
        "library",
        "--run",
        run_dir().to_str().unwrap(),
        "--png",
        png.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(stdout.starts_with("skill  start"), "{stdout}");
    assert_eq!(rows(&csv).len(), 12, "teaching preset: S = 12");
    let share: f64 = rows(&csv).iter().map(|r| num(r, "time_share")).sum();
    assert!((share - 1.0).abs() < 1e-9, "time shares sum to 1: {share}");
    assert!(png.is_file());
}

fn args(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

/// `args` fail with `needle` in the message and `out` is not created.
fn refused(args: &[&str], needle: &str, out: &Path) {
    let o = skid(args);
    assert!(!o.status.success(), "{args:?} should fail");
    let msg = text(&o.stderr);
    assert!(
        msg.contains(needle),
        "{args:?}: expected `{needle}` in: {msg}"
    );
    assert!(!out.exists(), "{args:?} wrote {}", out.display());
}

/// Issue 18: a SKID run trained on cuts of recordings with ground truth scores
/// the whole recordings when it finishes (`summary.json` `whole`, `whole/`),
/// and `skid segment` on the same file says exactly the same.
#[test]
fn a_run_trained_on_cuts_scores_the_whole_recordings_as_skid_segment_does() {
    let tmp = tempfile::tempdir().unwrap();
    let printed = ok(&["train", "--dataset", "mocap6", "--print-config"]);
    let mut cfg: serde_json::Value = serde_json::from_str(&printed).unwrap();
    let source = &mut cfg["data"]["source"];
    source["path"] = data("take").into();
    source["train_trajectories"] = 120.into();
    source["cuts"] =
        serde_json::json!({"count": 60, "test_count": 20, "length": [4.0, 8.0], "unit": "time"});
    let cfg_path = tmp.path().join("cfg.json");
    std::fs::write(&cfg_path, cfg.to_string()).unwrap();
    let run = tmp.path().join("run");
    ok(&[
        "train",
        "--config",
        cfg_path.to_str().unwrap(),
        "--iterations",
        "20",
        "--eval-every",
        "10",
        "--out",
        run.to_str().unwrap(),
    ]);
    // metrics.json also names each skill's match from 1 (`matched_true_skill`).
    let read = |p: PathBuf| -> serde_json::Value {
        let mut v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap();
        v.as_object_mut().unwrap().remove("matched_true_skill");
        v
    };
    let summary = read(run.join("summary.json"));
    assert_eq!(summary["whole"], read(run.join("whole/metrics.json")));
    assert_eq!(summary["whole"]["segments_true"], 30);
    let seg = tmp.path().join("seg");
    ok(&[
        "segment",
        "--run",
        run.to_str().unwrap(),
        "--data-csv",
        &data("take"),
        "--out",
        seg.to_str().unwrap(),
    ]);
    assert_eq!(summary["whole"], read(seg.join("metrics.json")));
    assert_eq!(
        std::fs::read_to_string(run.join("whole/labels.csv")).unwrap(),
        std::fs::read_to_string(seg.join("labels.csv")).unwrap()
    );
}

#[test]
fn bad_input_is_refused_before_anything_is_written() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("never");
    let o = out.to_str().unwrap();
    let run = run_dir().to_str().unwrap();
    let heldout = data("heldout");
    let seg = |run: &str, csv: &str| {
        vec!["segment", "--run", run, "--data-csv", csv, "--out", o]
            .into_iter()
            .map(String::from)
            .collect::<Vec<_>>()
    };

    let empty = tmp.path().join("empty-run");
    std::fs::create_dir(&empty).unwrap();
    refused(
        &args(&seg(empty.to_str().unwrap(), &heldout)),
        "not a run folder",
        &out,
    );

    let corrupt = tmp.path().join("corrupt-run");
    std::fs::create_dir(&corrupt).unwrap();
    std::fs::copy(run_dir().join("summary.json"), corrupt.join("summary.json")).unwrap();
    std::fs::write(corrupt.join("params.safetensors"), b"not tensors").unwrap();
    refused(
        &args(&seg(corrupt.to_str().unwrap(), &heldout)),
        "parameters cannot be read",
        &out,
    );

    let three_d = tmp.path().join("3d.csv");
    std::fs::write(&three_d, "demo,t,x,y,z\na,0,0,0,0\na,1,1,1,1\n").unwrap();
    refused(
        &args(&seg(run, three_d.to_str().unwrap())),
        "3 dimension(s) but the run was trained on 2",
        &out,
    );

    let empty_csv = tmp.path().join("empty.csv");
    std::fs::write(&empty_csv, "").unwrap();
    refused(
        &args(&seg(run, empty_csv.to_str().unwrap())),
        "the file is empty",
        &out,
    );

    let mut short = seg(run, &heldout);
    short.extend(["--window".into(), "0.01".into()]);
    refused(&args(&short), "shorter than one skill", &out);

    let path = tmp.path().join("never.csv");
    let p = path.to_str().unwrap();
    refused(
        &["compose", "--run", run, "--skills", "2,13", "--out", p],
        "skill 13 is not in the library: its 12 skills are numbered 1 to 12",
        &path,
    );
    refused(
        &["compose", "--run", run, "--skills", "0", "--out", p],
        "skill 0 is not in the library",
        &path,
    );
    refused(
        &[
            "compose", "--run", run, "--skills", "1", "--start", "1,2,3", "--out", p,
        ],
        "--start",
        &path,
    );
}
