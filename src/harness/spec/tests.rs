//! Malformed specs, each with the error it must get (docs/harness.md lists them).
use std::path::Path;

use super::*;

const GOOD: &str = "dataset: synthetic-1d\nseeds: 3\n";

fn err(text: &[u8]) -> String {
    let e = Spec::parse(Path::new("experiments/bad.yaml"), text)
        .and_then(|s| crate::harness::Plan::new(&s, &Default::default()).map(|_| s));
    e.expect_err("a malformed spec was accepted").to_string()
}

/// (what is wrong, spec text, expected "file:line:col: `key`", a phrase of the fix).
pub(crate) const MALFORMED: &[(&str, &str, &str, &str)] = &[
    ("unknown top-level key", "dataset: synthetic-1d\nseeds: 3\nsedes: 3\n", "bad.yaml:3:1: `sedes`", "a spec has only `description`, `dataset`"),
    ("unknown key at depth 2", "dataset: synthetic-1d\nseeds: 3\nmodel:\n  skils: 4\n", "bad.yaml:4:3: `model.skils`", "`model` has `conditioning`, `hidden`, `linear`, `n_max`, `preprocess`, `search`, `search_cost`, `skill_sample`, `skills`, `soft_stop`"),
    ("unknown key at depth 3", "dataset: synthetic-1d\nseeds: 3\ntrain:\n  c_d: {start: 0, stop: 2}\n", "bad.yaml:4:19: `train.c_d.stop`", "`train.c_d` has `end`, `iterations`, `start`"),
    ("unknown key at depth 3 (data)", "dataset: synthetic-1d\nseeds: 3\ndata:\n  source:\n    goal_nose: 0.1\n", "bad.yaml:5:5: `data.source.goal_nose`", "has `augmentation_std`"),
    ("string for an integer", "dataset: synthetic-1d\nseeds: 3\nmodel: {skills: six}\n", "bad.yaml:3:17: `model.skills`", "expected a non-negative integer, found a string"),
    ("string for a float", "dataset: synthetic-1d\nseeds: 3\ntrain: {lr: fast}\n", "bad.yaml:3:13: `train.lr`", "expected a number, found a string"),
    ("list for a section", "dataset: synthetic-1d\nseeds: 3\nmodel: [1, 2]\n", "bad.yaml:3:8: `model`", "expected a mapping with keys `conditioning`, `hidden`"),
    ("float for an integer", "dataset: synthetic-1d\nseeds: 3\ntrain: {batch: 1.5}\n", "bad.yaml:3:16: `train.batch`", "expected a non-negative integer, found a float"),
    ("negative batch", "dataset: synthetic-1d\nseeds: 3\ntrain: {batch: -4}\n", "bad.yaml:3:16: `train.batch`", "-4 is not allowed: expected a non-negative integer"),
    ("negative seed count", "dataset: synthetic-1d\nseeds: -3\n", "bad.yaml:2:8: `seeds`", "-3 is not allowed: the number of seeds must be a positive integer"),
    ("zero seed count", "dataset: synthetic-1d\nseeds: 0\n", "bad.yaml:2:8: `seeds`", "0 is not allowed"),
    // Regression: a huge count exhausted memory while the plan was built.
    ("huge seed count", "dataset: synthetic-1d\nseeds: 100000000000\n", "bad.yaml:2:8: `seeds`", "100000000000 seeds is more than the 100000 jobs a spec may run"),
    ("huge sweep", "dataset: synthetic-1d\nseeds: 1000\nsweep:\n  model.skills: [2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30, 31, 32, 33, 34, 35, 36, 37, 38, 39, 40, 41, 42, 43, 44, 45, 46, 47, 48, 49, 50, 51, 52, 53, 54, 55, 56, 57, 58, 59, 60, 61, 62, 63, 64, 65, 66, 67, 68, 69, 70, 71, 72, 73, 74, 75, 76, 77, 78, 79, 80, 81, 82, 83, 84, 85, 86, 87, 88, 89, 90, 91, 92, 93, 94, 95, 96, 97, 98, 99, 100, 101, 102]\n", "bad.yaml:4:3: `sweep`", "makes more than the 100000 jobs"),
    ("empty seed list", "dataset: synthetic-1d\nseeds: []\n", "bad.yaml:2:8: `seeds`", "an empty list runs nothing"),
    ("repeated seed index", "dataset: synthetic-1d\nseeds: [0, 2, 0]\n", "bad.yaml:2:15: `seeds`", "seed index 0 is listed twice"),
    ("zero iterations", "dataset: synthetic-1d\nseeds: 3\ntrain:\n  iterations: 0\n", "bad.yaml:4:15: `train.iterations`", "0 is not allowed: train for at least 1 iteration"),
    ("S = 1", "dataset: synthetic-1d\nseeds: 3\nmodel: {skills: 1}\n", "bad.yaml:3:17: `model.skills`", "a skill library needs S >= 2"),
    ("S = 1 inside a sweep", "dataset: synthetic-1d\nseeds: 3\nsweep:\n  model.skills: [4, 1]\n", "bad.yaml:4:21: `model.skills`", "a skill library needs S >= 2"),
    ("zero eval interval", "dataset: synthetic-1d\nseeds: 3\neval_every: 0\n", "bad.yaml:3:13: `eval_every`", "must be a positive integer"),
    ("eval interval set twice", "dataset: synthetic-1d\nseeds: 3\ntrain: {eval_every: 10}\neval_every: 5\n", "bad.yaml:4:13: `eval_every`", "also set as `train.eval_every` at line 3"),
    ("empty sweep", "dataset: synthetic-1d\nseeds: 3\nsweep: {}\n", "bad.yaml:3:8: `sweep`", "an empty sweep"),
    ("empty sweep axis", "dataset: synthetic-1d\nseeds: 3\nsweep:\n  model.skills: []\n", "bad.yaml:4:17: `sweep.model.skills`", "an empty list sweeps nothing"),
    ("sweep axis not a list", "dataset: synthetic-1d\nseeds: 3\nsweep:\n  model.skills: 4\n", "bad.yaml:4:17: `sweep.model.skills`", "expected a list of values, found an integer"),
    ("sweep over an unknown path", "dataset: synthetic-1d\nseeds: 3\nsweep:\n  model.skils: [4, 6]\n", "bad.yaml:4:3: `sweep.model.skils`", "unknown key `skils`; `model` has"),
    ("sweep over an unknown section", "dataset: synthetic-1d\nseeds: 3\nsweep:\n  optim.lr: [1]\n", "bad.yaml:4:3: `sweep.optim.lr`", "a path starts with `data`, `method`, `model`, `peers`, `train`"),
    ("sweep over the run seed", "dataset: synthetic-1d\nseeds: 3\nsweep:\n  train.seed: [1, 2]\n", "bad.yaml:4:3: `sweep.train.seed`", "run seeds come from `seeds`"),
    ("repeated sweep value", "dataset: synthetic-1d\nseeds: 3\nsweep:\n  model.skills: [4, 6, 4]\n", "bad.yaml:4:24: `sweep.model.skills`", "the value 4 is listed twice"),
    ("overlapping sweeps", "dataset: synthetic-1d\nseeds: 3\nsweep:\n  train.c_d: [{end: 2}]\n  train.c_d.end: [1, 3]\n", "bad.yaml:5:3: `sweep.train.c_d.end`", "overlaps the sweep over `train.c_d`"),
    ("wrong type in a sweep", "dataset: synthetic-1d\nseeds: 3\nsweep:\n  train.lr: [0.001, high]\n", "bad.yaml:4:21: `sweep.train.lr`", "expected a number, found a string"),
    ("unknown data set", "dataset: synthetic-9d\nseeds: 3\n", "bad.yaml:1:10: `dataset`", "unknown data set `synthetic-9d`; allowed: `synthetic-1d`"),
    ("data set not a name", "dataset: [synthetic-1d]\nseeds: 3\n", "bad.yaml:1:10: `dataset`", "expected a preset name"),
    ("missing data set", "seeds: 3\n", "bad.yaml:1:1: `dataset`", "missing; give a preset name"),
    ("missing seeds", "dataset: synthetic-1d\n", "bad.yaml:1:1: `seeds`", "missing; give a count"),
    ("duplicate top-level key", "dataset: synthetic-1d\nseeds: 3\nseeds: 4\n", "bad.yaml:3:1: `seeds`", "is given twice (first at line 2, column 1)"),
    ("duplicate nested key", "dataset: synthetic-1d\nseeds: 3\nmodel:\n  skills: 4\n  skills: 8\n", "bad.yaml:5:3: `model.skills`", "is given twice (first at line 4, column 3)"),
    ("null value", "dataset: synthetic-1d\nseeds: 3\nmodel:\n  skills:\n", "bad.yaml:4:9: `model.skills`", "null is not allowed; remove the key to keep the preset's value 6"),
    ("fixed-length list too long", "dataset: synthetic-1d\nseeds: 3\ndata:\n  source: {duration_range: [0.7, 1.0, 1.3]}\n", "bad.yaml:4:28: `data.source.duration_range`", "invalid length 3"),
    ("two goals at one place", "dataset: synthetic-1d\nseeds: 3\ndata:\n  source: {goals: [[0.5], [0.5]]}\n", "bad.yaml:4:19: `data.source.goals`", "goals must be distinct"),
    ("YAML syntax error", "dataset: synthetic-1d\nseeds: 3\nmodel: {skills: 4\n", "bad.yaml:", "not valid YAML"),
    ("top level is a list", "- dataset: synthetic-1d\n", "bad.yaml:1:1: `(spec)`", "expected a mapping with the keys `description`"),
    ("empty file", "", "bad.yaml:1:1: `(spec)`", "found null"),
    ("non-finite float", "dataset: synthetic-1d\nseeds: 3\ntrain: {lr: .inf}\n", "bad.yaml:3:13: `(yaml)`", "non-finite float `.inf` rejected"),
    ("unknown conditioning", "dataset: synthetic-1d\nseeds: 3\nmodel:\n  conditioning: priors\n", "bad.yaml:4:17: `model.conditioning`", "unknown variant `priors`, expected one of `encoder`, `encoder-and-prior`, `prior`"),
    ("unknown method", "dataset: synthetic-1d\nseeds: 3\nmethod: hmm\n", "bad.yaml:3:9: `method`", "unknown variant `hmm`, expected one of `skid`, `velocity-minima`, `ar-hmm`"),
    ("peer parameter out of range", "dataset: synthetic-1d\nseeds: 3\nmethod: ar-hmm\npeers:\n  ar_hmm: {restarts: 0}\n", "bad.yaml:5:22: `peers.ar_hmm.restarts`", "0 is not allowed: must be >= 1"),
];

