//! The learning objective, paper Eq. (elbo_capacities) with IWAE (Sec. II-B):
//!
//! `L = E_q[log p(tau|z)] + E_q[log p(tau_bar|z_s)] − gamma_d |KL_d − C_d| − gamma_s |KL_s − C_s|`
//!
//! Each term is a small function over dfdx tensors, generic over the float
//! type so that the gradient checks run in f64 while training runs in f32.
//! Likelihoods omit the Gaussian constants (docs/model.md, "no constants in the
//! objective"); the reported log-likelihoods in `evaluation` keep them.

use dfdx::prelude::*;

pub type T2<E, T> = Tensor<(usize, usize), E, Cpu, T>;
pub type T1<E, T> = Tensor<(usize,), E, Cpu, T>;
pub type T0<E, T> = Tensor<(), E, Cpu, T>;

fn e<E: Dtype>(v: f64) -> E {
    E::from_f64(v).expect("f64 fits the float type")
}

/// Per-row Gaussian log-likelihood without constants: `−½ Σ_j ((x_j − x̂_j)/sigma)²`.
/// `target` is data and carries no gradient. Shape (M, N) → (M,).
pub fn gaussian_log_lik<E: Dtype, T: Tape<E, Cpu>>(
    x_hat: T2<E, T>,
    target: &T2<E, NoneTape>,
    sigma: f64,
) -> T1<E, T>
where
    Cpu: Device<E>,
{
    let diff = x_hat - target.clone();
    (diff.square() * e::<E>(-0.5 / (sigma * sigma))).sum::<(usize,), Axis<1>>()
}

/// Analytic `KL(N(mu, s²) || N(mu_p, s_p²))` per row, with `log_sigma = ln s`.
/// Shapes (M, 1) → (M, 1).
pub fn kl_normal<E: Dtype, T: Tape<E, Cpu>>(
    mu: T2<E, T>,
    log_sigma: T2<E, T>,
    mu_p: f64,
    sigma_p: f64,
) -> T2<E, T>
where
    Cpu: Device<E>,
{
    let var = (log_sigma.retaped::<T>() * e::<E>(2.0)).exp();
    let dm2 = (mu - e::<E>(mu_p)).square();
    let quad = (var + dm2) * e::<E>(0.5 / (sigma_p * sigma_p));
    quad - log_sigma + e::<E>(sigma_p.ln() - 0.5)
}

/// Batch prior regularisation (Zhao et al. 2018): the KL of the batch-averaged
/// skill posterior `q̄` to the uniform prior over S skills, `Σ_j q̄_j ln(S q̄_j)`.
/// `q_sum` (S,) is the sum of the posteriors of all active iterations, `count` their number.
pub fn batch_prior_kl<E: Dtype, T: Tape<E, Cpu>>(q_sum: T1<E, T>, count: f64) -> T0<E, T>
where
    Cpu: Device<E>,
{
    let s = q_sum.shape().0 as f64;
    let q_bar = q_sum * e::<E>(1.0 / count.max(1.0));
    let log_term = (q_bar.retaped::<T>() * e::<E>(s))
        .clamp(1e-12, f64::INFINITY)
        .ln();
    (q_bar * log_term).sum()
}

/// Per-row log-likelihood of the skill posterior `q` (M, S) under the
/// conditional prior `softmax(logits)` (M, S): `Σ_j q_j ln softmax(logits)_j`,
/// shape (M,). The cross-entropy part of `−KL(q || p)`, and the only part that
/// reaches the prior's parameters; `q` is data here, so the term fits the
/// prior to the posterior (docs/model.md, "Conditional prior").
pub fn transition_log_lik<E: Dtype, T: Tape<E, Cpu>>(
    logits: T2<E, T>,
    q: &T2<E, NoneTape>,
) -> T1<E, T>
where
    Cpu: Device<E>,
{
    (logits.log_softmax::<Axis<1>>() * q.clone()).sum::<(usize,), Axis<1>>()
}

/// IWAE bound: mean over trajectories of `log (1/K) Σ_k exp(log_w_k)`.
/// `log_w` (B·K,) is ordered trajectory-major (row = b K + k).
pub fn iwae<E: Dtype, T: Tape<E, Cpu>>(log_w: T1<E, T>, batch: usize, k: usize) -> T0<E, T>
where
    Cpu: Device<E>,
{
    let lw = log_w.reshape_like(&(batch, k));
    let lse = lw.logsumexp::<(usize,), Axis<1>>() - e::<E>((k as f64).ln());
    lse.mean()
}

