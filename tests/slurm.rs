//! `skid slurm` on a real one-node Slurm cluster: experiments/smoke.yaml as a
//! 3-task array throttled to 2 (`%2`), one task cancelled (`scancel`), one sent
//! the time-limit warning (USR1: it requeues itself) and one requeued
//! (`scontrol requeue`) mid-run, the cancelled one resubmitted with the
//! command `skid collect` prints; then the results must be bit-identical to a
//! local `skid run`, and a second submission must schedule nothing.
//!
//! The cluster is the one `SLURM_CONF` names if `sinfo` answers (`.ci/run`
//! starts one), else one this test starts with tests/slurm/start.sh on port
//! 6917 and stops by process id. If neither works the test prints SKIPPED and
//! why, and passes, unless `SKID_REQUIRE_SLURM=1` (set by `.ci/run`).

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

/// Prints past the test harness's capture (it captures `print!`, not the
/// stderr handle), so `make test` shows the Slurm lines and a SKIPPED reason.
macro_rules! say {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), "slurm test: {}", format!($($t)*));
    }};
}

const SKID: &str = env!("CARGO_BIN_EXE_skid");
const ROOT: &str = env!("CARGO_MANIFEST_DIR");
/// Long enough (about 4 s per job here) that both throttled tasks are caught
/// mid-run after their first checkpoint even when Slurm starts them a scheduling
/// pass apart; at 600 iterations (about 1 s) task 0 could finish before task 1
/// started.
const ITERATIONS: [&str; 2] = ["--iterations", "3000"];
const CHECKPOINT: [&str; 2] = ["--checkpoint-every", "50"];
/// `skid slurm` as the test plans (and plans again): three tasks, two at a time.
const SLURM: [&str; 5] = [
    "slurm",
    "--array-parallelism",
    "2",
    CHECKPOINT[0],
    CHECKPOINT[1],
];

/// A reachable cluster; stopped on drop if this test started it.
struct Cluster {
    conf: PathBuf,
    started: Option<tempfile::TempDir>,
}

impl Drop for Cluster {
    fn drop(&mut self) {
        if let Some(dir) = &self.started {
            let _ = Command::new(format!("{ROOT}/tests/slurm/stop.sh"))
                .arg(dir.path())
                .status();
        }
    }
}

fn sinfo_answers(conf: &Path) -> bool {
    Command::new("sinfo")
        .arg("-h")
        .env("SLURM_CONF", conf)
        .output()
        .is_ok_and(|o| o.status.success())
}

/// The running cluster, or why there is none.
fn cluster() -> Result<Cluster, String> {
    if let Some(conf) = std::env::var_os("SLURM_CONF").map(PathBuf::from) {
        if sinfo_answers(&conf) {
            return Ok(Cluster {
                conf,
                started: None,
            });
        }
    }
    let dir = tempfile::tempdir().map_err(|e| format!("no temporary folder: {e}"))?;
    let out = Command::new(format!("{ROOT}/tests/slurm/start.sh"))
        .arg(dir.path())
        .env("SKID_SLURM_NO_INSTALL", "1")
        .env("SKID_SLURM_PORT", "6917")
        .output()
        .map_err(|e| format!("cannot run tests/slurm/start.sh: {e}"))?;
    let conf = dir.path().join("slurm.conf");
    let cluster = Cluster {
        conf,
        started: Some(dir),
    };
    if out.status.success() {
        Ok(cluster)
    } else {
        let err = String::from_utf8_lossy(&out.stderr);
        Err(err.lines().last().unwrap_or("start.sh failed").to_string())
    }
}

impl Cluster {
    fn cmd(&self, program: &str) -> Command {
        let mut c = Command::new(program);
        c.env("SLURM_CONF", &self.conf).current_dir(ROOT);
        c
    }

    fn skid(&self, args: &[&str], results: &Path) -> Output {
        let smoke = format!("{ROOT}/experiments/smoke.yaml");
        let out = self
            .cmd(SKID)
            .args(&args[..1])
            .arg(smoke)
            .args(&args[1..])
            .args(ITERATIONS)
            .arg("--results")
            .arg(results)
            .output()
            .expect("skid starts");
        assert!(
            out.status.success(),
            "skid {args:?} failed:\n{}",
            text(&out)
        );
        out
    }

