//! `method: ar-hmm`: a sticky autoregressive hidden Markov model, the
//! parametric core of the BP-AR-HMM family (Fox, Hughes, Sudderth and Jordan,
//! AOAS 2014), fit by EM and decoded by Viterbi.
//!
//! Model, per trajectory x_0 … x_{T−1} (D dims, standardised): hidden states
//! z_1 … z_{T−1} ∈ {1 … S}, z_1 ~ π, z_t | z_{t−1} ~ A, and an AR(1) emission
//! with an affine term, x_t = W_k [x_{t−1}; 1] + e_t, e_t ~ N(0, Σ_k), with a
//! full covariance per state. EM is Baum–Welch with scaled forward–backward
//! (Rabiner 1989); the M-step adds the sticky bonus κ to each self-transition
//! count (the sticky HDP-HMM's κ, Fox et al. 2011), and weighted least squares
//! gives W_k and Σ_k. Several restarts, each from a k-means clustering of
//! (position, velocity), the highest training likelihood kept. Labels are the
//! Viterbi path; runs shorter than `min_segment` join a neighbour, and the
//! boundaries are where the label changes. docs/peers.md, "Sticky AR-HMM".

use serde::{Deserialize, Serialize};

use super::kmeans::{kmeans, nearest};
use super::{resample_cut, Cut, CutFn, Fit, Series};
use crate::config::ArHmmConfig;

/// Added to every covariance's diagonal (standardised units²): keeps a state
/// that explains a near-deterministic stretch from collapsing to zero variance.
pub const COVARIANCE_FLOOR: f64 = 1e-6;
/// Pseudo-count added to every transition and initial count, so no move is impossible.
const PSEUDO_COUNT: f64 = 1e-6;

/// One state's AR(1) emission.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ArState {
    /// D × (D + 1), row-major: x_t ≈ W [x_{t−1}; 1].
    pub w: Vec<f64>,
    /// D × D noise covariance, row-major.
    pub cov: Vec<f64>,
}

/// The fitted model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ArHmm {
    pub dim: usize,
    pub pi: Vec<f64>,
    /// S × S, row = previous state.
    pub a: Vec<Vec<f64>>,
    pub states: Vec<ArState>,
}

/// A state's emission ready for evaluation: W, the Cholesky factor of Σ and ln det Σ.
struct Density {
    w: Vec<f64>,
    chol: Vec<f64>,
    log_norm: f64,
}

impl ArHmm {
    fn densities(&self) -> Vec<Density> {
        let d = self.dim;
        self.states
            .iter()
            .map(|s| {
                let chol =
                    cholesky(&s.cov, d).expect("covariances are floored, so positive definite");
                let log_det: f64 = (0..d).map(|i| 2.0 * chol[i * d + i].ln()).sum();
                Density {
                    w: s.w.clone(),
                    chol,
                    log_norm: -0.5 * (d as f64 * (2.0 * std::f64::consts::PI).ln() + log_det),
                }
            })
            .collect()
    }

    /// ln p(x_t | x_{t−1}, z_t = k) for t = 1 … T−1: (T − 1) × S values.
    pub fn log_emissions(&self, x: &[f64]) -> Vec<f64> {
        let d = self.dim;
        let dens = self.densities();
        let steps = x.len() / d;
        let mut out = Vec::with_capacity((steps - 1) * dens.len());
        let mut r = vec![0.0; d];
        for t in 1..steps {
            let (prev, y) = (&x[(t - 1) * d..t * d], &x[t * d..(t + 1) * d]);
            for k in &dens {
                for i in 0..d {
                    let row = &k.w[i * (d + 1)..(i + 1) * (d + 1)];
                    let mean: f64 =
                        row[..d].iter().zip(prev).map(|(a, b)| a * b).sum::<f64>() + row[d];
                    r[i] = y[i] - mean;
                }
                forward_substitute(&k.chol, d, &mut r);
                let q: f64 = r.iter().map(|v| v * v).sum();
                out.push(k.log_norm - 0.5 * q);
            }
        }
        out
    }

