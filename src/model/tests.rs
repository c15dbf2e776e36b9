//! Where the conditioning layer acts (`model.conditioning`, docs/model.md,
//! "Conditional prior"): which terms of a forward pass reach W.

use dfdx::prelude::*;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

use super::*;
use crate::config::Conditioning;

pub(crate) const STEPS: usize = 40;
const BATCH: usize = 3;

/// A small model for `STEPS` × `dim` data (also the evaluation tests').
pub(crate) fn small_model(dim: usize, edit: impl FnOnce(&mut ModelConfig)) -> Skid {
    let mut cfg = ModelConfig {
        hidden: 8,
        linear: 4,
        skills: 4,
        sub_steps: 10,
        vae_hidden: vec![6, 5],
        ..ModelConfig::default()
    };
    edit(&mut cfg);
    Skid::new(&cfg, STEPS, dim, &mut Pcg64::seed_from_u64(3))
}

fn model(mode: Conditioning) -> Skid {
    small_model(1, |c| c.conditioning = mode)
}

/// One training pass (K = 2, temperature 1) over `BATCH` rows of `(x, p)`.
fn train_pass(skid: &Skid, w: &[C2], (x, p): (&[f32], &[f32]), rng: &mut Pcg64) -> Pass {
    let sampling = Sampling::Train {
        k: 2,
        temperature: 1.0,
        rng,
    };
    let priors = Priors {
        p_sigma: 0.1,
        mu_d: 0.0,
        sigma_d: 1.0,
        vae_sigma: 0.02,
    };
    skid.forward(w, x, p, BATCH, sampling, priors)
}

/// Runs one training pass and returns it with the tensors of the parameters.
fn pass(skid: &Skid, dev: &Cpu) -> (Pass, Vec<C2>) {
    let mut rng = Pcg64::seed_from_u64(5);
    let x: Vec<f32> = (0..BATCH * STEPS)
        .map(|_| rng.gen_range(-1.0..1.0))
        .collect();
    let p: Vec<f32> = (0..BATCH * STEPS)
        .map(|_| rng.gen_range(-1.0..1.0))
        .collect();
    let w = skid.tensors(dev);
    let pass = train_pass(skid, &w, (&x, &p), &mut rng);
    // At least one row must reach iteration 2, or no term can involve z_s^{n-1}.
    assert!(
        pass.active_count() > (BATCH * 2) as f64,
        "{}",
        pass.active_count()
    );
    (pass, w)
}

/// Largest |dL/dW| of the conditioning layer for the loss `term(pass)`.
fn cond_gradient(
    mode: Conditioning,
    term: impl Fn(Pass) -> Tensor<(), f32, Cpu, layers::Tape>,
) -> f32 {
    let dev = Cpu::default();
    let skid = model(mode);
    let (pass, w) = pass(&skid, &dev);
    let mut grads = term(pass).backward();
    let g = grads
        .get_or_alloc_mut(&w[skid.layout.cond])
        .unwrap()
        .to_vec();
    g.iter().fold(0.0, |m, v| m.max(v.abs()))
}

/// The terms the paper's objective has: reconstruction and the skill KL's input.
fn elbo_terms(p: Pass) -> Tensor<(), f32, Cpu, layers::Tape> {
    p.rec_vae.sum() + p.q_sum.sum() + p.anchor
}

#[test]
fn the_paper_reading_has_no_prior_term_and_w_reaches_the_elbo() {
    let dev = Cpu::default();
    let (pass, _) = pass(&model(Conditioning::Encoder), &dev);
    assert!(pass.transition_ll.is_none());
    assert!(cond_gradient(Conditioning::Encoder, elbo_terms) > 0.0);
}

#[test]
fn as_a_prior_only_w_is_fitted_by_the_transition_term_alone() {
    // The encoder does not read z_s^{n-1}: no ELBO term reaches W.
    assert_eq!(cond_gradient(Conditioning::Prior, elbo_terms), 0.0);
    let fit = |p: Pass| p.transition_ll.expect("prior mode has the term").sum() + p.anchor;
    assert!(cond_gradient(Conditioning::Prior, fit) > 0.0);
}