/// Capacity penalty `gamma |KL − C|` of Eq. (elbo_capacities).
pub fn capacity<E: Dtype, T: Tape<E, Cpu>>(kl: T0<E, T>, c: f64, gamma: f64) -> T0<E, T>
where
    Cpu: Device<E>,
{
    (kl - e::<E>(c)).abs() * e::<E>(gamma)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    type F = f64;

    fn random(n: usize, seed: u64) -> Vec<F> {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
        (0..n).map(|_| rng.gen_range(-1.0..1.0)).collect()
    }

    /// A scalar function of an (m, n) tensor on the tape.
    type Scalar<'a> = dyn Fn(T2<F, OwnedTape<F, Cpu>>) -> T0<F, OwnedTape<F, Cpu>> + 'a;

    /// Checks dfdx's gradient of `f` at `x` (shape (m, n)) against central differences.
    fn check(f: &Scalar, x: &[F], shape: (usize, usize)) {
        let dev = Cpu::default();
        let t = dev.tensor_from_vec(x.to_vec(), shape);
        let grads = f(t.retaped::<OwnedTape<F, Cpu>>()).backward();
        let analytic = grads.get(&t).as_vec();
        let value = |v: &[F]| f(dev.tensor_from_vec(v.to_vec(), shape).leaky_traced()).as_vec()[0];
        let h = 1e-6;
        for i in 0..x.len() {
            let (mut up, mut dn) = (x.to_vec(), x.to_vec());
            up[i] += h;
            dn[i] -= h;
            let numeric = (value(&up) - value(&dn)) / (2.0 * h);
            let tol = 1e-6 * (1.0 + numeric.abs());
            assert!(
                (analytic[i] - numeric).abs() < tol,
                "entry {i}: analytic {} vs numeric {numeric}",
                analytic[i]
            );
        }
    }

    #[test]
    fn gaussian_log_lik_gradient_matches_finite_differences() {
        let dev = Cpu::default();
        let target = dev.tensor_from_vec(random(12, 2), (3, 4));
        check(
            &|x| gaussian_log_lik(x, &target, 0.1).sum(),
            &random(12, 1),
            (3, 4),
        );
    }

    #[test]
    fn gaussian_log_lik_value_is_half_squared_error() {
        let dev = Cpu::default();
        let x = dev.tensor_from_vec(vec![1.0f64, 2.0], (1, 2));
        let target = dev.tensor_from_vec(vec![0.0f64, 0.0], (1, 2));
        let v = gaussian_log_lik(x, &target, 0.5).as_vec();
        assert!((v[0] - (-0.5 * (4.0 + 16.0))).abs() < 1e-12);
    }

    #[test]
    fn kl_normal_gradient_and_value() {
        // Both mu and log sigma in one (m, 2) tensor, split by slicing.
        let f = |x: T2<F, OwnedTape<F, Cpu>>| {
            let m = x.shape().0;
            let mu = x
                .retaped::<OwnedTape<F, Cpu>>()
                .slice((0..m, 0..1))
                .realize::<(usize, usize)>();
            let ls = x.slice((0..m, 1..2)).realize::<(usize, usize)>();
            kl_normal(mu, ls, 0.5, 1.3).sum()
        };
        check(&f, &random(8, 3), (4, 2));
        let dev = Cpu::default();
        let mu = dev.tensor_from_vec(vec![0.5f64], (1, 1));
        let ls = dev.tensor_from_vec(vec![1.3f64.ln()], (1, 1));
        assert!(
            kl_normal(mu, ls, 0.5, 1.3).as_vec()[0].abs() < 1e-12,
            "KL of a distribution to itself is 0"
        );
    }

    #[test]
    fn transition_log_lik_gradient_and_value() {
        let (m, s) = (3, 4);
        let q_raw = random(m * s, 11);
        // Rows of q on the simplex, as a posterior is.
        let q: Vec<F> = q_raw
            .chunks(s)
            .flat_map(|r| {
                let e: Vec<F> = r.iter().map(|v| v.exp()).collect();
                let z: F = e.iter().sum();
                e.into_iter().map(move |v| v / z)
            })
            .collect();
        let dev = Cpu::default();
        let q_t = dev.tensor_from_vec(q, (m, s));
        check(
            &|x| transition_log_lik(x, &q_t).sum(),
            &random(m * s, 12),
            (m, s),
        );
        // Equal logits: ln(1/S) per row; a prior that puts all mass where q
        // does: close to 0.
        let flat = dev.zeros_like(&(m, s)).leaky_traced();
        let v = transition_log_lik(flat, &q_t).as_vec();
        assert!(v.iter().all(|x| (x + (s as F).ln()).abs() < 1e-12), "{v:?}");
        let onehot = dev.tensor_from_vec(vec![1.0 as F, 0.0, 0.0, 0.0], (1, 4));
        let sharp = dev
            .tensor_from_vec(vec![30.0 as F, 0.0, 0.0, 0.0], (1, 4))
            .leaky_traced();
        assert!(transition_log_lik(sharp, &onehot).as_vec()[0].abs() < 1e-9);
    }

    #[test]
    fn batch_prior_kl_gradient_and_value() {
        let q: Vec<F> = random(5, 4).iter().map(|v| v + 1.5).collect();
        check(&|x| batch_prior_kl(x.reshape_like(&(5,)), 7.0), &q, (1, 5));
        let dev = Cpu::default();
        let uniform = dev.tensor_from_vec(vec![2.0f64; 4], (4,));
        assert!(batch_prior_kl(uniform, 8.0).as_vec()[0].abs() < 1e-12);
        let onehot = dev.tensor_from_vec(vec![3.0f64, 0.0, 0.0, 0.0], (4,));
        assert!((batch_prior_kl(onehot, 3.0).as_vec()[0] - 4f64.ln()).abs() < 1e-9);
    }

    #[test]
    fn iwae_gradient_and_value() {
        check(
            &|x| iwae(x.reshape_like(&(6,)), 2, 3),
            &random(6, 5),
            (1, 6),
        );
        let dev = Cpu::default();
        let lw = dev.tensor_from_vec(vec![1.0f64, 1.0, 3.0, 3.0], (4,));
        assert!((iwae(lw, 2, 2).as_vec()[0] - 2.0).abs() < 1e-12);
    }

    #[test]
    fn capacity_gradient_and_value() {
        check(&|x| capacity(x.sum(), 0.3, 5.0), &[0.7, -0.1], (1, 2));
        check(&|x| capacity(x.sum(), 0.9, 5.0), &[0.7, -0.1], (1, 2));
        let dev = Cpu::default();
        assert!((capacity(dev.tensor(2.0f64), 0.5, 3.0).as_vec()[0] - 4.5).abs() < 1e-12);
    }
}
