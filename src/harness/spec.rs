//! Experiment specs: one YAML file names a data-set preset (paper Table I) and
//! states only what it changes, the run seeds and an optional sweep.
//!
//! Parsing goes raw YAML → located [`Node`] tree → [`Spec`] (preset merged with
//! the overrides, sweep axes checked against the preset). Every problem is a
//! [`SpecError`] naming the file, line, column, key and what is allowed, and is
//! found before any job runs. The format is documented in `docs/harness.md`.

use std::path::{Path, PathBuf};

use serde_json::Value as J;
use thiserror::Error;

use super::node::{Key, Loc, Node, Value};
use crate::config::{ConfigError, RunConfig};

/// Data-set presets that [`RunConfig::preset`] knows (the data module's list).
pub use crate::data::PRESETS as DATASETS;

/// Top-level keys of a spec, each with what it takes.
const TOP_KEYS: [(&str, &str); 11] = [
    ("description", "free text saying what the experiment shows"),
    ("dataset", "a preset name"),
    (
        "method",
        "`skid` (the default), `velocity-minima` or `ar-hmm` (docs/peers.md)",
    ),
    ("data", "a mapping of data-set fields to change"),
    ("model", "a mapping of model fields to change"),
    ("train", "a mapping of training fields to change"),
    ("peers", "a mapping of the peer methods' fields to change"),
    (
        "seeds",
        "a count (`seeds: 10`) or a list of seed indices (`seeds: [0, 3]`)",
    ),
    (
        "seeds_of",
        "the name of another spec in the same folder whose run seeds these jobs take (paired runs)",
    ),
    (
        "sweep",
        "a mapping from a dotted path (`model.skills`) to a list of values",
    ),
    (
        "eval_every",
        "evaluate every this many iterations (a positive integer)",
    ),
];

/// A spec that cannot be run, with where and why.
#[derive(Debug, Error)]
pub enum SpecError {
    #[error("{file}: cannot read the spec: {reason}{hint}")]
    Read {
        file: String,
        reason: std::io::Error,
        /// How to name an existing spec, when the file is not there.
        hint: String,
    },
    #[error("{file}:{line}:{column}: `{key}`: {problem}")]
    At {
        file: String,
        line: u64,
        column: u64,
        key: String,
        problem: String,
    },
}

/// A problem found while walking the tree, before the file name is attached.
#[derive(Debug)]
pub(crate) struct Problem {
    pub loc: Loc,
    pub key: String,
    pub problem: String,
}

fn problem(loc: Loc, key: impl Into<String>, text: impl Into<String>) -> Problem {
    Problem {
        loc,
        key: key.into(),
        problem: text.into(),
    }
}

impl Problem {
    pub fn in_file(self, file: &Path) -> SpecError {
        SpecError::At {
            file: file.display().to_string(),
            line: self.loc.line,
            column: self.loc.column,
            key: self.key,
            problem: self.problem,
        }
    }
}

/// One sweep axis: a dotted path and the full values it takes there.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    pub path: String,
    /// Each value already merged onto the preset's value at `path`.
    pub values: Vec<J>,
    /// Where each value was written, for errors found when a job is resolved.
    pub value_locs: Vec<Loc>,
}

/// A parsed spec: the preset with the spec's overrides, its seeds and sweep.
#[derive(Clone, Debug)]
pub struct Spec {
    /// The file stem; results go to `results/<name>/`.
    pub name: String,
    pub path: PathBuf,
    pub description: Option<String>,
    pub dataset: String,
    /// The Table I preset as a JSON tree, before the spec's changes.
    pub preset: J,
    /// The preset with `data`, `model`, `train` and `eval_every` merged in.
    pub base: J,
    /// Seed indices; each job's run seed is derived from one of them.
    pub seeds: Vec<u64>,
    /// The name run seeds are derived from: `seeds_of`, or the spec's own.
    pub seed_name: String,
    pub sweep: Vec<Axis>,
    /// Every leaf the spec set, as (dotted path, location).
    pub(crate) set_at: Vec<(String, Loc)>,
    pub(crate) dataset_loc: Loc,
}

