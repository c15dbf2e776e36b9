//! A spec expands into jobs: sweep points × seeds, each a fully resolved
//! [`RunConfig`] whose SHA-256 is the job's id.
//!
//! A job's run seed is derived from (spec name, sweep point, seed index) and
//! nothing else, so no worker, shard or machine can change it.

use std::fmt;
use std::str::FromStr;

use serde_json::Value as J;
use sha2::{Digest, Sha256};
use thiserror::Error;

use super::spec::{lookup, Problem, Spec, SpecError};
use crate::config::RunConfig;

/// One run: a resolved config and where it sits in its spec.
#[derive(Clone, Debug, PartialEq)]
pub struct Job {
    /// SHA-256 (hex) of the canonical JSON of `config`.
    pub id: String,
    pub spec: String,
    pub seed_index: u64,
    /// Sweep path → value of this job, in the spec's axis order.
    pub point: Vec<(String, J)>,
    pub config: RunConfig,
}

/// Every job of a spec (after `--seeds`, `--iterations` and `--shard`), in plan order.
#[derive(Clone, Debug)]
pub struct Plan {
    pub spec: String,
    pub jobs: Vec<Job>,
}

/// Command-line changes to a spec's plan.
#[derive(Clone, Debug, Default)]
pub struct PlanOptions {
    /// Keep only seed indices in this half-open range.
    pub seeds: Option<SeedRange>,
    /// Train this many iterations (schedules scaled to match); enters the job id.
    pub iterations: Option<u64>,
    pub shard: Option<Shard>,
}

/// `A..B` (half-open, like Rust) or a single index `A`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SeedRange {
    pub start: u64,
    pub end: u64,
}

/// `I/N`: the I-th (1-based) of N disjoint slices of a plan.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: u64,
    pub count: u64,
}

#[derive(Debug, Error, PartialEq)]
#[error("`{text}` is not {what}")]
pub struct ArgError {
    text: String,
    what: &'static str,
}

impl FromStr for SeedRange {
    type Err = ArgError;
    fn from_str(s: &str) -> Result<Self, ArgError> {
        let err = || ArgError {
            text: s.into(),
            what: "a seed range: give `A..B` (A included, B not, A < B) or one index `A`",
        };
        let (start, end) = match s.split_once("..") {
            Some((a, b)) => (
                a.trim().parse().map_err(|_| err())?,
                b.trim().parse().map_err(|_| err())?,
            ),
            None => {
                let a: u64 = s.trim().parse().map_err(|_| err())?;
                (a, a + 1)
            }
        };
        if start < end {
            Ok(SeedRange { start, end })
        } else {
            Err(err())
        }
    }
}

impl FromStr for Shard {
    type Err = ArgError;
    fn from_str(s: &str) -> Result<Self, ArgError> {
        let err = || ArgError {
            text: s.into(),
            what: "a shard: give `I/N` with 1 <= I <= N",
        };
        let (i, n) = s.split_once('/').ok_or_else(err)?;
        let (index, count): (u64, u64) = (
            i.trim().parse().map_err(|_| err())?,
            n.trim().parse().map_err(|_| err())?,
        );
        if index >= 1 && index <= count {
            Ok(Shard { index, count })
        } else {
            Err(err())
        }
    }
}

impl fmt::Display for SeedRange {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}..{}", self.start, self.end)
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl Plan {
    /// Expands and checks every job of `spec`. Every job is resolved and validated,
    /// including those another shard will run, so all shards accept or reject a spec alike.
    pub fn new(spec: &Spec, opts: &PlanOptions) -> Result<Plan, SpecError> {
        let seeds: Vec<u64> = match opts.seeds {
            None => spec.seeds.clone(),
            Some(r) => spec
                .seeds
                .iter()
                .copied()
                .filter(|s| (r.start..r.end).contains(s))
                .collect(),
        };
        if seeds.is_empty() {
            let problem = format!(
                "--seeds {}..{} selects none of the spec's seed indices {:?}",
                opts.seeds.map_or(0, |r| r.start),
                opts.seeds.map_or(0, |r| r.end),
                spec.seeds
            );
            return Err(SpecError::At {
                file: spec.path.display().to_string(),
                line: 0,
                column: 0,
                key: "seeds".into(),
                problem,
            });
        }
        let mut jobs = Vec::new();
        for point in grid(spec) {
            for &seed_index in &seeds {
                jobs.push(
                    resolve(spec, &point, seed_index, opts.iterations)
                        .map_err(|p| p.in_file(&spec.path))?,
                );
            }
        }
        if let Some(s) = opts.shard {
            jobs = jobs
                .into_iter()
                .enumerate()
                .filter(|(i, _)| *i as u64 % s.count == s.index - 1)
                .map(|(_, j)| j)
                .collect();
        }
        Ok(Plan {
            spec: spec.name.clone(),
            jobs,
        })
    }
}

