//! The 2-D teaching stand-in (paper Sec. III, "2D Teaching"). The real data (the
//! wrist of a person moving 1–3 boxes among four stacking places, 223 recorded
//! demonstrations) is not public; this simulates its recipe and augments it to
//! 5,000 trajectories per box count.
//!
//! Moving k boxes visits source 1, target 1, source 2, ..., target k: carry, reach,
//! carry, ... = 2k − 1 skills (1, 3 or 5). Every source and target is drawn uniformly
//! among the places other than where the hand is, so all 12 transitions occur.

use rand::Rng;
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

use super::augment::Augmenter;
use super::human::{perform, HumanVariation};
use super::resample::{augmented, base_of, Base, Recording, TimedTruth};
use super::{min_distance, skill_id, stream_rng, DataConfig, Dataset, Trajectory};

/// Parameters of the teaching stand-in; see `docs/data.md` for each value's origin.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TeachingConfig {
    /// The four stacking places, one 2-vector each.
    pub goals: Vec<Vec<f64>>,
    /// Boxes moved per demonstration; demonstration i moves `boxes[i % len]`.
    pub boxes: Vec<usize>,
    /// Simulated training demonstrations (the paper: 223).
    pub demonstrations: usize,
    /// Augmented training trajectories per box count (the paper: 5,000).
    pub train_per_count: usize,
    /// Held-out demonstrations for the test set (not in the paper); 0 augments
    /// the training demonstrations instead (with the test set's own noise), the
    /// paper's likely reading (issue 19, "test split").
    pub test_demonstrations: usize,
    pub test_per_count: usize,
    /// A carry takes this many times as long as a reach of the same length.
    pub carry_slowdown: f64,
    /// Rest at the start and end of a recording, U(lo, hi) s: it starts as the hand
    /// grasps the first box and ends after the last release.
    pub edge_dwell: [f64; 2],
    /// Largest marginal std of the augmentation, fraction of d_min.
    pub augmentation_std: f64,
    pub human: HumanVariation,
}

const TRAIN_DEMO: u64 = 21;
/// The random stream of the example takes ([`example_take`]).
const TAKE: u64 = 29;
const TEST_DEMO: u64 = 22;
const AUGMENT_TRAIN: u64 = 23;
const AUGMENT_TEST: u64 = 24;

impl TeachingConfig {
    /// The paper's counts with the places at the corners of the square ±1.
    pub fn paper() -> Self {
        Self {
            goals: super::human::square_corners(),
            boxes: vec![1, 2, 3],
            demonstrations: 223,
            train_per_count: 5_000,
            test_demonstrations: 30,
            test_per_count: 1_000,
            carry_slowdown: 1.15,
            edge_dwell: [0.1, 0.4],
            augmentation_std: 0.05,
            human: HumanVariation::teaching(),
        }
    }
}

/// The teaching stand-in of `cfg` with parameters `teach` (both validated).
pub fn generate_teaching(cfg: &DataConfig, teach: &TeachingConfig) -> Dataset {
    let d_min = min_distance(&teach.goals);
    let augmenter = Augmenter::with_max_std(cfg.steps, teach.augmentation_std * d_min);
    let split = |demo: u64, demos: usize, augment: u64, per_count: usize| -> Vec<Trajectory> {
        let recs: Vec<Recording> = (0..demos)
            .map(|i| demonstrate(teach, i, &mut stream_rng(cfg.seed, demo, i as u64)))
            .collect();
        let mut out = Vec::with_capacity(per_count * teach.boxes.len());
        for (c, &k) in teach.boxes.iter().enumerate() {
            let bases: Vec<Base> = recs
                .iter()
                .skip(c)
                .step_by(teach.boxes.len())
                .map(|r| base_of(r, cfg.steps).expect("validated: segments span many steps"))
                .collect();
            let mut rng = stream_rng(cfg.seed, augment, k as u64);
            out.extend(augmented(
                &bases,
                per_count,
                teach.goals[0].len(),
                &augmenter,
                &mut rng,
            ));
        }
        out
    };
    // `test_demonstrations: 0`: the training demonstrations (same stream domain).
    let (test_domain, test_demonstrations) = match teach.test_demonstrations {
        0 => (TRAIN_DEMO, teach.demonstrations),
        n => (TEST_DEMO, n),
    };
    let g = teach.goals.len();
    Dataset {
        name: cfg.name.clone(),
        dim: teach.goals[0].len(),
        steps: cfg.steps,
        train: split(
            TRAIN_DEMO,
            teach.demonstrations,
            AUGMENT_TRAIN,
            teach.train_per_count,
        ),
        test: split(
            test_domain,
            test_demonstrations,
            AUGMENT_TEST,
            teach.test_per_count,
        ),
        goal_positions: teach.goals.clone(),
        true_skills: g * (g - 1),
        task_skills: (0..g * (g - 1)).collect(),
        demo_duration: None,
    }
}

/// The demonstration test trajectory `j` of [`generate_teaching`] is augmented
/// from: the test set is one block of `test_per_count` per box count `c`, each
/// block cycling through its bases, the demonstrations `c, c + len, c + 2·len, ...`
/// (`len` = `boxes.len()`). Held-out demonstrations are numbered in their own
/// stream (0 .. `test_demonstrations`), training ones otherwise.
pub fn test_demonstration(teach: &TeachingConfig, j: usize) -> usize {
    let counts = teach.boxes.len();
    let demos = match teach.test_demonstrations {
        0 => teach.demonstrations,
        n => n,
    };
    let c = j / teach.test_per_count;
    let bases = (demos - c).div_ceil(counts);
    c + counts * ((j % teach.test_per_count) % bases)
}