#[test]
fn the_transition_term_reaches_no_parameter_but_w() {
    let dev = Cpu::default();
    let skid = model(Conditioning::EncoderAndPrior);
    let (pass, w) = pass(&skid, &dev);
    let ll = pass.transition_ll.expect("encoder-and-prior has the term");
    let mut grads = (ll.sum() + pass.anchor).backward();
    for (i, p) in w.iter().enumerate() {
        let g = grads.get_or_alloc_mut(p).unwrap().to_vec();
        let largest = g.iter().fold(0f32, |m, v| m.max(v.abs()));
        let name = &skid.store.params[i].name;
        if i == skid.layout.cond {
            assert!(largest > 0.0, "{name}");
        } else {
            assert_eq!(largest, 0.0, "{name} has a gradient from the prior term");
        }
    }
}

#[test]
fn the_prior_term_is_the_log_softmax_of_the_previous_skill_times_w() {
    // Iteration 2 of row r: Σ_j q_j ln softmax(z_s^1 W)_j ≤ 0, summed over
    // active iterations: never positive, and 0 only for a sure prediction.
    let dev = Cpu::default();
    let (pass, _) = pass(&model(Conditioning::Prior), &dev);
    let v = pass.transition_ll.unwrap().as_vec();
    assert!(v.iter().all(|x| *x <= 0.0), "{v:?}");
    assert!(v.iter().any(|x| *x < 0.0), "{v:?}");
}

/// `model.skill_sample: straight-through` (docs/model.md, "Straight-through
/// skills"): the forward value is the one-hot of the relaxed sample's argmax,
/// the gradient into the logits is the relaxed sample's, to the bit.
#[test]
fn straight_through_skills_are_one_hot_forward_and_relaxed_backward() {
    let dev = Cpu::default();
    let (m, s) = (6, 4);
    let logits: Vec<f32> = {
        let mut rng = Pcg64::seed_from_u64(9);
        (0..m * s).map(|_| rng.gen_range(-2.0..2.0)).collect()
    };
    let weights = dev.tensor_from_vec((0..m * s).map(|i| (i % 7) as f32 - 3.0).collect(), (m, s));
    let draw = |sample: crate::config::SkillSample| {
        let mut skid = model(Conditioning::Encoder);
        skid.cfg.skill_sample = sample;
        let l = dev.tensor_from_vec(logits.clone(), (m, s));
        let mut rng = Pcg64::seed_from_u64(4);
        let mut sampling = Sampling::Train {
            k: 1,
            temperature: 0.5,
            rng: &mut rng,
        };
        let (zs, skills) = skid.sample_skill(l.retaped::<layers::Tape>(), &mut sampling, &dev);
        let z = zs.as_vec();
        let g = (zs * weights.clone()).sum().backward();
        (z, skills, g.get(&l).as_vec())
    };
    let (soft, skills, g_soft) = draw(crate::config::SkillSample::Relaxed);
    let (hard, skills_st, g_hard) = draw(crate::config::SkillSample::StraightThrough);
    assert_eq!(skills, skills_st);
    assert!(soft.iter().any(|&v| v > 0.01 && v < 0.99), "{soft:?}");
    for (r, &j) in skills.iter().enumerate() {
        for c in 0..s {
            let want = if c == j { 1.0 } else { 0.0 };
            assert!(
                (hard[r * s + c] - want).abs() < 1e-6,
                "row {r}: {:?}",
                &hard[r * s..(r + 1) * s]
            );
        }
    }
    assert_eq!(g_soft, g_hard);
    assert!(g_soft.iter().any(|&g| g != 0.0));
}

/// `fresh_library` (restarts at phase changes): the encoder, decoder and
/// conditioning layer are drawn again, the inference RNN and its output layer
/// keep every value.
#[test]
fn a_fresh_library_redraws_only_the_skill_vae_and_the_conditioning() {
    let mut skid = model(Conditioning::Encoder);
    let before = skid.store.clone();
    let drawn = skid.fresh_library(&mut Pcg64::seed_from_u64(77));
    for (i, (old, new)) in before.params.iter().zip(&skid.store.params).enumerate() {
        let library = ["enc.", "dec.", "cond."]
            .iter()
            .any(|p| old.name.starts_with(p));
        assert_eq!(drawn.contains(&i), library, "{}", old.name);
        if library {
            assert_ne!(old.data, new.data, "{}", old.name);
        } else {
            assert_eq!(old.data, new.data, "{}", old.name);
        }
    }
    assert!(drawn.len() >= 10, "{drawn:?}");
}

