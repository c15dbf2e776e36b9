//! Evaluation of a trained model on the held-out test set ("test model" of
//! Sec. III-B): hard one-hot `z_s`, `z_d` at its mean.
//!
//! Reported quantities (definitions in `metrics`):
//! - test log-likelihood: `log p(tau | z)` per trajectory with the Gaussian
//!   constants, `−½ Σ ((tau − tilde-tau)/sigma)² − T·D (ln sigma + ½ ln 2π)` in
//!   standardised units, averaged over the test set (upper bound for 1-D:
//!   200 (−ln 0.1 − ½ ln 2π) = 276.7 nats);
//! - missed skills (of the ground-truth skills), from each library skill's decoded
//!   start and end points in data units, tolerance half the smallest goal distance;
//! - boundary F1 within ±5 steps; accuracy of the number of segments; per-step
//!   skill-label accuracy after Hungarian matching; error of the conditioning
//!   layer against the true transition frequencies.

pub mod hungarian;
pub mod metrics;

use rand::SeedableRng;
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

use crate::data::{Dataset, GroundTruth, Standardizer};
use crate::model::layers::C2;
use crate::model::preprocess::Inputs;
use crate::model::{Priors, Sampling, Skid};

/// Tolerance of boundary F1, in steps.
pub const BOUNDARY_TOLERANCE: f64 = 5.0;
/// Test trajectories per forward pass, to bound memory.
const CHUNK: usize = 512;

/// One test trajectory's segmentation by the test model.
#[derive(Clone, Debug, PartialEq)]
pub struct Segmentation {
    /// Active segments: window (a, b) as fractions of the trajectory, and the skill used.
    pub segments: Vec<(f32, f32, usize)>,
    /// Reconstruction tilde-tau (T × D), standardised units.
    pub canvas: Vec<f32>,
}

/// Metrics of one evaluation; ground-truth metrics are `None` without ground truth.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    pub test_ll: f64,
    pub missed_skills: Option<usize>,
    pub boundary_f1: Option<f64>,
    pub segment_accuracy: Option<f64>,
    pub label_accuracy: Option<f64>,
    pub conditioning_error: Option<f64>,
}

/// Everything an evaluation produces.
pub struct Evaluation {
    pub metrics: Metrics,
    pub segmentations: Vec<Segmentation>,
    /// Learned skills decoded from their one-hots, T_sub × D in data units.
    pub library: Vec<Vec<f32>>,
    /// The conditioning layer as a row-stochastic matrix (row = previous skill).
    pub conditioning: Vec<Vec<f64>>,
    /// Row-normalised frequencies of consecutive learned skills in the test segmentations.
    pub empirical_transitions: Vec<Vec<f64>>,
}

/// Runs the test model over `test` and scores it against the ground truth of `data.test`.
pub fn evaluate(
    model: &Skid,
    w: &[C2],
    test: &Inputs,
    data: &Dataset,
    stdz: &Standardizer,
    p_sigma: f64,
    priors: Priors,
) -> Evaluation {
    let segmentations = segment_test(model, w, test, priors);
    let test_ll = mean_log_lik(&segmentations, test, p_sigma);
    let library: Vec<Vec<f32>> = model.library(w).iter().map(|s| stdz.invert(s)).collect();
    let conditioning = model.conditioning();
    assemble(
        segmentations,
        test_ll,
        library,
        conditioning,
        model.cfg.skills,
        data,
    )
}

/// An [`Evaluation`] of any method's segmentations of `data.test` (SKID's test
/// model, or a peer of `crate::peers`): the empirical transitions and, where
/// the data have ground truth, every ground-truth metric. `library` holds the
/// `skills` learned skills in data units, `conditioning` the method's S × S
/// row-stochastic skill-transition matrix.
pub fn assemble(
    segmentations: Vec<Segmentation>,
    test_ll: f64,
    library: Vec<Vec<f32>>,
    conditioning: Vec<Vec<f64>>,
    skills: usize,
    data: &Dataset,
) -> Evaluation {
    let skill_seqs: Vec<Vec<usize>> = segmentations
        .iter()
        .map(|s| s.segments.iter().map(|g| g.2).collect())
        .collect();
    let empirical_transitions =
        metrics::row_normalize(&metrics::transition_counts(&skill_seqs, skills));
    let mut m = Metrics {
        test_ll,
        ..Default::default()
    };
    let truths: Option<Vec<&GroundTruth>> = data.test.iter().map(|t| t.truth.as_ref()).collect();
    if let Some(truths) = truths {
        score_against_truth(
            &mut m,
            &segmentations,
            &truths,
            &library,
            &conditioning,
            skills,
            data,
        );
    }
    Evaluation {
        metrics: m,
        segmentations,
        library,
        conditioning,
        empirical_transitions,
    }
}

