//! Running a spec's jobs as Slurm job arrays: a manifest of job ids and a
//! batch script whose array tasks each run `skid run-one MANIFEST --index I`.
//!
//! We write no scheduler: jobs are already independent and content-addressed,
//! so an array task only has to find its job and run it through
//! [`run_plan`](super::run::run_plan) like `skid run` does (lock, resume from
//! the checkpoint, atomic publish, SHA256SUMS under its lock). Slurm does the
//! queueing, throttling (`%P`), requeueing and signalling.
//!
//! A plan lives in `<scratch>/slurm/<spec>/plan-<hash>/` (`manifest`, `job.sh`,
//! `logs/`), named by the manifest's SHA-256 so that writing a new plan never
//! changes the lines a queued task of an older plan reads.

use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{ensure, Context};
use sha2::{Digest, Sha256};

use super::atomic::write_atomic;
use super::plan::{hex, Job, Plan, PlanOptions, SeedRange};
use super::run::Layout;
use super::Spec;

/// Slurm's default `MaxArraySize`, assumed where `scontrol` cannot be asked.
pub const DEFAULT_MAX_ARRAY_SIZE: usize = 1001;
/// The environment variable that shifts a task's index when a plan needs several arrays.
pub const OFFSET_VAR: &str = "SKID_ARRAY_OFFSET";
const MAGIC: &str = "# skid slurm manifest v1";

/// Everything an array task needs to rebuild its job, and the job ids in task order.
#[derive(Clone, Debug, PartialEq)]
pub struct Manifest {
    /// The spec file, absolute: tasks start in whatever folder Slurm gives them.
    pub spec: PathBuf,
    pub seeds: Option<SeedRange>,
    pub iterations: Option<u64>,
    pub checkpoint_every: u64,
    pub results: PathBuf,
    pub scratch: PathBuf,
    /// `%P` of every array of this plan (and of its resubmissions); `None` is unthrottled.
    pub parallelism: Option<u64>,
    /// Tasks per array: the cluster's `MaxArraySize` when the plan was written.
    pub max_array_size: usize,
    /// One job id per task, in plan order; finished jobs are left out.
    pub ids: Vec<String>,
}

impl Manifest {
    /// The manifest's text: `# key: value` header lines, then one job id per line.
    pub fn render(&self) -> String {
        let mut s = format!("{MAGIC}\n");
        let mut header = |k: &str, v: String| writeln!(s, "# {k}: {v}").expect("a String");
        header("spec", self.spec.display().to_string());
        header("seeds", self.seeds.map_or("all".into(), |r| r.to_string()));
        header(
            "iterations",
            self.iterations.map_or("spec".into(), |i| i.to_string()),
        );
        header("checkpoint-every", self.checkpoint_every.to_string());
        header("results", self.results.display().to_string());
        header("scratch", self.scratch.display().to_string());
        header(
            "array-parallelism",
            self.parallelism.map_or("none".into(), |p| p.to_string()),
        );
        header("max-array-size", self.max_array_size.to_string());
        for id in &self.ids {
            s.push_str(id);
            s.push('\n');
        }
        s
    }

    pub fn load(path: &Path) -> anyhow::Result<Self> {
        let text = fs::read_to_string(path).with_context(|| {
            format!(
                "reading the manifest {}; `skid slurm SPEC` writes it",
                path.display()
            )
        })?;
        Self::parse(&text).with_context(|| format!("reading the manifest {}", path.display()))
    }