#[test]
fn every_malformed_spec_is_rejected_with_its_location_key_and_fix() {
    assert!(MALFORMED.len() >= 15);
    let mut wrong = Vec::new();
    for (what, text, at, fix) in MALFORMED {
        let msg = err(text.as_bytes());
        if !(msg.contains(at) && msg.contains(fix)) {
            wrong.push(format!("{what}: got\n  {msg}\nwant `{at}` and `{fix}`"));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

#[test]
fn a_non_utf8_spec_is_named_with_the_bad_byte() {
    let msg = err(b"dataset: synthetic-1d\nseeds: 3\ndescription: caf\xe9\n");
    assert!(
        msg.contains("bad.yaml:3:17: `(encoding)`: byte 0xe9 is not UTF-8"),
        "{msg}"
    );
}

#[test]
fn a_file_stem_that_cannot_name_a_folder_is_rejected() {
    let e = Spec::parse(Path::new("experiments/my spec.yaml"), GOOD.as_bytes())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("`(file name)`") && e.contains("`my spec`"),
        "{e}"
    );
}

#[test]
fn a_missing_file_names_the_file() {
    let e = Spec::load(Path::new("/nonexistent/nothing.yaml"))
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("/nonexistent/nothing.yaml: cannot read the spec"),
        "{e}"
    );
}

#[test]
fn a_bare_spec_name_is_answered_with_its_path() {
    // Unit tests run in the package root, where experiments/ is.
    let e = Spec::load(Path::new("synthetic-1d"))
        .unwrap_err()
        .to_string();
    assert!(
        e.ends_with("No such file or directory (os error 2); give the spec's path: experiments/synthetic-1d.yaml"),
        "{e}"
    );
    let e = Spec::load(Path::new("no-such-spec"))
        .unwrap_err()
        .to_string();
    assert!(e.ends_with("e.g. experiments/synthetic-1d.yaml"), "{e}");
}

#[test]
fn overrides_merge_onto_the_preset_and_keep_the_rest() {
    let text = "dataset: synthetic-1d\nseeds: [0, 4]\neval_every: 50\nmodel: {skills: 8}\ntrain:\n  lr: 1\n  c_d: {end: 2}\n";
    let s = Spec::parse(Path::new("x/ok.yaml"), text.as_bytes()).unwrap();
    assert_eq!((s.name.as_str(), s.seeds.clone()), ("ok", vec![0, 4]));
    let cfg: RunConfig = serde_json::from_value(s.base.clone()).unwrap();
    let preset = RunConfig::preset("synthetic-1d").unwrap();
    assert_eq!(
        (cfg.model.skills, cfg.model.hidden),
        (8, preset.model.hidden)
    );
    assert_eq!((cfg.train.lr, cfg.train.eval_every), (1.0, 50));
    assert_eq!(
        (
            cfg.train.c_d.start,
            cfg.train.c_d.end,
            cfg.train.c_d.iterations
        ),
        (0.0, 2.0, preset.train.c_d.iterations)
    );
    assert_eq!(cfg.data, preset.data);
}

#[test]
fn a_sweep_over_a_mapping_merges_each_value_onto_the_preset() {
    let text = "dataset: synthetic-1d\nseeds: 1\nsweep:\n  train.temperature: [{end: 0.5}, {start: 2, end: 0.1}]\n";
    let s = Spec::parse(Path::new("t.yaml"), text.as_bytes()).unwrap();
    let v = &s.sweep[0].values;
    assert_eq!(
        v[0],
        serde_json::json!({"start": 1.0, "end": 0.5, "iterations": 30000})
    );
    assert_eq!(
        v[1],
        serde_json::json!({"start": 2.0, "end": 0.1, "iterations": 30000})
    );
}
