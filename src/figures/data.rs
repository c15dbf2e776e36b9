//! What the figures read: a spec's collected tables (`runs.csv`, `curves.csv`,
//! written by `skid collect`) and the per-run files of one job (`segments.csv`,
//! `library.csv`, `conditioning.csv`, `job.yaml`; see `training::outputs`).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use polars::prelude::*;

use super::style::Band;
use super::FigureError;
use crate::tables::{self, BAND_QUANTILES, PLAIN_CURVES_FILE, RUNS_FILE};

/// The collected tables of one spec.
#[derive(Clone)]
pub struct SpecResults {
    pub spec: String,
    pub dir: PathBuf,
    pub runs: DataFrame,
    pub curves: DataFrame,
}

fn read_error(path: &Path, e: impl std::fmt::Display, fix: String) -> FigureError {
    FigureError::Read {
        path: path.to_path_buf(),
        reason: e.to_string(),
        fix,
    }
}

impl SpecResults {
    /// The tables of `spec` under `results`, or None if `skid collect` has not written them.
    pub fn load(results: &Path, spec: &str) -> Result<Option<Self>, FigureError> {
        let dir = results.join(spec);
        // `curves.csv.gz`, or the plain `curves.csv` of an older collect.
        let curves_path = crate::harness::gzip::either(&dir, PLAIN_CURVES_FILE);
        let runs_path = dir.join(RUNS_FILE);
        if !runs_path.is_file() || !curves_path.is_file() {
            return Ok(None);
        }
        let fix = || {
            format!(
                "rewrite it with `skid collect experiments/{spec}.yaml --results {}`",
                results.display()
            )
        };
        let runs = tables::read_csv(&runs_path)
            .map_err(|e| read_error(&runs_path, format!("{e:#}"), fix()))?;
        let curves = tables::read_csv(&curves_path)
            .map_err(|e| read_error(&curves_path, format!("{e:#}"), fix()))?;
        for (df, path, cols) in [
            (&runs, &runs_path, &["job_id", "best.test_ll"][..]),
            (
                &curves,
                &curves_path,
                &["job_id", "iteration", "train_ll", "test_ll"][..],
            ),
        ] {
            if let Some(c) = cols.iter().find(|c| df.column(c).is_err()) {
                return Err(read_error(path, format!("no column `{c}`"), fix()));
            }
        }
        let me = Self {
            spec: spec.to_string(),
            dir,
            runs,
            curves,
        };
        Ok(Some(me))
    }

    fn runs_path(&self) -> PathBuf {
        self.dir.join(RUNS_FILE)
    }

    fn err(&self, e: impl std::fmt::Display) -> FigureError {
        read_error(
            &self.runs_path(),
            e,
            format!(
                "rewrite it with `skid collect experiments/{}.yaml`",
                self.spec
            ),
        )
    }

    pub fn n_runs(&self) -> usize {
        self.runs.height()
    }

    /// "quick profile: 3 seeds × 200 iterations", or "paper scale: …" at the paper's
    /// 30,000 iterations: the profile every caption line names, so that no one takes
    /// a quick profile for the paper's runs.
    pub fn profile(&self) -> String {
        let n = self.n_runs();
        let its = f64s(&self.runs, "final.iteration").unwrap_or_default();
        let (range, paper) = match super::style::extent(its) {
            Some((lo, hi)) if lo == hi => (thousands(hi as u64), lo >= PAPER_ITERATIONS),
            Some((lo, hi)) => (
                format!("{}–{}", thousands(lo as u64), thousands(hi as u64)),
                lo >= PAPER_ITERATIONS,
            ),
            None => ("?".into(), false),
        };
        let scale = if paper {
            "paper scale"
        } else {
            "quick profile"
        };
        // A sweep has several runs per seed: count seeds, and say the runs.
        let mut seeds = f64s(&self.runs, "seed_index").unwrap_or_default();
        seeds.sort_by(f64::total_cmp);
        seeds.dedup();
        let k = if seeds.is_empty() { n } else { seeds.len() };
        let plural = if k == 1 { "" } else { "s" };
        let runs = if n > k {
            format!(" ({n} runs)")
        } else {
            String::new()
        };
        format!("{scale}: {k} seed{plural} × {range} iterations{runs}")
    }

