//! The per-iteration small ops of the forward loop as hand-written passes
//! (docs/performance.md, change 13 made bit-identical): the duration part on
//! (M, 1) and (M, 2) buffers, the skill posterior and its `q_sum` on (M, S),
//! the Gumbel-softmax sample, and the masked accumulation of the VAE term.
//! Each is one tape entry in place of the 5 to 20 dfdx ops (with their (M, 1)
//! or (M, S) intermediates and zeroed gradients) it replaces.
//!
//! Forward and backward repeat the dfdx graph they replace operation by
//! operation, in f32 and in the same order, so values and gradients are equal
//! to the bit (the tests compare them with the graph bit for bit). In the
//! backward that means dfdx's reverse creation order, its derivative formulas
//! (`y.recip()` and `−x / y²` for a quotient, `fx (1 − fx)` for the sigmoid,
//! `x + x` for a square, ½ at min's tie), and every `0.0 +` where dfdx adds
//! into a freshly zeroed gradient (it turns −0 into +0; slices assign
//! instead).
//!
//! An op with several outputs puts its tape entry on the one that always
//! reaches the objective (the accumulated KL_d resp. `q_sum`); the others carry
//! empty tapes. dfdx runs the entries in reverse creation order, so by the time
//! this entry runs every consumer of every output has added its gradient, as
//! it had when the graph's own ops ran there.

use std::rc::Rc;

use dfdx::prelude::*;
use dfdx::tensor::Tape as _;

use super::layers::{values, Tape, T2};

pub type T1 = Tensor<(usize,), f32, Cpu, Tape>;
type G1 = Tensor<(usize,), f32, Cpu>;

/// Takes the gradient of an output out of `grads` (zeros if none reached it);
/// nothing reads an output's gradient after the op that made it.
fn take<S: Shape>(
    grads: &mut Gradients<f32, Cpu>,
    t: &Tensor<S, f32, Cpu>,
) -> Result<Vec<f32>, dfdx::tensor::CpuError> {
    Ok(std::mem::take(&mut **grads.get_or_alloc_mut(t)?))
}

/// Adds `src` to the gradient of `t`.
fn add<S: Shape>(
    grads: &mut Gradients<f32, Cpu>,
    t: &Tensor<S, f32, Cpu>,
    src: &[f32],
) -> Result<(), dfdx::tensor::CpuError> {
    let g = grads.get_or_alloc_mut(t)?;
    g.iter_mut().zip(src).for_each(|(d, s)| *d += s);
    Ok(())
}

/// Splits an optional accumulator into its values (zeros when absent, as the
/// zero tensor the loop used to start from), its ghost and its tape.
fn split_acc(acc: Option<T1>, len: usize) -> (Vec<f32>, Option<G1>, Tape) {
    match acc {
        Some(t) => {
            let (t, tape) = t.split_tape();
            (values(&t), Some(t), tape)
        }
        None => (vec![0f32; len], None, Tape::default()),
    }
}

/// The prior of z_d, N(mu_p, sigma_p²), as the f32 constants `kl_normal` uses.
#[derive(Clone, Copy, Debug)]
pub struct DurationPrior {
    pub mu: f64,
    pub sigma: f64,
}

/// The outputs of [`duration`].
pub struct Duration {
    /// z_d = sigmoid(mu + exp(log sigma) eps), (M, 1), empty tape.
    pub zd: T2,
    /// b = min(a + z_d, 1), (M, 1), empty tape.
    pub b: T2,
    /// acc + mask · KL(q(z_d) || p(z_d)), (M,); carries the op's tape.
    pub kl_d: T1,
    /// Values of a and b (the window for the extract and the canvas edges).
    pub a_val: Vec<f32>,
    pub b_val: Vec<f32>,
}

