//! The synthetic generator of paper Sec. III ("1D Synthetic", "3D Synthetic"):
//! uniformly drawn goal sequences, Gaussian noise on every goal visit,
//! minimum-jerk segments with random relative durations, then the smooth
//! augmentation of Eq. (augmentation).

use rand::distributions::{Distribution, Uniform};
use rand::Rng;
use rand_distr::StandardNormal;
use rand_pcg::Pcg64;

use super::augment::Augmenter;
use super::{
    minjerk, skill_id, stream_rng, DataConfig, Dataset, GroundTruth, SyntheticConfig, Trajectory,
};

/// Stream domains: each (split, skill count) pair has its own RNG, so the test set
/// does not change with `train_per_count` and one count's data does not change with another's.
const TRAIN_STREAM: u64 = 1;
const TEST_STREAM: u64 = 2;

/// The synthetic data set of `cfg` (name, seed, steps) with parameters `syn`;
/// both must have passed [`DataConfig::validate`].
pub fn generate_synthetic(cfg: &DataConfig, syn: &SyntheticConfig) -> Dataset {
    let gen = Generator::new(syn, cfg.steps);
    let split = |tag: u64, per_count: usize| {
        let mut out = Vec::with_capacity(per_count * syn.skills_per_trajectory.len());
        let mut scratch = Scratch::default();
        for &n in &syn.skills_per_trajectory {
            let mut rng = stream_rng(cfg.seed, tag, n as u64);
            out.extend((0..per_count).map(|_| gen.sample(&mut rng, n, &mut scratch)));
        }
        out
    };
    let g = syn.goals.len();
    Dataset {
        name: cfg.name.clone(),
        dim: gen.dim,
        steps: cfg.steps,
        train: split(TRAIN_STREAM, syn.train_per_count),
        test: split(TEST_STREAM, syn.test_per_count),
        goal_positions: syn.goals.clone(),
        true_skills: g * (g - 1),
        task_skills: (0..g * (g - 1)).collect(),
        demo_duration: None,
    }
}

/// The validated constants of one synthetic data set.
struct Generator<'a> {
    goals: &'a [Vec<f64>],
    dim: usize,
    steps: usize,
    /// Goal noise std in raw units (fraction × d_min).
    noise_std: f64,
    duration: Uniform<f64>,
    augmenter: Augmenter,
}

/// Buffers reused across trajectories, so generation allocates only its output.
#[derive(Default)]
struct Scratch {
    durations: Vec<f64>,
    noisy_goals: Vec<f64>,
    knots: Vec<f64>,
    values: Vec<f64>,
}

impl<'a> Generator<'a> {
    fn new(cfg: &'a SyntheticConfig, steps: usize) -> Self {
        let d_min = cfg.min_goal_distance();
        let [lo, hi] = cfg.duration_range;
        Self {
            goals: &cfg.goals,
            dim: cfg.dim(),
            steps,
            noise_std: cfg.goal_noise * d_min,
            duration: Uniform::new_inclusive(lo, hi),
            augmenter: Augmenter::with_max_std(steps, cfg.augmentation_std * d_min),
        }
    }

    /// One trajectory of `n` skills with its ground truth.
    fn sample(&self, rng: &mut Pcg64, n: usize, s: &mut Scratch) -> Trajectory {
        let goals = self.goal_sequence(rng, n);
        s.noisy_goals.clear();
        for &k in &goals {
            // Every visit gets its own noise draw, also a goal visited twice.
            let noise =
                (0..self.dim).map(|_| self.noise_std * rng.sample::<f64, _>(StandardNormal));
            s.noisy_goals
                .extend(self.goals[k].iter().zip(noise).map(|(g, e)| g + e));
        }
        s.durations.clear();
        s.durations
            .extend((0..n).map(|_| self.duration.sample(rng)));
        minjerk::knot_times(&s.durations, self.steps, &mut s.knots);
        s.values.resize(self.steps * self.dim, 0.0);
        minjerk::render(&s.noisy_goals, self.dim, &s.knots, &mut s.values);
        self.augmenter.add_noise(rng, self.dim, &mut s.values);
        let g = self.goals.len();
        let truth = GroundTruth {
            skills: goals.windows(2).map(|w| skill_id(w[0], w[1], g)).collect(),
            boundaries: minjerk::boundary_steps(&s.knots),
            goals,
            rests: None,
        };
        Trajectory {
            values: s.values.iter().map(|&v| v as f32).collect(),
            truth: Some(truth),
        }
    }