    pub fn parse(text: &str) -> anyhow::Result<Self> {
        let mut lines = text.lines().enumerate();
        ensure!(
            lines.next().map(|(_, l)| l) == Some(MAGIC),
            "line 1: expected `{MAGIC}`; this is not a manifest written by `skid slurm`"
        );
        let mut header = std::collections::BTreeMap::new();
        let mut ids = Vec::new();
        for (n, line) in lines {
            if let Some(kv) = line.strip_prefix("# ") {
                let (k, v) = kv
                    .split_once(": ")
                    .with_context(|| format!("line {}: expected `# key: value`", n + 1))?;
                header.insert(k.to_string(), (n + 1, v.to_string()));
            } else {
                ensure!(
                    line.len() == 64 && line.bytes().all(|b| b.is_ascii_hexdigit()),
                    "line {}: `{line}` is not a job id (64 hex digits)",
                    n + 1
                );
                ids.push(line.to_string());
            }
        }
        let get = |k: &str| {
            header
                .get(k)
                .map(|(n, v)| (*n, v.as_str()))
                .with_context(|| format!("the header line `# {k}: ...` is missing"))
        };
        let num = |k: &str| -> anyhow::Result<Option<u64>> {
            let (n, v) = get(k)?;
            match v {
                "spec" | "none" => Ok(None),
                v => Ok(Some(v.parse().with_context(|| {
                    format!("line {n}: `{k}`: `{v}` is not a non-negative integer")
                })?)),
            }
        };
        let seeds = match get("seeds")? {
            (_, "all") => None,
            (n, v) => Some(
                v.parse()
                    .with_context(|| format!("line {n}: `seeds`: `{v}`"))?,
            ),
        };
        let required = |k: &str| num(k)?.with_context(|| format!("`{k}` needs a number"));
        Ok(Self {
            spec: get("spec")?.1.into(),
            seeds,
            iterations: num("iterations")?,
            checkpoint_every: required("checkpoint-every")?,
            results: get("results")?.1.into(),
            scratch: get("scratch")?.1.into(),
            parallelism: num("array-parallelism")?,
            max_array_size: required("max-array-size")? as usize,
            ids,
        })
    }

    pub fn plan_options(&self) -> PlanOptions {
        PlanOptions {
            seeds: self.seeds,
            iterations: self.iterations,
            shard: None,
        }
    }

    pub fn layout(&self) -> Layout {
        Layout::new(&self.results, Some(&self.scratch))
    }

    /// The job of task `index`, rebuilt from the spec; an error if the spec no
    /// longer expands to the id the manifest lists.
    pub fn job(&self, index: usize) -> anyhow::Result<Job> {
        let id = self.ids.get(index).with_context(|| {
            format!(
                "--index {index} is out of range: the manifest lists {} job(s), indices 0..{}",
                self.ids.len(),
                self.ids.len()
            )
        })?;
        let plan = Plan::new(&Spec::load(&self.spec)?, &self.plan_options())?;
        plan.jobs
            .into_iter()
            .find(|j| &j.id == id)
            .with_context(|| {
                format!(
                    "job {id} (index {index}) is not in the plan of {} any more: the spec changed \
                 since `skid slurm` wrote the manifest; run `skid slurm` again for a new plan",
                    self.spec.display()
                )
            })
    }
}

/// `#SBATCH` settings of a plan's batch script.
#[derive(Clone, Debug)]
pub struct BatchOptions {
    pub partition: Option<String>,
    pub time: Option<String>,
    pub cpus_per_task: u64,
    /// The `skid` binary the tasks run; it must be reachable from every node.
    pub skid: PathBuf,
}

/// The files of one written plan.
#[derive(Clone, Debug)]
pub struct PlanFiles {
    pub dir: PathBuf,
    pub manifest: PathBuf,
    pub script: PathBuf,
    pub logs: PathBuf,
}

impl PlanFiles {
    pub fn in_dir(dir: &Path) -> Self {
        Self {
            dir: dir.to_path_buf(),
            manifest: dir.join("manifest"),
            script: dir.join("job.sh"),
            logs: dir.join("logs"),
        }
    }

    /// The log of one job's task(s): requeues and resubmissions append to it.
    pub fn log(&self, id: &str) -> PathBuf {
        self.logs.join(format!("{id}.log"))
    }
}

/// The folder of a spec's plans, and the file naming the newest one.
fn plans_dir(layout: &Layout, spec: &str) -> PathBuf {
    layout.scratch.join("slurm").join(spec)
}

/// Writes the manifest and batch script into a new plan folder and marks it the newest.
pub fn write_plan(
    manifest: &Manifest,
    spec: &str,
    batch: &BatchOptions,
) -> anyhow::Result<PlanFiles> {
    let text = manifest.render();
    let name = format!("plan-{}", &hex(&Sha256::digest(text.as_bytes()))[..12]);
    let root = plans_dir(&manifest.layout(), spec);
    let files = PlanFiles::in_dir(&root.join(&name));
    fs::create_dir_all(&files.logs)
        .with_context(|| format!("creating {}", files.logs.display()))?;
    write_atomic(&files.manifest, text.as_bytes())?;
    write_atomic(
        &files.script,
        batch_script(manifest, spec, batch, &files).as_bytes(),
    )?;
    make_executable(&files.script)?;
    write_atomic(&root.join("latest"), format!("{name}\n").as_bytes())?;
    Ok(files)
}