/// The duration part of one iteration as one op. `o` (M, 2) is the RNN output
/// layer's (mu, log sigma), `a` (M, 1) the window start c_{n−1} (read with an
/// empty tape: its own tape stays with the canvas), `eps` the standard normal
/// noise (None in evaluation: z_d at its mean), `mask` the t_eps mask and
/// `kl_acc` the KL_d sum of the earlier iterations (None at n = 1).
///
/// Same f32 operations in the same order as the dfdx graph it replaces:
/// `zt = mu + exp(ls) * eps`, `zd = 1 / (1 + exp(−zt))`, `kl_normal`'s
/// `((exp(ls·2) + (mu − mu_p)²) · ½/σ_p² − ls) + (ln σ_p − ½)`,
/// `kl_d = acc + kl · mask`, `b = min(a + zd, 1)`.
pub fn duration(
    o: T2,
    a: &T2,
    eps: Option<Vec<f32>>,
    mask: &[f32],
    kl_acc: Option<T1>,
    prior: DurationPrior,
) -> Duration {
    let m = o.shape().0;
    assert_eq!(o.shape().1, 2, "duration: (mu, log sigma)");
    let (o, tape_o) = o.split_tape();
    let (acc, g_acc, tape_acc) = split_acc(kl_acc, m);
    let mut tape = tape_o.merge(tape_acc);
    let ov = values(&o);
    let a_val = values(a);
    let mu_p = prior.mu as f32;
    let c_quad = (0.5 / (prior.sigma * prior.sigma)) as f32;
    let c_kl = (prior.sigma.ln() - 0.5) as f32;
    // Per row: e = exp(ls) (train only), zd, var = exp(2 ls), d = mu − mu_p, a + zd.
    let mut zd = Vec::with_capacity(m);
    let mut b_val = Vec::with_capacity(m);
    let mut kl_d = Vec::with_capacity(m);
    let mut saved = Vec::with_capacity(m);
    for r in 0..m {
        let (mu, ls) = (ov[2 * r], ov[2 * r + 1]);
        let (zt, e) = match &eps {
            Some(eps) => {
                let e = ls.exp();
                (mu + e * eps[r], e)
            }
            None => (mu, 0.0),
        };
        let z = 1.0 / (1.0 + (-zt).exp());
        let var = (ls * 2.0).exp();
        let d = mu - mu_p;
        let quad = (var + d.powi(2)) * c_quad;
        let kl = (quad - ls) + c_kl;
        kl_d.push(acc[r] + kl * mask[r]);
        let sum = a_val[r] + z;
        b_val.push(sum.min(1.0));
        zd.push(z);
        saved.push(Row { e, var, d, sum });
    }
    let dev = o.device().clone();
    let zd_t = dev.tensor_from_vec(zd.clone(), (m, 1));
    let b_t = dev.tensor_from_vec(b_val.clone(), (m, 1));
    let kl_t = dev.tensor_from_vec(kl_d, (m,));
    let ghosts = (o, a.retaped::<NoneTape>(), g_acc);
    let outs = (zd_t.clone(), b_t.clone(), kl_t.clone());
    let mask = mask.to_vec();
    tape.add_backward_op(move |grads| {
        let (go, ga, gacc) = &ghosts;
        let (gzd_t, gb_t, gkl_t) = &outs;
        let g_kl_out = take(grads, gkl_t)?;
        let g_b = take(grads, gb_t)?;
        let g_zd = take(grads, gzd_t)?;
        if let Some(gacc) = gacc {
            add(grads, gacc, &g_kl_out)?;
        }
        let mut g_o = vec![0f32; 2 * m];
        let mut g_a = Vec::with_capacity(m);
        for r in 0..m {
            let g = duration_row_backward(
                saved[r],
                zd[r],
                (g_zd[r], g_b[r], g_kl_out[r]),
                mask[r],
                eps.as_ref().map(|e| e[r]),
                c_quad,
            );
            g_a.push(g.a);
            g_o[2 * r] = g.mu;
            g_o[2 * r + 1] = g.ls;
        }
        // The two slices of o assign their gradients (dfdx's slice backward), so
        // o's gradient is copied in, not added to its zeros.
        grads.get_or_alloc_mut(go)?.copy_from_slice(&g_o);
        add(grads, ga, &g_a)?;
        Ok(())
    });
    Duration {
        zd: zd_t.put_tape(Tape::default()),
        b: b_t.put_tape(Tape::default()),
        kl_d: kl_t.put_tape(tape),
        a_val,
        b_val,
    }
}