/// All sweep points as value indices per axis, first axis outermost.
fn grid(spec: &Spec) -> Vec<Vec<usize>> {
    let mut points = vec![Vec::new()];
    for axis in &spec.sweep {
        points = points
            .into_iter()
            .flat_map(|p| (0..axis.values.len()).map(move |i| [p.clone(), vec![i]].concat()))
            .collect();
    }
    points
}

fn set_path(tree: &mut J, path: &str, value: J) {
    let mut here = tree;
    for seg in path.split('.') {
        here = &mut here[seg];
    }
    *here = value;
}

/// The run seed of a job: the first 53 bits of SHA-256 over (spec, point, index),
/// so any JSON reader holds it exactly.
pub fn derive_seed(spec: &str, point: &[(String, J)], seed_index: u64) -> u64 {
    let point: serde_json::Map<String, J> = point.iter().cloned().collect();
    let key = serde_json::json!({ "spec": spec, "point": point, "seed_index": seed_index });
    let digest = Sha256::digest(canonical_json(&key).as_bytes());
    u64::from_be_bytes(digest[..8].try_into().expect("8 bytes")) >> 11
}

fn resolve(
    spec: &Spec,
    point: &[usize],
    seed_index: u64,
    iterations: Option<u64>,
) -> Result<Job, Problem> {
    let mut tree = spec.base.clone();
    let mut values = Vec::new();
    for (axis, &i) in spec.sweep.iter().zip(point) {
        set_path(&mut tree, &axis.path, axis.values[i].clone());
        values.push((axis.path.clone(), axis.values[i].clone()));
    }
    let sweep_loc = |field: &str| {
        spec.sweep
            .iter()
            .zip(point)
            .find(|(a, _)| {
                field
                    .split('/')
                    .any(|f| f == a.path || f.starts_with(&format!("{}.", a.path)))
            })
            .map(|(a, &i)| a.value_locs[i])
    };
    let mut config = deserialize(spec, &tree)?;
    config.train.seed = derive_seed(&spec.seed_name, &values, seed_index);
    if let Some(it) = iterations {
        config.shorten(it);
    }
    config
        .validate()
        .map_err(|e| spec.config_problem(&e, sweep_loc(&e.field)))?;
    Ok(Job {
        id: job_id(&config),
        spec: spec.name.clone(),
        seed_index,
        point: values,
        config,
    })
}

/// The merged tree as a [`RunConfig`]; a type the merge could not check (e.g. a
/// fixed-length list) is blamed on the first spec leaf that alone breaks the preset.
fn deserialize(spec: &Spec, tree: &J) -> Result<RunConfig, Problem> {
    let err = match serde_json::from_value::<RunConfig>(tree.clone()) {
        Ok(c) => return Ok(c),
        Err(e) => e,
    };
    for (path, loc) in &spec.set_at {
        let mut alone = spec.preset.clone();
        let Ok(v) = lookup(tree, path, *loc) else {
            continue;
        };
        set_path(&mut alone, path, v.clone());
        if let Err(e) = serde_json::from_value::<RunConfig>(alone) {
            return Err(Problem {
                loc: *loc,
                key: path.clone(),
                problem: format!("not allowed here: {e}"),
            });
        }
    }
    Err(Problem {
        loc: spec.dataset_loc,
        key: "(config)".into(),
        problem: format!("the resolved config is not a valid run config: {err}"),
    })
}

/// JSON with object keys sorted at every depth and no whitespace: the form hashed into job ids.
pub fn canonical_json(v: &J) -> String {
    match v {
        J::Object(obj) => {
            let mut keys: Vec<&String> = obj.keys().collect();
            keys.sort();
            let body: Vec<String> = keys
                .iter()
                .map(|k| format!("{}:{}", J::String((*k).clone()), canonical_json(&obj[*k])))
                .collect();
            format!("{{{}}}", body.join(","))
        }
        J::Array(items) => format!(
            "[{}]",
            items
                .iter()
                .map(canonical_json)
                .collect::<Vec<_>>()
                .join(",")
        ),
        other => other.to_string(),
    }
}