/// The newest plan of `spec` under `layout`, if `skid slurm` wrote one.
pub fn latest_plan(layout: &Layout, spec: &str) -> anyhow::Result<Option<PlanFiles>> {
    let root = plans_dir(layout, spec);
    let latest = root.join("latest");
    match fs::read_to_string(&latest) {
        Ok(name) => Ok(Some(PlanFiles::in_dir(&root.join(name.trim())))),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(e).with_context(|| format!("reading {}", latest.display())),
    }
}

fn make_executable(path: &Path) -> anyhow::Result<()> {
    use std::os::unix::fs::PermissionsExt;
    fs::set_permissions(path, fs::Permissions::from_mode(0o755))
        .with_context(|| format!("making {} executable", path.display()))
}

/// A shell word that stays one word whatever the path holds.
fn quote(s: &Path) -> String {
    format!("'{}'", s.display().to_string().replace('\'', r"'\''"))
}

/// The Slurm job name of a spec's tasks, so `squeue --name` finds them.
pub fn job_name(spec: &str) -> String {
    format!("skid-{spec}")
}

/// The batch script. Its task index is `SKID_ARRAY_OFFSET + SLURM_ARRAY_TASK_ID`;
/// it sends its output to `logs/<job-id>.log` and then `exec`s skid, so skid *is*
/// the batch shell: `--signal=B:USR1@60` reaches it without a job step (`srun`),
/// and so does the SIGTERM of a pre-emption or `scancel`.
fn batch_script(m: &Manifest, spec: &str, b: &BatchOptions, files: &PlanFiles) -> String {
    let mut s = String::from("#!/usr/bin/env bash\n");
    s += "# Written by `skid slurm`: each array task runs one job of the manifest.\n";
    let mut opt = |o: String| writeln!(s, "#SBATCH {o}").expect("a String");
    opt(format!("--job-name={}", job_name(spec)));
    if let Some(first) = arrays(&(0..m.ids.len()).collect::<Vec<_>>(), m.max_array_size).first() {
        opt(format!("--array={}", first.spec(m.parallelism)));
    }
    opt(format!("--cpus-per-task={}", b.cpus_per_task));
    if let Some(p) = &b.partition {
        opt(format!("--partition={p}"));
    }
    if let Some(t) = &b.time {
        opt(format!("--time={t}"));
    }
    opt(format!(
        "--output={}",
        files.logs.join("slurm-%A_%a.out").display()
    ));
    opt("--open-mode=append".into());
    opt("--signal=B:USR1@60".into());
    opt("--requeue".into());
    let _ = writeln!(
        s,
        r#"set -euo pipefail
manifest={manifest}
index=$(( ${{{OFFSET_VAR}:-0}} + SLURM_ARRAY_TASK_ID ))
id=$(grep -v '^#' "$manifest" | sed -n "$((index + 1))p")
if [ -z "$id" ]; then
  echo "skid: task index $index is not a line of $manifest" >&2
  exit 2
fi
exec >>{logs}/"$id.log" 2>&1
echo "== task ${{SLURM_ARRAY_JOB_ID}}_${{SLURM_ARRAY_TASK_ID}} index $index restart ${{SLURM_RESTART_COUNT:-0}} on $(hostname) at $(date -u +%FT%TZ)"
exec {skid} run-one "$manifest" --index "$index""#,
        manifest = quote(&files.manifest),
        logs = quote(&files.logs),
        skid = quote(&b.skid),
    );
    s
}

/// Some manifest indices that fit one Slurm array: `offset + task id`, task ids < MaxArraySize.
#[derive(Clone, Debug, PartialEq)]
pub struct Array {
    pub offset: usize,
    /// Task ids, ascending.
    pub tasks: Vec<usize>,
}

impl Array {
    /// The `--array` value: ranges and single ids (`0-4,7`), then `%P`.
    pub fn spec(&self, parallelism: Option<u64>) -> String {
        let mut parts: Vec<String> = Vec::new();
        let mut i = 0;
        while i < self.tasks.len() {
            let mut j = i;
            while j + 1 < self.tasks.len() && self.tasks[j + 1] == self.tasks[j] + 1 {
                j += 1;
            }
            parts.push(if i == j {
                self.tasks[i].to_string()
            } else {
                format!("{}-{}", self.tasks[i], self.tasks[j])
            });
            i = j + 1;
        }
        let throttle = parallelism.map_or(String::new(), |p| format!("%{p}"));
        format!("{}{throttle}", parts.join(","))
    }

