//! Comparing a rerun of stored jobs with the stored results.
//!
//! `skid verify --against DIR SPEC` judges a finished rerun folder (what
//! `skid run SPEC --results DIR` filled; `make reproduce` makes one) and runs
//! nothing. `skid verify --rerun SPEC` runs the stored jobs again from scratch
//! into a temporary folder, then makes the same comparison ([`rerun`] calls
//! [`compare`]). Same bits: reproduced. Different bits on the same numeric
//! platform (`provenance::NumericPlatform`): a defect (a run must be a pure
//! function of its config). Different platform: the largest relative
//! difference per metric, judged against the tolerances in a YAML file
//! (`experiments/tolerances/cross-platform.yaml`); the fair test there is
//! `skid verify --distribution` (`super::distribution`).
//! [`decide`] is the one place where the verdict is taken.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

use anyhow::Context;
use serde::Deserialize;

use super::executor::Executor;
use super::plan::{Job, Plan};
use super::record::{JobRecord, JOB_FILE};
use super::run::{run_plan, Layout, Settings};
use super::status::Unfinished;

/// Largest allowed relative difference per metric (`curve.csv:test_ll`,
/// `summary.json:final.test_ll`, `segments.csv.gz:*` for every column of a file,
/// `params.safetensors` for a binary file as a whole), with a default for the rest.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tolerances {
    pub default: f64,
    #[serde(default)]
    pub metrics: BTreeMap<String, f64>,
}

impl Tolerances {
    pub fn load(path: &Path) -> anyhow::Result<Self> {
        let text = fs::read_to_string(path)
            .with_context(|| format!("reading the tolerances {}", path.display()))?;
        serde_saphyr::from_str(&text)
            .with_context(|| format!("parsing the tolerances {}", path.display()))
    }

    /// The tolerance of `file:column`: its own entry, else `file:*`, else the default.
    /// A file in a phase folder (`phase-1/curve.csv:test_ll`) takes its name's entries.
    pub fn of(&self, metric: &str) -> f64 {
        let metric = &match metric.split_once(':') {
            Some((file, key)) => format!("{}:{key}", file_name(file)),
            None => file_name(metric).to_string(),
        };
        let file_wide = metric.split_once(':').map(|(f, _)| format!("{f}:*"));
        let found = self
            .metrics
            .get(metric)
            .or_else(|| file_wide.and_then(|f| self.metrics.get(&f)));
        found.copied().unwrap_or(self.default)
    }
}

/// The last component of a `/`-separated path.
fn file_name(path: &str) -> &str {
    path.rsplit('/').next().unwrap_or(path)
}

/// The largest relative difference of one metric over all its values.
#[derive(Clone, Debug, PartialEq)]
pub struct MetricDiff {
    pub metric: String,
    pub max_rel: f64,
    pub tolerance: f64,
}