    /// Runs a command line that `skid` printed, through sh; returns the Slurm job id.
    fn submit(&self, line: &str) -> String {
        let out = self.cmd("sh").args(["-c", line]).output().unwrap();
        assert!(out.status.success(), "{line} failed:\n{}", text(&out));
        let stdout = String::from_utf8_lossy(&out.stdout);
        stdout
            .trim()
            .strip_prefix("Submitted batch job ")
            .unwrap_or_else(|| panic!("unexpected sbatch output: {stdout}"))
            .to_string()
    }

    fn run(&self, program: &str, args: &[&str]) -> String {
        let out = self.cmd(program).args(args).output().unwrap();
        assert!(out.status.success(), "{program} {args:?}:\n{}", text(&out));
        String::from_utf8_lossy(&out.stdout).into_owned()
    }

    /// `TASK STATE REASON` of each task of array `job` still in the queue.
    fn queue(&self, job: &str) -> Vec<(String, String, String)> {
        self.run("squeue", &["-h", "-j", job, "-o", "%i %T %r"])
            .lines()
            .map(|l| {
                let f: Vec<&str> = l.split_whitespace().collect();
                (f[0].to_string(), f[1].to_string(), f[2..].join(" "))
            })
            .collect()
    }

    fn wait_empty(&self, job: &str, logs: &Path) {
        self.wait_for(
            Duration::from_secs(180),
            &format!("array {job} ends"),
            job,
            logs,
            || self.queue(job).is_empty(),
        );
    }