    fn states_count(&self) -> usize {
        self.pi.len()
    }

    /// Scaled forward–backward on one trajectory's log emissions: adds the
    /// posteriors to `stats` and returns ln p(x_1 … x_{T−1} | x_0).
    fn e_step(&self, x: &[f64], stats: &mut Stats) -> f64 {
        let s = self.states_count();
        let logb = self.log_emissions(x);
        let n = logb.len() / s;
        // b_t(k) = exp(ln b_t(k) − m_t), so ln p = Σ_t (ln c_t + m_t).
        let mut b = vec![0.0; n * s];
        let mut ll = 0.0;
        for t in 0..n {
            let row = &logb[t * s..(t + 1) * s];
            let m = row.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            ll += m;
            for k in 0..s {
                b[t * s + k] = (row[k] - m).exp();
            }
        }
        let mut alpha = vec![0.0; n * s];
        let mut c = vec![0.0; n];
        for t in 0..n {
            for j in 0..s {
                let prior = if t == 0 {
                    self.pi[j]
                } else {
                    (0..s).map(|i| alpha[(t - 1) * s + i] * self.a[i][j]).sum()
                };
                alpha[t * s + j] = prior * b[t * s + j];
            }
            c[t] = alpha[t * s..(t + 1) * s].iter().sum();
            alpha[t * s..(t + 1) * s]
                .iter_mut()
                .for_each(|v| *v /= c[t]);
            ll += c[t].ln();
        }
        let mut beta = vec![1.0; n * s];
        for t in (0..n.saturating_sub(1)).rev() {
            for i in 0..s {
                beta[t * s + i] = (0..s)
                    .map(|j| self.a[i][j] * b[(t + 1) * s + j] * beta[(t + 1) * s + j])
                    .sum::<f64>()
                    / c[t + 1];
            }
        }
        let d = self.dim;
        for t in 0..n {
            let g: Vec<f64> = (0..s).map(|k| alpha[t * s + k] * beta[t * s + k]).collect();
            let norm: f64 = g.iter().sum();
            let (prev, y) = (&x[t * d..(t + 1) * d], &x[(t + 1) * d..(t + 2) * d]);
            for (k, gk) in g.iter().enumerate() {
                stats.add(k, gk / norm, prev, y);
                if t == 0 {
                    stats.first[k] += gk / norm;
                }
            }
            if t + 1 < n {
                for i in 0..s {
                    for j in 0..s {
                        stats.trans[i][j] += alpha[t * s + i]
                            * self.a[i][j]
                            * b[(t + 1) * s + j]
                            * beta[(t + 1) * s + j]
                            / c[t + 1];
                    }
                }
            }
        }
        ll
    }

    /// The most likely state of every step x_1 … x_{T−1} (Viterbi, log space).
    pub fn viterbi(&self, x: &[f64]) -> Vec<usize> {
        let s = self.states_count();
        let logb = self.log_emissions(x);
        let n = logb.len() / s;
        let log_a: Vec<Vec<f64>> = self
            .a
            .iter()
            .map(|r| r.iter().map(|p| p.ln()).collect())
            .collect();
        let mut delta: Vec<f64> = (0..s).map(|k| self.pi[k].ln() + logb[k]).collect();
        let mut back = vec![0usize; n * s];
        for t in 1..n {
            let mut next = vec![0.0; s];
            for j in 0..s {
                let (arg, best) = (0..s)
                    .map(|i| (i, delta[i] + log_a[i][j]))
                    .fold((0, f64::NEG_INFINITY), |b, c| if c.1 > b.1 { c } else { b });
                back[t * s + j] = arg;
                next[j] = best + logb[t * s + j];
            }
            delta = next;
        }
        let mut path = vec![0usize; n];
        path[n - 1] = (0..s).fold(0, |b, k| if delta[k] > delta[b] { k } else { b });
        for t in (1..n).rev() {
            path[t - 1] = back[t * s + path[t]];
        }
        path
    }