/// For a spec file that does not exist: the path to give instead when a
/// spec of that name is under `experiments/` (a bare name was given).
fn missing_hint(path: &Path, e: &std::io::Error) -> String {
    if e.kind() != std::io::ErrorKind::NotFound {
        return String::new();
    }
    let named = Path::new("experiments").join(path).with_extension("yaml");
    if named.is_file() {
        format!("; give the spec's path: {}", named.display())
    } else {
        "; give the path of a spec file, e.g. experiments/synthetic-1d.yaml".into()
    }
}

impl Spec {
    /// Reads and checks a spec file; nothing is written anywhere.
    pub fn load(path: &Path) -> Result<Spec, SpecError> {
        let bytes = std::fs::read(path).map_err(|reason| SpecError::Read {
            file: path.display().to_string(),
            hint: missing_hint(path, &reason),
            reason,
        })?;
        Self::parse(path, &bytes)
    }

    /// Checks a spec given as bytes; `path` names it in errors and gives its name.
    pub fn parse(path: &Path, bytes: &[u8]) -> Result<Spec, SpecError> {
        Self::parse_inner(path, bytes).map_err(|p| p.in_file(path))
    }

    fn parse_inner(path: &Path, bytes: &[u8]) -> Result<Spec, Problem> {
        let name = spec_name(path)?;
        let text = utf8(bytes)?;
        let root = parse_yaml(text)?;
        let Value::Map(entries) = &root.value else {
            let loc = if root.loc.line == 0 {
                Loc { line: 1, column: 1 }
            } else {
                root.loc
            };
            return Err(problem(
                loc,
                "(spec)",
                format!(
                    "expected a mapping with the keys {}, found {}",
                    top_key_list(),
                    root.type_name()
                ),
            ));
        };
        check_top_keys(entries)?;
        let (dataset, dataset_loc) = dataset(&root)?;
        let preset = RunConfig::preset(&dataset)
            .map_err(|e| problem(dataset_loc, "dataset", e.to_string()))?
            .to_full_json();
        let mut set_at = Vec::new();
        let mut base = preset.clone();
        for section in ["method", "data", "model", "train", "peers"] {
            if let Some((_, node)) = root.get(section) {
                let merged = merge(&base[section], node, section, &mut set_at)?;
                base[section] = merged;
            }
        }
        eval_every(&root, &mut base, &mut set_at)?;
        let (seeds, sweep) = (seeds(&root)?, sweep(&root, &base)?);
        check_size(&root, &seeds, &sweep)?;
        let seed_name = seeds_of(&root, path)?.unwrap_or_else(|| name.clone());
        Ok(Spec {
            seed_name,
            name,
            path: path.to_path_buf(),
            description: description(&root)?,
            dataset,
            seeds,
            sweep,
            preset,
            base,
            set_at,
            dataset_loc,
        })
    }

    /// Where the spec set `field` (a dotted path, as [`ConfigError::field`] names it).
    pub(crate) fn locate(&self, field: &str) -> Option<Loc> {
        let related = |p: &str, f: &str| {
            p == f || p.starts_with(&format!("{f}.")) || f.starts_with(&format!("{p}."))
        };
        let candidates = field_candidates(field);
        candidates.iter().find_map(|f| {
            self.set_at
                .iter()
                .rev()
                .find(|(p, _)| related(p, f))
                .map(|(_, l)| *l)
        })
    }

    /// A [`ConfigError`] from [`RunConfig::validate`], placed where the spec set the field.
    pub(crate) fn config_problem(&self, err: &ConfigError, sweep_loc: Option<Loc>) -> Problem {
        let (loc, origin) = match (sweep_loc, self.locate(&err.field)) {
            (Some(l), _) => (l, ""),
            (None, Some(l)) => (l, ""),
            (None, None) => (self.dataset_loc, " (the value comes from the preset)"),
        };
        problem(
            loc,
            err.field.clone(),
            format!("{} is not allowed: {}{origin}", err.value, err.fix),
        )
    }
}

/// `model.hidden/linear` names two fields; try each.
fn field_candidates(field: &str) -> Vec<String> {
    let mut parts = field.split('/');
    let first = parts.next().unwrap_or_default().to_string();
    let prefix = first.rsplit_once('.').map(|(p, _)| p.to_string());
    let mut out = vec![first];
    for alt in parts {
        out.push(
            prefix
                .as_ref()
                .map_or(alt.to_string(), |p| format!("{p}.{alt}")),
        );
    }
    out
}