    /// Polls `done` every 50 ms; past `limit` it fails with what Slurm and the
    /// tasks said, so that a failure on a CI machine can be read off its output.
    fn wait_for(
        &self,
        limit: Duration,
        what: &str,
        job: &str,
        logs: &Path,
        mut done: impl FnMut() -> bool,
    ) {
        let start = Instant::now();
        while !done() {
            if start.elapsed() > limit {
                panic!(
                    "timed out after {limit:?} waiting until {what}\n{}",
                    self.report(job, logs)
                );
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        say!("[{:.1} s until {what}]", start.elapsed().as_secs_f64());
    }

    /// The queue, Slurm's record of array `job`, every task log under `logs`
    /// and the ends of the daemons' logs (for a cluster of tests/slurm/start.sh).
    fn report(&self, job: &str, logs: &Path) -> String {
        let ask = |program: &str, args: &[&str]| {
            self.cmd(program)
                .args(args)
                .output()
                .map(|o| text(&o))
                .unwrap_or_else(|e| format!("cannot run {program}: {e}"))
        };
        let mut r = format!(
            "--- squeue -j {job}\n{}--- scontrol -o show job {job}\n{}",
            ask("squeue", &["-j", job]),
            ask("scontrol", &["-o", "show", "job", job])
        );
        let mut files: Vec<PathBuf> = fs::read_dir(logs)
            .map(|d| d.flatten().map(|e| e.path()).collect())
            .unwrap_or_default();
        let daemons = self.conf.parent().map(|d| d.join("log"));
        for d in ["slurmctld.log", "slurmd.log"] {
            files.extend(daemons.as_ref().map(|l| l.join(d)));
        }
        for f in files {
            let body = fs::read_to_string(&f).unwrap_or_else(|e| format!("unreadable: {e}\n"));
            let tail: Vec<&str> = body.lines().rev().take(40).collect();
            r += &format!("--- {} (last {} lines)\n", f.display(), tail.len());
            for l in tail.iter().rev() {
                r += l;
                r.push('\n');
            }
        }
        r
    }

    /// `(task, state, restarts)` of every task of a finished array, from `scontrol show job`.
    fn states(&self, job: &str) -> Vec<(String, String, String)> {
        let field = |l: &str, k: &str| {
            l.split_whitespace()
                .find_map(|w| w.strip_prefix(k))
                .unwrap_or("?")
                .to_string()
        };
        let mut v: Vec<_> = self
            .run("scontrol", &["-o", "show", "job", job])
            .lines()
            .map(|l| {
                (
                    field(l, "ArrayTaskId="),
                    field(l, "JobState="),
                    field(l, "Restarts="),
                )
            })
            .collect();
        v.sort();
        v
    }
}

fn text(o: &Output) -> String {
    format!(
        "{}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

fn lines(o: &Output) -> Vec<String> {
    String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(str::to_string)
        .collect()
}

/// `(file name, SHA-256)` of every file of every job but `job.yaml`, per job id.
fn job_files(results: &Path) -> Vec<(String, Vec<(String, String)>)> {
    use sha2::{Digest, Sha256};
    let mut jobs = Vec::new();
    for job in fs::read_dir(results.join("smoke")).unwrap().flatten() {
        if !job.path().is_dir() {
            continue;
        }
        let mut files: Vec<(String, String)> = fs::read_dir(job.path())
            .unwrap()
            .flatten()
            .map(|f| f.file_name().to_string_lossy().into_owned())
            .filter(|n| n != "job.yaml")
            .map(|n| {
                let bytes = fs::read(job.path().join(&n)).unwrap();
                let sum = format!("{:x}", Sha256::digest(bytes));
                (n, sum)
            })
            .collect();
        files.sort();
        jobs.push((job.file_name().to_string_lossy().into_owned(), files));
    }
    jobs.sort();
    jobs
}

fn has_checkpoint(scratch: &Path, id: &str) -> bool {
    scratch
        .join("smoke")
        .join(id)
        .join("ckpt/checkpoint.json")
        .exists()
}

#[test]
fn a_spec_runs_as_a_slurm_array_survives_cancel_and_requeue_and_is_bit_identical() {
    let cluster = match cluster() {
        Ok(c) => c,
        Err(why) if std::env::var("SKID_REQUIRE_SLURM").as_deref() == Ok("1") => {
            panic!("SKID_REQUIRE_SLURM=1 but no Slurm cluster: {why}")
        }
        Err(why) => {
            say!("SKIPPED: no Slurm cluster here: {why}");
            return;
        }
    };
    let tmp = tempfile::tempdir().unwrap();
    let (local, shared) = (tmp.path().join("local"), tmp.path().join("results"));
    let scratch = tmp.path().join("scratch/results");
    say!(
        "sinfo: {}",
        cluster
            .run("sinfo", &["-h", "-o", "%P %a %D %T %c %N"])
            .trim()
    );

    let start = Instant::now();
    let args = ["run", "--jobs", "2", CHECKPOINT[0], CHECKPOINT[1]];
    cluster.skid(&args, &local);
    say!("[{:.1} s for the local run]", start.elapsed().as_secs_f64());

    // The plan: one 3-task array throttled to 2.
    let planned = cluster.skid(&SLURM, &shared);
    let submit = lines(&planned);
    assert_eq!(submit.len(), 1, "one array:\n{}", text(&planned));
    assert!(
        submit[0].starts_with("sbatch --array=0-2%2 "),
        "{}",
        submit[0]
    );
    let plan_dir = scratch.join("slurm/smoke").join(
        fs::read_to_string(scratch.join("slurm/smoke/latest"))
            .unwrap()
            .trim(),
    );
    let ids: Vec<String> = fs::read_to_string(plan_dir.join("manifest"))
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(str::to_string)
        .collect();
    assert_eq!(ids.len(), 3);
    let job = cluster.submit(&submit[0]);

    // Both throttled slots run, the third task waits on the array's limit.
    let logs = plan_dir.join("logs");
    cluster.wait_for(
        Duration::from_secs(120),
        "tasks 0 and 1 checkpoint",
        &job,
        &logs,
        || has_checkpoint(&scratch, &ids[0]) && has_checkpoint(&scratch, &ids[1]),
    );
    let squeue = cluster.run("squeue", &["-j", &job]);
    say!("squeue while tasks 0 and 1 run:\n{squeue}");
    let q = cluster.queue(&job);
    let state = |t: &str| q.iter().find(|(id, ..)| id == &format!("{job}_{t}"));
    assert_eq!(state("0").map(|s| s.1.as_str()), Some("RUNNING"), "{q:?}");
    assert_eq!(state("1").map(|s| s.1.as_str()), Some("RUNNING"), "{q:?}");
    assert_eq!(
        state("2").map(|s| (s.1.as_str(), s.2.as_str())),
        Some(("PENDING", "JobArrayTaskLimit")),
        "%2 holds task 2 back: {q:?}"
    );

    // Task 0 is cancelled for good. Task 1 gets the time-limit warning of
    // `--signal=B:USR1@60` (sent now): it checkpoints and requeues itself.
    // Task 2, which then starts, is requeued by Slurm as a pre-emption would.
    cluster.run("scancel", &[&format!("{job}_0")]);
    cluster.run(
        "scancel",
        &["--signal=USR1", "--batch", &format!("{job}_1")],
    );
    cluster.wait_for(
        Duration::from_secs(60),
        "task 2 checkpoints",
        &job,
        &logs,
        || has_checkpoint(&scratch, &ids[2]),
    );
    cluster.run("scontrol", &["requeue", &format!("{job}_2")]);
    cluster.wait_empty(&job, &logs);
    let states = cluster.states(&job);
    say!("array {job} after it ended (task, state, restarts): {states:?}");
    assert_eq!(
        states,
        [
            ("0".into(), "CANCELLED".into(), "0".into()),
            ("1".into(), "COMPLETED".into(), "1".into()),
            ("2".into(), "COMPLETED".into(), "1".into())
        ]
    );

    // collect names the cancelled task and how to resubmit only it.
    let collected = cluster.skid(&["collect"], &shared);
    say!("skid collect:\n{}", text(&collected));
    let resubmit = lines(&collected);
    assert_eq!(resubmit.len(), 1, "{}", text(&collected));
    assert!(
        resubmit[0].starts_with("sbatch --array=0%2 --export=ALL,SKID_ARRAY_OFFSET=0 "),
        "{}",
        resubmit[0]
    );
    assert!(text(&collected).contains(&format!("job {}  started, did not finish", ids[0])));
    let again = cluster.submit(&resubmit[0]);
    cluster.wait_empty(&again, &logs);
    say!("resubmitted array {again}: {:?}", cluster.states(&again));

    // Bit-identical to the local run; every interrupted job really resumed.
    assert_eq!(job_files(&shared), job_files(&local));
    for (i, id) in ids.iter().enumerate() {
        let record = fs::read_to_string(shared.join("smoke").join(id).join("job.yaml")).unwrap();
        assert!(record.contains("resumed: true"), "job {i}:\n{record}");
    }
    let log1 = fs::read_to_string(plan_dir.join("logs").join(format!("{}.log", ids[1]))).unwrap();
    assert!(
        log1.contains("interrupted by SIGUSR1")
            && log1.contains("slurm: asking Slurm to requeue job"),
        "task 1 checkpointed and requeued itself:\n{log1}"
    );
    let log = fs::read_to_string(plan_dir.join("logs").join(format!("{}.log", ids[0]))).unwrap();
    assert_eq!(log.matches("== task ").count(), 2, "{log}");
    let verified = cluster
        .cmd(SKID)
        .args(["verify", "--results"])
        .arg(&shared)
        .output()
        .unwrap();
    assert!(verified.status.success(), "{}", text(&verified));

    // Everything is finished: collect has nothing to resubmit, slurm nothing to submit.
    let collected = cluster.skid(&["collect"], &shared);
    assert!(lines(&collected).is_empty(), "{}", text(&collected));
    assert!(text(&collected).contains("slurm: all 3 tasks of"));
    let second = cluster.skid(&SLURM, &shared);
    assert!(lines(&second).is_empty(), "{}", text(&second));
    assert!(text(&second).contains("nothing to submit: all 3 jobs are finished"));
    let plans = fs::read_dir(scratch.join("slurm/smoke")).unwrap().count();
    assert_eq!(plans, 2, "the plan folder and `latest`, no new plan");
    say!("second submission: {}", text(&second).trim());
}