    /// The state's mean path over `points` steps from x = `start` (no noise).
    fn rollout(&self, k: usize, start: &[f64], points: usize) -> Vec<f64> {
        let d = self.dim;
        let w = &self.states[k].w;
        let mut x = start.to_vec();
        let mut out = Vec::with_capacity(points * d);
        for _ in 0..points {
            out.extend_from_slice(&x);
            x = (0..d)
                .map(|i| {
                    let row = &w[i * (d + 1)..(i + 1) * (d + 1)];
                    row[..d].iter().zip(&x).map(|(a, b)| a * b).sum::<f64>() + row[d]
                })
                .collect();
        }
        out
    }
}

/// Sufficient statistics of one EM pass.
struct Stats {
    dim: usize,
    first: Vec<f64>,
    trans: Vec<Vec<f64>>,
    /// Per state: Σγ, Σγ u uᵀ ((D+1)²), Σγ y uᵀ (D × (D+1)), Σγ y yᵀ (D²); u = [x_{t−1}; 1].
    n: Vec<f64>,
    uu: Vec<Vec<f64>>,
    yu: Vec<Vec<f64>>,
    yy: Vec<Vec<f64>>,
}

impl Stats {
    fn new(s: usize, d: usize) -> Self {
        let p = d + 1;
        Self {
            dim: d,
            first: vec![0.0; s],
            trans: vec![vec![0.0; s]; s],
            n: vec![0.0; s],
            uu: vec![vec![0.0; p * p]; s],
            yu: vec![vec![0.0; d * p]; s],
            yy: vec![vec![0.0; d * d]; s],
        }
    }

    fn add(&mut self, k: usize, g: f64, prev: &[f64], y: &[f64]) {
        if g == 0.0 {
            return;
        }
        let d = self.dim;
        let p = d + 1;
        let u = |i: usize| if i < d { prev[i] } else { 1.0 };
        self.n[k] += g;
        for i in 0..p {
            for j in 0..p {
                self.uu[k][i * p + j] += g * u(i) * u(j);
            }
        }
        for i in 0..d {
            for j in 0..p {
                self.yu[k][i * p + j] += g * y[i] * u(j);
            }
            for j in 0..d {
                self.yy[k][i * d + j] += g * y[i] * y[j];
            }
        }
    }

    /// The M-step: sticky transitions, initial distribution, and weighted least
    /// squares per state; a state with too little weight keeps `old`'s emission.
    fn m_step(&self, kappa: f64, old: Option<&ArHmm>) -> ArHmm {
        let (s, d) = (self.n.len(), self.dim);
        let p = d + 1;
        let a = (0..s)
            .map(|i| {
                let row: Vec<f64> = (0..s)
                    .map(|j| self.trans[i][j] + PSEUDO_COUNT + if i == j { kappa } else { 0.0 })
                    .collect();
                let sum: f64 = row.iter().sum();
                row.into_iter().map(|v| v / sum).collect()
            })
            .collect();
        let first_sum: f64 = self.first.iter().map(|v| v + PSEUDO_COUNT).sum();
        let pi = self
            .first
            .iter()
            .map(|v| (v + PSEUDO_COUNT) / first_sum)
            .collect();
        let states = (0..s)
            .map(|k| {
                if self.n[k] < (p + 1) as f64 {
                    if let Some(o) = old {
                        return o.states[k].clone();
                    }
                }
                self.emission(k)
            })
            .collect();
        ArHmm {
            dim: d,
            pi,
            a,
            states,
        }
    }

