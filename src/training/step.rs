//! One optimisation step of Eq. (elbo_capacities) with IWAE.

use anyhow::Result;
use dfdx::prelude::*;

use super::guard::{check, Term};
use super::{Setup, State};
use crate::config::{Iwae, KlD};
use crate::model::{ParamStore, Sampling};
use crate::objective::{batch_prior_kl, capacity, iwae};

/// Values of the objective's terms in one step (for the curve and the NaN guard).
pub struct Terms {
    /// IWAE estimate of log p(tau | z) per trajectory, with Gaussian constants.
    pub train_ll: f64,
    pub kl_d: f64,
    pub kl_s: f64,
    pub temperature: f64,
}

pub fn train_step(setup: &mut Setup, state: &mut State, idx: &[usize], dev: &Cpu) -> Result<Terms> {
    let t = &setup.cfg.train;
    let it = state.iteration;
    // The temperature schedule restarts with each data phase (Sec. III-C).
    let temperature = t.temperature.cosine(it - setup.phase_start());
    let (c_d, c_s) = (t.c_d.linear(it), t.c_s.linear(it));
    let (x, p) = setup.train.gather(idx);
    let (b, k) = (idx.len(), t.k_samples);
    let model = &setup.model;
    let w = model.tensors(dev);
    let sampling = Sampling::Train {
        k,
        temperature: temperature as f32,
        rng: &mut state.rng,
    };
    let pass = model.forward(&w, &x, &p, b, sampling, setup.priors());

    let active_count = pass.active_count();
    let row = model.steps * model.dim;
    let rec_canvas = pass.rec_canvas;
    let train_ll = iwae_value(&rec_canvas.as_vec(), b, k)
        - row as f64 * (t.p_sigma.ln() + 0.5 * (2.0 * std::f64::consts::PI).ln());

    let rec = match t.iwae {
        Iwae::Joint => iwae(rec_canvas + pass.rec_vae, b, k),
        Iwae::Canvas => iwae(rec_canvas, b, k) + pass.rec_vae.mean(),
    };
    let kl_d = match t.kl_d {
        KlD::Sum => pass.kl_d.mean(),
        KlD::PerSegment => {
            let per: Vec<f32> = pass.row_active.iter().map(|n| 1.0 / n).collect();
            (pass.kl_d * dev.tensor_from_vec(per, (pass.rows,))).mean()
        }
    };
    let kl_s = batch_prior_kl(pass.q_sum, active_count);
    let (kl_d_v, kl_s_v, rec_v) = (
        kl_d.as_vec()[0] as f64,
        kl_s.as_vec()[0] as f64,
        rec.as_vec()[0] as f64,
    );
    // Guards (1-based iteration): they only read values computed anyway.
    let n = it + 1;
    check(Term::Reconstruction, rec_v, n)?;
    check(Term::KlD, kl_d_v, n)?;
    check(Term::KlS, kl_s_v, n)?;
    let mut loss = rec.negate()
        + capacity(kl_d, c_d, t.gamma_d)
        + capacity(kl_s, c_s, t.gamma_s)
        + pass.anchor;
    if let Some(n_soft) = pass.soft_segments.filter(|_| t.segment_cost > 0.0) {
        // The count prior p(N) ∝ exp(−lambda N) on the soft stop's expected count.
        loss = loss + n_soft.mean() * t.segment_cost as f32;
    }
    if let Some(ll) = pass.transition_ll {
        // Maximum likelihood of the learned conditional prior (docs/model.md).
        loss = loss - ll.mean();
    }
    check(Term::Loss, loss.as_vec()[0] as f64, n)?;
    let mut grads = loss.backward();
    let mut g: Vec<Vec<f32>> = w
        .iter()
        .map(|p| grads.get_or_alloc_mut(p).map(|v| v.to_vec()))
        .collect::<Result<_, _>>()?;
    let norm = ParamStore::global_norm(&g);
    check(Term::GradientNorm, norm, n)?;
    if t.grad_clip > 0.0 && norm > t.grad_clip {
        let scale = (t.grad_clip / norm) as f32;
        g.iter_mut().flatten().for_each(|v| *v *= scale);
    }
    state.optimiser.update(&mut setup.model.store, &g);
    Ok(Terms {
        train_ll,
        kl_d: kl_d_v,
        kl_s: kl_s_v,
        temperature,
    })
}

/// Mean over trajectories of log (1/K) Σ_k exp(v_bk), computed stably in f64.
fn iwae_value(v: &[f32], b: usize, k: usize) -> f64 {
    let mut total = 0.0;
    for i in 0..b {
        let row = &v[i * k..(i + 1) * k];
        let mx = row.iter().cloned().fold(f32::MIN, f32::max) as f64;
        let s: f64 = row.iter().map(|&x| (x as f64 - mx).exp()).sum();
        total += mx + (s / k as f64).ln();
    }
    total / b as f64
}