/// The gradients one row of [`duration`] sends back.
struct RowGrads {
    mu: f32,
    ls: f32,
    a: f32,
}

/// One row of the duration backward, dfdx's ops in reverse creation order:
/// `b = min(sum, 1)`, `sum = a + zd`, `kl_d = acc + klm`, `klm = kl · mask`,
/// `kl = kq + c`, `kq = quad − ls`, `quad = s2 · c_quad`, `s2 = var + dm2`,
/// `dm2 = dmu²`, `dmu = mu − mu_p`, `var = exp(ls2)`, `ls2 = ls · 2`,
/// `zd = sigmoid(zt)`, then (training) `zt = mu + me`, `me = e · eps`,
/// `e = exp(ls)`. `g` holds the outputs' gradients (z_d's from its later
/// consumers; b; KL_d); each `0.0 +` is a gradient dfdx zeroed before adding.
fn duration_row_backward(
    row: Row,
    z: f32,
    (g_zd, g_b, g_kl_d): (f32, f32, f32),
    mask: f32,
    eps: Option<f32>,
    c_quad: f32,
) -> RowGrads {
    let Row { e, var, d, sum } = row;
    // min's derivative, ½ at a tie.
    let dmin = if sum < 1.0 {
        1.0
    } else if sum > 1.0 {
        0.0
    } else {
        0.5
    };
    let g_sum = 0.0 + dmin * g_b;
    let g_zd = g_zd + g_sum;
    let g_klm = 0.0 + g_kl_d;
    let g_kl = 0.0 + mask * g_klm;
    let g_kq = 0.0 + g_kl;
    let g_quad = 0.0 + g_kq;
    let mut g_ls = 0.0 + -g_kq;
    let g_s2 = 0.0 + c_quad * g_quad;
    let (g_var, g_dm2) = (0.0 + g_s2, 0.0 + g_s2);
    let g_dmu = 0.0 + (d + d) * g_dm2;
    let mut g_mu = 0.0 + g_dmu;
    let g_ls2 = 0.0 + var * g_var;
    g_ls += 2.0 * g_ls2;
    let g_sig = (z * (1.0 - z)) * g_zd;
    match eps {
        Some(eps) => {
            // zt = mu + me, its own zeroed gradient first.
            let g_zt = 0.0 + g_sig;
            g_mu += g_zt;
            let g_me = 0.0 + g_zt;
            let g_e = 0.0 + eps * g_me;
            g_ls += e * g_e;
        }
        // Evaluation: the sigmoid reads mu itself.
        None => g_mu += g_sig,
    }
    RowGrads {
        mu: g_mu,
        ls: g_ls,
        a: g_sum,
    }
}

/// Per-row values the duration backward needs.
#[derive(Clone, Copy)]
struct Row {
    e: f32,
    var: f32,
    d: f32,
    sum: f32,
}

/// dfdx's softmax of rows of `s` values: per row `tme = exp(x − max)` (max
/// folded from −∞), `sum = Σ tme` from 0 in column order, `y = tme / sum`.
/// Returns (tme, sums, y); the backward needs the first two.
fn softmax_rows(x: &[f32], s: usize) -> (Vec<f32>, Vec<f32>, Vec<f32>) {
    let mut tme = Vec::with_capacity(x.len());
    let mut sums = Vec::with_capacity(x.len() / s);
    for row in x.chunks_exact(s) {
        let mx = row.iter().fold(f32::NEG_INFINITY, |t, &v| t.max(v));
        let start = tme.len();
        tme.extend(row.iter().map(|&v| (v - mx).exp()));
        sums.push(tme[start..].iter().fold(0f32, |t, &v| t + v));
    }
    let y = tme
        .chunks_exact(s)
        .zip(&sums)
        .flat_map(|(row, &sum)| row.iter().map(move |&v| v / sum))
        .collect();
    (tme, sums, y)
}