fn spec_name(path: &Path) -> Result<String, Problem> {
    let stem = path
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or_default();
    let ok = !stem.is_empty()
        && stem
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
    if ok {
        Ok(stem.to_string())
    } else {
        Err(problem(Loc { line: 1, column: 1 }, "(file name)", format!("the spec's file stem `{stem}` names its results folder; use only ASCII letters, digits, `-` and `_`")))
    }
}

fn utf8(bytes: &[u8]) -> Result<&str, Problem> {
    std::str::from_utf8(bytes).map_err(|e| {
        let good = &bytes[..e.valid_up_to()];
        let line = good.iter().filter(|&&b| b == b'\n').count() as u64 + 1;
        let line_start = good.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        let column = String::from_utf8_lossy(&good[line_start..]).chars().count() as u64 + 1;
        problem(
            Loc { line, column },
            "(encoding)",
            format!(
                "byte 0x{:02x} is not UTF-8; save the spec as UTF-8",
                bytes[e.valid_up_to()]
            ),
        )
    })
}

fn parse_yaml(text: &str) -> Result<Node, Problem> {
    let mut options = serde_saphyr::Options::default();
    options.duplicate_keys = serde_saphyr::DuplicateKeyPolicy::PassThrough;
    options.with_snippet = false;
    let root: Node = serde_saphyr::from_str_with_options(text, options).map_err(|e| {
        let loc = e
            .location()
            .map(Loc::from)
            .unwrap_or(Loc { line: 1, column: 1 });
        problem(
            loc,
            "(yaml)",
            format!("not valid YAML: {}", first_line(&e.to_string())),
        )
    })?;
    reject_duplicates(&root, "")?;
    Ok(root)
}

fn first_line(s: &str) -> String {
    s.lines().next().unwrap_or_default().trim().to_string()
}

