//! The hand-written small ops against the dfdx graphs they replace (values and
//! gradients to the bit) and against central differences.

use dfdx::prelude::*;
use rand::{Rng, SeedableRng};

use super::*;
use crate::model::fused::vae_log_lik;
use crate::model::layers::{Tape, C2};
use crate::objective::kl_normal;

fn uniform(n: usize, lo: f32, hi: f32, seed: u64) -> Vec<f32> {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    (0..n).map(|_| rng.gen_range(lo..hi)).collect()
}

fn leaf2(dev: &Cpu, v: Vec<f32>, shape: (usize, usize)) -> C2 {
    dev.tensor_from_vec(v, shape)
}

fn leaf1(dev: &Cpu, v: Vec<f32>) -> G1 {
    let n = v.len();
    dev.tensor_from_vec(v, (n,))
}

/// 1 for active rows, 0 for every third row (rows past t_eps).
fn mask(m: usize) -> Vec<f32> {
    (0..m).map(|r| if r % 3 == 2 { 0.0 } else { 1.0 }).collect()
}

/// Gradients to the bit (the sign of a zero included): same operations, same order.
fn assert_bits(p: &[f32], q: &[f32], what: &str) {
    assert_eq!(p.len(), q.len(), "{what}: length");
    for (i, (u, v)) in p.iter().zip(q).enumerate() {
        assert_eq!(
            u.to_bits(),
            v.to_bits(),
            "{what}[{i}]: fused {u} vs dfdx {v}"
        );
    }
}

/// `Σ_i w_i t_i` with fixed weights per output, so every output's gradient is tested.
fn weighted<S: Shape>(t: Tensor<S, f32, Cpu, Tape>, seed: u64) -> Tensor<(), f32, Cpu, Tape> {
    let shape = *t.shape();
    let n = shape.num_elements();
    let w = t
        .device()
        .tensor_from_vec(uniform(n, -1.0, 1.0, seed), shape);
    (t * w).sum()
}

/// The same weighted sum of plain values, in f64, for the central differences.
fn weighted_value(v: &[f32], seed: u64) -> f64 {
    let w = uniform(v.len(), -1.0, 1.0, seed);
    v.iter().zip(&w).map(|(&v, &w)| v as f64 * w as f64).sum()
}

/// Central differences of `f` at `x` against `analytic`, for f32 ops: step 1e-3,
/// tolerance 2e-3 relative (f32 rounding of the loss over 2h is ~1e-4).
fn finite_differences(x: &[f32], analytic: &[f32], what: &str, f: impl Fn(&[f32]) -> f64) {
    let h = 1e-3f32;
    for i in 0..x.len() {
        let (mut up, mut dn) = (x.to_vec(), x.to_vec());
        up[i] += h;
        dn[i] -= h;
        let numeric = (f(&up) - f(&dn)) / ((up[i] - dn[i]) as f64);
        let g = analytic[i] as f64;
        assert!(
            (g - numeric).abs() <= 2e-3 * (1.0 + numeric.abs()),
            "{what}[{i}]: analytic {g} vs numeric {numeric}"
        );
    }
}

const PRIOR: DurationPrior = DurationPrior {
    mu: 0.3,
    sigma: 0.7,
};

/// The dfdx graph of forward loop before change 13 for the duration part.
fn duration_reference(
    o: T2,
    a: T2,
    eps: Option<&[f32]>,
    mask: &[f32],
    acc: Option<T1>,
) -> (T2, T2, T1) {
    let m = o.shape().0;
    let dev = o.device().clone();
    let mu = o
        .retaped::<Tape>()
        .slice((0..m, 0..1))
        .realize::<(usize, usize)>();
    let log_sigma = o.slice((0..m, 1..2)).realize::<(usize, usize)>();
    let zt = match eps {
        Some(eps) => {
            mu.retaped::<Tape>()
                + log_sigma.retaped::<Tape>().exp() * dev.tensor_from_vec(eps.to_vec(), (m, 1))
        }
        None => mu.retaped::<Tape>(),
    };
    let zd = zt.sigmoid();
    let kl = kl_normal(mu, log_sigma, PRIOR.mu, PRIOR.sigma).reshape_like(&(m,));
    let acc = acc.unwrap_or_else(|| dev.zeros_like(&(m,)).put_tape(Tape::default()));
    let kl_d = acc + kl * dev.tensor_from_vec(mask.to_vec(), (m,));
    let sum = a.retaped::<Tape>() + zd.retaped::<Tape>();
    let b = sum.minimum(dev.ones_like(&(m, 1)));
    (zd, b, kl_d)
}

