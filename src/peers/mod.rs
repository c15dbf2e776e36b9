//! Classical peers of SKID, run by the harness like SKID (`method:` in a spec,
//! `crate::config::Method`): each turns a data set into segments and skill
//! labels, and is scored by the same evaluation on the same test trajectories
//! (`crate::evaluation::assemble`). docs/peers.md describes both methods, their
//! parameters and how their outputs map onto SKID's.
//!
//! - [`velocity_minima`]: boundaries at minima of smoothed speed, k-means labels;
//! - [`ar_hmm`]: a sticky AR(1) hidden Markov model fit by EM, Viterbi labels.
//!
//! Both work in standardised units (the training set's per-dimension mean and
//! std, as SKID's inputs), are seeded by `train.seed` and deterministic.

pub mod ar_hmm;
mod kmeans;
pub mod velocity_minima;

pub use kmeans::{kmeans, nearest, KMeans};

use thiserror::Error;

use crate::apply::segment::Segmenter;
use crate::config::{ConfigError, Method, RunConfig};
use crate::data::{self, DataError, Dataset, Standardizer};
use crate::evaluation::{self, Evaluation, Segmentation};

/// Why a peer could not run.
#[derive(Debug, Error)]
pub enum PeerError {
    #[error(transparent)]
    Config(#[from] ConfigError),
    #[error("generating the data set: {0}")]
    Data(#[from] DataError),
    #[error("method `skid` is not a peer; it is trained by `skid::training::train`")]
    NotAPeer,
}

/// One segment of a trajectory: steps `start ..= end` (consecutive segments
/// share their boundary step, which belongs to the later one, as in the
/// ground truth) and its skill label.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Cut {
    pub start: usize,
    pub end: usize,
    pub label: usize,
}

impl Cut {
    /// The segments between sorted internal `boundaries` of a trajectory of
    /// `steps` steps, all labelled 0.
    pub fn from_boundaries(boundaries: &[usize], steps: usize) -> Vec<Cut> {
        let edges: Vec<usize> = std::iter::once(0)
            .chain(boundaries.iter().copied())
            .chain(std::iter::once(steps - 1))
            .collect();
        edges
            .windows(2)
            .map(|w| Cut {
                start: w[0],
                end: w[1],
                label: 0,
            })
            .collect()
    }
}

/// The standardised trajectories a peer works on (T × D values each).
pub struct Series {
    pub steps: usize,
    pub dim: usize,
    /// The fit subsample of the training set.
    pub train: Vec<Vec<f64>>,
    pub test: Vec<Vec<f64>>,
}

/// A fitted peer's segmentation of one standardised trajectory (T × D values).
pub type CutFn = Box<dyn Fn(&[f64]) -> Vec<Cut> + Send + Sync>;

/// What a peer method produces, in standardised units.
pub struct Fit {
    /// Segments and labels any trajectory of T steps (test trajectories and
    /// the windows of whole recordings, `crate::apply::whole`).
    pub cut: CutFn,
    /// Segments of the fit trajectories.
    pub train_cuts: Vec<Vec<Cut>>,
    /// S skills of L × D values: the method's typical segment per label.
    pub library: Vec<Vec<f64>>,
    /// S × S row-stochastic skill-transition matrix (row = previous skill).
    pub conditioning: Vec<Vec<f64>>,
    /// The fitted parameters, stored as `params.json.gz`.
    pub params: serde_json::Value,
    /// Score of each restart (higher is better) and the one kept.
    pub restart_scores: Vec<f64>,
    pub chosen: usize,
    /// Iterations of the kept restart (Lloyd or EM).
    pub iterations: u64,
}

/// A finished peer run: everything the output writers need.
pub struct PeerRun {
    pub data: Dataset,
    pub stdz: Standardizer,
    pub eval: Evaluation,
    /// Reconstruction log-likelihood of the fit trajectories (as `test_ll`).
    pub train_ll: f64,
    pub iterations: u64,
    pub params: serde_json::Value,
    pub restart_scores: Vec<f64>,
    pub chosen: usize,
    /// The fitted peer, for recordings of any length (`crate::apply::segment`).
    pub segmenter: PeerSegmenter,
}

/// A fitted peer as a [`Segmenter`]: windows in standardised units, cut by
/// the peer, reconstructed from its library.
pub struct PeerSegmenter {
    steps: usize,
    dim: usize,
    stdz: Standardizer,
    p_sigma: f64,
    library: Vec<Vec<f64>>,
    cut: CutFn,
}

impl Segmenter for PeerSegmenter {
    fn steps(&self) -> usize {
        self.steps
    }
    fn dim(&self) -> usize {
        self.dim
    }
    fn stdz(&self) -> &Standardizer {
        &self.stdz
    }
    fn p_sigma(&self) -> f64 {
        self.p_sigma
    }
    fn segment_windows(&self, windows: &[data::Trajectory]) -> (Vec<f32>, Vec<Segmentation>) {
        let xs: Vec<Vec<f64>> = windows
            .iter()
            .map(|t| standardised(&self.stdz, t))
            .collect();
        let cuts: Vec<Vec<Cut>> = xs.iter().map(|x| (self.cut)(x)).collect();
        let segs = segmentations(&cuts, &self.library, self.steps, self.dim);
        (xs.iter().flatten().map(|&v| v as f32).collect(), segs)
    }
}

/// A trajectory in the standardised units a peer works in.
fn standardised(stdz: &Standardizer, t: &data::Trajectory) -> Vec<f64> {
    stdz.apply(&t.values)
        .iter()
        .map(|&v| f64::from(v))
        .collect()
}

/// Runs the peer `cfg.method` on `cfg.data`: fits on a spread of training
/// trajectories, segments and labels every test trajectory, and evaluates.
pub fn run(cfg: &RunConfig) -> Result<PeerRun, PeerError> {
    cfg.validate()?;
    let data = data::generate(&cfg.data)?;
    let stdz = Standardizer::fit(&data);
    let fit_count = match cfg.method {
        Method::Skid => return Err(PeerError::NotAPeer),
        Method::VelocityMinima => cfg.peers.velocity_minima.fit_trajectories,
        Method::ArHmm => cfg.peers.ar_hmm.fit_trajectories,
    };
    let series = Series {
        steps: data.steps,
        dim: data.dim,
        train: spread(data.train.len(), fit_count)
            .map(|i| standardised(&stdz, &data.train[i]))
            .collect(),
        test: data.test.iter().map(|t| standardised(&stdz, t)).collect(),
    };
    let (m, seed) = (&cfg.model, cfg.train.seed);
    let fit = match cfg.method {
        Method::VelocityMinima => velocity_minima::fit(
            &series,
            m.skills,
            m.sub_steps,
            &cfg.peers.velocity_minima,
            seed,
        ),
        Method::ArHmm => ar_hmm::fit(&series, m.skills, m.sub_steps, &cfg.peers.ar_hmm, seed),
        Method::Skid => unreachable!("rejected above"),
    };
    let p_sigma = cfg.train.p_sigma;
    let train_ll = reconstruction_ll(&series.train, &fit.train_cuts, &fit, &series, p_sigma);
    let test_cuts: Vec<Vec<Cut>> = series.test.iter().map(|x| (fit.cut)(x)).collect();
    let segmentations = segmentations(&test_cuts, &fit.library, series.steps, series.dim);
    let row = series.steps * series.dim;
    let x: Vec<f32> = series.test.iter().flatten().map(|&v| v as f32).collect();
    let test_ll = evaluation::mean_reconstruction_log_lik(&segmentations, &x, row, p_sigma);
    let library = fit
        .library
        .iter()
        .map(|s| stdz.invert(&s.iter().map(|&v| v as f32).collect::<Vec<_>>()))
        .collect();
    let eval = evaluation::assemble(
        segmentations,
        test_ll,
        library,
        fit.conditioning.clone(),
        m.skills,
        &data,
    );
    let mut params = fit.params;
    params["standardizer"] = serde_json::json!({ "mean": stdz.mean, "std": stdz.std });
    let segmenter = PeerSegmenter {
        steps: series.steps,
        dim: series.dim,
        stdz: stdz.clone(),
        p_sigma,
        library: fit.library,
        cut: fit.cut,
    };
    Ok(PeerRun {
        data,
        stdz,
        eval,
        segmenter,
        train_ll,
        iterations: fit.iterations,
        params,
        restart_scores: fit.restart_scores,
        chosen: fit.chosen,
    })
}

/// `n` indices spread evenly over `0..len` (data sets are stored grouped by
/// skill count, so a prefix would see one count only).
pub fn spread(len: usize, n: usize) -> impl Iterator<Item = usize> {
    let n = n.min(len);
    (0..n).map(move |i| i * len / n)
}

/// Segment `cut` of trajectory `x` (T × D) resampled to `points` evenly spaced
/// points, linearly interpolated (`points` × D values).
pub fn resample_cut(x: &[f64], dim: usize, cut: &Cut, points: usize) -> Vec<f64> {
    let times: Vec<f64> = (cut.start..=cut.end).map(|t| t as f64).collect();
    let values = &x[cut.start * dim..(cut.end + 1) * dim];
    let mut out = Vec::new();
    let window = [cut.start as f64, cut.end as f64];
    data::resample::resample(&times, values, dim, window, points, &mut out);
    out
}

/// A skill of L × D values stretched over the steps of `cut` (its end step
/// included), the reconstruction of that segment.
fn stretch(skill: &[f64], dim: usize, cut: &Cut) -> Vec<f64> {
    let l = skill.len() / dim;
    let span = (cut.end - cut.start) as f64;
    let times: Vec<f64> = (0..l)
        .map(|j| cut.start as f64 + span * j as f64 / (l - 1) as f64)
        .collect();
    let mut out = Vec::new();
    let window = [cut.start as f64, cut.end as f64];
    data::resample::resample(
        &times,
        skill,
        dim,
        window,
        cut.end - cut.start + 1,
        &mut out,
    );
    out
}

/// Each trajectory's [`Segmentation`]: windows as fractions of the trajectory
/// (the form of SKID's segments) and the reconstruction from the library.
fn segmentations(
    cuts: &[Vec<Cut>],
    library: &[Vec<f64>],
    steps: usize,
    dim: usize,
) -> Vec<Segmentation> {
    let scale = (steps - 1) as f32;
    cuts.iter()
        .map(|cuts| {
            let mut canvas = vec![0.0f32; steps * dim];
            for c in cuts {
                let part = stretch(&library[c.label], dim, c);
                canvas[c.start * dim..(c.end + 1) * dim]
                    .iter_mut()
                    .zip(part)
                    .for_each(|(v, p)| *v = p as f32);
            }
            Segmentation {
                segments: cuts
                    .iter()
                    .map(|c| (c.start as f32 / scale, c.end as f32 / scale, c.label))
                    .collect(),
                canvas,
            }
        })
        .collect()
}

/// Mean reconstruction log-likelihood of `xs` (as SKID's test log-likelihood).
fn reconstruction_ll(xs: &[Vec<f64>], cuts: &[Vec<Cut>], fit: &Fit, s: &Series, sigma: f64) -> f64 {
    let segs = segmentations(cuts, &fit.library, s.steps, s.dim);
    let x: Vec<f32> = xs.iter().flatten().map(|&v| v as f32).collect();
    evaluation::mean_reconstruction_log_lik(&segs, &x, s.steps * s.dim, sigma)
}

/// Row-normalised counts of consecutive segment labels (row = previous skill).
pub fn transition_matrix(cuts: &[Vec<Cut>], skills: usize) -> Vec<Vec<f64>> {
    let seqs: Vec<Vec<usize>> = cuts
        .iter()
        .map(|c| c.iter().map(|c| c.label).collect())
        .collect();
    evaluation::metrics::row_normalize(&evaluation::metrics::transition_counts(&seqs, skills))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cuts_share_their_boundary_steps_and_cover_the_trajectory() {
        let c = Cut::from_boundaries(&[60, 140], 201);
        let spans: Vec<(usize, usize)> = c.iter().map(|c| (c.start, c.end)).collect();
        assert_eq!(spans, vec![(0, 60), (60, 140), (140, 200)]);
        assert_eq!(Cut::from_boundaries(&[], 10).len(), 1);
    }

    #[test]
    fn a_segment_resampled_and_stretched_back_is_unchanged_when_linear() {
        // x_t = 2t in 1-D: any linear resampling is exact.
        let x: Vec<f64> = (0..50).map(|t| 2.0 * t as f64).collect();
        let cut = Cut {
            start: 10,
            end: 30,
            label: 0,
        };
        let r = resample_cut(&x, 1, &cut, 5);
        assert_eq!(r, vec![20.0, 30.0, 40.0, 50.0, 60.0]);
        let back = stretch(&r, 1, &cut);
        assert_eq!(back.len(), 21);
        assert!(back
            .iter()
            .zip(&x[10..=30])
            .all(|(a, b)| (a - b).abs() < 1e-9));
    }
}