/// YAML requires unique keys; a repeated key is a mistake, never an override.
fn reject_duplicates(node: &Node, path: &str) -> Result<(), Problem> {
    match &node.value {
        Value::Map(entries) => {
            for (i, (k, v)) in entries.iter().enumerate() {
                let full = join(path, &k.name);
                if let Some((first, _)) = entries[..i].iter().find(|(f, _)| f.name == k.name) {
                    return Err(problem(
                        k.loc,
                        full,
                        format!(
                            "is given twice (first at line {}, column {}); keep one",
                            first.loc.line, first.loc.column
                        ),
                    ));
                }
                reject_duplicates(v, &full)?;
            }
        }
        Value::Seq(items) => items.iter().try_for_each(|n| reject_duplicates(n, path))?,
        _ => {}
    }
    Ok(())
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

fn top_key_list() -> String {
    TOP_KEYS
        .iter()
        .map(|(k, _)| format!("`{k}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn check_top_keys(entries: &[(Key, Node)]) -> Result<(), Problem> {
    for (k, _) in entries {
        if !TOP_KEYS.iter().any(|(name, _)| *name == k.name) {
            return Err(problem(
                k.loc,
                k.name.clone(),
                format!("unknown key; a spec has only {}", top_key_list()),
            ));
        }
    }
    Ok(())
}

fn required<'a>(root: &'a Node, key: &str) -> Result<&'a Node, Problem> {
    let what = TOP_KEYS
        .iter()
        .find(|(k, _)| *k == key)
        .map_or("", |(_, w)| w);
    root.get(key).map(|(_, n)| n).ok_or_else(|| {
        problem(
            Loc { line: 1, column: 1 },
            key,
            format!("missing; give {what}"),
        )
    })
}

fn dataset(root: &Node) -> Result<(String, Loc), Problem> {
    let node = required(root, "dataset")?;
    let allowed = DATASETS.map(|d| format!("`{d}`")).join(", ");
    match &node.value {
        Value::Str(s) if DATASETS.contains(&s.as_str()) => Ok((s.clone(), node.loc)),
        Value::Str(s) => Err(problem(
            node.loc,
            "dataset",
            format!("unknown data set `{s}`; allowed: {allowed}"),
        )),
        _ => Err(problem(
            node.loc,
            "dataset",
            format!(
                "expected a preset name ({allowed}), found {}",
                node.type_name()
            ),
        )),
    }
}

fn description(root: &Node) -> Result<Option<String>, Problem> {
    match root.get("description") {
        None => Ok(None),
        Some((
            _,
            Node {
                value: Value::Str(s),
                ..
            },
        )) => Ok(Some(s.clone())),
        Some((_, n)) => Err(problem(
            n.loc,
            "description",
            format!("expected text, found {}", n.type_name()),
        )),
    }
}

/// `seeds_of: NAME`: another spec of the same folder, whose run seeds the
/// jobs take, so a change that acts only at test time (`model.search`) is
/// compared on the very same training runs.
fn seeds_of(root: &Node, path: &Path) -> Result<Option<String>, Problem> {
    let Some((_, n)) = root.get("seeds_of") else {
        return Ok(None);
    };
    let Value::Str(other) = &n.value else {
        return Err(problem(
            n.loc,
            "seeds_of",
            format!("expected a spec name, found {}", n.type_name()),
        ));
    };
    let file = path.with_file_name(format!("{other}.yaml"));
    if !file.is_file() {
        return Err(problem(
            n.loc,
            "seeds_of",
            format!(
                "no spec `{other}` beside this one ({} does not exist): name a spec file without `.yaml`",
                file.display()
            ),
        ));
    }
    Ok(Some(other.clone()))
}

fn positive_int(node: &Node, key: &str, what: &str) -> Result<u64, Problem> {
    match node.value {
        Value::Int(i) if i >= 1 && i <= u64::MAX as i128 => Ok(i as u64),
        Value::Int(i) => Err(problem(
            node.loc,
            key,
            format!("{i} is not allowed: {what} must be a positive integer"),
        )),
        _ => Err(problem(
            node.loc,
            key,
            format!(
                "expected a positive integer ({what}), found {}",
                node.type_name()
            ),
        )),
    }
}

fn eval_every(root: &Node, base: &mut J, set_at: &mut Vec<(String, Loc)>) -> Result<(), Problem> {
    let Some((_, node)) = root.get("eval_every") else {
        return Ok(());
    };
    if let Some((_, l)) = set_at.iter().find(|(p, _)| p == "train.eval_every") {
        return Err(problem(
            node.loc,
            "eval_every",
            format!(
                "also set as `train.eval_every` at line {}; set it once",
                l.line
            ),
        ));
    }
    base["train"]["eval_every"] = J::from(positive_int(node, "eval_every", "the eval interval")?);
    set_at.push(("train.eval_every".into(), node.loc));
    Ok(())
}

/// The most jobs a spec may expand into. Far above any study here (the
/// largest has 60); it keeps a typo like `seeds: 1000000000` from exhausting
/// memory while the plan is built (found by the `spec_parser` fuzz target).
pub const MAX_JOBS: u64 = 100_000;

/// Fails if sweep points × seeds is more than [`MAX_JOBS`], before any job is built.
fn check_size(root: &Node, seeds: &[u64], sweep: &[Axis]) -> Result<(), Problem> {
    let jobs = sweep.iter().try_fold(seeds.len() as u64, |n, a| {
        n.checked_mul(a.values.len() as u64)
    });
    match jobs {
        Some(n) if n <= MAX_JOBS => Ok(()),
        _ => Err(problem(
            root.get("sweep").map_or(root.loc, |(_, n)| n.loc),
            "sweep",
            format!(
                "the sweep times the seeds makes more than the {MAX_JOBS} jobs a spec may run; \
                 split the study into several specs"
            ),
        )),
    }
}

fn seeds(root: &Node) -> Result<Vec<u64>, Problem> {
    let node = required(root, "seeds")?;
    match &node.value {
        Value::Int(_) => match positive_int(node, "seeds", "the number of seeds")? {
            n if n > MAX_JOBS => Err(problem(
                node.loc,
                "seeds",
                format!("{n} seeds is more than the {MAX_JOBS} jobs a spec may run; split the study into several specs"),
            )),
            n => Ok((0..n).collect()),
        },
        Value::Seq(items) if items.is_empty() => Err(problem(
            node.loc,
            "seeds",
            "an empty list runs nothing; give at least one seed index",
        )),
        Value::Seq(items) => {
            let mut out = Vec::new();
            for item in items {
                let s = match item.value {
                    Value::Int(i) if i >= 0 && i <= u64::MAX as i128 => i as u64,
                    _ => {
                        return Err(problem(
                            item.loc,
                            "seeds",
                            format!("a seed index must be an integer >= 0, found {item}"),
                        ))
                    }
                };
                if out.contains(&s) {
                    return Err(problem(
                        item.loc,
                        "seeds",
                        format!("seed index {s} is listed twice"),
                    ));
                }
                out.push(s);
            }
            Ok(out)
        }
        _ => Err(problem(
            node.loc,
            "seeds",
            format!(
                "expected a count (`seeds: 10`) or a list of seed indices, found {}",
                node.type_name()
            ),
        )),
    }
}

/// The keys of a JSON object, for "allowed: ..." messages.
fn allowed_keys(obj: &serde_json::Map<String, J>) -> String {
    obj.keys()
        .map(|k| format!("`{k}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn json_type(v: &J) -> &'static str {
    match v {
        J::Null => "null",
        J::Bool(_) => "a boolean",
        J::Number(n) if n.is_u64() => "a non-negative integer",
        J::Number(n) if n.is_i64() => "an integer",
        J::Number(_) => "a number",
        J::String(_) => "a string",
        J::Array(_) => "a list",
        J::Object(_) => "a mapping",
    }
}

/// `node` merged onto the preset value `base` at `path`: mappings merge key by
/// key, anything else replaces the preset value after a type check. Records
/// every leaf it sets in `set_at`.
pub(crate) fn merge(
    base: &J,
    node: &Node,
    path: &str,
    set_at: &mut Vec<(String, Loc)>,
) -> Result<J, Problem> {
    let mismatch = || {
        problem(
            node.loc,
            path,
            format!(
                "expected {}, found {} ({node})",
                json_type(base),
                node.type_name()
            ),
        )
    };
    if matches!(node.value, Value::Null) {
        return Err(problem(
            node.loc,
            path,
            format!("null is not allowed; remove the key to keep the preset's value {base}"),
        ));
    }
    let merged = match (base, &node.value) {
        (J::Object(obj), Value::Map(entries)) if switches_kind(obj, entries) => {
            // Another variant of a tagged enum (`data.source.kind: csv`) has other
            // fields: it replaces the preset's whole, and deserialising checks them.
            node.to_json()
        }
        (J::Object(obj), Value::Map(entries)) => {
            let mut out = obj.clone();
            for (k, v) in entries {
                let full = join(path, &k.name);
                let Some(old) = obj.get(&k.name) else {
                    return Err(problem(
                        k.loc,
                        full,
                        format!("unknown key; `{path}` has {}", allowed_keys(obj)),
                    ));
                };
                out.insert(k.name.clone(), merge(old, v, &full, set_at)?);
            }
            return Ok(J::Object(out));
        }
        (J::Object(obj), _) => {
            return Err(problem(
                node.loc,
                path,
                format!(
                    "expected a mapping with keys {}, found {}",
                    allowed_keys(obj),
                    node.type_name()
                ),
            ))
        }
        (J::Array(items), Value::Seq(nodes)) => {
            let mut out = Vec::new();
            for n in nodes {
                out.push(match items.first() {
                    Some(first) => merge(first, n, path, &mut Vec::new())?,
                    None => n.to_json(),
                });
            }
            J::Array(out)
        }
        (J::Number(n), Value::Int(i)) if n.is_u64() => match u64::try_from(*i) {
            Ok(u) => J::from(u),
            Err(_) => {
                return Err(problem(
                    node.loc,
                    path,
                    format!("{i} is not allowed: expected a non-negative integer"),
                ))
            }
        },
        (J::Number(n), Value::Int(i)) if n.is_i64() => {
            i64::try_from(*i).map(J::from).map_err(|_| mismatch())?
        }
        (J::Number(n), Value::Int(i)) if n.is_f64() => J::from(*i as f64),
        (J::Number(n), Value::Float(f)) if n.is_f64() => match serde_json::Number::from_f64(*f) {
            Some(x) => J::Number(x),
            None => {
                return Err(problem(
                    node.loc,
                    path,
                    format!("{f} is not allowed: expected a finite number"),
                ))
            }
        },
        (J::String(_), Value::Str(s)) => J::String(s.clone()),
        (J::Bool(_), Value::Bool(b)) => J::Bool(*b),
        (J::Null, _) => node.to_json(),
        _ => return Err(mismatch()),
    };
    set_at.push((path.to_string(), node.loc));
    Ok(merged)
}

/// True if `entries` set the `kind` tag of the preset mapping `obj` to another variant.
fn switches_kind(obj: &serde_json::Map<String, J>, entries: &[(Key, Node)]) -> bool {
    let Some(J::String(old)) = obj.get("kind") else {
        return false;
    };
    entries
        .iter()
        .any(|(k, v)| k.name == "kind" && matches!(&v.value, Value::Str(s) if s != old))
}

/// The value at a dotted `path` of `tree`, or a problem naming the first unknown segment.
pub(crate) fn lookup<'a>(tree: &'a J, path: &str, loc: Loc) -> Result<&'a J, Problem> {
    let mut here = tree;
    let mut walked = String::new();
    for seg in path.split('.') {
        let obj = here.as_object().ok_or_else(|| {
            problem(
                loc,
                path,
                format!(
                    "`{walked}` is {}, not a mapping; it has no key `{seg}`",
                    json_type(here)
                ),
            )
        })?;
        here = obj.get(seg).ok_or_else(|| {
            let scope = if walked.is_empty() {
                "a path starts with".to_string()
            } else {
                format!("`{walked}` has")
            };
            problem(
                loc,
                path,
                format!("unknown key `{seg}`; {scope} {}", allowed_keys(obj)),
            )
        })?;
        walked = join(&walked, seg);
    }
    Ok(here)
}

fn sweep(root: &Node, base: &J) -> Result<Vec<Axis>, Problem> {
    let Some((_, node)) = root.get("sweep") else {
        return Ok(Vec::new());
    };
    let Value::Map(entries) = &node.value else {
        return Err(problem(
            node.loc,
            "sweep",
            format!(
                "expected a mapping from a dotted path to a list of values, found {}",
                node.type_name()
            ),
        ));
    };
    if entries.is_empty() {
        return Err(problem(node.loc, "sweep", "an empty sweep; give at least one path with its values, e.g. `model.skills: [4, 6, 8]`, or remove `sweep`"));
    }
    let mut axes: Vec<Axis> = Vec::new();
    for (k, v) in entries {
        let key = format!("sweep.{}", k.name);
        if k.name == "train.seed" {
            return Err(problem(
                k.loc,
                key,
                "run seeds come from `seeds`; they cannot be swept",
            ));
        }
        let old = lookup(base, &k.name, k.loc).map_err(|p| Problem {
            key: key.clone(),
            ..p
        })?;
        if let Some(a) = axes.iter().find(|a| {
            a.path.starts_with(&format!("{}.", k.name))
                || k.name.starts_with(&format!("{}.", a.path))
        }) {
            return Err(problem(
                k.loc,
                key,
                format!("overlaps the sweep over `{}`; sweep a path once", a.path),
            ));
        }
        axes.push(axis(k, v, old, &key)?);
    }
    Ok(axes)
}

fn axis(k: &Key, v: &Node, old: &J, key: &str) -> Result<Axis, Problem> {
    let Value::Seq(items) = &v.value else {
        return Err(problem(
            v.loc,
            key,
            format!("expected a list of values, found {} ({v})", v.type_name()),
        ));
    };
    if items.is_empty() {
        return Err(problem(
            v.loc,
            key,
            "an empty list sweeps nothing; give at least one value",
        ));
    }
    let mut values = Vec::new();
    for item in items {
        let merged = merge(old, item, &k.name, &mut Vec::new()).map_err(|p| Problem {
            key: key.to_string(),
            ..p
        })?;
        if values.contains(&merged) {
            return Err(problem(
                item.loc,
                key,
                format!("the value {item} is listed twice"),
            ));
        }
        values.push(merged);
    }
    Ok(Axis {
        path: k.name.clone(),
        values,
        value_locs: items.iter().map(|n| n.loc).collect(),
    })
}

#[cfg(test)]
mod tests;