impl MetricDiff {
    pub fn passed(&self) -> bool {
        self.max_rel <= self.tolerance
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum Verdict {
    /// Every output file is byte-identical.
    Identical,
    /// Same numeric platform, different files: a defect.
    Defect { files: Vec<String> },
    /// Another numeric platform: per-metric differences against tolerances.
    OtherPlatform {
        stored: String,
        rerun: String,
        diffs: Vec<MetricDiff>,
    },
    /// The job did not finish in the rerun (failed, interrupted, never started).
    Failed(String),
}

impl Verdict {
    pub fn passed(&self) -> bool {
        match self {
            Verdict::Identical => true,
            Verdict::OtherPlatform { diffs, .. } => diffs.iter().all(MetricDiff::passed),
            Verdict::Defect { .. } | Verdict::Failed(_) => false,
        }
    }
}

/// One compared job.
#[derive(Clone, Debug)]
pub struct Judged {
    pub job: Job,
    pub verdict: Verdict,
    /// `wall_time_s` of the rerun's `job.yaml`, if the job finished there.
    pub rerun_wall_time_s: Option<f64>,
}

/// A rerun folder against the stored results, job by job.
#[derive(Clone, Debug, Default)]
pub struct Comparison {
    /// The planned jobs that are stored, in plan order.
    pub judged: Vec<Judged>,
    /// Planned jobs with no stored counterpart (other seeds, or another
    /// `--iterations`, which gives other job ids): nothing to compare.
    pub not_stored: Vec<Job>,
}

impl Comparison {
    /// How many compared jobs did not reproduce.
    pub fn failures(&self) -> usize {
        self.judged.iter().filter(|j| !j.verdict.passed()).count()
    }
}

/// The verdict on one job from its stored and rerun `job.yaml`, the output
/// files that differ (never `job.yaml`) and their per-metric differences.
/// Whether two records come from the same numeric platform is decided here
/// and nowhere else.
pub fn decide(
    stored: &JobRecord,
    rerun: &JobRecord,
    differing: Vec<String>,
    diffs: Vec<MetricDiff>,
) -> Verdict {
    if differing.is_empty() {
        return Verdict::Identical;
    }
    // The stored record's numeric platform, or for a record written before it
    // existed, the one derived from its machine facts (docs/reproducibility.md).
    let (s, r) = (
        stored.provenance.numeric_platform(),
        rerun.provenance.numeric_platform(),
    );
    if s == r {
        Verdict::Defect { files: differing }
    } else {
        Verdict::OtherPlatform {
            stored: format!("{} ({})", s.id(), s.differences(&r).join("; ")),
            rerun: r.id(),
            diffs,
        }
    }
}

/// Compares the finished jobs of `plan` in the rerun folder `rerun` with those
/// in `stored`; runs nothing. A planned job that is not stored is listed in
/// [`Comparison::not_stored`]; a stored one that did not finish in the rerun is
/// [`Verdict::Failed`] with the reason its scratch folder gives.
pub fn compare(
    plan: &Plan,
    stored: &Layout,
    rerun: &Layout,
    tol: &Tolerances,
) -> anyhow::Result<Comparison> {
    let mut out = Comparison::default();
    for job in &plan.jobs {
        let stored_dir = stored.job_dir(job);
        if !stored_dir.exists() {
            out.not_stored.push(job.clone());
            continue;
        }
        let fresh = rerun.job_dir(job);
        let judged = if fresh.exists() {
            let rec = JobRecord::read(&fresh)?;
            Judged {
                job: job.clone(),
                verdict: judge(
                    &stored_dir,
                    &JobRecord::read(&stored_dir)?,
                    &fresh,
                    &rec,
                    tol,
                )
                .with_context(|| {
                    format!(
                        "comparing {} with {}",
                        fresh.display(),
                        stored_dir.display()
                    )
                })?,
                rerun_wall_time_s: Some(rec.wall_time_s),
            }
        } else {
            let why = Unfinished::of(&rerun.work_dir(job), &rerun.lock_file(job))?;
            let detail = match &why {
                Unfinished::Failed(d) | Unfinished::Interrupted(d) => format!(": {d}"),
                _ => String::new(),
            };
            Judged {
                job: job.clone(),
                verdict: Verdict::Failed(format!(
                    "not finished in the rerun ({}{detail}); {} does not exist",
                    why.kind(),
                    fresh.display()
                )),
                rerun_wall_time_s: None,
            }
        };
        out.judged.push(judged);
    }
    Ok(out)
}

/// Reruns the stored jobs of `plan` (those not stored are skipped) in a
/// temporary folder, then [`compare`]s them.
pub fn rerun(
    plan: &Plan,
    stored: &Layout,
    exec: &dyn Executor,
    settings: &Settings,
    tol: &Tolerances,
) -> anyhow::Result<Comparison> {
    let (jobs, not_stored): (Vec<Job>, Vec<Job>) = plan
        .jobs
        .iter()
        .cloned()
        .partition(|j| stored.job_dir(j).exists());
    anyhow::ensure!(
        !jobs.is_empty(),
        "none of the {} planned jobs of `{}` is stored in {}; nothing to rerun",
        plan.jobs.len(),
        plan.spec,
        stored.results.display()
    );
    let tmp = TempDir::new()?;
    let fresh = Layout::new(&tmp.0.join("results"), Some(&tmp.0.join("scratch")));
    let stored_plan = Plan {
        spec: plan.spec.clone(),
        jobs,
    };
    run_plan(&stored_plan, &fresh, exec, settings)?;
    let mut comparison = compare(&stored_plan, stored, &fresh, tol)?;
    comparison.not_stored = not_stored;
    Ok(comparison)
}

/// One job's verdict from its stored and rerun folders and their records.
fn judge(
    stored: &Path,
    stored_rec: &JobRecord,
    fresh: &Path,
    fresh_rec: &JobRecord,
    tol: &Tolerances,
) -> anyhow::Result<Verdict> {
    let differing = differing_files(stored, fresh)?;
    let mut diffs = Vec::new();
    for name in &differing {
        diffs.extend(metric_diffs(
            name,
            &stored.join(name),
            &fresh.join(name),
            tol,
        )?);
    }
    Ok(decide(stored_rec, fresh_rec, differing, diffs))
}

/// Output files (all but job.yaml), by path in the job folder (a continuous-learning
/// run's `phase-1/curve.csv` too), that are missing on one side or differ in a byte.
fn differing_files(a: &Path, b: &Path) -> anyhow::Result<Vec<String>> {
    let mut all = output_files(a, "")?;
    all.extend(output_files(b, "")?);
    all.sort();
    all.dedup();
    Ok(all
        .into_iter()
        .filter(|n| !same_content(&a.join(n), &b.join(n)))
        .collect())
}

/// The files under `dir`, as paths relative to the job folder (`prefix` is
/// `dir`'s own), without the top-level job.yaml.
fn output_files(dir: &Path, prefix: &str) -> anyhow::Result<Vec<String>> {
    let mut out = Vec::new();
    for e in fs::read_dir(dir).with_context(|| format!("reading {}", dir.display()))? {
        let e = e?;
        let name = format!("{prefix}{}", e.file_name().to_string_lossy());
        if e.file_type()?.is_dir() {
            out.extend(output_files(&e.path(), &format!("{name}/"))?);
        } else if name != JOB_FILE {
            out.push(name);
        }
    }
    Ok(out)
}

/// Byte equality, except that a JSON file's top-level `provenance` (the git
/// commit and CPU that produced it) is not part of the result.
fn same_content(a: &Path, b: &Path) -> bool {
    let (Ok(x), Ok(y)) = (fs::read(a), fs::read(b)) else {
        return false;
    };
    if x == y {
        return true;
    }
    let strip = |bytes: &[u8]| -> Option<serde_json::Value> {
        let mut v: serde_json::Value = serde_json::from_slice(bytes).ok()?;
        v.as_object_mut()?.remove("provenance");
        Some(v)
    };
    a.extension().is_some_and(|e| e == "json") && strip(&x).is_some_and(|v| Some(v) == strip(&y))
}

/// |a − b| / max(|a|, |b|); 0 for two equal values (zeros and NaNs included).
pub fn relative_difference(a: f64, b: f64) -> f64 {
    if a == b || (a.is_nan() && b.is_nan()) {
        0.0
    } else {
        let d = (a - b).abs() / a.abs().max(b.abs());
        if d.is_nan() {
            f64::INFINITY
        } else {
            d
        }
    }
}

/// Per numeric column (CSV) or leaf (JSON) of one file, the largest relative difference.
/// A file that is neither, or whose shape changed, counts as one infinitely different metric.
fn metric_diffs(
    name: &str,
    stored: &Path,
    fresh: &Path,
    tol: &Tolerances,
) -> anyhow::Result<Vec<MetricDiff>> {
    let plain = name.strip_suffix(".gz").unwrap_or(name);
    let values = match Path::new(plain).extension().and_then(|e| e.to_str()) {
        Some("csv") => csv_values(stored)
            .and_then(|a| Ok((a, csv_values(fresh)?)))
            .ok(),
        Some("json") => json_values(stored)
            .and_then(|a| Ok((a, json_values(fresh)?)))
            .ok(),
        _ => None,
    };
    let whole = |m: String| {
        vec![MetricDiff {
            tolerance: tol.of(&m),
            metric: m,
            max_rel: f64::INFINITY,
        }]
    };
    let Some((a, b)) = values else {
        return Ok(whole(name.to_string()));
    };
    let mut out = Vec::new();
    for (key, va) in &a {
        let metric = format!("{name}:{key}");
        let max_rel = match b.get(key) {
            Some(vb) if vb.len() == va.len() => va
                .iter()
                .zip(vb)
                .map(|(x, y)| relative_difference(*x, *y))
                .fold(0.0, f64::max),
            _ => f64::INFINITY,
        };
        if max_rel > 0.0 {
            out.push(MetricDiff {
                tolerance: tol.of(&metric),
                metric,
                max_rel,
            });
        }
    }
    if out.is_empty() {
        // Same numbers, different bytes (text columns or formatting).
        return Ok(whole(name.to_string()));
    }
    Ok(out)
}

/// Column name → values of a CSV file; text cells that are not numbers become NaN.
fn csv_values(path: &Path) -> anyhow::Result<BTreeMap<String, Vec<f64>>> {
    let text = String::from_utf8(super::gzip::read(path)?)?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let mut cols: BTreeMap<String, Vec<f64>> =
        header.iter().map(|h| (h.to_string(), Vec::new())).collect();
    for line in lines {
        for (h, cell) in header.iter().zip(line.split(',')) {
            cols.get_mut(*h)
                .expect("a header column")
                .push(cell.trim().parse().unwrap_or(f64::NAN));
        }
    }
    Ok(cols)
}

/// Dotted key → value of every numeric leaf of a JSON file (provenance and config left out).
fn json_values(path: &Path) -> anyhow::Result<BTreeMap<String, Vec<f64>>> {
    let v: serde_json::Value = serde_json::from_slice(&super::gzip::read(path)?)?;
    let mut leaves = Vec::new();
    crate::tables::flatten_json(&v, &mut leaves);
    Ok(leaves
        .into_iter()
        .filter_map(|(k, v)| v.as_f64().map(|x| (k, vec![x])))
        .collect())
}

/// A temporary folder removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new() -> anyhow::Result<Self> {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.subsec_nanos());
        let dir = std::env::temp_dir().join(format!("skid-rerun-{}-{nanos}", std::process::id()));
        fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
        Ok(Self(dir))
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.0);
    }
}