    fn emission(&self, k: usize) -> ArState {
        let d = self.dim;
        let p = d + 1;
        let n = self.n[k].max(1e-12);
        // W = Syu (Suu + λI)⁻¹, λ a tiny ridge relative to the scale of Suu.
        let mut m = self.uu[k].clone();
        let ridge = 1e-9 * (0..p).map(|i| m[i * p + i]).sum::<f64>() / p as f64 + 1e-12;
        (0..p).for_each(|i| m[i * p + i] += ridge);
        let chol = cholesky(&m, p).expect("Suu + ridge is positive definite");
        let mut w = vec![0.0; d * p];
        for i in 0..d {
            let mut row = self.yu[k][i * p..(i + 1) * p].to_vec();
            forward_substitute(&chol, p, &mut row);
            back_substitute(&chol, p, &mut row);
            w[i * p..(i + 1) * p].copy_from_slice(&row);
        }
        // Σ = (Syy − W Syuᵀ − Syu Wᵀ + W Suu Wᵀ) / n, symmetrised and floored.
        let suu = &self.uu[k];
        let syu = &self.yu[k];
        let mut cov = vec![0.0; d * d];
        for i in 0..d {
            for j in 0..d {
                let mut v = self.yy[k][i * d + j];
                for a in 0..p {
                    v -= w[i * p + a] * syu[j * p + a] + syu[i * p + a] * w[j * p + a];
                    for b in 0..p {
                        v += w[i * p + a] * suu[a * p + b] * w[j * p + b];
                    }
                }
                cov[i * d + j] = v / n;
            }
        }
        for i in 0..d {
            for j in 0..i {
                let v = 0.5 * (cov[i * d + j] + cov[j * d + i]);
                cov[i * d + j] = v;
                cov[j * d + i] = v;
            }
            cov[i * d + i] = cov[i * d + i].max(0.0) + COVARIANCE_FLOOR;
        }
        ArState { w, cov }
    }
}

/// Lower Cholesky factor of the n × n symmetric matrix `m`, or None if it is
/// not positive definite.
fn cholesky(m: &[f64], n: usize) -> Option<Vec<f64>> {
    let mut l = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..=i {
            let s: f64 = m[i * n + j] - (0..j).map(|k| l[i * n + k] * l[j * n + k]).sum::<f64>();
            if i == j {
                if s <= 0.0 || !s.is_finite() {
                    return None;
                }
                l[i * n + i] = s.sqrt();
            } else {
                l[i * n + j] = s / l[j * n + j];
            }
        }
    }
    Some(l)
}

/// Solves L y = b in place.
fn forward_substitute(l: &[f64], n: usize, b: &mut [f64]) {
    for i in 0..n {
        let s: f64 = (0..i).map(|k| l[i * n + k] * b[k]).sum();
        b[i] = (b[i] - s) / l[i * n + i];
    }
}

/// Solves Lᵀ x = y in place.
fn back_substitute(l: &[f64], n: usize, b: &mut [f64]) {
    for i in (0..n).rev() {
        let s: f64 = (i + 1..n).map(|k| l[k * n + i] * b[k]).sum();
        b[i] = (b[i] - s) / l[i * n + i];
    }
}

/// Steps of the k-means initialisation: at most this many (position, velocity) points.
const INIT_POINTS: usize = 20_000;

/// One EM run from a k-means clustering drawn from PCG stream `restart` of
/// `seed`: returns the model, its training log-likelihood and the iterations.
pub fn em(
    train: &[Vec<f64>],
    dim: usize,
    skills: usize,
    cfg: &ArHmmConfig,
    seed: u64,
    restart: u64,
) -> (ArHmm, f64, u64) {
    let init = initial_model(train, dim, skills, cfg.kappa, seed, restart);
    let steps: usize = train.iter().map(|x| x.len() / dim - 1).sum();
    let mut model = init;
    let mut prev = f64::NEG_INFINITY;
    let mut iterations = 0;
    loop {
        let mut stats = Stats::new(skills, dim);
        let ll: f64 = train.iter().map(|x| model.e_step(x, &mut stats)).sum();
        iterations += 1;
        let converged = (ll - prev) / steps.max(1) as f64 <= cfg.tolerance;
        if converged || iterations >= cfg.iterations as u64 {
            return (model, ll, iterations);
        }
        prev = ll;
        model = stats.m_step(cfg.kappa, Some(&model));
    }
}