    /// A run column as floats (nulls as NaN), one value per run.
    pub fn per_run(&self, column: &str) -> Result<Vec<f64>, FigureError> {
        f64s(&self.runs, column).map_err(|e| self.err(e))
    }

    /// The distinct values of an integer sweep column (e.g. `model.skills`), sorted;
    /// None if the spec does not sweep it.
    pub fn sweep_values(&self, column: &str) -> Option<Vec<i64>> {
        let v = f64s(&self.runs, column).ok()?;
        let mut v: Vec<i64> = v
            .into_iter()
            .filter(|x| x.is_finite())
            .map(|x| x.round() as i64)
            .collect();
        v.sort_unstable();
        v.dedup();
        Some(v)
    }

    /// The runs (and their curves) whose `column` equals `value`.
    pub fn subset(&self, column: &str, value: i64) -> Result<Self, FigureError> {
        let keep: Vec<bool> = self
            .per_run(column)?
            .iter()
            .map(|x| x.round() as i64 == value)
            .collect();
        let ids: Vec<String> = self
            .job_ids()?
            .into_iter()
            .zip(&keep)
            .filter(|(_, k)| **k)
            .map(|(id, _)| id)
            .collect();
        let runs = self
            .runs
            .filter(&keep.into_iter().collect::<BooleanChunked>())
            .map_err(|e| self.err(e))?;
        let curve_ids = strings(&self.curves, "job_id").map_err(|e| self.err(e))?;
        let mask: BooleanChunked = curve_ids.iter().map(|id| ids.contains(id)).collect();
        let curves = self.curves.filter(&mask).map_err(|e| self.err(e))?;
        Ok(Self {
            spec: self.spec.clone(),
            dir: self.dir.clone(),
            runs,
            curves,
        })
    }

    pub fn job_ids(&self) -> Result<Vec<String>, FigureError> {
        strings(&self.runs, "job_id").map_err(|e| self.err(e))
    }

    /// The representative job: the highest `best.test_ll` (the first of equals).
    pub fn best_job(&self) -> Result<String, FigureError> {
        let ll = self.per_run("best.test_ll")?;
        let ids = self.job_ids()?;
        let best = (0..ll.len()).filter(|&i| ll[i].is_finite()).fold(
            None,
            |b: Option<usize>, i| match b {
                Some(j) if ll[j] >= ll[i] => Some(j),
                _ => Some(i),
            },
        );
        best.map(|i| ids[i].clone())
            .ok_or_else(|| self.err("no run has a finite `best.test_ll`"))
    }

    /// Median, 50 % and 90 % bands of a curve column over runs, per iteration.
    pub fn band(&self, value: &str) -> Result<Band, FigureError> {
        let b = tables::bands(&self.curves, &["iteration"], value, &BAND_QUANTILES)
            .map_err(|e| self.err(e))?;
        let q = |p: u32| f64s(&b, &format!("{value}_q{p:02}")).map_err(|e| self.err(e));
        Ok(Band {
            x: f64s(&b, "iteration").map_err(|e| self.err(e))?,
            q05: q(5)?,
            q25: q(25)?,
            q50: q(50)?,
            q75: q(75)?,
            q95: q(95)?,
        })
    }

    /// The largest value of a curve column over each run's evaluations, one per run.
    pub fn per_run_max(&self, value: &str) -> Result<Vec<f64>, FigureError> {
        let ids = strings(&self.curves, "job_id").map_err(|e| self.err(e))?;
        let v = f64s(&self.curves, value).map_err(|e| self.err(e))?;
        let mut best: BTreeMap<&str, f64> = BTreeMap::new();
        for (id, x) in ids.iter().zip(v).filter(|(_, x)| x.is_finite()) {
            let e = best.entry(id).or_insert(x);
            *e = e.max(x);
        }
        Ok(best.into_values().collect())
    }

