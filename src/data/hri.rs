//! The 2-D HRI stand-in (paper Sec. III, "2D Human-Robot-Interaction"). The real
//! data (tracked hand of one person in the collaborative task of Koert et al. 2019)
//! is not public; this simulates its recipe: 10 long task executions of a hand
//! moving among 4 goal locations in a fixed order, 1,000 random cuts at goal visits
//! spanning 2–5 goals, augmented to 30,000 trajectories.
//!
//! The task is a cycle of goal visits (default 0 → 1 → 2 → 1 → 3 → 0: parts bin,
//! assembly spot, screw tray, assembly spot, hand-over point), so only the cycle's
//! 5 transitions occur ("ideally 5 different skills").

use rand::Rng;
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

use super::augment::Augmenter;
use super::human::{perform, HumanVariation, Performance};
use super::resample::{augmented, resample, truth_in_steps, Base, Recording, TimedTruth};
use super::{min_distance, skill_id, stream_rng, DataConfig, Dataset};

/// Parameters of the HRI stand-in; see `docs/data.md` for each value's origin.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HriConfig {
    /// Goal locations on the table, one 2-vector each.
    pub goals: Vec<Vec<f64>>,
    /// One cycle of the task as goal indices; the task repeats it, and the last
    /// goal moves on to the first.
    pub task: Vec<usize>,
    /// Task cycles in one execution.
    pub cycles: usize,
    /// Executions the training cuts come from (the paper: 10).
    pub executions: usize,
    /// Random cuts from them (the paper: 1,000).
    pub cuts: usize,
    /// Goals per cut, [lo, hi] inclusive, drawn uniformly (the paper: 2 to 5).
    pub goals_per_cut: [usize; 2],
    /// Augmented training trajectories (the paper: 30,000).
    pub train_trajectories: usize,
    /// Held-out executions for the test set (not in the paper); 0 cuts the test
    /// set from the training executions instead, the paper's likely reading
    /// (issue 19, "test split"): new cuts and augmentations, same recordings.
    pub test_executions: usize,
    pub test_cuts: usize,
    pub test_trajectories: usize,
    /// Largest marginal std of the augmentation, fraction of d_min.
    pub augmentation_std: f64,
    pub human: HumanVariation,
}

/// Stream domains of the stand-in's RNGs (distinct from the synthetic generator's).
const TRAIN_EXECUTION: u64 = 11;
const TEST_EXECUTION: u64 = 12;
const CUTS: u64 = 13;
const AUGMENT: u64 = 14;

impl HriConfig {
    /// The paper's counts with a square table layout (design note: 2-D goals at the
    /// corners of the square ±1).
    pub fn paper() -> Self {
        Self {
            goals: super::human::square_corners(),
            task: vec![0, 1, 2, 1, 3],
            cycles: 8,
            executions: 10,
            cuts: 1_000,
            goals_per_cut: [2, 5],
            train_trajectories: 30_000,
            test_executions: 2,
            test_cuts: 100,
            test_trajectories: 1_000,
            augmentation_std: 0.05,
            human: HumanVariation::hri(),
        }
    }

    /// The goal visits of one execution: the cycle `cycles` times, back at its start.
    pub fn visits(&self) -> Vec<usize> {
        let mut v: Vec<usize> = (0..self.cycles)
            .flat_map(|_| self.task.iter().copied())
            .collect();
        v.push(self.task[0]);
        v
    }

    /// The skill ids of the task graph: one per distinct transition of the cycle, sorted.
    pub fn task_skills(&self) -> Vec<usize> {
        let g = self.goals.len();
        let mut ids: Vec<usize> = self
            .visits()
            .windows(2)
            .map(|w| skill_id(w[0], w[1], g))
            .collect();
        ids.sort_unstable();
        ids.dedup();
        ids
    }
}

/// The HRI stand-in of `cfg` with parameters `hri` (both validated).
pub fn generate_hri(cfg: &DataConfig, hri: &HriConfig) -> Dataset {
    let d_min = min_distance(&hri.goals);
    let augmenter = Augmenter::with_max_std(cfg.steps, hri.augmentation_std * d_min);
    let split = |domain: u64, executions: usize, cuts: usize, count: usize, index: u64| {
        let (runs, drawn) = draws(cfg.seed, hri, (domain, executions), cuts, index);
        let bases: Vec<Base> = drawn
            .iter()
            .map(|&c| cut(hri, &runs[c.run], c, cfg.steps))
            .collect();
        augmented(
            &bases,
            count,
            hri.goals[0].len(),
            &augmenter,
            &mut stream_rng(cfg.seed, AUGMENT, index),
        )
    };
    let (test_domain, test_executions) = test_source(hri);
    let g = hri.goals.len();
    Dataset {
        name: cfg.name.clone(),
        dim: hri.goals[0].len(),
        steps: cfg.steps,
        train: split(
            TRAIN_EXECUTION,
            hri.executions,
            hri.cuts,
            hri.train_trajectories,
            0,
        ),
        test: split(
            test_domain,
            test_executions,
            hri.test_cuts,
            hri.test_trajectories,
            1,
        ),
        goal_positions: hri.goals.clone(),
        true_skills: g * (g - 1),
        task_skills: hri.task_skills(),
        demo_duration: None,
    }
}