/// Inputs of the duration tests: (mu, log sigma), a, eps, the KL_d so far. Rows
/// with a ≥ 0.95 are clipped at 1; with `tie`, row 0 has mu = 0 and a = ½, so in
/// evaluation a + z_d = 1 exactly (min's derivative ½).
fn duration_inputs(m: usize, tie: bool) -> (Vec<f32>, Vec<f32>, Vec<f32>, Vec<f32>) {
    let mu = uniform(m, -1.0, 1.0, 1);
    let ls = uniform(m, -1.0, 0.0, 2);
    let mut o: Vec<f32> = mu.iter().zip(&ls).flat_map(|(&a, &b)| [a, b]).collect();
    let mut a: Vec<f32> = uniform(m, 0.0, 0.05, 3)
        .into_iter()
        .enumerate()
        .map(|(r, v)| if r % 4 == 1 { 0.95 + v } else { v })
        .collect();
    if tie {
        o[0] = 0.0;
        a[0] = 0.5;
    }
    (o, a, uniform(m, -1.0, 1.0, 4), uniform(m, 0.0, 2.0, 5))
}

fn duration_against_dfdx(train: bool, with_acc: bool) {
    let dev = Cpu::default();
    let m = 2000;
    let (o, a, eps, acc) = duration_inputs(m, !train);
    let (o, a) = (leaf2(&dev, o, (m, 2)), leaf2(&dev, a, (m, 1)));
    let acc = leaf1(&dev, acc);
    let eps = train.then_some(eps);
    let mk = mask(m);
    let acc_in = || with_acc.then(|| acc.retaped::<Tape>());
    let fused = duration(o.retaped(), &a.retaped(), eps.clone(), &mk, acc_in(), PRIOR);
    let (zd, b, kl) = duration_reference(o.retaped(), a.retaped(), eps.as_deref(), &mk, acc_in());
    assert_eq!(fused.zd.as_vec(), zd.as_vec(), "z_d");
    assert_eq!(fused.b.as_vec(), b.as_vec(), "b");
    assert_eq!(fused.b_val, b.as_vec(), "b values");
    assert_eq!(fused.a_val, a.as_vec(), "a values");
    assert_eq!(fused.kl_d.as_vec(), kl.as_vec(), "KL_d");
    if !train {
        assert_eq!(b.as_vec()[0], 1.0, "the tie row reaches 1 exactly");
    }
    let loss = |zd, b, kl| weighted(zd, 7) + weighted(b, 8) + weighted(kl, 9);
    let g = loss(fused.zd, fused.b, fused.kl_d).backward();
    let r = loss(zd, b, kl).backward();
    assert_bits(
        &g.get(&o).as_vec(),
        &r.get(&o).as_vec(),
        "d/d(mu, log sigma)",
    );
    assert_bits(&g.get(&a).as_vec(), &r.get(&a).as_vec(), "d/da");
    if with_acc {
        assert_bits(&g.get(&acc).as_vec(), &r.get(&acc).as_vec(), "d/d acc");
    }
}

#[test]
fn duration_matches_the_dfdx_graph_in_training() {
    duration_against_dfdx(true, false);
    duration_against_dfdx(true, true);
}

#[test]
fn duration_matches_the_dfdx_graph_in_evaluation() {
    duration_against_dfdx(false, false);
    duration_against_dfdx(false, true);
}

#[test]
fn duration_gradient_matches_finite_differences() {
    let dev = Cpu::default();
    let m = 9;
    let (o0, a0, eps, acc0) = duration_inputs(m, false);
    let mk = mask(m);
    let run = |o: &[f32], a: &[f32], acc: &[f32]| {
        let (o, a) = (
            leaf2(&dev, o.to_vec(), (m, 2)),
            leaf2(&dev, a.to_vec(), (m, 1)),
        );
        let acc = leaf1(&dev, acc.to_vec());
        let d = duration(
            o.retaped(),
            &a.retaped(),
            Some(eps.clone()),
            &mk,
            Some(acc.retaped()),
            PRIOR,
        );
        for (&s, _) in d.b_val.iter().zip(&d.a_val) {
            assert!((s - 1.0).abs() > 0.02 || s == 1.0, "away from min's kink");
        }
        let value = weighted_value(&d.zd.as_vec(), 7)
            + weighted_value(&d.b.as_vec(), 8)
            + weighted_value(&d.kl_d.as_vec(), 9);
        let g = (weighted(d.zd, 7) + weighted(d.b, 8) + weighted(d.kl_d, 9)).backward();
        let grads = [g.get(&o).as_vec(), g.get(&a).as_vec(), g.get(&acc).as_vec()];
        (value, grads)
    };
    let (_, [g_o, g_a, g_acc]) = run(&o0, &a0, &acc0);
    finite_differences(&o0, &g_o, "d/d(mu, log sigma)", |o| run(o, &a0, &acc0).0);
    finite_differences(&a0, &g_a, "d/da", |a| run(&o0, a, &acc0).0);
    finite_differences(&acc0, &g_acc, "d/d acc", |acc| run(&o0, &a0, acc).0);
}