    /// The data set the runs trained on (`config.data.name` of the first job's
    /// `job.yaml`), e.g. `synthetic-1d`; None if it cannot be read.
    pub fn data_name(&self) -> Option<String> {
        let id = self.job_ids().ok()?.into_iter().next()?;
        job_yaml(&self.dir.join(id))?
            .pointer("/config/data/name")?
            .as_str()
            .map(str::to_string)
    }

    /// The per-run files of job `id`.
    pub fn job(&self, id: &str) -> Result<JobFiles, FigureError> {
        JobFiles::load(&self.dir.join(id))
    }
}

/// A float column (integers converted, nulls as NaN).
pub fn f64s(df: &DataFrame, name: &str) -> PolarsResult<Vec<f64>> {
    let c = df.column(name)?.cast(&DataType::Float64)?;
    Ok(c.f64()?.iter().map(|v| v.unwrap_or(f64::NAN)).collect())
}

pub fn strings(df: &DataFrame, name: &str) -> PolarsResult<Vec<String>> {
    let c = df.column(name)?.cast(&DataType::String)?;
    Ok(c.str()?
        .iter()
        .map(|v| v.unwrap_or_default().to_string())
        .collect())
}

fn indices(df: &DataFrame, name: &str) -> PolarsResult<Vec<Option<usize>>> {
    Ok(f64s(df, name)?
        .into_iter()
        .map(|v| (v.is_finite() && v >= 0.0).then_some(v.round() as usize))
        .collect())
}

/// One test trajectory of `segments.csv`, in data units.
#[derive(Clone, Debug)]
pub struct Trajectory {
    /// Position in the test set.
    pub test_index: usize,
    pub steps: usize,
    pub dim: usize,
    /// `values[t * dim + d]`.
    pub values: Vec<f64>,
    pub reconstruction: Vec<f64>,
    /// The learned skill used at each step.
    pub skill: Vec<usize>,
    /// The segment index (0, 1, …) at each step.
    pub segment: Vec<usize>,
}

impl Trajectory {
    /// (step, value) of dimension `d`.
    pub fn series(&self, d: usize, recon: bool) -> Vec<(f64, f64)> {
        let v = if recon {
            &self.reconstruction
        } else {
            &self.values
        };
        (0..self.steps)
            .map(|t| (t as f64, v[t * self.dim + d]))
            .collect()
    }

    pub fn segments(&self) -> usize {
        self.segment.iter().max().map_or(0, |m| m + 1)
    }

    /// The learned skill of each segment, in order.
    pub fn skill_sequence(&self) -> Vec<usize> {
        let mut seq = Vec::new();
        for t in 0..self.steps {
            if t == 0 || self.segment[t] != self.segment[t - 1] {
                seq.push(self.skill[t]);
            }
        }
        seq
    }
}

/// `library.csv`: every skill decoded from its one-hot, `values[k][j * dim + d]`.
#[derive(Clone, Debug)]
pub struct Library {
    pub steps: usize,
    pub dim: usize,
    pub values: Vec<Vec<f64>>,
}

impl Library {
    pub fn skills(&self) -> usize {
        self.values.len()
    }

    /// (sub-trajectory step, value) of skill `k`, dimension `d`.
    pub fn series(&self, k: usize, d: usize) -> Vec<(f64, f64)> {
        (0..self.steps)
            .map(|j| (j as f64, self.values[k][j * self.dim + d]))
            .collect()
    }

    pub fn point(&self, k: usize, j: usize) -> &[f64] {
        &self.values[k][j * self.dim..(j + 1) * self.dim]
    }
}

/// `conditioning.csv`: the layer's p(next j | previous i) and the empirical
/// transition frequencies of the test segmentations, both S×S.
#[derive(Clone, Debug)]
pub struct Conditioning {
    pub layer: Vec<Vec<f64>>,
    pub empirical: Vec<Vec<f64>>,
}

/// The per-run files of one job.
#[derive(Clone, Debug)]
pub struct JobFiles {
    pub id: String,
    pub dir: PathBuf,
    pub trajectories: Vec<Trajectory>,
    pub library: Library,
    pub conditioning: Conditioning,
}