/// The test model's mean log-likelihood (with constants) on `inputs`, without
/// ground truth: the score that picks among restarts.
pub fn log_likelihood(
    model: &Skid,
    w: &[C2],
    inputs: &Inputs,
    p_sigma: f64,
    priors: Priors,
) -> f64 {
    mean_log_lik(&segment_all(model, w, inputs, priors), inputs, p_sigma)
}

/// Segments every test trajectory in chunks of [`CHUNK`].
pub fn segment_all(model: &Skid, w: &[C2], inputs: &Inputs, priors: Priors) -> Vec<Segmentation> {
    let mut out = Vec::with_capacity(inputs.n);
    for start in (0..inputs.n).step_by(CHUNK) {
        let idx: Vec<usize> = (start..(start + CHUNK).min(inputs.n)).collect();
        let (x, p) = inputs.gather(&idx);
        let pass = model.forward::<Pcg64>(w, &x, &p, idx.len(), Sampling::Eval, priors);
        out.extend(pass_segmentations(
            &pass,
            idx.len(),
            inputs.steps * inputs.dim,
        ));
    }
    out
}

/// Seed of the draws of the posterior search (`model.search`; any fixed value).
pub const SEARCH_SEED: u64 = 19;

/// The test model's segmentation of every row: z_d at its mean
/// ([`segment_all`], the paper's), or with `model.search` draws the best fit
/// of [`segment_all_search`].
pub fn segment_test(model: &Skid, w: &[C2], inputs: &Inputs, priors: Priors) -> Vec<Segmentation> {
    match model.cfg.search {
        0 => segment_all(model, w, inputs, priors),
        k => segment_all_search(
            model,
            w,
            inputs,
            priors,
            Search::priced(k, model.cfg.search_cost),
        ),
    }
}

/// How the posterior search draws and scores (`model.search`, `model.search_cost`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Search {
    /// Draws of z_d per trajectory beside the mean.
    pub samples: usize,
    /// Seed of chunk 0's draws.
    pub seed: u64,
    /// Nats per segment subtracted from log p(tau | z) (0: the best fit alone).
    pub segment_cost: f64,
}

impl Search {
    /// `samples` draws with [`SEARCH_SEED`], scored by the fit alone.
    pub fn best_fit(samples: usize) -> Self {
        Self::priced(samples, 0.0)
    }

    /// `samples` draws with [`SEARCH_SEED`], each segment priced `segment_cost` nats.
    pub fn priced(samples: usize, segment_cost: f64) -> Self {
        Self {
            samples,
            seed: SEARCH_SEED,
            segment_cost,
        }
    }
}

/// Posterior search at test time (issue 19; not in the paper, docs/model.md,
/// "Posterior search"): each trajectory is segmented by the test model
/// (`z_d` at its mean) and by `samples` more passes that draw `z_d` from
/// q(z_d) (`Sampling::Search`), and keeps the segmentation whose canvas is
/// closest to it (least squared error, the highest log p(tau | z)), or with
/// a price per segment the highest log p(tau | z) − lambda N. The draws of
/// chunk c come from `Pcg64::seed_from_u64(seed + c)`, so the result does
/// not depend on threads. `samples = 0` is [`segment_all`].
pub fn segment_all_search(
    model: &Skid,
    w: &[C2],
    inputs: &Inputs,
    priors: Priors,
    search: Search,
) -> Vec<Segmentation> {
    let row = inputs.steps * inputs.dim;
    // lambda nats are 2 sigma^2 lambda in squared error: -log p = SE / (2 sigma^2) + const.
    let per_segment = 2.0 * priors.p_sigma * priors.p_sigma * search.segment_cost;
    let score = |x: &[f32], s: &Segmentation| {
        squared_error(x, &s.canvas) + per_segment * s.segments.len() as f64
    };
    let mut out = Vec::with_capacity(inputs.n);
    for (c, start) in (0..inputs.n).step_by(CHUNK).enumerate() {
        let idx: Vec<usize> = (start..(start + CHUNK).min(inputs.n)).collect();
        let (x, p) = inputs.gather(&idx);
        let pass = model.forward::<Pcg64>(w, &x, &p, idx.len(), Sampling::Eval, priors);
        let mut best = pass_segmentations(&pass, idx.len(), row);
        let mut rng = Pcg64::seed_from_u64(search.seed.wrapping_add(c as u64));
        for _ in 0..search.samples {
            let sampling = Sampling::Search { rng: &mut rng };
            let pass = model.forward(w, &x, &p, idx.len(), sampling, priors);
            for (r, cand) in pass_segmentations(&pass, idx.len(), row)
                .into_iter()
                .enumerate()
            {
                let xr = &x[r * row..(r + 1) * row];
                if score(xr, &cand) < score(xr, &best[r]) {
                    best[r] = cand;
                }
            }
        }
        out.extend(best);
    }
    out
}