/// The dfdx graph of the skill posterior: softmax, masked column sums into `q_sum`.
fn posterior_reference(logits: T2, mask: &[f32], acc: Option<T1>) -> (T1, Vec<f32>) {
    let (m, s) = *logits.shape();
    let dev = logits.device().clone();
    let q = logits.softmax::<Axis<1>>();
    let qv = q.as_vec();
    let mask_s = dev
        .tensor_from_vec(mask.to_vec(), (m,))
        .broadcast_like::<(usize, usize), Axis<1>>(&(m, s));
    let acc = acc.unwrap_or_else(|| dev.zeros_like(&(s,)).put_tape(Tape::default()));
    (acc + (q * mask_s).sum::<(usize,), Axis<0>>(), qv)
}

#[test]
fn posterior_matches_the_dfdx_graph() {
    let dev = Cpu::default();
    let (m, s) = (1000, 5);
    let l = leaf2(&dev, uniform(m * s, -3.0, 3.0, 11), (m, s));
    let acc = leaf1(&dev, uniform(s, 0.0, 4.0, 12));
    let mk = mask(m);
    for with_acc in [false, true] {
        let acc_in = || with_acc.then(|| acc.retaped::<Tape>());
        // The logits' own tape goes on to the skill sample; here it carries a second use.
        let lt = l.retaped::<Tape>();
        let (q_sum, q) = posterior(&lt, &mk, acc_in());
        let (r_sum, rq) = posterior_reference(l.retaped(), &mk, acc_in());
        assert_eq!(q, rq, "q");
        assert_eq!(q_sum.as_vec(), r_sum.as_vec(), "q_sum");
        let g = (weighted(q_sum, 13) + weighted(lt, 14)).backward();
        let r = (weighted(r_sum, 13) + weighted(l.retaped::<Tape>(), 14)).backward();
        assert_bits(&g.get(&l).as_vec(), &r.get(&l).as_vec(), "d/d logits");
        if with_acc {
            assert_bits(&g.get(&acc).as_vec(), &r.get(&acc).as_vec(), "d/d acc");
        }
    }
}

#[test]
fn posterior_gradient_matches_finite_differences() {
    let dev = Cpu::default();
    let (m, s) = (7, 4);
    let (l0, acc0) = (uniform(m * s, -2.0, 2.0, 15), uniform(s, 0.0, 3.0, 16));
    let mk = mask(m);
    let run = |l: &[f32], acc: &[f32]| {
        let (l, acc) = (leaf2(&dev, l.to_vec(), (m, s)), leaf1(&dev, acc.to_vec()));
        let (q_sum, _) = posterior(&l.retaped(), &mk, Some(acc.retaped()));
        let value = weighted_value(&q_sum.as_vec(), 17);
        let g = weighted(q_sum, 17).backward();
        (value, [g.get(&l).as_vec(), g.get(&acc).as_vec()])
    };
    let (_, [g_l, g_acc]) = run(&l0, &acc0);
    finite_differences(&l0, &g_l, "d/d logits", |l| run(l, &acc0).0);
    finite_differences(&acc0, &g_acc, "d/d acc", |acc| run(&l0, acc).0);
}

/// `sample_skill`'s dfdx graph before change 13.
fn gumbel_reference(logits: T2, g: &[f32], temperature: f32, straight: bool) -> (T2, Vec<usize>) {
    let (m, s) = *logits.shape();
    let dev = logits.device().clone();
    let y = ((logits + dev.tensor_from_vec(g.to_vec(), (m, s))) * (1.0 / temperature))
        .softmax::<Axis<1>>();
    let y_val = values(&y);
    let skills = crate::model::argmax_rows(&y_val, s);
    if straight {
        let mut delta: Vec<f32> = y_val.iter().map(|v| -v).collect();
        skills
            .iter()
            .enumerate()
            .for_each(|(r, &j)| delta[r * s + j] += 1.0);
        return (y + dev.tensor_from_vec(delta, (m, s)), skills);
    }
    (y, skills)
}

/// Gumbel noise as `sample_skill` draws it.
fn gumbel_noise(n: usize, seed: u64) -> Vec<f32> {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    (0..n)
        .map(|_| -(-(rng.gen::<f32>().max(1e-20)).ln()).ln())
        .collect()
}