#[cfg(test)]
mod tests {
    use std::sync::atomic::Ordering;

    use super::*;
    use crate::harness::executor::fake::Fake;
    use crate::harness::{PlanOptions, Spec};

    const SPEC: &str = "dataset: synthetic-1d\nseeds: 2\ntrain: {iterations: 60, eval_every: 20}\n";

    fn setup() -> (tempfile::TempDir, Plan, Layout, Settings, Tolerances) {
        let dir = tempfile::tempdir().unwrap();
        let plan = Plan::new(
            &Spec::parse(Path::new("re.yaml"), SPEC.as_bytes()).unwrap(),
            &PlanOptions::default(),
        )
        .unwrap();
        let layout = Layout::new(&dir.path().join("results"), None);
        let settings = Settings {
            threads: 2,
            show_progress: false,
        };
        run_plan(&plan, &layout, &Fake::default(), &settings).unwrap();
        let tol = Tolerances {
            default: 0.0,
            metrics: [("curve.csv:test_ll".to_string(), 0.5)].into(),
        };
        (dir, plan, layout, settings, tol)
    }

    /// Rewrites the first data row's test_ll of a stored curve (the last CSV column).
    fn nudge_curve(dir: &Path) {
        let path = dir.join("curve.csv");
        let text = fs::read_to_string(&path).unwrap();
        let mut lines: Vec<String> = text.lines().map(String::from).collect();
        let mut cells: Vec<String> = lines[1].split(',').map(String::from).collect();
        let v: f64 = cells[2].parse().unwrap();
        cells[2] = format!("{}", v * 1.25 - 0.5);
        lines[1] = cells.join(",");
        fs::write(&path, lines.join("\n") + "\n").unwrap();
    }

