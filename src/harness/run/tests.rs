//! The run loop with the fake trainer: skip, fail, resume, workers, concurrency.
use std::path::Path;
use std::sync::atomic::Ordering;

use super::*;
use crate::harness::executor::fake::Fake;
use crate::harness::{Plan, PlanOptions, Spec};

const SPEC: &str = "dataset: synthetic-1d\nseeds: 2\ntrain: {iterations: 120, eval_every: 40}\nsweep:\n  model.skills: [4, 6]\n";

fn plan(text: &str) -> Plan {
    Plan::new(
        &Spec::parse(Path::new("exp.yaml"), text.as_bytes()).unwrap(),
        &PlanOptions::default(),
    )
    .unwrap()
}

fn settings(threads: usize) -> Settings {
    Settings {
        threads,
        show_progress: false,
    }
}

fn fake(checkpoint_every: u64) -> Fake {
    Fake {
        checkpoint_every,
        ..Default::default()
    }
}

/// Every stored file of a results folder with its bytes, for exact comparisons.
fn contents(results: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    for spec in fs::read_dir(results)
        .unwrap()
        .flatten()
        .filter(|e| e.path().is_dir())
    {
        for job in fs::read_dir(spec.path()).unwrap().flatten() {
            for f in fs::read_dir(job.path()).unwrap().flatten() {
                if f.file_name() != "job.yaml" {
                    out.push((
                        f.path()
                            .strip_prefix(results)
                            .unwrap()
                            .display()
                            .to_string(),
                        fs::read(f.path()).unwrap(),
                    ));
                }
            }
        }
    }
    out.push((
        "SHA256SUMS".into(),
        fs::read(results.join("SHA256SUMS")).unwrap(),
    ));
    out.sort();
    out
}

#[test]
fn a_run_finishes_every_job_and_a_rerun_skips_them_all() {
    let dir = tempfile::tempdir().unwrap();
    let layout = Layout::new(&dir.path().join("results"), None);
    let (p, exec) = (plan(SPEC), fake(50));
    let r = run_plan(&p, &layout, &exec, &settings(2)).unwrap();
    assert_eq!((r.ran.len(), r.skipped.len(), r.failed.len()), (4, 0, 0));
    for job in &p.jobs {
        let d = layout.job_dir(job);
        for f in [
            "curve.csv",
            "summary.json",
            "params.safetensors",
            "segments.csv",
            "library.csv",
            "job.yaml",
        ] {
            assert!(d.join(f).is_file(), "{} lacks {f}", d.display());
        }
        let rec = JobRecord::read(&d).unwrap();
        assert_eq!(
            (rec.id.as_str(), rec.config.clone(), rec.resumed),
            (job.id.as_str(), job.config.clone(), false)
        );
    }
    assert!(hashes::verify(&layout.results).unwrap().passed());
    assert!(
        !layout.scratch.join("exp").read_dir().unwrap().any(|_| true),
        "checkpoints and locks are gone"
    );
    let again = run_plan(&p, &layout, &exec, &settings(2)).unwrap();
    assert_eq!((again.ran.len(), again.skipped.len()), (0, 4));
    assert_eq!(exec.calls.load(Ordering::SeqCst), 4, "nothing reran");
}

#[test]
fn a_failed_job_is_reported_with_its_id_and_the_others_finish() {
    let dir = tempfile::tempdir().unwrap();
    let layout = Layout::new(&dir.path().join("results"), None);
    let p = plan(&SPEC.replace("[4, 6]", "[4, 7]"));
    let r = run_plan(&p, &layout, &fake(0), &settings(2)).unwrap();
    assert_eq!((r.ran.len(), r.failed.len()), (2, 2));
    for (id, err) in &r.failed {
        let job = p.jobs.iter().find(|j| &j.id == id).unwrap();
        assert_eq!(job.config.model.skills, 7);
        assert!(
            err.contains(&format!("training job {id}")) && err.contains("S = 7 diverged"),
            "{err}"
        );
        assert!(
            !layout.job_dir(job).exists(),
            "a failed job leaves no finished folder"
        );
    }
    let retry = run_plan(&p, &layout, &fake(0), &settings(2)).unwrap();
    assert_eq!(
        (retry.skipped.len(), retry.failed.len()),
        (2, 2),
        "failed jobs are tried again"
    );
}

#[test]
fn a_crashed_job_resumes_from_its_checkpoint_and_matches_an_uninterrupted_run() {
    let dir = tempfile::tempdir().unwrap();
    let (clean, crashed) = (
        Layout::new(&dir.path().join("clean"), None),
        Layout::new(&dir.path().join("crashed"), None),
    );
    let p = plan(SPEC);
    run_plan(&p, &clean, &fake(25), &settings(2)).unwrap();
    let crash = Fake {
        checkpoint_every: 25,
        crash_at: Some(70),
        ..Default::default()
    };
    let r = run_plan(&p, &crashed, &crash, &settings(2)).unwrap();
    assert_eq!(r.failed.len(), 4);
    assert!(crashed
        .scratch
        .join("exp")
        .join(&p.jobs[0].id)
        .join("ckpt/fake.json")
        .is_file());
    let r = run_plan(&p, &crashed, &fake(25), &settings(1)).unwrap();
    assert_eq!(r.ran.len(), 4);
    assert!(
        JobRecord::read(&crashed.job_dir(&p.jobs[0]))
            .unwrap()
            .resumed
    );
    assert_eq!(contents(&clean.results), contents(&crashed.results));
}

