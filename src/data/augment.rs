//! Smooth trajectory augmentation, paper Eq. (augmentation): tau = tau_o + eps,
//! eps ~ N(0, a M^+), after Osa et al. (2020).
//!
//! M has a zero first row and column and the tridiagonal (−1, 2, −1) block A of
//! size T − 1 on steps 1 .. T − 1, so M^+ = diag(0, A^{-1}): step 0 never moves and
//! the disturbance is a random walk pinned at step 0 (and at a virtual step T).
//! With A = L Lᵀ (L lower bidiagonal), eps = sqrt(a) L^{-T} z has covariance
//! a A^{-1}; one back substitution per dimension draws it in O(T), no dense matrix.

use rand::Rng;
use rand_distr::StandardNormal;

/// (A^{-1})_{tu} for the (T − 1)×(T − 1) block on steps t, u in 1 .. T − 1:
/// min(t, u)·(T − max(t, u)) / T (the discrete Green's function of −d²/dt²).
pub fn block_inverse_entry(steps: usize, t: usize, u: usize) -> f64 {
    let (lo, hi) = (t.min(u) as f64, t.max(u) as f64);
    lo * (steps as f64 - hi) / steps as f64
}

/// max_t (A^{-1})_{tt}: the largest marginal variance of eps per unit a.
pub fn max_marginal_variance(steps: usize) -> f64 {
    (1..steps)
        .map(|t| block_inverse_entry(steps, t, t))
        .fold(0.0, f64::max)
}

/// The constant a for which the largest marginal std of eps equals `std`
/// (raw units): a = std² / max_t (A^{-1})_{tt}.
pub fn a_for_max_std(steps: usize, std: f64) -> f64 {
    std * std / max_marginal_variance(steps)
}

/// The exact covariance a M^+ of one dimension of eps, dense T×T row-major.
/// For tests and checks only: generation never builds it.
pub fn covariance(steps: usize, a: f64) -> Vec<f64> {
    let mut c = vec![0.0; steps * steps];
    for t in 1..steps {
        for u in 1..steps {
            c[t * steps + u] = a * block_inverse_entry(steps, t, u);
        }
    }
    c
}

/// Draws eps ~ N(0, a M^+) for trajectories of a fixed length T.
#[derive(Clone, Debug)]
pub struct Augmenter {
    steps: usize,
    sqrt_a: f64,
    /// Diagonal of L (index i ↔ step i + 1).
    diag: Vec<f64>,
    /// Sub-diagonal of L: `sub[i]` = L_{i+1, i}.
    sub: Vec<f64>,
}

impl Augmenter {
    /// Augmentation with constant `a` for T = `steps` (T >= 2).
    pub fn new(steps: usize, a: f64) -> Self {
        let m = steps - 1;
        let (mut diag, mut sub) = (Vec::with_capacity(m), Vec::with_capacity(m));
        let mut l = 2f64.sqrt();
        diag.push(l);
        for _ in 1..m {
            let s = -1.0 / l;
            l = (2.0 - s * s).sqrt();
            sub.push(s);
            diag.push(l);
        }
        Self {
            steps,
            sqrt_a: a.sqrt(),
            diag,
            sub,
        }
    }

    /// Augmentation whose largest marginal std is `std` (raw units).
    pub fn with_max_std(steps: usize, std: f64) -> Self {
        Self::new(steps, a_for_max_std(steps, std))
    }