    /// n + 1 goal indices, each uniform among the goals other than its predecessor.
    fn goal_sequence(&self, rng: &mut Pcg64, n: usize) -> Vec<usize> {
        let g = self.goals.len();
        let mut seq = Vec::with_capacity(n + 1);
        seq.push(rng.gen_range(0..g));
        for i in 0..n {
            let b = rng.gen_range(0..g - 1);
            seq.push(if b >= seq[i] { b + 1 } else { b });
        }
        seq
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::data::generate;
    use std::collections::BTreeSet;

    fn small(name: &str, train: usize, test: usize) -> DataConfig {
        let mut cfg = DataConfig::preset(name).unwrap();
        let s = cfg.synthetic_mut().unwrap();
        s.train_per_count = train;
        s.test_per_count = test;
        cfg
    }

    fn syn(cfg: &mut DataConfig) -> &mut SyntheticConfig {
        cfg.synthetic_mut().unwrap()
    }

    #[test]
    fn counts_and_ground_truth_are_consistent() {
        let cfg = small("synthetic-3d", 40, 10);
        let data = generate(&cfg).unwrap();
        assert_eq!((data.dim, data.steps, data.true_skills), (3, 200, 12));
        assert_eq!((data.train.len(), data.test.len()), (120, 30));
        for (split, per) in [(&data.train, 40), (&data.test, 10)] {
            for (i, traj) in split.iter().enumerate() {
                let n = 1 + i / per; // grouped by skill count 1, 2, 3
                let gt = traj.truth.as_ref().unwrap();
                assert_eq!(traj.values.len(), 200 * 3);
                assert_eq!(
                    (gt.goals.len(), gt.skills.len(), gt.boundaries.len()),
                    (n + 1, n, n - 1)
                );
                assert!(
                    gt.goals.windows(2).all(|w| w[0] != w[1]),
                    "repeated goal {:?}",
                    gt.goals
                );
                assert!(
                    gt.boundaries.windows(2).all(|w| w[0] < w[1]),
                    "{:?}",
                    gt.boundaries
                );
                assert!(
                    gt.boundaries.iter().all(|&b| b > 0 && b < 199),
                    "{:?}",
                    gt.boundaries
                );
            }
        }
    }

    #[test]
    fn every_skill_occurs() {
        for (name, want) in [("synthetic-1d", 6), ("synthetic-3d", 12)] {
            let data = generate(&small(name, 60, 0)).unwrap();
            let seen: BTreeSet<usize> = data
                .train
                .iter()
                .flat_map(|t| t.truth.as_ref().unwrap().skills.clone())
                .collect();
            assert_eq!(seen, (0..want).collect(), "{name}");
        }
    }

    /// Step 0 is the noisy first goal (eps_0 = 0); step T − 1 is the noisy last goal
    /// plus eps at T − 1. Both must lie within 5 std of the noise-free goal, per coordinate.
    #[test]
    fn trajectories_start_and_end_at_their_goals() {
        let cfg = small("synthetic-3d", 50, 0);
        let data = generate(&cfg).unwrap();
        let s = cfg.synthetic().unwrap();
        let d_min = s.min_goal_distance();
        let noise = s.goal_noise * d_min;
        let aug_end = Augmenter::with_max_std(200, s.augmentation_std * d_min).a() * 199.0 / 200.0;
        let end_std = (noise * noise + aug_end).sqrt();
        for t in &data.train {
            let gt = t.truth.as_ref().unwrap();
            let (first, last) = (
                &data.goal_positions[gt.goals[0]],
                &data.goal_positions[*gt.goals.last().unwrap()],
            );
            for d in 0..3 {
                assert!((t.values[d] as f64 - first[d]).abs() < 5.0 * noise);
                assert!((t.values[199 * 3 + d] as f64 - last[d]).abs() < 5.0 * end_std);
            }
        }
    }

    #[test]
    fn without_noise_every_boundary_sits_on_its_goal() {
        let mut cfg = small("synthetic-1d", 30, 0);
        syn(&mut cfg).goal_noise = 0.0;
        syn(&mut cfg).augmentation_std = 0.0;
        let data = generate(&cfg).unwrap();
        for t in &data.train {
            let gt = t.truth.as_ref().unwrap();
            assert_eq!(t.values[0] as f64, data.goal_positions[gt.goals[0]][0]);
            assert!(
                (t.values[199] as f64 - data.goal_positions[*gt.goals.last().unwrap()][0]).abs()
                    < 1e-6
            );
            for (b, &g) in gt.boundaries.iter().zip(&gt.goals[1..]) {
                assert!(
                    (t.values[*b] as f64 - data.goal_positions[g][0]).abs() < 1e-3,
                    "step {b}"
                );
            }
        }
    }

    #[test]
    fn generation_is_a_pure_function_of_the_config() {
        let cfg = small("synthetic-1d", 20, 5);
        let (a, b) = (generate(&cfg).unwrap(), generate(&cfg).unwrap());
        assert_eq!((&a.train, &a.test), (&b.train, &b.test));
        let mut other = cfg.clone();
        other.seed = 1;
        let c = generate(&other).unwrap();
        assert_ne!(a.train[0].values, c.train[0].values);
        assert_ne!(a.test[0].values, c.test[0].values);
    }

    #[test]
    fn test_set_does_not_depend_on_train_count() {
        let a = generate(&small("synthetic-1d", 5, 8)).unwrap();
        let b = generate(&small("synthetic-1d", 17, 8)).unwrap();
        assert_eq!(a.test, b.test);
        assert_eq!(a.train[..5], b.train[..5]);
        assert_ne!(a.train[5], b.train[5]); // n = 2 starts at 5 in a, is still n = 1 in b
    }
}