    fn verdicts(c: &Comparison) -> Vec<&Verdict> {
        c.judged.iter().map(|j| &j.verdict).collect()
    }

    /// What `make reproduce` does: `skid run` into a folder of its own, then
    /// `compare` with that folder. Returns the rerun layout and how many jobs ran.
    fn reproduce_style(dir: &Path, plan: &Plan, settings: &Settings) -> (Layout, usize) {
        let rerun_layout = Layout::new(&dir.join("rerun/results"), None);
        let fake = Fake::default();
        run_plan(plan, &rerun_layout, &fake, settings).unwrap();
        (rerun_layout, fake.calls.load(Ordering::SeqCst))
    }

    #[test]
    fn a_just_rerun_folder_is_identical_and_comparing_runs_no_job() {
        let (d, plan, layout, settings, tol) = setup();
        let (rerun_layout, calls) = reproduce_style(d.path(), &plan, &settings);
        assert_eq!(calls, 2, "the rerun runs each of the 2 jobs once");
        let c = compare(&plan, &layout, &rerun_layout, &tol).unwrap();
        assert_eq!(verdicts(&c), [&Verdict::Identical, &Verdict::Identical]);
        assert!(c.not_stored.is_empty() && c.failures() == 0);
        assert!(c.judged.iter().all(|j| j.rerun_wall_time_s.is_some()));
    }