    /// The `sbatch` command that submits this array of `script`.
    pub fn sbatch(&self, parallelism: Option<u64>, script: &Path) -> String {
        format!(
            "sbatch --array={} --export=ALL,{OFFSET_VAR}={} {}",
            self.spec(parallelism),
            self.offset,
            quote(script)
        )
    }
}

/// Splits manifest indices into arrays of at most `max_array_size` task ids each:
/// index i goes to the array with offset `(i / max) * max`, as task `i % max`.
pub fn arrays(indices: &[usize], max_array_size: usize) -> Vec<Array> {
    let max = max_array_size.max(1);
    let mut out: Vec<Array> = Vec::new();
    let mut sorted = indices.to_vec();
    sorted.sort_unstable();
    sorted.dedup();
    for i in sorted {
        let offset = i / max * max;
        match out.last_mut() {
            Some(a) if a.offset == offset => a.tasks.push(i - offset),
            _ => out.push(Array {
                offset,
                tasks: vec![i - offset],
            }),
        }
    }
    out
}

/// The `sbatch` commands that (re)submit these indices of a plan.
pub fn sbatch_commands(m: &Manifest, files: &PlanFiles, indices: &[usize]) -> Vec<String> {
    arrays(indices, m.max_array_size)
        .iter()
        .map(|a| a.sbatch(m.parallelism, &files.script))
        .collect()
}

/// The cluster's `MaxArraySize` from `scontrol show config`; `None` when Slurm is not reachable.
pub fn cluster_max_array_size() -> Option<usize> {
    let out = Command::new("scontrol")
        .args(["show", "config"])
        .output()
        .ok()?;
    if !out.status.success() {
        return None;
    }
    parse_max_array_size(&String::from_utf8_lossy(&out.stdout))
}

fn parse_max_array_size(config: &str) -> Option<usize> {
    config.lines().find_map(|l| {
        let (k, v) = l.split_once('=')?;
        (k.trim() == "MaxArraySize").then(|| v.trim().parse().ok())?
    })
}

/// Why a manifest's job is not finished, as far as its log tells.
#[derive(Clone, Debug, PartialEq)]
pub enum Unfinished {
    /// No log: the task never started (still pending, or never submitted).
    NotStarted,
    /// The newest run in the log failed.
    Failed,
    /// Started but neither finished nor failed: cancelled, killed, timed out, or still running.
    Stopped,
}

/// A manifest entry whose job is not finished.
#[derive(Clone, Debug, PartialEq)]
pub struct Missing {
    pub index: usize,
    pub id: String,
    pub why: Unfinished,
}

/// The manifest entries of `files` whose job has no finished folder.
pub fn missing(m: &Manifest, spec: &str, files: &PlanFiles) -> Vec<Missing> {
    let layout = m.layout();
    m.ids
        .iter()
        .enumerate()
        .filter(|(_, id)| !layout.spec_dir(spec).join(id).exists())
        .map(|(index, id)| Missing {
            index,
            id: id.clone(),
            why: match fs::read_to_string(files.log(id)) {
                Err(_) => Unfinished::NotStarted,
                Ok(log) if last_run(&log).any(failed) => Unfinished::Failed,
                Ok(_) => Unfinished::Stopped,
            },
        })
        .collect()
}

/// The lines of the newest run in a job's log: each run starts with `== task`.
fn last_run(log: &str) -> impl Iterator<Item = &str> {
    let lines: Vec<&str> = log.lines().collect();
    let start = lines
        .iter()
        .rposition(|l| l.starts_with("== task "))
        .unwrap_or(0);
    lines.into_iter().skip(start)
}

/// A failure line: `run_plan`'s `FAILED  <job>` or the `error:` skid exits with.
fn failed(line: &str) -> bool {
    line.starts_with("FAILED") || line.starts_with("error: ")
}

/// Tasks of `spec` that Slurm still has queued or running (`squeue --name`), as
/// `JOBID STATE` lines; `None` when `squeue` cannot be run here.
pub fn queued(spec: &str) -> Option<Vec<String>> {
    let out = Command::new("squeue")
        .args(["-h", "--name", &job_name(spec), "-o", "%i %T"])
        .output()
        .ok()?;
    out.status.success().then(|| {
        String::from_utf8_lossy(&out.stdout)
            .lines()
            .map(str::to_string)
            .collect()
    })
}

#[cfg(test)]
mod tests;
