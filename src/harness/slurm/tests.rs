use std::path::Path;

use super::*;

fn manifest(ids: Vec<String>) -> Manifest {
    Manifest {
        spec: "/abs/experiments/smoke.yaml".into(),
        seeds: Some(SeedRange { start: 0, end: 2 }),
        iterations: Some(300),
        checkpoint_every: 100,
        results: "/abs/results".into(),
        scratch: "/abs/scratch/results".into(),
        parallelism: Some(2),
        max_array_size: 1001,
        ids,
    }
}

fn id(n: u8) -> String {
    format!("{n:02x}").repeat(32)
}

#[test]
fn a_manifest_round_trips_through_its_text() {
    let m = manifest(vec![id(1), id(2)]);
    let text = m.render();
    assert!(text.starts_with("# skid slurm manifest v1\n# spec: /abs/experiments/smoke.yaml\n"));
    assert!(text.ends_with(&format!("{}\n{}\n", id(1), id(2))));
    assert_eq!(Manifest::parse(&text).unwrap(), m);
    let bare = Manifest {
        seeds: None,
        iterations: None,
        parallelism: None,
        ..m
    };
    assert_eq!(Manifest::parse(&bare.render()).unwrap(), bare);
}

#[test]
fn a_bad_manifest_names_its_line_and_problem() {
    let good = manifest(vec![id(1)]).render();
    let cases = [
        (
            good.replace("# skid slurm manifest v1", "# something"),
            "line 1: expected `# skid slurm manifest v1`",
        ),
        (
            good.replace(&id(1), "abc"),
            "line 10: `abc` is not a job id",
        ),
        (
            good.replace("# iterations: 300\n", ""),
            "the header line `# iterations: ...` is missing",
        ),
        (
            good.replace("checkpoint-every: 100", "checkpoint-every: often"),
            "line 5: `checkpoint-every`: `often` is not a non-negative integer",
        ),
        (
            good.replace("# seeds: 0..2", "# seeds: 2..0"),
            "line 3: `seeds`: `2..0`",
        ),
    ];
    for (text, want) in cases {
        let e = format!("{:#}", Manifest::parse(&text).unwrap_err());
        assert!(e.contains(want), "{e}\nwanted: {want}");
    }
}

#[test]
fn a_plan_larger_than_max_array_size_splits_into_arrays_with_offsets() {
    let all: Vec<usize> = (0..2500).collect();
    let a = arrays(&all, 1001);
    assert_eq!(
        a.iter().map(|a| a.offset).collect::<Vec<_>>(),
        [0, 1001, 2002]
    );
    assert_eq!(a[0].spec(Some(8)), "0-1000%8");
    assert_eq!(a[1].spec(Some(8)), "0-1000%8");
    assert_eq!(a[2].spec(None), "0-497");
    let total: usize = a.iter().map(|a| a.tasks.len()).sum();
    assert_eq!(total, 2500);
    assert!(a.iter().all(|a| a.tasks.iter().all(|&t| t < 1001)));
}

#[test]
fn a_resubmission_names_only_the_missing_indices() {
    let a = arrays(&[6, 1, 4, 5, 1003], 1001);
    assert_eq!(
        a,
        [
            Array {
                offset: 0,
                tasks: vec![1, 4, 5, 6]
            },
            Array {
                offset: 1001,
                tasks: vec![2]
            }
        ]
    );
    assert_eq!(a[0].spec(Some(2)), "1,4-6%2");
    assert_eq!(
        a[1].sbatch(Some(2), Path::new("/p/it's/job.sh")),
        r"sbatch --array=2%2 --export=ALL,SKID_ARRAY_OFFSET=1001 '/p/it'\''s/job.sh'"
    );
    assert!(arrays(&[], 1001).is_empty());
}