/// `model.preprocess: identity` (docs/model.md, "Preprocessing p(tau)"): the
/// RNN's input weight has T·D rows and every one of them gets a gradient, so
/// each dimension of the trajectory reaches the RNN.
#[test]
fn identity_preprocessing_feeds_every_dimension_to_the_rnn() {
    let dim = 2;
    let skid = small_model(dim, |c| c.preprocess = crate::config::Preprocess::Identity);
    let w_x = skid.layout.rnn_x.w;
    assert_eq!(
        (skid.store.params[w_x].rows, skid.store.params[w_x].cols),
        (STEPS * dim, 8)
    );
    let dev = Cpu::default();
    let mut rng = Pcg64::seed_from_u64(5);
    let x: Vec<f32> = (0..BATCH * STEPS * dim)
        .map(|_| rng.gen_range(-1.0..1.0))
        .collect();
    let w = skid.tensors(&dev);
    let pass = train_pass(&skid, &w, (&x, &x), &mut rng);
    // Every term, since each carries part of the tape (as in the training step).
    let loss = pass.rec_canvas.sum() + pass.rec_vae.sum() + pass.kl_d.sum() + pass.q_sum.sum();
    let mut grads = (loss + pass.anchor).backward();
    let g = grads.get_or_alloc_mut(&w[w_x]).unwrap().to_vec();
    let rows_reached = g.chunks(8).filter(|r| r.iter().any(|&v| v != 0.0)).count();
    assert_eq!(rows_reached, STEPS * dim, "rows of W_x with a gradient");
}

/// The soft stop (`model.soft_stop`, docs/model.md, "Soft stop"): the loss's
/// (canvas, KL_d and the expected count that `train.segment_cost` prices)
/// gradient along the duration head's mu bias and the RNN's c input, which move
/// every c_{n−1} and so every soft weight, matches central differences of the
/// same pass (same noise). Without the weight's path into c_{n−1} it would not.
/// The trajectory is constant, so the window the library reads as data (a
/// stop-gradient copy, docs/model.md) does not move with c; p(tau) is random.
#[test]
fn the_soft_stop_gradient_reaches_c_and_matches_finite_differences() {
    let skid = small_model(1, |c| {
        c.soft_stop = 0.1;
        c.t_eps = 0.5;
    });
    let dev = Cpu::default();
    let mut rng = Pcg64::seed_from_u64(5);
    let x = vec![0.3f32; BATCH * STEPS];
    let p: Vec<f32> = (0..BATCH * STEPS)
        .map(|_| rng.gen_range(-1.0..1.0))
        .collect();
    // The terms the taped weight enters: canvas and KL_d (the VAE term's and
    // q_sum's weights are values).
    let loss = |skid: &Skid| {
        let w = skid.tensors(&dev);
        let pass = train_pass(skid, &w, (&x, &p), &mut Pcg64::seed_from_u64(9));
        let weights: Vec<f32> = pass.row_active.clone();
        let n_soft = pass.soft_segments.expect("the soft stop sums its weights");
        // Σ_{n≥2} w_n: each row's active count less its first iteration.
        for (n, active) in n_soft.as_vec().iter().zip(&weights) {
            assert!((n - (active - 1.0)).abs() < 1e-5, "{n} vs {active}");
        }
        let l = pass.rec_canvas.sum() * 1e-3 - pass.kl_d.sum() + n_soft.sum();
        (
            l + pass.rec_vae.sum() * 0.0 + pass.q_sum.sum() * 0.0 + pass.anchor,
            w,
            weights,
        )
    };
    let (l, w, active) = loss(&skid);
    // Some rows end partly active: a weight strictly between 0 and 1 is summed in.
    assert!(
        active.iter().any(|a| a.fract() > 0.01 && a.fract() < 0.99),
        "{active:?}"
    );
    let mut grads = l.backward();
    let (out2_b, rnn_c) = (skid.layout.out2.b, skid.layout.rnn_c);
    for (param, index) in [(out2_b, 0), (rnn_c, 0), (rnn_c, 3)] {
        let analytic = grads.get_or_alloc_mut(&w[param]).unwrap()[index] as f64;
        let h = 2e-3f32;
        let at = |delta: f32| {
            let mut moved = skid.clone();
            moved.store.params[param].data[index] += delta;
            loss(&moved).0.as_vec()[0] as f64
        };
        let numeric = (at(h) - at(-h)) / (2.0 * h as f64);
        let tol = 0.03 * (1.0 + numeric.abs());
        let name = &skid.store.params[param].name;
        assert!(
            (analytic - numeric).abs() < tol,
            "{name}[{index}]: analytic {analytic} vs numeric {numeric}"
        );
    }
}