/// The executions the test set is cut from: stream domain and count.
/// `test_executions: 0`: the same executions as training (same stream domain).
fn test_source(hri: &HriConfig) -> (u64, usize) {
    match hri.test_executions {
        0 => (TRAIN_EXECUTION, hri.executions),
        n => (TEST_EXECUTION, n),
    }
}

/// The executions of one split and its `cuts` random cuts, in the order the
/// data set uses them (trajectory i is cut i mod `cuts`, then augmented).
fn draws(
    seed: u64,
    hri: &HriConfig,
    (domain, executions): (u64, usize),
    cuts: usize,
    index: u64,
) -> (Vec<Performance>, Vec<Cut>) {
    let runs: Vec<Performance> = (0..executions)
        .map(|e| execute(hri, &mut stream_rng(seed, domain, e as u64)))
        .collect();
    let mut rng = stream_rng(seed, CUTS, index);
    let drawn = (0..cuts).map(|_| draw_cut(hri, &runs, &mut rng)).collect();
    (runs, drawn)
}

/// Where each test trajectory of `generate_hri` comes from, for diagnostics
/// (`examples/missed_boundaries`, issue 19): the test executions and, per
/// test trajectory, its cut. Cut `c`'s true boundary j is the rest after
/// move `c.first + j` of execution `c.run`.
pub fn test_origins(cfg: &DataConfig, hri: &HriConfig) -> (Vec<Performance>, Vec<Cut>) {
    let (runs, drawn) = draws(cfg.seed, hri, test_source(hri), hri.test_cuts, 1);
    let origins = (0..hri.test_trajectories)
        .map(|i| drawn[i % drawn.len()])
        .collect();
    (runs, origins)
}

/// One long execution of the task by the simulated person.
pub fn execute(hri: &HriConfig, rng: &mut Pcg64) -> Performance {
    perform(rng, &hri.human, &hri.goals, &hri.visits(), None, |_| 1.0)
}

/// A cut: which execution, its first goal visit and its number of goals.
#[derive(Clone, Copy, Debug)]
pub struct Cut {
    pub run: usize,
    pub first: usize,
    pub goals: usize,
}

/// A random cut: an execution, a number of goals m in `goals_per_cut` (uniform) and
/// a first visit (uniform among those with m visits left).
fn draw_cut(hri: &HriConfig, runs: &[Performance], rng: &mut Pcg64) -> Cut {
    let run = rng.gen_range(0..runs.len());
    let [lo, hi] = hri.goals_per_cut;
    let goals = rng.gen_range(lo..=hi);
    let first = rng.gen_range(0..=runs[run].goals.len() - goals);
    Cut { run, first, goals }
}

/// The cut's window, from the middle of the rest at its first visit to the middle
/// of the rest at its last, and its ground truth in time.
fn window_and_truth(hri: &HriConfig, run: &Performance, c: Cut) -> ([f64; 2], TimedTruth) {
    let last = c.first + c.goals - 1;
    let goals = run.goals[c.first..=last].to_vec();
    let g = hri.goals.len();
    let truth = TimedTruth {
        skills: goals.windows(2).map(|w| skill_id(w[0], w[1], g)).collect(),
        boundaries: run.visit_times[c.first + 1..last].to_vec(),
        goals,
        rests: Some(run.rests[c.first + 1..last].to_vec()),
    };
    ([run.visit_times[c.first], run.visit_times[last]], truth)
}

/// Cut `c` of `run` resampled to T steps.
fn cut(hri: &HriConfig, run: &Performance, c: Cut, steps: usize) -> Base {
    let (window, truth) = window_and_truth(hri, run, c);
    let mut values = Vec::with_capacity(steps * run.dim);
    resample(&run.times, &run.values, run.dim, window, steps, &mut values);
    let truth = truth_in_steps(&truth, window, steps).expect("validated: segments span many steps");
    Base {
        values,
        truth: Some(truth),
    }
}

/// The first `n` training cuts of data seed 0 as the tracker recorded them (the
/// samples inside each window, not resampled, not augmented): for looking at.
pub fn example_cuts(hri: &HriConfig, n: usize) -> Vec<Recording> {
    let runs: Vec<Performance> = (0..hri.executions)
        .map(|e| execute(hri, &mut stream_rng(0, TRAIN_EXECUTION, e as u64)))
        .collect();
    let mut rng = stream_rng(0, CUTS, 0);
    (0..n)
        .map(|i| {
            let c = draw_cut(hri, &runs, &mut rng);
            let run = &runs[c.run];
            let ([t0, t1], truth) = window_and_truth(hri, run, c);
            let keep: Vec<usize> = (0..run.times.len())
                .filter(|&j| (t0..=t1).contains(&run.times[j]))
                .collect();
            Recording {
                id: format!("cut-{i}"),
                dim: run.dim,
                times: keep.iter().map(|&j| run.times[j]).collect(),
                values: keep
                    .iter()
                    .flat_map(|&j| run.values[j * run.dim..(j + 1) * run.dim].to_vec())
                    .collect(),
                truth: Some(truth),
            }
        })
        .collect()
}
