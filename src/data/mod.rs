//! Data sets of the paper (Sec. III) with their ground truth, the smooth
//! augmentation of Eq. (augmentation), standardisation and seeded batching.
//!
//! A data set is a pure function of its [`DataConfig`] (which holds the data seed),
//! and of the file it names for recordings. `presets` names the data sets and
//! validates configs; `synthetic` generates the two synthetic sets from `minjerk`
//! segments and the `augment`ation; `hri` and `teaching` simulate stand-ins of the
//! two recorded sets with the person of `human`; `recordings` reads real ones from
//! CSV; `resample` brings recordings to T steps. `standardize`, `batch` and the
//! training-subset filter prepare a data set for training. `docs/data.md` describes
//! every generator and parameter.

pub mod augment;
pub mod batch;
pub mod cuts;
pub mod hri;
pub mod human;
pub mod minjerk;
pub mod presets;
pub mod recordings;
pub mod resample;
pub mod standardize;
mod subset;
pub mod synthetic;
pub mod teaching;

use rand::SeedableRng;
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

use thiserror::Error;

use crate::config::ConfigError;

pub use augment::Augmenter;
pub use batch::{BatchError, Batcher, BatcherState};
pub use cuts::{CutUnit, CutsConfig};
pub use hri::HriConfig;
pub use human::HumanVariation;
pub use presets::PRESETS;
pub use recordings::{CsvConfig, CsvError};
pub use standardize::Standardizer;

/// Which generator makes the data, with its parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DataConfig {
    /// Name shown in tables and figures, e.g. `synthetic-1d`.
    pub name: String,
    /// Data seed: the data set is a pure function of the config and this seed.
    pub seed: u64,
    /// T: steps per trajectory.
    pub steps: usize,
    /// The generator and its parameters.
    pub source: DataSource,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case", tag = "kind")]
pub enum DataSource {
    Synthetic(SyntheticConfig),
    /// Simulated stand-in of the paper's 2-D HRI recordings.
    HriStandin(HriConfig),
    /// Simulated stand-in of the paper's 2-D teaching recordings.
    TeachingStandin(TeachingConfig),
    /// Recorded demonstrations from a CSV file.
    Csv(CsvConfig),
}

pub use teaching::TeachingConfig;

/// Parameters of the synthetic generator (Sec. III, "1D Synthetic"): minimum-jerk
/// segments through noisy goals, then the smooth augmentation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SyntheticConfig {
    /// Goal positions, one vector of length D per goal.
    pub goals: Vec<Vec<f64>>,
    /// Std of the Gaussian noise added to each goal, as a fraction of d_min
    /// (the smallest distance between two goals).
    pub goal_noise: f64,
    /// Range of each segment's random relative duration, U(lo, hi).
    pub duration_range: [f64; 2],
    /// Largest marginal std of the augmentation eps ~ N(0, a M^+), as a fraction of d_min;
    /// the constant a is derived from it.
    pub augmentation_std: f64,
    /// Numbers of skills per trajectory, e.g. [1, 2, 3].
    pub skills_per_trajectory: Vec<usize>,
    /// Training trajectories per entry of `skills_per_trajectory`.
    pub train_per_count: usize,
    /// Held-out test trajectories per entry of `skills_per_trajectory`.
    pub test_per_count: usize,
}

/// What the model never sees and the evaluation uses.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GroundTruth {
    /// Goal index sequence, n + 1 entries for n skills.
    pub goals: Vec<usize>,
    /// Internal segment boundaries in steps (n − 1 entries), increasing.
    pub boundaries: Vec<usize>,
    /// Skill id of each segment (n entries), see [`skill_id`].
    pub skills: Vec<usize>,
    /// Where the data have rests between movements (the human-motion stand-ins):
    /// for each internal boundary, the rest around it as the first and last step
    /// of the rest, `[lo, hi]` with lo <= boundary <= hi; `None` where no rests
    /// are known (synthetic sets, CSV recordings). Read by the rest-aware
    /// boundary score ([`crate::evaluation::metrics::rest_boundary_f1`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rests: Option<Vec<[usize; 2]>>,
}

/// One demonstration: `values[t * dim + d]`, raw (not standardised) units.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    pub values: Vec<f32>,
    pub truth: Option<GroundTruth>,
}