/// The version of the numerics: bump it with any change that alters the bits of
/// a training run (a kernel, a math library, a crate version, the order of a
/// sum), so new runs get new job ids and never mix with old ones in one table,
/// while old results stay verifiable at their recorded commit
/// (docs/reproducibility.md). Version 1 is every result up to now.
pub const NUMERIC_VERSION: u32 = 1;

/// The job id of a config under [`NUMERIC_VERSION`] ([`job_id_at`]).
pub fn job_id(config: &RunConfig) -> String {
    job_id_at(config, NUMERIC_VERSION)
}

/// The SHA-256 (hex) of a config's canonical JSON; from numeric version 2 on,
/// of `{"config": …, "numeric_version": N}` instead, so version 1 keeps the ids
/// of every stored result.
pub fn job_id_at(config: &RunConfig, numeric_version: u32) -> String {
    let tree = serde_json::to_value(config).expect("a RunConfig serialises to JSON");
    let tree = if numeric_version <= 1 {
        tree
    } else {
        serde_json::json!({ "config": tree, "numeric_version": numeric_version })
    };
    hex(&Sha256::digest(canonical_json(&tree).as_bytes()))
}

pub(crate) fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use super::*;

    const SWEEP: &str = "dataset: synthetic-1d\nseeds: 2\nsweep:\n  model.skills: [4, 6, 8]\n";

    fn plan(text: &str, opts: &PlanOptions) -> Plan {
        Plan::new(
            &Spec::parse(Path::new("sw.yaml"), text.as_bytes()).unwrap(),
            opts,
        )
        .unwrap()
    }

    /// Version 1 is the plain hash of the config (the ids under results/);
    /// every later version gives every config a new id.
    #[test]
    fn the_numeric_version_enters_the_job_id_from_version_2() {
        let cfg = crate::config::RunConfig::preset("synthetic-1d").unwrap();
        let tree = serde_json::to_value(&cfg).unwrap();
        let plain = hex(&Sha256::digest(canonical_json(&tree).as_bytes()));
        assert_eq!(
            NUMERIC_VERSION, 1,
            "a numeric version bump needs results/ rerun"
        );
        assert_eq!(job_id(&cfg), plain);
        assert_eq!(job_id_at(&cfg, 1), plain);
        let v2 = job_id_at(&cfg, 2);
        assert_ne!(v2, plain);
        assert_ne!(job_id_at(&cfg, 3), v2);
    }

    #[test]
    fn a_sweep_expands_into_points_times_seeds_in_spec_order() {
        let p = plan(SWEEP, &PlanOptions::default());
        let got: Vec<(usize, u64)> = p
            .jobs
            .iter()
            .map(|j| (j.config.model.skills, j.seed_index))
            .collect();
        assert_eq!(got, [(4, 0), (4, 1), (6, 0), (6, 1), (8, 0), (8, 1)]);
        let mut ids: Vec<&str> = p.jobs.iter().map(|j| j.id.as_str()).collect();
        ids.sort();
        ids.dedup();
        assert_eq!(ids.len(), 6);
        assert!(p
            .jobs
            .iter()
            .all(|j| j.id == job_id(&j.config) && j.id.len() == 64));
        assert_eq!(
            p.jobs[2].point,
            vec![("model.skills".to_string(), J::from(6u64))]
        );
    }

    #[test]
    fn run_seeds_depend_only_on_spec_point_and_index() {
        let full = plan(SWEEP, &PlanOptions::default());
        let one = plan(
            SWEEP,
            &PlanOptions {
                seeds: Some("1".parse().unwrap()),
                shard: Some("2/2".parse().unwrap()),
                ..Default::default()
            },
        );
        let same = full
            .jobs
            .iter()
            .find(|j| j.id == one.jobs[0].id)
            .expect("the shard's job is in the full plan");
        assert_eq!(
            (same.seed_index, same.config.train.seed),
            (1, one.jobs[0].config.train.seed)
        );
        let seeds: Vec<u64> = full.jobs.iter().map(|j| j.config.train.seed).collect();
        assert!(seeds.iter().all(|&s| s < 1 << 53));
        assert_ne!(
            seeds[0], seeds[2],
            "different sweep points get different seeds"
        );
        assert_eq!(derive_seed("sw", &full.jobs[0].point, 0), seeds[0]);
        assert_ne!(
            derive_seed("other", &full.jobs[0].point, 0),
            seeds[0],
            "the spec name enters the seed"
        );
    }

    /// `seeds_of`: the jobs take the named spec's run seeds (a test-time
    /// change on the same training runs); a name with no spec file is refused.
    #[test]
    fn seeds_of_takes_the_run_seeds_of_the_named_spec() {
        let dir = tempfile::tempdir().unwrap();
        let base = "dataset: synthetic-1d\nseeds: 2\n";
        std::fs::write(dir.path().join("first.yaml"), base).unwrap();
        let paired = format!("{base}seeds_of: first\nmodel: {{search: 4}}\n");
        let load = |name: &str, text: &str| {
            Spec::parse(&dir.path().join(format!("{name}.yaml")), text.as_bytes())
        };
        let seeds = |spec: &Spec| -> Vec<u64> {
            let p = Plan::new(spec, &PlanOptions::default()).unwrap();
            p.jobs.iter().map(|j| j.config.train.seed).collect()
        };
        let first = load("first", base).unwrap();
        let second = load("second", &paired).unwrap();
        let alone = load("second", base).unwrap();
        assert_eq!(seeds(&second), seeds(&first));
        assert_ne!(seeds(&alone), seeds(&first));
        let err = load("third", &format!("{base}seeds_of: firts\n"))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("`seeds_of`") && err.contains("no spec `firts`"),
            "{err}"
        );
    }

    #[test]
    fn shards_are_disjoint_and_cover_the_plan() {
        let full = plan(SWEEP, &PlanOptions::default());
        let mut union: Vec<String> = Vec::new();
        for i in 1..=4 {
            let s = plan(
                SWEEP,
                &PlanOptions {
                    shard: Some(Shard { index: i, count: 4 }),
                    ..Default::default()
                },
            );
            assert!(s.jobs.iter().all(|j| !union.contains(&j.id)));
            union.extend(s.jobs.into_iter().map(|j| j.id));
        }
        union.sort();
        let mut all: Vec<String> = full.jobs.into_iter().map(|j| j.id).collect();
        all.sort();
        assert_eq!(union, all);
    }

    #[test]
    fn an_iterations_override_shortens_schedules_and_changes_the_id() {
        let full = plan(SWEEP, &PlanOptions::default());
        let quick = plan(
            SWEEP,
            &PlanOptions {
                iterations: Some(300),
                ..Default::default()
            },
        );
        let (f, q) = (&full.jobs[0].config.train, &quick.jobs[0].config.train);
        assert_eq!(
            (q.iterations, q.c_d.iterations, q.temperature.iterations),
            (300, 300, 300)
        );
        assert_eq!((f.seed, f.c_d.end), (q.seed, q.c_d.end));
        assert_ne!(full.jobs[0].id, quick.jobs[0].id);
    }

    #[test]
    fn a_seed_range_that_selects_nothing_is_an_error() {
        let spec = Spec::parse(Path::new("sw.yaml"), SWEEP.as_bytes()).unwrap();
        let e = Plan::new(
            &spec,
            &PlanOptions {
                seeds: Some("5..9".parse().unwrap()),
                ..Default::default()
            },
        )
        .unwrap_err();
        assert!(
            e.to_string()
                .contains("--seeds 5..9 selects none of the spec's seed indices [0, 1]"),
            "{e}"
        );
    }

    #[test]
    fn canonical_json_sorts_keys_at_every_depth() {
        let v = serde_json::json!({"b": {"z": 1, "a": [2.5, {"y": null, "x": "s"}]}, "a": true});
        assert_eq!(
            canonical_json(&v),
            r#"{"a":true,"b":{"a":[2.5,{"x":"s","y":null}],"z":1}}"#
        );
    }

    #[test]
    fn seed_ranges_and_shards_parse_or_explain() {
        assert_eq!(
            "2..5".parse::<SeedRange>(),
            Ok(SeedRange { start: 2, end: 5 })
        );
        assert_eq!("7".parse::<SeedRange>(), Ok(SeedRange { start: 7, end: 8 }));
        assert!("5..5"
            .parse::<SeedRange>()
            .unwrap_err()
            .to_string()
            .contains("A < B"));
        assert_eq!("3/4".parse::<Shard>(), Ok(Shard { index: 3, count: 4 }));
        for bad in ["0/4", "5/4", "1", "a/b"] {
            assert!(
                bad.parse::<Shard>()
                    .unwrap_err()
                    .to_string()
                    .contains("1 <= I <= N"),
                "{bad}"
            );
        }
    }
}