impl JobFiles {
    pub fn load(dir: &Path) -> Result<Self, FigureError> {
        let id = dir
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
        let read = |name: &str| {
            let path = crate::harness::gzip::either(dir, name);
            let fix = || {
                "the job folder is incomplete or damaged: `skid verify` checks it, and `skid run` remakes a removed job".to_string()
            };
            let df =
                tables::read_csv(&path).map_err(|e| read_error(&path, format!("{e:#}"), fix()))?;
            Ok::<_, FigureError>((df, path, fix))
        };
        let (seg, p, fix) = read("segments.csv")?;
        let trajectories = trajectories(&seg).map_err(|e| read_error(&p, e, fix()))?;
        let (lib, p, fix) = read("library.csv")?;
        let library = library(&lib).map_err(|e| read_error(&p, e, fix()))?;
        let (cond, p, fix) = read("conditioning.csv")?;
        let conditioning = conditioning(&cond).map_err(|e| read_error(&p, e, fix()))?;
        Ok(Self {
            id,
            dir: dir.to_path_buf(),
            trajectories,
            library,
            conditioning,
        })
    }

    pub fn dim(&self) -> usize {
        self.library.dim
    }

    /// The goal positions of the job's data (`config.data.source.goals` in `job.yaml`),
    /// if its generator has them.
    pub fn goals(&self) -> Option<Vec<Vec<f64>>> {
        let v = job_yaml(&self.dir)?;
        let goals = v.pointer("/config/data/source/goals")?.as_array()?;
        goals
            .iter()
            .map(|g| {
                g.as_array()
                    .map(|c| c.iter().filter_map(serde_json::Value::as_f64).collect())
            })
            .collect()
    }
}

/// A job folder's `job.yaml` as a JSON tree (None if absent or unreadable).
pub(crate) fn job_yaml(dir: &Path) -> Option<serde_json::Value> {
    let text = std::fs::read_to_string(dir.join(crate::harness::record::JOB_FILE)).ok()?;
    serde_saphyr::from_str(&text).ok()
}

fn bad(what: &str) -> PolarsError {
    PolarsError::ComputeError(what.to_string().into())
}

fn trajectories(df: &DataFrame) -> PolarsResult<Vec<Trajectory>> {
    let traj = indices(df, "trajectory")?;
    let (test, step, dim) = (
        indices(df, "test_index")?,
        indices(df, "step")?,
        indices(df, "dim")?,
    );
    let (value, recon) = (f64s(df, "value")?, f64s(df, "reconstruction")?);
    let (segment, skill) = (indices(df, "segment")?, indices(df, "skill")?);
    let dims = dim.iter().flatten().max().map_or(0, |m| m + 1);
    let mut out: BTreeMap<usize, Trajectory> = BTreeMap::new();
    for r in 0..df.height() {
        let (Some(i), Some(t), Some(d)) = (traj[r], step[r], dim[r]) else {
            return Err(bad("a row without trajectory, step or dim"));
        };
        let tr = out.entry(i).or_insert_with(|| Trajectory {
            test_index: test[r].unwrap_or(i),
            steps: 0,
            dim: dims,
            values: vec![],
            reconstruction: vec![],
            skill: vec![],
            segment: vec![],
        });
        let need = (t + 1) * dims;
        if tr.values.len() < need {
            tr.values.resize(need, f64::NAN);
            tr.reconstruction.resize(need, f64::NAN);
            tr.skill.resize(t + 1, 0);
            tr.segment.resize(t + 1, 0);
            tr.steps = t + 1;
        }
        tr.values[t * dims + d] = value[r];
        tr.reconstruction[t * dims + d] = recon[r];
        tr.skill[t] = skill[r].unwrap_or(0);
        tr.segment[t] = segment[r].unwrap_or(0);
    }
    if out.is_empty() {
        return Err(bad("no trajectories"));
    }
    Ok(out.into_values().collect())
}