/// Hard assignments from k-means on (x_t, Δx_t / std Δx) of every step, then one M-step.
fn initial_model(
    train: &[Vec<f64>],
    dim: usize,
    skills: usize,
    kappa: f64,
    seed: u64,
    restart: u64,
) -> ArHmm {
    let d = dim;
    let mut feats: Vec<Vec<f64>> = Vec::new();
    for x in train {
        for t in 1..x.len() / d {
            let (prev, y) = (&x[(t - 1) * d..t * d], &x[t * d..(t + 1) * d]);
            feats.push(
                y.iter()
                    .chain(
                        y.iter()
                            .zip(prev)
                            .map(|(a, b)| a - b)
                            .collect::<Vec<_>>()
                            .iter(),
                    )
                    .copied()
                    .collect(),
            );
        }
    }
    // Velocities are tiny next to standardised positions: scale them to unit std.
    for j in d..2 * d {
        let n = feats.len() as f64;
        let mean = feats.iter().map(|f| f[j]).sum::<f64>() / n;
        let sd = (feats.iter().map(|f| (f[j] - mean).powi(2)).sum::<f64>() / n).sqrt();
        let sd = if sd > 0.0 { sd } else { 1.0 };
        feats.iter_mut().for_each(|f| f[j] /= sd);
    }
    let stride = feats.len().div_ceil(INIT_POINTS);
    let sample: Vec<Vec<f64>> = feats.iter().step_by(stride).cloned().collect();
    let km = kmeans(&sample, skills, 1, seed, 1000 + restart);
    let mut stats = Stats::new(skills, d);
    let mut i = 0;
    for x in train {
        let mut last: Option<usize> = None;
        for t in 1..x.len() / d {
            let k = nearest(&km.centroids, &feats[i]).0;
            i += 1;
            stats.add(k, 1.0, &x[(t - 1) * d..t * d], &x[t * d..(t + 1) * d]);
            match last {
                None => stats.first[k] += 1.0,
                Some(j) => stats.trans[j][k] += 1.0,
            }
            last = Some(k);
        }
    }
    // A state k-means left without points gets the pooled emission.
    let mut model = stats.m_step(kappa, None);
    let pooled = {
        let mut all = Stats::new(1, d);
        for x in train {
            for t in 1..x.len() / d {
                all.add(0, 1.0, &x[(t - 1) * d..t * d], &x[t * d..(t + 1) * d]);
            }
        }
        all.emission(0)
    };
    for k in 0..skills {
        if stats.n[k] < (d + 2) as f64 {
            model.states[k] = pooled.clone();
        }
    }
    model
}

/// Per-step labels of a trajectory of `steps` steps from its Viterbi path
/// (x_0 takes the state of x_1), with runs shorter than `min_segment` merged.
pub fn step_labels(path: &[usize], min_segment: usize) -> Vec<usize> {
    let mut labels: Vec<usize> = std::iter::once(path[0])
        .chain(path.iter().copied())
        .collect();
    merge_short_runs(&mut labels, min_segment);
    labels
}

/// Runs of equal labels as (start, length).
fn runs(labels: &[usize]) -> Vec<(usize, usize)> {
    let mut out: Vec<(usize, usize)> = Vec::new();
    for (t, l) in labels.iter().enumerate() {
        match out.last_mut() {
            Some((s, n)) if labels[*s] == *l => *n += 1,
            _ => out.push((t, 1)),
        }
    }
    out
}

/// While a run is shorter than `min` and others exist: the shortest such run
/// (the first on a tie) takes the label of its longer neighbour (the left one on a tie).
pub fn merge_short_runs(labels: &mut [usize], min: usize) {
    loop {
        let r = runs(labels);
        if r.len() <= 1 {
            return;
        }
        let Some((i, &(start, len))) = r
            .iter()
            .enumerate()
            .filter(|(_, run)| run.1 < min)
            .min_by_key(|(i, run)| (run.1, *i))
        else {
            return;
        };
        let left = i.checked_sub(1).map(|j| r[j]);
        let right = r.get(i + 1).copied();
        let target = match (left, right) {
            (Some(a), Some(b)) if b.1 > a.1 => b.0,
            (Some(a), _) => a.0,
            (None, Some(b)) => b.0,
            (None, None) => unreachable!("more than one run"),
        };
        let label = labels[target];
        labels[start..start + len]
            .iter_mut()
            .for_each(|l| *l = label);
    }
}