#[test]
fn gumbel_softmax_matches_the_dfdx_graph() {
    let dev = Cpu::default();
    let (m, s) = (1000, 6);
    let l = leaf2(&dev, uniform(m * s, -2.0, 2.0, 21), (m, s));
    let g = gumbel_noise(m * s, 22);
    for straight in [false, true] {
        for temperature in [0.5f32, 1.0, 3.7] {
            let (y, skills) = gumbel_softmax(l.retaped(), &g, temperature, straight);
            let (r, r_skills) = gumbel_reference(l.retaped(), &g, temperature, straight);
            assert_eq!(skills, r_skills, "argmax");
            assert_eq!(y.as_vec(), r.as_vec(), "sample");
            let gf = weighted(y, 23).backward();
            let gr = weighted(r, 23).backward();
            assert_bits(&gf.get(&l).as_vec(), &gr.get(&l).as_vec(), "d/d logits");
        }
    }
}

#[test]
fn gumbel_softmax_gradient_matches_finite_differences() {
    // The relaxed sample only: the straight-through forward is piecewise constant.
    let dev = Cpu::default();
    let (m, s) = (6, 4);
    let l0 = uniform(m * s, -2.0, 2.0, 25);
    let g = gumbel_noise(m * s, 26);
    let run = |l: &[f32]| {
        let l = leaf2(&dev, l.to_vec(), (m, s));
        let (y, _) = gumbel_softmax(l.retaped(), &g, 0.8, false);
        let value = weighted_value(&y.as_vec(), 27);
        (value, weighted(y, 27).backward().get(&l).as_vec())
    };
    let (_, g_l) = run(&l0);
    finite_differences(&l0, &g_l, "d/d logits", |l| run(l).0);
}

#[test]
fn vae_term_matches_the_dfdx_graph() {
    let dev = Cpu::default();
    let (m, cols) = (600, 7);
    let x = leaf2(&dev, uniform(m * cols, -1.0, 1.0, 31), (m, cols));
    let t = leaf2(&dev, uniform(m * cols, -1.0, 1.0, 32), (m, cols));
    let acc = leaf1(&dev, uniform(m, -3.0, 0.0, 33));
    let mk = mask(m);
    for with_acc in [false, true] {
        let acc_in = || with_acc.then(|| acc.retaped::<Tape>());
        let (y, xv) = vae_term(x.retaped(), Rc::new(values(&t)), 0.37, &mk, acc_in());
        assert_eq!(*xv, x.as_vec(), "x_hat's values");
        let mask_t = dev.tensor_from_vec(mk.clone(), (m,));
        let zeros = || dev.zeros_like(&(m,)).put_tape(Tape::default());
        let r = acc_in().unwrap_or_else(zeros)
            + vae_log_lik(x.retaped(), Rc::new(values(&t)), 0.37) * mask_t;
        assert_eq!(y.as_vec(), r.as_vec(), "values");
        let (gf, gr) = (weighted(y, 34).backward(), weighted(r, 34).backward());
        assert_bits(&gf.get(&x).as_vec(), &gr.get(&x).as_vec(), "d/d x_hat");
        if with_acc {
            assert_bits(&gf.get(&acc).as_vec(), &gr.get(&acc).as_vec(), "d/d acc");
        }
    }
}

#[test]
fn vae_term_gradient_matches_finite_differences() {
    let dev = Cpu::default();
    let (m, cols) = (5, 4);
    let (x0, acc0) = (uniform(m * cols, -1.0, 1.0, 35), uniform(m, -1.0, 0.0, 36));
    let t = leaf2(&dev, uniform(m * cols, -1.0, 1.0, 37), (m, cols));
    let mk = mask(m);
    let run = |x: &[f32], acc: &[f32]| {
        let (x, acc) = (
            leaf2(&dev, x.to_vec(), (m, cols)),
            leaf1(&dev, acc.to_vec()),
        );
        let (y, _) = vae_term(
            x.retaped(),
            Rc::new(values(&t)),
            0.8,
            &mk,
            Some(acc.retaped()),
        );
        let value = weighted_value(&y.as_vec(), 38);
        let g = weighted(y, 38).backward();
        (value, [g.get(&x).as_vec(), g.get(&acc).as_vec()])
    };
    let (_, [g_x, g_acc]) = run(&x0, &acc0);
    finite_differences(&x0, &g_x, "d/d x_hat", |x| run(x, &acc0).0);
    finite_differences(&acc0, &g_acc, "d/d acc", |acc| run(&x0, acc).0);
}