    #[test]
    fn one_changed_byte_of_a_rerun_output_is_a_defect_naming_the_file() {
        let (d, plan, layout, settings, tol) = setup();
        let (rerun_layout, _) = reproduce_style(d.path(), &plan, &settings);
        let params = rerun_layout
            .job_dir(&plan.jobs[1])
            .join("params.safetensors");
        let mut bytes = fs::read(&params).unwrap();
        bytes[7] ^= 1;
        fs::write(&params, bytes).unwrap();
        let c = compare(&plan, &layout, &rerun_layout, &tol).unwrap();
        assert_eq!(
            verdicts(&c),
            [
                &Verdict::Identical,
                &Verdict::Defect {
                    files: vec!["params.safetensors".into()]
                }
            ]
        );
        assert_eq!(c.failures(), 1);
    }

    #[test]
    fn files_in_a_phase_folder_are_compared_one_by_one() {
        let (d, plan, layout, settings, tol) = setup();
        let (rerun_layout, _) = reproduce_style(d.path(), &plan, &settings);
        for l in [&layout, &rerun_layout] {
            let phase = l.job_dir(&plan.jobs[0]).join("phase-1");
            fs::create_dir_all(&phase).unwrap();
            fs::write(phase.join("curve.csv"), "iteration,test_ll\n1,-2.0\n").unwrap();
            fs::write(phase.join("summary.json"), "{}").unwrap();
        }
        let c = compare(&plan, &layout, &rerun_layout, &tol).unwrap();
        assert_eq!(verdicts(&c), [&Verdict::Identical, &Verdict::Identical]);
        let fresh = rerun_layout
            .job_dir(&plan.jobs[0])
            .join("phase-1/curve.csv");
        fs::write(fresh, "iteration,test_ll\n1,-2.5\n").unwrap();
        let c = compare(&plan, &layout, &rerun_layout, &tol).unwrap();
        assert_eq!(
            verdicts(&c)[0],
            &Verdict::Defect {
                files: vec!["phase-1/curve.csv".into()]
            }
        );
    }