#[test]
fn max_array_size_is_read_from_scontrol_show_config() {
    let config = "Configuration data as of 2024-01-01T00:00:00\nMailProg                = /bin/mail\nMaxArraySize            = 1001\nMaxJobCount             = 10000\n";
    assert_eq!(parse_max_array_size(config), Some(1001));
    assert_eq!(parse_max_array_size("MaxJobCount = 5\n"), None);
}

#[test]
fn the_batch_script_throttles_requeues_signals_and_logs_per_job() {
    let m = manifest(vec![id(1), id(2), id(3)]);
    let files = PlanFiles::in_dir(Path::new("/abs/plan"));
    let b = BatchOptions {
        partition: Some("gpu".into()),
        time: Some("1:00:00".into()),
        cpus_per_task: 1,
        skid: "/abs/target/release/skid".into(),
    };
    let s = batch_script(&m, "smoke", &b, &files);
    for want in [
        "#SBATCH --job-name=skid-smoke\n",
        "#SBATCH --array=0-2%2\n",
        "#SBATCH --cpus-per-task=1\n",
        "#SBATCH --partition=gpu\n",
        "#SBATCH --time=1:00:00\n",
        "#SBATCH --output=/abs/plan/logs/slurm-%A_%a.out\n",
        "#SBATCH --signal=B:USR1@60\n",
        "#SBATCH --requeue\n",
        "index=$(( ${SKID_ARRAY_OFFSET:-0} + SLURM_ARRAY_TASK_ID ))",
        "exec >>'/abs/plan/logs'/\"$id.log\" 2>&1",
        "exec '/abs/target/release/skid' run-one \"$manifest\" --index \"$index\"",
    ] {
        assert!(s.contains(want), "missing {want:?} in\n{s}");
    }
}

#[test]
fn run_one_rejects_an_index_out_of_range_and_a_changed_spec() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("tiny.yaml");
    fs::write(&spec, "dataset: synthetic-1d\nseeds: 2\n").unwrap();
    let plan = Plan::new(&Spec::load(&spec).unwrap(), &PlanOptions::default()).unwrap();
    let mut m = Manifest {
        spec: spec.clone(),
        seeds: None,
        iterations: None,
        ..manifest(plan.jobs.iter().map(|j| j.id.clone()).collect())
    };
    assert_eq!(m.job(1).unwrap().id, plan.jobs[1].id);
    let e = m.job(2).unwrap_err().to_string();
    assert!(
        e.contains("--index 2 is out of range: the manifest lists 2 job(s)"),
        "{e}"
    );
    m.ids[0] = id(7);
    let e = m.job(0).unwrap_err().to_string();
    assert!(
        e.contains(&format!("job {} (index 0) is not in the plan of", id(7)))
            && e.contains("the spec changed"),
        "{e}"
    );
}

#[test]
fn missing_tasks_are_told_apart_by_their_logs() {
    let dir = tempfile::tempdir().unwrap();
    let mut m = manifest(vec![id(1), id(2), id(3), id(4), id(5)]);
    m.results = dir.path().join("results");
    m.scratch = dir.path().join("scratch");
    let files = PlanFiles::in_dir(&dir.path().join("plan"));
    fs::create_dir_all(&files.logs).unwrap();
    fs::create_dir_all(m.results.join("smoke").join(id(1))).unwrap();
    fs::write(files.log(&id(2)), "== task 5_1\nFAILED  seed 1 (x): boom\n").unwrap();
    fs::write(files.log(&id(3)), "== task 5_2\nerror: gone\n== task 6_0\n").unwrap();
    fs::write(
        files.log(&id(5)),
        "== task 5_4\nerror: creating results/smoke\n",
    )
    .unwrap();
    let got: Vec<(usize, Unfinished)> = missing(&m, "smoke", &files)
        .into_iter()
        .map(|x| (x.index, x.why))
        .collect();
    assert_eq!(
        got,
        [
            (1, Unfinished::Failed),
            (2, Unfinished::Stopped),
            (3, Unfinished::NotStarted),
            (4, Unfinished::Failed)
        ]
    );
}