fn library(df: &DataFrame) -> PolarsResult<Library> {
    let (skill, step, dim, value) = (
        indices(df, "skill")?,
        indices(df, "step")?,
        indices(df, "dim")?,
        f64s(df, "value")?,
    );
    let max = |v: &[Option<usize>]| v.iter().flatten().max().map_or(0, |m| m + 1);
    let (skills, steps, dims) = (max(&skill), max(&step), max(&dim));
    if skills == 0 || steps == 0 || dims == 0 {
        return Err(bad("an empty skill library"));
    }
    let mut values = vec![vec![f64::NAN; steps * dims]; skills];
    for r in 0..df.height() {
        if let (Some(k), Some(j), Some(d)) = (skill[r], step[r], dim[r]) {
            values[k][j * dims + d] = value[r];
        }
    }
    Ok(Library {
        steps,
        dim: dims,
        values,
    })
}

fn conditioning(df: &DataFrame) -> PolarsResult<Conditioning> {
    let (prev, next) = (indices(df, "previous")?, indices(df, "next")?);
    let (layer, emp) = (f64s(df, "layer")?, f64s(df, "empirical")?);
    let s = prev
        .iter()
        .chain(&next)
        .flatten()
        .max()
        .map_or(0, |m| m + 1);
    if s == 0 {
        return Err(bad("an empty conditioning matrix"));
    }
    let mut c = Conditioning {
        layer: vec![vec![0.0; s]; s],
        empirical: vec![vec![0.0; s]; s],
    };
    for r in 0..df.height() {
        if let (Some(i), Some(j)) = (prev[r], next[r]) {
            c.layer[i][j] = layer[r];
            c.empirical[i][j] = if emp[r].is_finite() { emp[r] } else { 0.0 };
        }
    }
    Ok(c)
}

/// The iterations of the paper's runs (Table I).
const PAPER_ITERATIONS: f64 = 30_000.0;