/// The active segments and canvas of each of a pass's `n` rows (K = 1).
fn pass_segmentations(pass: &crate::model::Pass, n: usize, row: usize) -> Vec<Segmentation> {
    (0..n)
        .map(|r| Segmentation {
            segments: pass
                .segments
                .iter()
                .map(|it| it[r])
                .filter(|s| s.active)
                .map(|s| (s.a, s.b, s.skill))
                .collect(),
            canvas: pass.canvas[r * row..(r + 1) * row].to_vec(),
        })
        .collect()
}

/// Σ (x − canvas)² in standardised units.
fn squared_error(x: &[f32], canvas: &[f32]) -> f64 {
    x.iter()
        .zip(canvas)
        .map(|(a, b)| ((a - b) as f64).powi(2))
        .sum()
}

/// Mean Gaussian log-likelihood with constants of the reconstructions.
fn mean_log_lik(segs: &[Segmentation], inputs: &Inputs, sigma: f64) -> f64 {
    mean_reconstruction_log_lik(segs, &inputs.x, inputs.steps * inputs.dim, sigma)
}

/// Mean over trajectories of `log N(x | canvas, sigma² I)` with constants, for
/// trajectories of `row` standardised values stored one after another in `x`:
/// the test log-likelihood of the module docs.
pub fn mean_reconstruction_log_lik(
    segs: &[Segmentation],
    x: &[f32],
    row: usize,
    sigma: f64,
) -> f64 {
    let constant = row as f64 * (sigma.ln() + 0.5 * (2.0 * std::f64::consts::PI).ln());
    let total: f64 = segs
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let x = &x[i * row..(i + 1) * row];
            let sq: f64 = x
                .iter()
                .zip(&s.canvas)
                .map(|(a, b)| ((a - b) as f64 / sigma).powi(2))
                .sum();
            -0.5 * sq - constant
        })
        .sum();
    total / segs.len().max(1) as f64
}

/// Boundary F1 (±`tol` steps) of `segs`, the segmentations of `data.test`,
/// where every test trajectory has ground truth; as the evaluation scores it.
pub fn boundary_score(
    segs: &[Segmentation],
    data: &Dataset,
    tol: f64,
) -> Option<metrics::BoundaryScore> {
    let true_b: Vec<Vec<usize>> = data
        .test
        .iter()
        .map(|t| t.truth.as_ref().map(|g| g.boundaries.clone()))
        .collect::<Option<_>>()?;
    let pred: Vec<Vec<f64>> = segs.iter().map(|s| boundaries(s, data.steps)).collect();
    Some(metrics::boundary_f1(&pred, &true_b, tol))
}

/// The rest-aware boundary score ([`metrics::rest_boundary_f1`], ±[`BOUNDARY_TOLERANCE`]
/// around each rest) of `segs`, the segmentations of `data.test`, where every
/// test trajectory's ground truth knows its rests (the human-motion stand-ins);
/// `None` otherwise.
pub fn rest_aware(segs: &[Segmentation], data: &Dataset) -> Option<metrics::BoundaryScore> {
    let truths: Vec<&GroundTruth> = data
        .test
        .iter()
        .map(|t| t.truth.as_ref())
        .collect::<Option<_>>()?;
    let rests: Vec<Vec<[usize; 2]>> = truths
        .iter()
        .map(|g| g.rests.clone())
        .collect::<Option<_>>()?;
    if truths.is_empty() {
        return None;
    }
    let pred: Vec<Vec<f64>> = segs.iter().map(|s| boundaries(s, data.steps)).collect();
    let true_b: Vec<Vec<usize>> = truths.iter().map(|g| g.boundaries.clone()).collect();
    Some(metrics::rest_boundary_f1(
        &pred,
        &true_b,
        &rests,
        BOUNDARY_TOLERANCE,
    ))
}

