use std::fs;

use super::*;
use crate::harness::executor::fake::Fake;
use crate::harness::run::{run_plan, Settings};
use crate::harness::{PlanOptions, Shard, Spec};

const SPEC: &str = "dataset: synthetic-1d\nseeds: 2\ntrain: {iterations: 120, eval_every: 40}\nsweep:\n  model.skills: [6, 4]\n";

fn plan(opts: &PlanOptions) -> Plan {
    Plan::new(
        &Spec::parse(Path::new("exp.yaml"), SPEC.as_bytes()).unwrap(),
        opts,
    )
    .unwrap()
}

fn run(layout: &Layout, opts: &PlanOptions) {
    let r = run_plan(
        &plan(opts),
        layout,
        &Fake::default(),
        &Settings {
            threads: 2,
            show_progress: false,
        },
    )
    .unwrap();
    assert!(r.failed.is_empty());
}

fn u64s(df: &DataFrame, col: &str) -> Vec<u64> {
    df.column(col)
        .unwrap()
        .u64()
        .unwrap()
        .into_no_null_iter()
        .collect()
}

#[test]
fn collect_gives_one_row_per_job_and_per_eval_step_sorted_by_sweep_and_seed() {
    let dir = tempfile::tempdir().unwrap();
    let layout = Layout::new(&dir.path().join("results"), None);
    run(&layout, &PlanOptions::default());
    let t = collect(&plan(&PlanOptions::default()), &layout).unwrap();
    let names: Vec<String> = t
        .runs
        .get_column_names()
        .iter()
        .map(|n| n.to_string())
        .collect();
    assert_eq!(names[..4], ["job_id", "seed_index", "seed", "model.skills"]);
    assert!(
        names.contains(&"final.test_ll".to_string())
            && names.contains(&"best.missed_skills".to_string()),
        "{names:?}"
    );
    assert_eq!(u64s(&t.runs, "model.skills"), [4, 4, 6, 6]);
    assert_eq!(u64s(&t.runs, "seed_index"), [0, 1, 0, 1]);
    assert_eq!(t.curves.height(), 4 * 3);
    let its: Vec<i64> = t
        .curves
        .column("iteration")
        .unwrap()
        .i64()
        .unwrap()
        .into_no_null_iter()
        .collect();
    assert_eq!(its[..6], [40, 80, 120, 40, 80, 120]);
    assert_eq!(u64s(&t.curves, "model.skills")[..6], [4; 6]);
    assert!(t.missing.is_empty());
}

#[test]
fn written_tables_are_reproducible_and_hashed() {
    let dir = tempfile::tempdir().unwrap();
    let layout = Layout::new(&dir.path().join("results"), None);
    run(&layout, &PlanOptions::default());
    let p = plan(&PlanOptions::default());
    let paths = write_tables(&collect(&p, &layout).unwrap(), "exp", &layout).unwrap();
    let first: Vec<Vec<u8>> = paths.iter().map(|p| fs::read(p).unwrap()).collect();
    write_tables(&collect(&p, &layout).unwrap(), "exp", &layout).unwrap();
    assert_eq!(
        first,
        paths
            .iter()
            .map(|p| fs::read(p).unwrap())
            .collect::<Vec<_>>()
    );
    assert!(hashes::verify(&layout.results).unwrap().passed());
    let runs = read_csv(&paths[0]).unwrap();
    assert_eq!(runs.height(), 4);
}

#[test]
fn unfinished_jobs_are_left_out_and_listed() {
    let dir = tempfile::tempdir().unwrap();
    let layout = Layout::new(&dir.path().join("results"), None);
    run(
        &layout,
        &PlanOptions {
            shard: Some(Shard { index: 1, count: 2 }),
            ..Default::default()
        },
    );
    let t = collect(&plan(&PlanOptions::default()), &layout).unwrap();
    assert_eq!((t.runs.height(), t.missing.len()), (2, 2));
}

#[test]
fn shards_merged_from_two_folders_collect_like_one_full_run() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b, full) = (
        Layout::new(&dir.path().join("a"), None),
        Layout::new(&dir.path().join("b"), None),
        Layout::new(&dir.path().join("full"), None),
    );
    run(
        &a,
        &PlanOptions {
            shard: Some(Shard { index: 1, count: 2 }),
            ..Default::default()
        },
    );
    run(
        &b,
        &PlanOptions {
            shard: Some(Shard { index: 2, count: 2 }),
            ..Default::default()
        },
    );
    run(&full, &PlanOptions::default());
    let p = plan(&PlanOptions::default());
    let m = merge_from(&p, &a, std::slice::from_ref(&b.results)).unwrap();
    assert_eq!((m.copied.len(), m.conflicts.len()), (2, 0));
    let merged = csv_bytes(&collect(&p, &a).unwrap().curves).unwrap();
    assert_eq!(
        merged,
        csv_bytes(&collect(&p, &full).unwrap().curves).unwrap()
    );
    assert!(hashes::verify(&a.results).unwrap().passed());
}