/// 30000 → "30,000".
fn thousands(n: u64) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, name: &str, text: &str) {
        std::fs::write(dir.join(name), text).unwrap();
    }

    /// A job folder with two 3-step 1-D trajectories, two 2-step skills and their conditioning.
    fn job_dir(dir: &Path) {
        let mut seg = String::from(
            "trajectory,test_index,step,dim,value,reconstruction,segment,skill,true_skill\n",
        );
        for (i, test) in [(0, 0), (1, 30)] {
            for t in 0..3 {
                let (segment, skill) = if i == 1 && t == 2 { (1, 0) } else { (0, 1) };
                seg += &format!("{i},{test},{t},0,{}.5,{},{segment},{skill},\n", t, t * 10);
            }
        }
        write(dir, "segments.csv", &seg);
        write(
            dir,
            "library.csv",
            "skill,step,dim,value\n0,0,0,1.0\n0,1,0,2.0\n1,0,0,-1.0\n1,1,0,-2.0\n",
        );
        write(
            dir,
            "conditioning.csv",
            "previous,next,layer,empirical\n0,0,0.25,0\n0,1,0.75,1\n1,0,0.5,0.5\n1,1,0.5,0.5\n",
        );
        write(dir, "job.yaml", "config:\n  data:\n    name: synthetic-2d\n    source:\n      goals:\n      - [-1.0, 0.5]\n      - [1.0, 0.0]\n");
    }

    #[test]
    fn job_files_parse_trajectories_library_conditioning_and_goals() {
        let tmp = tempfile::tempdir().unwrap();
        job_dir(tmp.path());
        let job = JobFiles::load(tmp.path()).unwrap();
        assert_eq!(job.trajectories.len(), 2);
        let t = &job.trajectories[1];
        assert_eq!((t.test_index, t.steps, t.dim), (30, 3, 1));
        assert_eq!(t.values, [0.5, 1.5, 2.5]);
        assert_eq!(t.reconstruction, [0.0, 10.0, 20.0]);
        assert_eq!((t.segments(), t.skill_sequence()), (2, vec![1, 0]));
        assert_eq!(job.library.series(1, 0), [(0.0, -1.0), (1.0, -2.0)]);
        assert_eq!(job.conditioning.layer, [[0.25, 0.75], [0.5, 0.5]]);
        assert_eq!(job.conditioning.empirical[0], [0.0, 1.0]);
        assert_eq!(job.goals().unwrap(), [[-1.0, 0.5], [1.0, 0.0]]);
    }

    #[test]
    fn a_missing_job_file_names_the_file_and_the_fix() {
        let tmp = tempfile::tempdir().unwrap();
        job_dir(tmp.path());
        std::fs::remove_file(tmp.path().join("library.csv")).unwrap();
        let e = JobFiles::load(tmp.path()).unwrap_err().to_string();
        assert!(
            e.contains("library.csv") && e.contains("skid verify"),
            "{e}"
        );
    }

    fn spec_dir(results: &Path) -> PathBuf {
        let dir = results.join("sweep");
        std::fs::create_dir_all(&dir).unwrap();
        write(&dir, "runs.csv", "job_id,seed_index,model.skills,best.test_ll,final.iteration,final.missed_skills\na,0,4,-10.0,200,1\nb,1,4,-5.0,200,0\nc,0,6,-1.0,200,2\n");
        let mut curves =
            String::from("job_id,seed_index,model.skills,iteration,train_ll,test_ll\n");
        for (id, s, lls) in [
            ("a", 4, [-30.0, -20.0]),
            ("b", 4, [-10.0, -40.0]),
            ("c", 6, [-3.0, -2.0]),
        ] {
            for (k, ll) in lls.iter().enumerate() {
                curves += &format!("{id},0,{s},{},{ll},{}\n", (k + 1) * 100, ll - 1.0);
            }
        }
        write(&dir, "curves.csv", &curves);
        dir
    }

    #[test]
    fn spec_results_pick_the_best_run_and_split_by_sweep_value() {
        let tmp = tempfile::tempdir().unwrap();
        spec_dir(tmp.path());
        let r = SpecResults::load(tmp.path(), "sweep").unwrap().unwrap();
        assert_eq!(
            (r.n_runs(), r.profile()),
            // Seed indices 0, 1 and 0 again (a sweep): 2 seeds, 3 runs.
            (
                3,
                "quick profile: 2 seeds × 200 iterations (3 runs)".to_string()
            )
        );
        assert_eq!(r.best_job().unwrap(), "c");
        assert_eq!(r.sweep_values("model.skills").unwrap(), [4, 6]);
        let four = r.subset("model.skills", 4).unwrap();
        assert_eq!(
            (four.n_runs(), four.best_job().unwrap()),
            (2, "b".to_string())
        );
        assert_eq!(four.curves.height(), 4);
        assert_eq!(four.per_run_max("train_ll").unwrap(), [-20.0, -10.0]);
        let band = four.band("train_ll").unwrap();
        assert_eq!(
            (band.x.clone(), band.q50.clone()),
            (vec![100.0, 200.0], vec![-20.0, -30.0])
        );
        assert!(r.sweep_values("model.hidden").is_none());
        assert!(SpecResults::load(tmp.path(), "other").unwrap().is_none());
        assert_eq!(r.data_name(), None, "no job folders here");
        let c = tmp.path().join("sweep").join("c");
        std::fs::create_dir_all(&c).unwrap();
        write(
            &c,
            "job.yaml",
            "config:\n  data:\n    name: hri-2d-standin\n",
        );
        let six = r.subset("model.skills", 6).unwrap();
        assert_eq!(six.data_name().as_deref(), Some("hri-2d-standin"));
    }

    #[test]
    fn a_runs_table_without_its_key_columns_is_an_error_naming_the_fix() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = spec_dir(tmp.path());
        write(&dir, "runs.csv", "job_id,seed_index\na,0\n");
        let e = SpecResults::load(tmp.path(), "sweep")
            .err()
            .unwrap()
            .to_string();
        assert!(
            e.contains("best.test_ll") && e.contains("skid collect experiments/sweep.yaml"),
            "{e}"
        );
    }
}