/// dfdx's softmax backward for one row, its three ops in reverse creation
/// order: the quotient `y = tme / sum` (`tme`'s gradient `0 + sum⁻¹ g`, the
/// sum's `Σ_j (−tme_j / sum²) g_j` from 0), the row sum (adds the sum's
/// gradient to each `tme`'s) and `exp` (`tme · g_tme`). `inc` receives what
/// the exp adds to its input's gradient.
fn softmax_backward_row(g_y: &[f32], tme: &[f32], sum: f32, inc: &mut [f32]) {
    let (r, sq) = (sum.recip(), sum.powi(2));
    let mut g_sum = 0f32;
    for ((d, &g), &t) in inc.iter_mut().zip(g_y).zip(tme) {
        *d = 0.0 + r * g;
        g_sum += (-t / sq) * g;
    }
    for (d, &t) in inc.iter_mut().zip(tme) {
        *d = t * (*d + g_sum);
    }
}

/// The skill posterior of one iteration as one op: `q = softmax(logits)` per
/// row, and `q_sum = acc + Σ_rows q ⊙ mask` (S,), summed as dfdx's
/// `(q * mask).sum::<Axis<0>>()` does (per column, rows in order, from 0).
/// `logits` is read with an empty tape (its tape goes on to the skill
/// sample). Returns the accumulated `q_sum` (carrying the tape) and q's values
/// (the transition term reads them as data).
pub fn posterior(logits: &T2, mask: &[f32], q_acc: Option<T1>) -> (T1, Vec<f32>) {
    let (m, s) = *logits.shape();
    let l = logits.retaped::<NoneTape>();
    let (acc, g_acc, mut tape) = split_acc(q_acc, s);
    let (tme, sums, q) = softmax_rows(&values(&l), s);
    let mut cols = vec![0f32; s];
    for (row, &mk) in q.chunks_exact(s).zip(mask) {
        cols.iter_mut().zip(row).for_each(|(c, &v)| *c += v * mk);
    }
    let out: Vec<f32> = acc.iter().zip(&cols).map(|(a, c)| a + c).collect();
    let out = l.device().tensor_from_vec(out, (s,));
    let (go, mask) = (out.clone(), mask.to_vec());
    tape.add_backward_op(move |grads| {
        let g_out = take(grads, &go)?;
        if let Some(gacc) = &g_acc {
            add(grads, gacc, &g_out)?;
        }
        // dfdx: the accumulation's, the column sum's and the mask product's zeroed gradients.
        let g_col: Vec<f32> = g_out.iter().map(|&g| 0.0 + g).collect();
        let mut g = vec![0f32; m * s];
        let mut g_q = vec![0f32; s];
        for (r, (inc, &mk)) in g.chunks_exact_mut(s).zip(&mask).enumerate() {
            g_q.iter_mut()
                .zip(&g_col)
                .for_each(|(d, &c)| *d = 0.0 + mk * (0.0 + c));
            let span = r * s..(r + 1) * s;
            softmax_backward_row(&g_q, &tme[span], sums[r], inc);
        }
        add(grads, &l, &g)
    });
    (out.put_tape(tape), q)
}