/// Internal boundaries of a segmentation in steps: the end of every active segment but the last.
pub fn boundaries(seg: &Segmentation, steps: usize) -> Vec<f64> {
    let n = seg.segments.len();
    seg.segments
        .iter()
        .take(n.saturating_sub(1))
        .map(|s| s.1 as f64 * (steps - 1) as f64)
        .collect()
}

/// Skill label of every step: the active segment whose window holds it (the last one past its end).
pub fn step_labels(seg: &Segmentation, steps: usize) -> Vec<usize> {
    let scale = (steps - 1) as f32;
    (0..steps)
        .map(|t| {
            let hit = seg.segments.iter().find(|s| (t as f32) < s.1 * scale);
            hit.or(seg.segments.last()).map_or(0, |s| s.2)
        })
        .collect()
}

/// Ground-truth skill label of every step.
pub fn true_step_labels(gt: &GroundTruth, steps: usize) -> Vec<usize> {
    (0..steps)
        .map(|t| gt.skills[gt.boundaries.iter().filter(|&&b| b <= t).count()])
        .collect()
}

fn score_against_truth(
    m: &mut Metrics,
    segs: &[Segmentation],
    truths: &[&GroundTruth],
    library: &[Vec<f32>],
    conditioning: &[Vec<f64>],
    skills: usize,
    data: &Dataset,
) {
    let steps = data.steps;
    m.boundary_f1 = boundary_score(segs, data, BOUNDARY_TOLERANCE).map(|s| s.f1);
    let pred_n: Vec<usize> = segs.iter().map(|s| s.segments.len()).collect();
    let true_n: Vec<usize> = truths.iter().map(|g| g.skills.len()).collect();
    m.segment_accuracy = Some(metrics::segment_count_accuracy(&pred_n, &true_n));
    let pred_l: Vec<Vec<usize>> = segs.iter().map(|s| step_labels(s, steps)).collect();
    let true_l: Vec<Vec<usize>> = truths.iter().map(|g| true_step_labels(g, steps)).collect();
    let labels = metrics::label_accuracy(&pred_l, &true_l, skills, data.true_skills);
    m.label_accuracy = Some(labels.accuracy);
    if !data.goal_positions.is_empty() {
        let dim = data.dim;
        let ends: Vec<(Vec<f64>, Vec<f64>)> = library
            .iter()
            .map(|s| {
                let first = s[..dim].iter().map(|&v| v as f64).collect();
                let last = s[s.len() - dim..].iter().map(|&v| v as f64).collect();
                (first, last)
            })
            .collect();
        let tol = metrics::default_skill_tolerance(&data.goal_positions);
        let found = metrics::missed_skills(&ends, &data.goal_positions, tol).matched_by;
        // Only the skills the task can produce can be missed (HRI: 5 of the 12 pairs).
        let missed = data
            .task_skills
            .iter()
            .filter(|&&k| found.get(k).is_some_and(Option::is_none));
        m.missed_skills = Some(missed.count());
    }
    let true_seqs: Vec<Vec<usize>> = truths.iter().map(|g| g.skills.clone()).collect();
    let true_trans =
        metrics::row_normalize(&metrics::transition_counts(&true_seqs, data.true_skills));
    m.conditioning_error = metrics::conditioning_error(conditioning, &labels.mapping, &true_trans);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::tests::{small_model, STEPS};
    use rand::Rng;

    /// An untrained small model, its tensors, and `n` random 1-D trajectories
    /// (two chunks when n > [`CHUNK`]).
    fn setup(n: usize) -> (Skid, Vec<C2>, Inputs, Priors) {
        let skid = small_model(1, |_| {});
        let w = skid.tensors(&dfdx::prelude::Cpu::default());
        let mut rng = Pcg64::seed_from_u64(7);
        let mut draw =
            |len: usize| -> Vec<f32> { (0..len).map(|_| rng.gen_range(-1.0..1.0)).collect() };
        let inputs = Inputs {
            n,
            steps: STEPS,
            dim: 1,
            x: draw(n * STEPS),
            p: draw(n * STEPS),
            p_width: STEPS,
        };
        let priors = Priors {
            p_sigma: 0.1,
            mu_d: 0.0,
            sigma_d: 1.0,
            vae_sigma: 0.02,
        };
        (skid, w, inputs, priors)
    }

    /// The search with `samples` draws from `seed`, scored by the fit alone.
    fn fit(samples: usize, seed: u64) -> Search {
        Search {
            samples,
            seed,
            segment_cost: 0.0,
        }
    }

    #[test]
    fn posterior_search_keeps_the_best_fit_and_repeats_with_its_seed() {
        let n = CHUNK + 40;
        let (skid, w, inputs, priors) = setup(n);
        let eval = segment_all(&skid, &w, &inputs, priors);
        // No draws: the test model's segmentation itself.
        assert_eq!(
            segment_all_search(&skid, &w, &inputs, priors, fit(0, 1)),
            eval
        );
        let search = segment_all_search(&skid, &w, &inputs, priors, fit(8, 1));
        assert_eq!(search.len(), n);
        let row = STEPS;
        let err = |s: &Segmentation, i: usize| {
            squared_error(&inputs.x[i * row..(i + 1) * row], &s.canvas)
        };
        // Never a worse fit than the test model, and strictly better in some rows of both chunks.
        let better: Vec<usize> = (0..n)
            .filter(|&i| err(&search[i], i) < err(&eval[i], i))
            .collect();
        assert!((0..n).all(|i| err(&search[i], i) <= err(&eval[i], i)));
        assert!(better.iter().any(|&i| i < CHUNK) && better.iter().any(|&i| i >= CHUNK));
        // The same seed repeats to the bit; another seed draws other cuts.
        assert_eq!(
            segment_all_search(&skid, &w, &inputs, priors, fit(8, 1)),
            search
        );
        assert_ne!(
            segment_all_search(&skid, &w, &inputs, priors, fit(8, 2)),
            search
        );
    }

    /// `model.search_cost`: among the same candidates the priced search keeps
    /// the least SE + 2 sigma^2 lambda N, so it fits no better than the best
    /// fit, scores no worse in its own terms, and at a high price keeps fewer
    /// segments.
    #[test]
    fn a_price_per_segment_trades_fit_for_fewer_segments() {
        let n = 60;
        let (skid, w, inputs, priors) = setup(n);
        let best = segment_all_search(&skid, &w, &inputs, priors, fit(8, 1));
        let lambda = 1.0e4;
        let priced = Search {
            segment_cost: lambda,
            ..fit(8, 1)
        };
        let cheap = segment_all_search(&skid, &w, &inputs, priors, priced);
        let row = STEPS;
        let per = 2.0 * priors.p_sigma * priors.p_sigma * lambda;
        let err = |s: &Segmentation, i: usize| {
            squared_error(&inputs.x[i * row..(i + 1) * row], &s.canvas)
        };
        let score = |s: &Segmentation, i: usize| err(s, i) + per * s.segments.len() as f64;
        assert!((0..n).all(|i| err(&best[i], i) <= err(&cheap[i], i)));
        assert!((0..n).all(|i| score(&cheap[i], i) <= score(&best[i], i)));
        let count = |v: &[Segmentation]| v.iter().map(|s| s.segments.len()).sum::<usize>();
        assert!(
            count(&cheap) < count(&best),
            "{} vs {}",
            count(&cheap),
            count(&best)
        );
    }

    /// `model.search` switches the test model between the two: off it is the
    /// mean, on it is the search with [`SEARCH_SEED`].
    #[test]
    fn the_test_model_searches_when_model_search_is_set() {
        let (mut skid, w, inputs, priors) = setup(40);
        let mean = segment_all(&skid, &w, &inputs, priors);
        assert_eq!(segment_test(&skid, &w, &inputs, priors), mean);
        skid.cfg.search = 8;
        let search = segment_all_search(&skid, &w, &inputs, priors, Search::best_fit(8));
        assert_ne!(search, mean);
        assert_eq!(segment_test(&skid, &w, &inputs, priors), search);
    }
}