/// Demonstration `i`: moving `boxes[i % len]` boxes, recorded from the first grasp
/// to the last release.
pub fn demonstrate(teach: &TeachingConfig, i: usize, rng: &mut Pcg64) -> Recording {
    let k = teach.boxes[i % teach.boxes.len()];
    let visits = box_moves(rng, teach.goals.len(), k);
    // Movement 0, 2, 4, ... carries a box; 1, 3, ... reaches for the next one.
    let slowdown = |m: usize| {
        if m.is_multiple_of(2) {
            teach.carry_slowdown
        } else {
            1.0
        }
    };
    let p = perform(
        rng,
        &teach.human,
        &teach.goals,
        &visits,
        Some(teach.edge_dwell),
        slowdown,
    );
    let g = teach.goals.len();
    let truth = TimedTruth {
        skills: visits.windows(2).map(|w| skill_id(w[0], w[1], g)).collect(),
        boundaries: p.visit_times[1..visits.len() - 1].to_vec(),
        rests: Some(p.rests[1..visits.len() - 1].to_vec()),
        goals: visits,
    };
    Recording {
        id: format!("demo-{i}"),
        dim: p.dim,
        times: p.times,
        values: p.values,
        truth: Some(truth),
    }
}

/// The first `n` training demonstrations of data seed 0, as recorded (before
/// resampling and augmentation): for looking at and for the example CSV file.
pub fn example_recordings(teach: &TeachingConfig, n: usize) -> Vec<Recording> {
    example_range(teach, 0..n)
}

/// Training demonstrations `range` of data seed 0, as recorded: the example
/// file holds 0..6, the held-out example file 6..12.
pub fn example_range(teach: &TeachingConfig, range: std::ops::Range<usize>) -> Vec<Recording> {
    range
        .map(|i| demonstrate(teach, i, &mut stream_rng(0, TRAIN_DEMO, i as u64)))
        .collect()
}

/// A whole take of `boxes` boxes moved one after another by the same person
/// (2 · `boxes` skills, several times a demonstration's length), from its own
/// random stream: a long recording for `skid segment`'s streaming.
pub fn example_take(teach: &TeachingConfig, boxes: usize, i: usize) -> Recording {
    let cfg = TeachingConfig {
        boxes: vec![boxes],
        ..teach.clone()
    };
    let mut take = demonstrate(&cfg, i, &mut stream_rng(0, TAKE, i as u64));
    take.id = format!("take-{i}");
    take
}

/// Source, target, source, ... target of `k` boxes among `g` places: each place
/// uniform among those other than the hand's current one.
fn box_moves(rng: &mut Pcg64, g: usize, k: usize) -> Vec<usize> {
    let mut seq = vec![rng.gen_range(0..g)];
    for _ in 1..2 * k {
        let here = *seq.last().expect("non-empty");
        let b = rng.gen_range(0..g - 1);
        seq.push(if b >= here { b + 1 } else { b });
    }
    seq
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::DataSource;

    fn small(test_demonstrations: usize) -> (DataConfig, TeachingConfig) {
        let mut cfg = DataConfig::preset("teaching-2d-standin").expect("a preset");
        let DataSource::TeachingStandin(t) = &mut cfg.source else {
            unreachable!("the teaching preset")
        };
        (t.demonstrations, t.train_per_count, t.test_per_count) = (12, 4, 25);
        t.test_demonstrations = test_demonstrations;
        let t = t.clone();
        (cfg, t)
    }

    #[test]
    fn test_demonstration_known_answers() {
        let (_, t) = small(30);
        // Block 0 (1 box): demonstrations 0, 3, ..., 27 in turn.
        let got: Vec<usize> = [0, 1, 9, 10, 24, 25, 26, 74]
            .map(|j| test_demonstration(&t, j))
            .into();
        // j = 74: block 2, base 24 mod 10 = 4, demonstration 2 + 3 · 4.
        assert_eq!(got, [0, 3, 27, 0, 12, 1, 4, 14]);
        // Without held-out demonstrations: the 12 training ones, 4 per box count.
        let (_, t) = small(0);
        let got: Vec<usize> = [0, 3, 4, 25, 29, 50, 73]
            .map(|j| test_demonstration(&t, j))
            .into();
        // j = 73: block 2, base 23 mod 4 = 3, demonstration 2 + 3 · 3.
        assert_eq!(got, [0, 9, 0, 1, 1, 2, 11]);
    }

    #[test]
    fn every_test_trajectory_has_the_truth_of_its_demonstration() {
        for (held_out, domain) in [(30, TEST_DEMO), (0, TRAIN_DEMO)] {
            let (cfg, t) = small(held_out);
            let data = generate_teaching(&cfg, &t);
            let demos = if held_out == 0 {
                t.demonstrations
            } else {
                held_out
            };
            let truths: Vec<_> = (0..demos)
                .map(|i| {
                    let rec = demonstrate(&t, i, &mut stream_rng(cfg.seed, domain, i as u64));
                    base_of(&rec, cfg.steps).unwrap().truth
                })
                .collect();
            assert_eq!(data.test.len(), 75);
            for (j, traj) in data.test.iter().enumerate() {
                let d = test_demonstration(&t, j);
                assert_eq!(
                    traj.truth, truths[d],
                    "test trajectory {j}, demonstration {d}"
                );
            }
        }
    }
}