#[test]
fn a_tampered_job_is_not_merged() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (
        Layout::new(&dir.path().join("a"), None),
        Layout::new(&dir.path().join("b"), None),
    );
    run(&b, &PlanOptions::default());
    let p = plan(&PlanOptions::default());
    let victim = b.job_dir(&p.jobs[1]).join("summary.json");
    fs::write(&victim, "{}").unwrap();
    let e = merge_from(&p, &a, std::slice::from_ref(&b.results))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("summary.json differs from its SHA256SUMS"),
        "{e}"
    );
}

#[test]
fn bands_give_linear_quantiles_per_group() {
    let df = DataFrame::new(
        7,
        vec![
            Column::new("iteration".into(), [10i64, 10, 10, 10, 10, 20, 20]),
            Column::new("test_ll".into(), [5.0, 1.0, 4.0, 2.0, 3.0, -1.0, 1.0]),
        ],
    )
    .unwrap();
    let b = bands(&df, &["iteration"], "test_ll", &BAND_QUANTILES).unwrap();
    let col = |n: &str| {
        b.column(n)
            .unwrap()
            .f64()
            .unwrap()
            .into_no_null_iter()
            .collect::<Vec<f64>>()
    };
    assert_eq!(col("test_ll_q50"), [3.0, 0.0]);
    assert_eq!(col("test_ll_q25"), [2.0, -0.5]);
    assert!(
        (col("test_ll_q05")[0] - 1.2).abs() < 1e-12 && (col("test_ll_q95")[0] - 4.8).abs() < 1e-12
    );
    assert_eq!(b.get_column_names().len(), 1 + 5);
}

#[test]
fn curves_stack_with_integer_columns_widened_to_floats_where_jobs_disagree() {
    let a = DataFrame::new(
        2,
        vec![
            Column::new("iteration".into(), [1i64, 2]),
            Column::new("missed".into(), [3i64, 2]),
        ],
    )
    .unwrap();
    let b = DataFrame::new(
        1,
        vec![
            Column::new("iteration".into(), [1i64]),
            Column::new("missed".into(), [0.5f64]),
        ],
    )
    .unwrap();
    let s = stack(vec![(a.clone(), "a.csv".into()), (b, "b.csv".into())]).unwrap();
    assert_eq!(s.dtypes(), [DataType::Int64, DataType::Float64]);
    assert_eq!(
        s.column("missed")
            .unwrap()
            .f64()
            .unwrap()
            .into_no_null_iter()
            .collect::<Vec<_>>(),
        [3.0, 2.0, 0.5]
    );
    let c = DataFrame::new(1, vec![Column::new("iteration".into(), [1i64])]).unwrap();
    let e = stack(vec![(a, "a.csv".into()), (c, "c/curve.csv".into())])
        .unwrap_err()
        .to_string();
    assert!(e.contains("c/curve.csv has the columns"), "{e}");
}

#[test]
fn a_truncated_csv_stops_collect_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let layout = Layout::new(&dir.path().join("results"), None);
    run(&layout, &PlanOptions::default());
    let p = plan(&PlanOptions::default());
    let victim = layout.job_dir(&p.jobs[1]).join("curve.csv");
    let text = fs::read(&victim).unwrap();
    fs::write(&victim, &text[..text.len() / 2]).unwrap();
    let e = format!("{:#}", collect(&p, &layout).err().expect("refused"));
    assert!(
        e.contains(&format!(
            "{}: differs from SHA256SUMS (truncated or changed)",
            victim.display()
        )) && e.contains("nothing was collected"),
        "{e}"
    );
    assert!(!layout.spec_dir("exp").join(RUNS_FILE).exists());
}

#[test]
fn failed_and_interrupted_jobs_are_counted_and_never_collected() {
    use crate::harness::status::{JobStatus, State};
    let dir = tempfile::tempdir().unwrap();
    let layout = Layout::new(&dir.path().join("results"), None);
    let p = plan(&PlanOptions::default());
    let stop = Fake {
        checkpoint_every: 20,
        interrupt_at: Some(60),
        ..Default::default()
    };
    let settings = Settings {
        threads: 1,
        show_progress: false,
    };
    // One job finishes, the next is interrupted, the rest never start.
    let first = Plan {
        spec: p.spec.clone(),
        jobs: p.jobs[..1].to_vec(),
    };
    run_plan(&first, &layout, &Fake::default(), &settings).unwrap();
    let r = run_plan(&p, &layout, &stop, &settings).unwrap();
    assert_eq!((r.interrupted.len(), r.not_started.len()), (1, 2), "{r:?}");
    // A job that failed (as a NaN guard would) in an earlier run.
    fs::create_dir_all(layout.work_dir(&p.jobs[3])).unwrap();
    JobStatus::new(State::Failed, "the KL_d term became NaN")
        .write(&layout.work_dir(&p.jobs[3]))
        .unwrap();
    let t = collect(&p, &layout).unwrap();
    assert_eq!(t.runs.height(), 1);
    assert_eq!(
        count_kinds(&t.unfinished),
        "1 interrupted, 1 not started, 1 failed"
    );
}