#[test]
fn one_and_two_workers_store_identical_files() {
    let dir = tempfile::tempdir().unwrap();
    let (one, two) = (
        Layout::new(&dir.path().join("one"), None),
        Layout::new(&dir.path().join("two"), None),
    );
    let p = plan(SPEC);
    run_plan(&p, &one, &fake(30), &settings(1)).unwrap();
    run_plan(&p, &two, &fake(30), &settings(2)).unwrap();
    assert_eq!(contents(&one.results), contents(&two.results));
}

#[test]
fn two_concurrent_runs_on_one_folder_run_each_job_once() {
    let dir = tempfile::tempdir().unwrap();
    let layout = Layout::new(&dir.path().join("results"), None);
    let p = plan(&SPEC.replace("seeds: 2", "seeds: 3"));
    let exec = Fake {
        delay: std::time::Duration::from_millis(1),
        ..Default::default()
    };
    let reports: Vec<Report> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..2)
            .map(|_| s.spawn(|| run_plan(&p, &layout, &exec, &settings(2)).unwrap()))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(
        exec.calls.load(Ordering::SeqCst),
        6,
        "each job ran exactly once"
    );
    assert_eq!(reports[0].ran.len() + reports[1].ran.len(), 6);
    assert!(reports
        .iter()
        .all(|r| r.failed.is_empty() && r.ran.len() + r.skipped.len() == 6));
    let v = hashes::verify(&layout.results).unwrap();
    assert!(v.passed() && v.ok == 6 * 4, "{v:?}");
}

#[test]
fn at_most_n_jobs_run_at_once_even_when_jobs_use_their_own_pool() {
    let dir = tempfile::tempdir().unwrap();
    let layout = Layout::new(&dir.path().join("results"), None);
    let p = plan(&SPEC.replace("seeds: 2", "seeds: 4"));
    let exec = Fake {
        delay: std::time::Duration::from_micros(200),
        ..Default::default()
    };
    run_plan(&p, &layout, &exec, &settings(2)).unwrap();
    assert_eq!(exec.calls.load(Ordering::SeqCst), 8);
    assert_eq!(exec.max_running.load(Ordering::SeqCst), 2);
}

#[test]
fn leftover_partial_outputs_of_a_killed_run_are_cleared() {
    let dir = tempfile::tempdir().unwrap();
    let layout = Layout::new(&dir.path().join("results"), Some(&dir.path().join("tmp")));
    let p = plan(SPEC);
    let stale = layout.work_dir(&p.jobs[0]).join("out");
    fs::create_dir_all(&stale).unwrap();
    fs::write(stale.join("stale.csv"), "x\n").unwrap();
    run_plan(&p, &layout, &fake(0), &settings(1)).unwrap();
    assert!(!layout.job_dir(&p.jobs[0]).join("stale.csv").exists());
}

#[test]
fn the_default_scratch_folder_sits_beside_the_results() {
    assert_eq!(
        Layout::new(Path::new("results"), None).scratch,
        Path::new("./scratch/results")
    );
    assert_eq!(
        Layout::new(Path::new("/a/b/res"), None).scratch,
        Path::new("/a/b/scratch/res")
    );
}

#[test]
fn an_interrupted_run_marks_its_jobs_starts_no_more_and_resumes_to_the_same_files() {
    let dir = tempfile::tempdir().unwrap();
    let (clean, stopped) = (
        Layout::new(&dir.path().join("clean"), None),
        Layout::new(&dir.path().join("stopped"), None),
    );
    let p = plan(SPEC);
    run_plan(&p, &clean, &fake(25), &settings(2)).unwrap();
    let stop = Fake {
        checkpoint_every: 25,
        interrupt_at: Some(70),
        ..Default::default()
    };
    let r = run_plan(&p, &stopped, &stop, &settings(2)).unwrap();
    assert!(r.ran.is_empty() && r.failed.is_empty(), "{r:?}");
    assert!(!r.interrupted.is_empty(), "{r:?}");
    assert_eq!(r.interrupted.len() + r.not_started.len(), 4, "{r:?}");
    assert_eq!(
        stop.calls.load(Ordering::SeqCst),
        r.interrupted.len(),
        "no job started after the first interruption"
    );
    for job in p.jobs.iter().filter(|j| r.interrupted.contains(&j.id)) {
        let status = JobStatus::read(&stopped.work_dir(job)).unwrap().unwrap();
        assert_eq!(status.state, State::Interrupted);
        assert!(status.detail.contains("after iteration 70"), "{status:?}");
        assert!(!stopped.job_dir(job).exists());
    }
    let r = run_plan(&p, &stopped, &fake(25), &settings(2)).unwrap();
    assert_eq!(r.ran.len(), 4);
    assert_eq!(contents(&clean.results), contents(&stopped.results));
}

#[test]
fn a_read_only_results_path_fails_before_any_job_starts() {
    let dir = tempfile::tempdir().unwrap();
    // A file where the results folder should be: nothing can be created in it.
    let results = dir.path().join("results");
    fs::write(&results, "not a folder").unwrap();
    let exec = fake(0);
    let e = run_plan(
        &plan(SPEC),
        &Layout::new(&results, None),
        &exec,
        &settings(1),
    )
    .unwrap_err();
    assert!(format!("{e:#}").contains("is not writable"), "{e:#}");
    assert_eq!(exec.calls.load(Ordering::SeqCst), 0, "nothing was trained");
}