    /// The constant a of Eq. (augmentation).
    pub fn a(&self) -> f64 {
        self.sqrt_a * self.sqrt_a
    }

    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Adds an independent draw of eps to each of the `dim` dimensions of
    /// `values[t * dim + d]` (T·dim values); step 0 is left unchanged.
    pub fn add_noise<R: Rng + ?Sized>(&self, rng: &mut R, dim: usize, values: &mut [f64]) {
        debug_assert_eq!(values.len(), self.steps * dim);
        if self.sqrt_a == 0.0 {
            return;
        }
        let m = self.steps - 1;
        for d in 0..dim {
            // Back substitution Lᵀ x = z from the last step down; z is i.i.d., so its draw order is free.
            let mut next = 0.0;
            for i in (0..m).rev() {
                let z: f64 = rng.sample(StandardNormal);
                let coupling = if i + 1 < m { self.sub[i] * next } else { 0.0 };
                next = (z - coupling) / self.diag[i];
                values[(i + 1) * dim + d] += self.sqrt_a * next;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_pcg::Pcg64;

    #[test]
    fn closed_form_inverts_the_tridiagonal_block() {
        let steps = 12;
        for t in 1..steps {
            for u in 1..steps {
                // (A · A^{-1})_{tu} with A = tridiag(−1, 2, −1) on steps 1 .. T − 1.
                let mut s = 2.0 * block_inverse_entry(steps, t, u);
                if t > 1 {
                    s -= block_inverse_entry(steps, t - 1, u);
                }
                if t + 1 < steps {
                    s -= block_inverse_entry(steps, t + 1, u);
                }
                let want = if t == u { 1.0 } else { 0.0 };
                assert!((s - want).abs() < 1e-12, "(A A^-1)[{t},{u}] = {s}");
            }
        }
    }

    #[test]
    fn one_d_preset_constant_matches_the_design_note() {
        // d_min = 1, std 0.05 and T = 200 give a = 5.0e-5 (design note, finding 5).
        assert!((a_for_max_std(200, 0.05) - 5.0e-5).abs() < 1e-12);
    }

    /// 20,000 draws at T = 30: every entry of the empirical covariance lies within
    /// 5 standard errors of a M^+, where for a zero-mean Gaussian the estimate
    /// (1/N) Σ x_t x_u has variance (C_tt C_uu + C_tu²) / N.
    #[test]
    fn empirical_covariance_matches_a_m_pseudo_inverse() {
        let (steps, n, std) = (30, 20_000, 0.3);
        let aug = Augmenter::with_max_std(steps, std);
        let exact = covariance(steps, aug.a());
        let mut rng = Pcg64::seed_from_u64(7);
        let mut sums = vec![0.0; steps * steps];
        let mut x = vec![0.0; steps];
        for _ in 0..n {
            x.fill(0.0);
            aug.add_noise(&mut rng, 1, &mut x);
            assert_eq!(x[0], 0.0, "step 0 must not move");
            for t in 0..steps {
                for u in 0..steps {
                    sums[t * steps + u] += x[t] * x[u];
                }
            }
        }
        let nf = n as f64;
        for t in 1..steps {
            for u in 1..steps {
                let (c, e) = (exact[t * steps + u], sums[t * steps + u] / nf);
                let se = ((exact[t * steps + t] * exact[u * steps + u] + c * c) / nf).sqrt();
                assert!(
                    (e - c).abs() < 5.0 * se,
                    "cov[{t},{u}]: empirical {e}, exact {c}, se {se}"
                );
            }
        }
        // The largest marginal std is the configured one, exactly and empirically.
        let max_var = (1..steps).map(|t| exact[t * steps + t]).fold(0.0, f64::max);
        assert!((max_var.sqrt() - std).abs() < 1e-12);
        let emp_max = (1..steps)
            .map(|t| sums[t * steps + t] / nf)
            .fold(0.0, f64::max);
        // Var of a variance estimate is 2σ⁴/N, so its std error is σ²·sqrt(2/N).
        assert!(
            (emp_max - max_var).abs() < 5.0 * max_var * (2.0 / nf).sqrt(),
            "{emp_max} vs {max_var}"
        );
    }

    #[test]
    fn dimensions_are_disturbed_independently() {
        let (steps, n) = (20, 20_000);
        let aug = Augmenter::new(steps, 1.0);
        let mut rng = Pcg64::seed_from_u64(3);
        let (mut cross, mut var) = (0.0, 0.0);
        let mut x = vec![0.0; steps * 2];
        let t = steps / 2;
        for _ in 0..n {
            x.fill(0.0);
            aug.add_noise(&mut rng, 2, &mut x);
            cross += x[t * 2] * x[t * 2 + 1];
            var += x[t * 2] * x[t * 2];
        }
        let c = block_inverse_entry(steps, t, t);
        assert!((var / n as f64 - c).abs() < 5.0 * c * (2.0 / n as f64).sqrt());
        // Std error of a cross-covariance between independent dims is σ_1 σ_2 / sqrt(N).
        assert!((cross / n as f64).abs() < 5.0 * c / (n as f64).sqrt());
    }
}