/// Segments of a labelled trajectory: a boundary wherever the label changes.
fn cuts_of(labels: &[usize]) -> Vec<Cut> {
    let r = runs(labels);
    let bounds: Vec<usize> = r.iter().skip(1).map(|run| run.0).collect();
    let mut cuts = Cut::from_boundaries(&bounds, labels.len());
    for (c, run) in cuts.iter_mut().zip(&r) {
        c.label = labels[run.0];
    }
    cuts
}

/// Fits the AR-HMM on the fit trajectories (best of `cfg.restarts` EM runs),
/// labels them by their Viterbi paths (the returned `cut` labels any
/// trajectory so), and builds the library: each state's mean training segment
/// resampled to `sub_steps` points (a state that labels no segment: its
/// noise-free rollout from the data mean).
pub fn fit(series: &Series, skills: usize, sub_steps: usize, cfg: &ArHmmConfig, seed: u64) -> Fit {
    let dim = series.dim;
    let mut best: Option<(ArHmm, f64, u64, usize)> = None;
    let mut scores = Vec::new();
    for r in 0..cfg.restarts {
        let (model, ll, it) = em(&series.train, dim, skills, cfg, seed, r as u64);
        scores.push(ll);
        if best.as_ref().is_none_or(|b| ll > b.1) {
            best = Some((model, ll, it, r));
        }
    }
    let (model, _, iterations, chosen) = best.expect("at least one restart");
    let (viterbi_model, min_segment) = (model.clone(), cfg.min_segment);
    let label: CutFn =
        Box::new(move |x: &[f64]| cuts_of(&step_labels(&viterbi_model.viterbi(x), min_segment)));
    let train_cuts: Vec<Vec<Cut>> = series.train.iter().map(|x| label(x)).collect();
    let mut sums = vec![vec![0.0; sub_steps * dim]; skills];
    let mut counts = vec![0usize; skills];
    for (x, cuts) in series.train.iter().zip(&train_cuts) {
        for c in cuts {
            let r = resample_cut(x, dim, c, sub_steps);
            sums[c.label].iter_mut().zip(r).for_each(|(s, v)| *s += v);
            counts[c.label] += 1;
        }
    }
    let origin = vec![0.0; dim]; // the data mean in standardised units
    let library = (0..skills)
        .map(|k| match counts[k] {
            0 => model.rollout(k, &origin, sub_steps),
            n => sums[k].iter().map(|s| s / n as f64).collect(),
        })
        .collect();
    // Skill transitions between segments: A without its diagonal, renormalised.
    let conditioning = (0..skills)
        .map(|i| {
            let off: Vec<f64> = (0..skills)
                .map(|j| if i == j { 0.0 } else { model.a[i][j] })
                .collect();
            let sum: f64 = off.iter().sum();
            off.into_iter()
                .map(|v| if sum > 0.0 { v / sum } else { 0.0 })
                .collect()
        })
        .collect();
    let params = serde_json::json!({
        "method": "ar-hmm",
        "units": "standardised (see params.json standardizer)",
        "model": model,
    });
    Fit {
        cut: label,
        train_cuts,
        library,
        conditioning,
        params,
        restart_scores: scores,
        chosen,
        iterations,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_distr::{Distribution, Normal};
    use rand_pcg::Pcg64;

    /// x_t = a_k x_{t−1} + c_k + N(0, σ_k²) with z_t a Markov chain of matrix `trans`.
    fn two_state_sequence(n: usize, seed: u64) -> (Vec<f64>, Vec<usize>) {
        let (a, c, sd) = ([0.9, 0.5], [1.0, -2.0], [0.1, 0.3]);
        let trans = [[0.98, 0.02], [0.05, 0.95]];
        let mut rng = Pcg64::seed_from_u64(seed);
        let mut z = 0;
        let mut x = vec![10.0];
        let mut states = Vec::new();
        for _ in 1..n {
            if rng.gen::<f64>() >= trans[z][z] {
                z = 1 - z;
            }
            let prev = *x.last().unwrap();
            let e = Normal::new(0.0, sd[z]).unwrap().sample(&mut rng);
            x.push(a[z] * prev + c[z] + e);
            states.push(z);
        }
        (x, states)
    }

    #[test]
    fn em_recovers_a_two_state_ar_process() {
        // 4,000 steps of a known process; EM (not sticky) must find its
        // transitions within 0.015, AR coefficients within 0.03, offsets within
        // 0.15 and noise std within 10 %, and Viterbi 97 % of the states.
        let (x, truth) = two_state_sequence(4000, 11);
        let cfg = ArHmmConfig {
            kappa: 0.0,
            restarts: 3,
            iterations: 200,
            tolerance: 1e-9,
            ..ArHmmConfig::default()
        };
        let (m, ll, _) = em(std::slice::from_ref(&x), 1, 2, &cfg, 5, 0);
        assert!(ll.is_finite());
        // Name the states by their offset: the chain's state 0 has c = +1.
        let k0 = if m.states[0].w[1] > m.states[1].w[1] {
            0
        } else {
            1
        };
        let k = [k0, 1 - k0];
        let (a, c, sd) = ([0.9, 0.5], [1.0, -2.0], [0.1, 0.3]);
        let trans = [[0.98, 0.02], [0.05, 0.95]];
        for z in 0..2 {
            let s = &m.states[k[z]];
            assert!((s.w[0] - a[z]).abs() < 0.03, "state {z}: a = {}", s.w[0]);
            assert!((s.w[1] - c[z]).abs() < 0.15, "state {z}: c = {}", s.w[1]);
            let est = s.cov[0].sqrt();
            assert!((est / sd[z] - 1.0).abs() < 0.1, "state {z}: sd = {est}");
            for y in 0..2 {
                let p = m.a[k[z]][k[y]];
                assert!((p - trans[z][y]).abs() < 0.015, "A[{z}][{y}] = {p}");
            }
        }
        let path = m.viterbi(&x);
        let hits = path
            .iter()
            .zip(&truth)
            .filter(|(p, t)| **p == k[**t])
            .count();
        assert!(
            hits as f64 > 0.97 * truth.len() as f64,
            "{hits} of {}",
            truth.len()
        );
    }

    #[test]
    fn short_runs_join_their_longer_neighbour() {
        let mut l = vec![0, 0, 0, 0, 1, 2, 2, 2, 2, 2, 2, 0, 0];
        merge_short_runs(&mut l, 3);
        // The run "1" (length 1) joins the longer "2" run; then "0 0" at the end (2 < 3) joins "2".
        assert_eq!(l, vec![0, 0, 0, 0, 2, 2, 2, 2, 2, 2, 2, 2, 2]);
        let cuts = cuts_of(&l);
        assert_eq!(
            cuts,
            vec![
                Cut {
                    start: 0,
                    end: 4,
                    label: 0
                },
                Cut {
                    start: 4,
                    end: 12,
                    label: 2
                }
            ]
        );
    }

    #[test]
    fn a_sticky_bonus_raises_the_self_transitions() {
        let (x, _) = two_state_sequence(2000, 3);
        let base = ArHmmConfig {
            restarts: 1,
            ..ArHmmConfig::default()
        };
        let loose = em(
            std::slice::from_ref(&x),
            1,
            2,
            &ArHmmConfig {
                kappa: 0.0,
                ..base.clone()
            },
            1,
            0,
        )
        .0;
        let sticky = em(
            std::slice::from_ref(&x),
            1,
            2,
            &ArHmmConfig {
                kappa: 500.0,
                ..base
            },
            1,
            0,
        )
        .0;
        for k in 0..2 {
            assert!(
                sticky.a[k][k] > loose.a[k][k],
                "state {k}: {} vs {}",
                sticky.a[k][k],
                loose.a[k][k]
            );
        }
    }
}