/// A generated or loaded data set with its held-out test split.
#[derive(Clone, Debug)]
pub struct Dataset {
    pub name: String,
    pub dim: usize,
    pub steps: usize,
    pub train: Vec<Trajectory>,
    pub test: Vec<Trajectory>,
    /// Goal positions in raw units (for missed skills), if known.
    pub goal_positions: Vec<Vec<f64>>,
    /// Range of the ground-truth skill ids (G (G − 1) for G goals; 0 if unknown).
    pub true_skills: usize,
    /// The skill ids the task can produce, sorted: all G (G − 1) for the synthetic
    /// and teaching sets, the task cycle's transitions for HRI. Missed skills count
    /// only these.
    pub task_skills: Vec<usize>,
    /// Median duration of the training trajectories before resampling, in the
    /// recordings' own time units (the CSV's time column): of the cuts when the
    /// config cuts recordings, of the demonstrations otherwise. `None` for the
    /// generated data sets, whose unit is the step (T steps per trajectory).
    /// The default window of streaming segmentation; not part of any config.
    pub demo_duration: Option<f64>,
}

/// Why a data set could not be made: a bad config, or a bad recordings file.
#[derive(Debug, Error, PartialEq)]
pub enum DataError {
    #[error(transparent)]
    Config(#[from] ConfigError),
    #[error("malformed recordings: {0}")]
    Csv(#[from] CsvError),
}

/// Skill id of the transition from goal `a` to goal `b` among `g` goals: a (g − 1) + (b − [b > a]).
pub fn skill_id(a: usize, b: usize, g: usize) -> usize {
    debug_assert!(a != b && a < g && b < g);
    a * (g - 1) + if b > a { b - 1 } else { b }
}

impl DataConfig {
    /// The synthetic generator's parameters, if this config uses that generator.
    pub fn synthetic(&self) -> Option<&SyntheticConfig> {
        match &self.source {
            DataSource::Synthetic(s) => Some(s),
            _ => None,
        }
    }

    pub fn synthetic_mut(&mut self) -> Option<&mut SyntheticConfig> {
        match &mut self.source {
            DataSource::Synthetic(s) => Some(s),
            _ => None,
        }
    }

    /// Goal positions of a generator that has them (not recordings).
    pub fn goals(&self) -> Option<&[Vec<f64>]> {
        match &self.source {
            DataSource::Synthetic(s) => Some(&s.goals),
            DataSource::HriStandin(h) => Some(&h.goals),
            DataSource::TeachingStandin(t) => Some(&t.goals),
            DataSource::Csv(_) => None,
        }
    }
}

/// Generates the data set described by `cfg`: a pure function of the config
/// (which holds the data seed) and, for recordings, of the file. Rejects an invalid
/// config, then a malformed file, before any work.
pub fn generate(cfg: &DataConfig) -> Result<Dataset, DataError> {
    cfg.validate()?;
    Ok(match &cfg.source {
        DataSource::Synthetic(syn) => synthetic::generate_synthetic(cfg, syn),
        DataSource::HriStandin(h) => hri::generate_hri(cfg, h),
        DataSource::TeachingStandin(t) => teaching::generate_teaching(cfg, t),
        DataSource::Csv(c) => recordings::generate_csv(cfg, c)?,
    })
}

/// d_min: the smallest Euclidean distance between two of `goals`.
pub fn min_distance(goals: &[Vec<f64>]) -> f64 {
    let mut d_min = f64::INFINITY;
    for (i, a) in goals.iter().enumerate() {
        for b in &goals[i + 1..] {
            let d2: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum();
            d_min = d_min.min(d2.sqrt());
        }
    }
    d_min
}

/// An RNG stream derived from `seed` for one purpose (`domain`) and one item
/// (`index`), e.g. (data seed, test split, n = 2). SplitMix64 finalisers spread
/// the three numbers so nearby inputs give unrelated Pcg64 seeds.
pub(crate) fn stream_rng(seed: u64, domain: u64, index: u64) -> Pcg64 {
    let mixed = splitmix64(splitmix64(splitmix64(seed) ^ domain) ^ index);
    Pcg64::seed_from_u64(mixed)
}

fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}