/// The Gumbel-softmax sample `y = softmax((logits + g) · (1/omega))` as one op,
/// with the values and gradients of dfdx's graph; with `straight_through` the
/// forward value is `y + (onehot − y)` (the delta a constant), the gradient
/// y's. Returns the sample and each row's argmax of y.
pub fn gumbel_softmax(
    logits: T2,
    noise: &[f32],
    temperature: f32,
    straight_through: bool,
) -> (T2, Vec<usize>) {
    let (m, s) = *logits.shape();
    let (l, mut tape) = logits.split_tape();
    let inv = 1.0 / temperature;
    let mut x = values(&l);
    x.iter_mut()
        .zip(noise)
        .for_each(|(v, &g)| *v = (*v + g) * inv);
    let (tme, sums, y) = softmax_rows(&x, s);
    let skills = super::argmax_rows(&y, s);
    let out = if straight_through {
        let mut out: Vec<f32> = y.iter().map(|&v| v + -v).collect();
        for (r, &j) in skills.iter().enumerate() {
            let v = y[r * s + j];
            out[r * s + j] = v + (-v + 1.0);
        }
        out
    } else {
        y
    };
    let out = l.device().tensor_from_vec(out, (m, s));
    let go = out.clone();
    tape.add_backward_op(move |grads| {
        let mut g = take(grads, &go)?;
        if straight_through {
            // y + delta: y's zeroed gradient (+0 + v, which makes −0 +0).
            g.iter_mut().for_each(|v| *v += 0.0);
        }
        let mut inc = vec![0f32; s];
        for (r, g) in g.chunks_exact_mut(s).enumerate() {
            let span = r * s..(r + 1) * s;
            softmax_backward_row(g, &tme[span], sums[r], &mut inc);
            // exp's input (·(1/omega)) and the product's input (+ noise) had zeroed gradients.
            g.iter_mut()
                .zip(&inc)
                .for_each(|(d, &v)| *d = 0.0 + inv * (0.0 + v));
        }
        add(grads, &l, &g)
    });
    (out.put_tape(tape), skills)
}

/// `acc + mask · (−½ Σ_j (x̂ − τ̄)² / σ²)` per row: [`super::fused::vae_log_lik`]
/// with the mask product and the accumulation into `rec_vae` in the same op,
/// the same arithmetic in the same order. `target` holds τ̄'s values. Returns
/// the term and x̂'s values (for the canvas, which would copy them out again).
pub fn vae_term(
    x_hat: T2,
    target: Rc<Vec<f32>>,
    sigma: f64,
    mask: &[f32],
    acc: Option<T1>,
) -> (T1, Rc<Vec<f32>>) {
    let (m, cols) = *x_hat.shape();
    assert_eq!(target.len(), m * cols, "vae_term: target values");
    let (x_hat, tape_x) = x_hat.split_tape();
    let (xv, tv) = (Rc::new(values(&x_hat)), target);
    let (accv, g_acc, tape_acc) = split_acc(acc, m);
    let mut tape = tape_x.merge(tape_acc);
    let c = (-0.5 / (sigma * sigma)) as f32;
    let out: Vec<f32> = xv
        .chunks_exact(cols)
        .zip(tv.chunks_exact(cols))
        .enumerate()
        .map(|(r, (x, t))| {
            let ll = x.iter().zip(t).fold(0.0f32, |acc, (&x, &t)| {
                let d = x - t;
                acc + (d * d) * c
            });
            accv[r] + ll * mask[r]
        })
        .collect();
    let out = x_hat.device().tensor_from_vec(out, (m,));
    let (gx, go, mask, x_vals) = (x_hat.clone(), out.clone(), mask.to_vec(), xv.clone());
    tape.add_backward_op(move |grads| {
        let g_out = take(grads, &go)?;
        if let Some(gacc) = &g_acc {
            add(grads, gacc, &g_out)?;
        }
        let g_x = grads.get_or_alloc_mut(&gx)?;
        for (r, (g, mk)) in g_out.iter().zip(&mask).enumerate() {
            // The accumulation's and the mask product's zeroed gradients, then
            // `vae_log_lik`'s backward (its own three).
            let g_ll = 0.0 + mk * (0.0 + g);
            let g_sq = 0.0 + c * (0.0 + g_ll);
            let span = r * cols..(r + 1) * cols;
            for ((gi, &x), &t) in g_x[span.clone()]
                .iter_mut()
                .zip(&x_vals[span.clone()])
                .zip(&tv[span])
            {
                let d = x - t;
                *gi += 0.0 + (d + d) * g_sq;
            }
        }
        Ok(())
    });
    (out.put_tape(tape), xv)
}

#[cfg(test)]
mod tests;