    #[test]
    fn a_job_missing_from_the_rerun_fails_and_one_not_stored_is_listed() {
        let (d, plan, layout, settings, tol) = setup();
        let (rerun_layout, _) = reproduce_style(d.path(), &plan, &settings);
        fs::remove_dir_all(rerun_layout.job_dir(&plan.jobs[0])).unwrap();
        fs::remove_dir_all(layout.job_dir(&plan.jobs[1])).unwrap();
        let c = compare(&plan, &layout, &rerun_layout, &tol).unwrap();
        assert_eq!(c.judged.len(), 1);
        let Verdict::Failed(why) = &c.judged[0].verdict else {
            panic!("{:?}", c.judged[0].verdict)
        };
        assert!(why.contains("not started"), "{why}");
        assert_eq!(c.judged[0].rerun_wall_time_s, None);
        assert_eq!(c.not_stored.len(), 1);
        assert_eq!(c.not_stored[0].id, plan.jobs[1].id);
    }

    #[test]
    fn an_untouched_result_reruns_bit_identical_running_each_job_once() {
        let (_d, plan, layout, settings, tol) = setup();
        let fake = Fake::default();
        let c = rerun(&plan, &layout, &fake, &settings, &tol).unwrap();
        assert_eq!(verdicts(&c), [&Verdict::Identical, &Verdict::Identical]);
        assert_eq!(fake.calls.load(Ordering::SeqCst), 2);
    }

    #[test]
    fn a_difference_on_the_same_platform_is_a_defect_naming_the_file() {
        let (_d, plan, layout, settings, tol) = setup();
        nudge_curve(&layout.job_dir(&plan.jobs[0]));
        let c = rerun(&plan, &layout, &Fake::default(), &settings, &tol).unwrap();
        let v = verdicts(&c);
        assert_eq!(
            v[0],
            &Verdict::Defect {
                files: vec!["curve.csv".into()]
            }
        );
        assert!(!v[0].passed() && *v[1] == Verdict::Identical);
    }

    #[test]
    fn a_difference_on_another_platform_is_judged_per_metric() {
        let (_d, plan, layout, settings, tol) = setup();
        let dir = layout.job_dir(&plan.jobs[0]);
        nudge_curve(&dir);
        let mut rec = JobRecord::read(&dir).unwrap();
        let mut numeric = rec.provenance.numeric_platform();
        numeric.gemm_kernel = "sse".into();
        rec.provenance.numeric = Some(numeric);
        rec.write(&dir).unwrap();
        let c = rerun(&plan, &layout, &Fake::default(), &settings, &tol).unwrap();
        let Verdict::OtherPlatform { stored, diffs, .. } = verdicts(&c)[0] else {
            panic!("{:?}", c.judged[0].verdict)
        };
        assert!(
            stored.contains("gemm_kernel: \"sse\" vs \"fma\""),
            "{stored}"
        );
        assert_eq!(diffs.len(), 1, "{diffs:?}");
        assert_eq!(
            (diffs[0].metric.as_str(), diffs[0].tolerance),
            ("curve.csv:test_ll", 0.5)
        );
        assert!(diffs[0].max_rel > 0.0 && diffs[0].max_rel.is_finite());
        let strict = Tolerances {
            default: 0.0,
            metrics: BTreeMap::new(),
        };
        let c = rerun(&plan, &layout, &Fake::default(), &settings, &strict).unwrap();
        assert!(!c.judged[0].verdict.passed());
    }

    #[test]
    fn the_verdict_follows_the_two_numeric_platforms() {
        let (_d, plan, layout, _, _) = setup();
        let stored = JobRecord::read(&layout.job_dir(&plan.jobs[0])).unwrap();
        let mut other = stored.clone();
        let mut libm = stored.provenance.numeric_platform();
        libm.libm = "glibc 2.41".into();
        other.provenance.numeric = Some(libm.clone());
        // Another machine (CPU model, caches) on the same numeric platform.
        let mut machine = stored.clone();
        machine.provenance.cpu_model = "AMD EPYC 7B13".into();
        machine
            .provenance
            .platform
            .caches
            .insert("L2".into(), "512K".into());
        let diff = MetricDiff {
            metric: "curve.csv:test_ll".into(),
            max_rel: 0.1,
            tolerance: 0.5,
        };
        let files = vec!["curve.csv".to_string()];
        assert_eq!(decide(&stored, &other, vec![], vec![]), Verdict::Identical);
        for same in [&stored, &machine] {
            assert_eq!(
                decide(&stored, same, files.clone(), vec![diff.clone()]),
                Verdict::Defect {
                    files: files.clone()
                }
            );
        }
        let v = decide(&stored, &other, files, vec![diff.clone()]);
        let here = stored.provenance.numeric_platform();
        assert_eq!(
            v,
            Verdict::OtherPlatform {
                stored: format!("{} (libm: {:?} vs \"glibc 2.41\")", here.id(), here.libm),
                rerun: libm.id(),
                diffs: vec![diff]
            }
        );
        assert!(v.passed());
    }

    #[test]
    fn the_provenance_of_a_json_file_is_not_part_of_its_result() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b, c) = (
            dir.path().join("a.json"),
            dir.path().join("b.json"),
            dir.path().join("c.json"),
        );
        fs::write(
            &a,
            r#"{"best": {"test_ll": 1.5}, "provenance": {"git_commit": "abc"}}"#,
        )
        .unwrap();
        fs::write(
            &b,
            r#"{"best": {"test_ll": 1.5}, "provenance": {"git_commit": "def"}}"#,
        )
        .unwrap();
        fs::write(
            &c,
            r#"{"best": {"test_ll": 1.25}, "provenance": {"git_commit": "abc"}}"#,
        )
        .unwrap();
        assert!(same_content(&a, &b));
        assert!(!same_content(&a, &c));
    }

    #[test]
    fn a_gzip_csv_is_compared_per_column_like_a_plain_one() {
        let dir = tempfile::tempdir().unwrap();
        let (a, b) = (dir.path().join("a.csv.gz"), dir.path().join("b.csv.gz"));
        fs::write(
            &a,
            super::super::gzip::compress(b"step,value\n0,1.0\n1,2.0\n"),
        )
        .unwrap();
        fs::write(
            &b,
            super::super::gzip::compress(b"step,value\n0,1.0\n1,2.5\n"),
        )
        .unwrap();
        let tol = Tolerances {
            default: 0.1,
            metrics: BTreeMap::new(),
        };
        let d = metric_diffs("segments.csv.gz", &a, &b, &tol).unwrap();
        assert_eq!(d.len(), 1, "{d:?}");
        assert_eq!(d[0].metric, "segments.csv.gz:value");
        assert!((d[0].max_rel - 0.2).abs() < 1e-12, "{d:?}");
    }

    #[test]
    fn tolerances_fall_back_from_metric_to_file_to_default() {
        let t: Tolerances = serde_saphyr::from_str("default: 0.1\nmetrics:\n  curve.csv:test_ll: 0.2\n  segments.csv:*: 0.3\n  params.safetensors: .inf\n").unwrap();
        assert_eq!(
            (
                t.of("curve.csv:test_ll"),
                t.of("curve.csv:kl_d"),
                t.of("segments.csv:x")
            ),
            (0.2, 0.1, 0.3)
        );
        assert_eq!(t.of("params.safetensors"), f64::INFINITY);
        assert_eq!(t.of("phase-2/params.safetensors"), f64::INFINITY);
        assert_eq!(t.of("phase-1/curve.csv:test_ll"), t.of("curve.csv:test_ll"));
    }

    #[test]
    fn relative_differences_handle_zeros_and_nans() {
        assert_eq!(relative_difference(0.0, 0.0), 0.0);
        assert_eq!(relative_difference(f64::NAN, f64::NAN), 0.0);
        assert_eq!(relative_difference(2.0, 1.0), 0.5);
        assert_eq!(relative_difference(1.0, f64::NAN), f64::INFINITY);
    }
}
