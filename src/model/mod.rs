//! The SKID model, paper Sec. II-A and Fig. 2b.
//!
//! Per iteration n = 1..N_max, for every row (trajectory b, importance sample k):
//! 1. inference RNN `h_n = tanh(W_x p(tau) + W_h h_{n-1} + W_z z_d^{n-1} + W_c c_{n-1} + b)`,
//!    output layer (linear size, ELU, then 2) giving `mu`, `log sigma`;
//! 2. `z_d = sigmoid(mu + sigma eps)` (mean in evaluation);
//! 3. extract the window `[c_{n-1}, min(c_{n-1} + z_d, 1)]` of tau with the spatial
//!    transformer, as a stop-gradient copy (docs/model.md, "detached library input");
//! 4. skill library: encoder L·D → 30 → 15 → S logits, plus the conditioning
//!    layer on `z_s^{n-1}` (no bias); `z_s` ~ Gumbel-softmax(logits, omega) in
//!    training, hard one-hot argmax in evaluation; decoder S → 15 → 30 → L·D with
//!    `z_s` concatenated to every layer's input (skip connections);
//! 5. insert the decoded sub-trajectory into the canvas on `[c_{n-1}, c_n)`;
//! 6. rows whose `c_{n-1}` reached t_eps are masked from iteration n on.
//!
//! All N_max iterations run batched over all rows; masks, not loops, pick N.

pub mod fastmath;
pub mod fused;
pub mod layers;
pub mod narrow;
pub mod params;
pub mod preprocess;
pub mod slots;
pub mod small;
pub mod st;

use dfdx::prelude::*;
use rand::Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::config::{ModelConfig, SkillSample};
use crate::objective::transition_log_lik;
use fused::{mlp, mlp_on, rnn_step, Dense, RnnWeights};
use layers::{affine, values, C2, T2};
pub use params::{AdamW, ParamStore};
use st::{Dims, Edges};

type T1 = Tensor<(usize,), f32, Cpu, layers::Tape>;

/// Parameter indices of one affine layer; `skip` multiplies `z_s` (decoder skip connection).
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
struct Lin {
    w: usize,
    b: usize,
    skip: Option<usize>,
}

/// Where each layer's parameters sit in the [`ParamStore`].
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Layout {
    rnn_x: Lin,
    rnn_h: usize,
    rnn_zd: usize,
    rnn_c: usize,
    out1: Lin,
    out2: Lin,
    enc: [Lin; 3],
    cond: usize,
    dec: [Lin; 3],
}

/// The SKID model: sizes plus parameters.
#[derive(Clone, Debug)]
pub struct Skid {
    pub cfg: ModelConfig,
    /// T and D of the data the model is built for.
    pub steps: usize,
    pub dim: usize,
    pub store: ParamStore,
    layout: Layout,
}

/// How latents are drawn in a forward pass.
pub enum Sampling<'a, R: Rng> {
    /// Training: K reparameterised samples per trajectory, Gumbel-softmax at temperature omega.
    Train {
        k: usize,
        temperature: f32,
        rng: &'a mut R,
    },
    /// Evaluation: one sample, `z_d` at its mean, hard one-hot `z_s`.
    Eval,
    /// Posterior search at test time (issue 19; not in the paper): one
    /// reparameterised draw of `z_d` per row from q(z_d), hard one-hot `z_s`
    /// as in `Eval` (`evaluation::segment_all_search` keeps the best of several).
    Search { rng: &'a mut R },
}

/// One forward pass over a batch: taped terms for the objective, and plain
/// values of the segmentation for evaluation.
pub struct Pass {
    /// Rows M = B·K, ordered trajectory-major.
    pub rows: usize,
    pub k: usize,
    /// Reconstructed trajectory tilde-tau (M × T·D values), standardised units.
    pub canvas: Vec<f32>,
    /// log p(tau | z) of each row without constants, (M,).
    pub rec_canvas: T1,
    /// Σ over active iterations of the skill VAE log-likelihood (no constants), (M,).
    pub rec_vae: T1,
    /// Σ over active iterations of KL(q(z_d) || p(z_d)), (M,).
    pub kl_d: T1,
    /// Σ over active iterations and rows of the skill posterior q(z_s), (S,).
    pub q_sum: T1,
    /// Active iterations of each row, (M,) (at least 1: the first always is).
    pub row_active: Vec<f32>,
    /// With `model.conditioning` `prior` or `encoder-and-prior` only: Σ over
    /// active iterations n ≥ 2 of [`transition_log_lik`] of q(z_s^n) under
    /// softmax(z_s^{n-1} W), (M,). Only W has a gradient (docs/model.md,
    /// "Conditional prior").
    pub transition_ll: Option<T1>,
    /// Per iteration n and row r: window bounds (a, b) as fractions, whether active, the skill used.
    pub segments: Vec<Vec<Segment>>,
    /// With the soft stop only: Σ over iterations n ≥ 2 of the weight w_n, the
    /// expected number of segments beyond the first, (M,), taped to the c's
    /// (`train.segment_cost`; docs/model.md, "Soft stop").
    pub soft_segments: Option<T1>,
    /// Zero-valued scalar that carries the tapes of branches that reach no term.
    pub anchor: Tensor<(), f32, Cpu, layers::Tape>,
}

impl Pass {
    /// Number of active (row, iteration) pairs.
    pub fn active_count(&self) -> f64 {
        self.row_active.iter().map(|&n| n as f64).sum()
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    pub a: f32,
    pub b: f32,
    pub active: bool,
    pub skill: usize,
}

/// The soft stop's weight of an iteration, `sigmoid((t_eps − c_{n−1}) / tau)` per row,
/// (M,), taped to `c` (M, 1): the hard mask `c_{n−1} < t_eps` as tau → 0
/// (docs/model.md, "Soft stop").
fn soft_weight(c: T2, t_eps: f64, tau: f64) -> T1 {
    let m = c.shape().0;
    let inv = (1.0 / tau) as f32;
    let shift = (t_eps / tau) as f32;
    (c.reshape_like(&(m,)) * -inv + shift).sigmoid()
}

/// `acc + term`, or `term` where nothing was summed yet.
fn sum_into(acc: Option<T1>, term: T1) -> T1 {
    match acc {
        Some(acc) => acc + term,
        None => term,
    }
}

/// Per-row state carried from one iteration to the next.
struct Carry {
    h: T2,
    /// h's values, shared with the ops that read them (docs/performance.md, change 20).
    hv: std::rc::Rc<Vec<f32>>,
    zd: T2,
    c: T2,
    zs: Option<T2>,
    c_val: Vec<f32>,
}

impl Skid {
    /// Builds a model for data of `steps` × `dim`, parameters drawn with PyTorch's
    /// default bound U(±1/√fan_in) from `rng`.
    pub fn new(cfg: &ModelConfig, steps: usize, dim: usize, rng: &mut impl Rng) -> Self {
        let mut s = ParamStore::default();
        let (h, lin, sk) = (cfg.hidden, cfg.linear, cfg.skills);
        let ld = cfg.sub_steps * dim;
        let (e1, e2) = (cfg.vae_hidden[0], cfg.vae_hidden[1]);
        let mut add = |name: &str, r: usize, c: usize, fan_in: usize| {
            s.add(name, r, c, 1.0 / (fan_in as f32).sqrt(), rng)
        };
        // p(tau) has T values (mean velocity) or T·D (identity), `model.preprocess`.
        let p_width = cfg.preprocess.width(steps, dim);
        let rnn_fan = p_width + h + 2;
        let rnn_x = Lin {
            w: add("rnn.w_x", p_width, h, rnn_fan),
            b: add("rnn.b", 1, h, rnn_fan),
            skip: None,
        };
        let rnn_h = add("rnn.w_h", h, h, rnn_fan);
        let rnn_zd = add("rnn.w_zd", 1, h, rnn_fan);
        let rnn_c = add("rnn.w_c", 1, h, rnn_fan);
        let out1 = Lin {
            w: add("out.w1", h, lin, h),
            b: add("out.b1", 1, lin, h),
            skip: None,
        };
        let out2 = Lin {
            w: add("out.w2", lin, 2, lin),
            b: add("out.b2", 1, 2, lin),
            skip: None,
        };
        let enc = [
            Lin {
                w: add("enc.w1", ld, e1, ld),
                b: add("enc.b1", 1, e1, ld),
                skip: None,
            },
            Lin {
                w: add("enc.w2", e1, e2, e1),
                b: add("enc.b2", 1, e2, e1),
                skip: None,
            },
            Lin {
                w: add("enc.w3", e2, sk, e2),
                b: add("enc.b3", 1, sk, e2),
                skip: None,
            },
        ];
        let cond = add("cond.w", sk, sk, sk);
        let dec = [
            Lin {
                w: add("dec.w1", sk, e2, sk),
                b: add("dec.b1", 1, e2, sk),
                skip: None,
            },
            Lin {
                w: add("dec.w2", e2, e1, e2 + sk),
                b: add("dec.b2", 1, e1, e2 + sk),
                skip: Some(add("dec.w2_skip", sk, e1, e2 + sk)),
            },
            Lin {
                w: add("dec.w3", e1, ld, e1 + sk),
                b: add("dec.b3", 1, ld, e1 + sk),
                skip: Some(add("dec.w3_skip", sk, ld, e1 + sk)),
            },
        ];
        let layout = Layout {
            rnn_x,
            rnn_h,
            rnn_zd,
            rnn_c,
            out1,
            out2,
            enc,
            cond,
            dec,
        };
        Self {
            cfg: cfg.clone(),
            steps,
            dim,
            store: s,
            layout,
        }
    }

    /// Draws the skill library (encoder, decoder and conditioning layer) afresh
    /// from `rng`, as [`Skid::new`] draws it; the inference RNN and its output
    /// layer keep their values. Returns the indices of the parameters drawn.
    pub fn fresh_library(&mut self, rng: &mut impl Rng) -> Vec<usize> {
        let fresh = Skid::new(&self.cfg, self.steps, self.dim, rng);
        let library = |name: &str| {
            ["enc.", "dec.", "cond."]
                .iter()
                .any(|p| name.starts_with(p))
        };
        let drawn: Vec<usize> = (0..self.store.params.len())
            .filter(|&i| library(&self.store.params[i].name))
            .collect();
        for &i in &drawn {
            self.store.params[i] = fresh.store.params[i].clone();
        }
        drawn
    }

    fn dims(&self) -> Dims {
        Dims {
            steps: self.steps,
            sub: self.cfg.sub_steps,
            dim: self.dim,
        }
    }

    /// Wraps every parameter in a dfdx tensor for one pass; gradients are keyed by these.
    pub fn tensors(&self, dev: &Cpu) -> Vec<C2> {
        self.store
            .params
            .iter()
            .map(|p| dev.tensor_from_vec(p.data.clone(), (p.rows, p.cols)))
            .collect()
    }

    /// The forward pass over `batch` trajectories: `x` (B × T·D) standardised
    /// data, `p` (B × T) the preprocessed RNN input p(tau).
    pub fn forward<R: Rng>(
        &self,
        w: &[C2],
        x: &[f32],
        p: &[f32],
        batch: usize,
        mut sampling: Sampling<R>,
        priors: Priors,
    ) -> Pass {
        let dev = w[0].device().clone();
        let dims = self.dims();
        let k = match &sampling {
            Sampling::Train { k, .. } => *k,
            Sampling::Eval | Sampling::Search { .. } => 1,
        };
        let m = batch * k;
        let (l, s) = (&self.layout, self.cfg.skills);
        let taped = |t: C2| t.put_tape(layers::Tape::default());
        let zeros = |cols: usize| dev.zeros_like(&(m, cols));

        // W_x p(tau) + b is the same for all K samples and all iterations: once per trajectory.
        let p_width = self.cfg.preprocess.width(self.steps, self.dim);
        let p_t = taped(dev.tensor_from_vec(p.to_vec(), (batch, p_width)));
        let xp = affine(p_t, &w[l.rnn_x.w], &w[l.rnn_x.b]);
        let rows: Vec<usize> = (0..m).map(|r| r / k).collect();
        let rnn_w = RnnWeights {
            w_h: &w[l.rnn_h],
            w_zd: &w[l.rnn_zd],
            w_c: &w[l.rnn_c],
        };

        let mut carry = Carry {
            h: taped(zeros(self.cfg.hidden)),
            hv: std::rc::Rc::new(vec![0.0; m * self.cfg.hidden]),
            zd: taped(zeros(1)),
            c: taped(zeros(1)),
            zs: None,
            c_val: vec![0.0; m],
        };
        let mut placed = Vec::with_capacity(self.cfg.n_max);
        // Σ over iterations, each one op's output (None before the first).
        let mut rec_vae: Option<T1> = None;
        let mut kl_d: Option<T1> = None;
        let mut q_sum: Option<T1> = None;
        let mut row_active = vec![0.0f32; m];
        let mut soft_segments: Option<T1> = None;
        let mut transition_ll: Option<T1> = None;
        // z_s^{n-1} the encoder does not read (`prior`): their tapes join the anchor.
        let mut unread = Vec::new();
        let mode = self.cfg.conditioning;
        let mut segments = Vec::with_capacity(self.cfg.n_max);

        let soft_tau = match sampling {
            Sampling::Train { .. } if self.cfg.soft_stop > 0.0 => Some(self.cfg.soft_stop),
            _ => None,
        };
        for n in 0..self.cfg.n_max {
            // Soft stop (training only, n ≥ 2): this iteration's weight, taped to c_{n−1}.
            // A fresh graph per use, so no taped tensor is cloned.
            let soft = soft_tau.filter(|_| n > 0).map(|tau| {
                let c = &carry.c;
                move || soft_weight(c.retaped::<layers::Tape>(), self.cfg.t_eps, tau)
            });
            let mask: Vec<f32> = carry
                .c_val
                .iter()
                .map(|&c| {
                    if n == 0 || (c as f64) < self.cfg.t_eps {
                        1.0
                    } else {
                        0.0
                    }
                })
                .collect();
            // The weights the ops apply: the hard mask, or with the soft stop 1
            // (the taped weight is applied below) and its values for the VAE term
            // and the batch prior.
            let (op_mask, weight) = match &soft {
                Some(w) => (vec![1.0; m], values(&w())),
                None => (mask.clone(), mask.clone()),
            };
            row_active
                .iter_mut()
                .zip(&weight)
                .for_each(|(r, v)| *r += v);
            // The transition term's mask (prior modes only).
            let mask_t = || dev.tensor_from_vec(mask.clone(), (m,));

            // 1. inference RNN and output layer.
            let (h, hv) = rnn_step(
                &xp,
                &rows,
                (carry.h, carry.hv),
                carry.zd,
                carry.c.retaped::<layers::Tape>(),
                &rnn_w,
            );
            let out_layers = self.out_layers(w);
            let h_in = h.retaped::<layers::Tape>();
            let o = mlp_on(h_in, hv.clone(), None, &out_layers, true);

            // 2. duration z_d = sigmoid(zt), zt ~ N(mu, sigma^2) reparameterised, its KL
            // into KL_d, and the window [a, b] with b = min(a + z_d, 1); c_n = b. One op
            // (docs/performance.md, change 13).
            let eps = match &mut sampling {
                Sampling::Train { rng, .. } | Sampling::Search { rng } => {
                    Some((0..m).map(|_| StandardNormal.sample(rng)).collect())
                }
                Sampling::Eval => None,
            };
            let prior = small::DurationPrior {
                mu: priors.mu_d,
                sigma: priors.sigma_d,
            };
            let kl_acc = match soft {
                Some(_) => None,
                None => kl_d.take(),
            };
            let dur = small::duration(o, &carry.c, eps, &op_mask, kl_acc, prior);
            kl_d = Some(match &soft {
                Some(w) => {
                    let kl = sum_into(kl_d.take(), dur.kl_d * w());
                    soft_segments = Some(sum_into(soft_segments.take(), w()));
                    kl
                }
                None => dur.kl_d,
            });
            let (zd, b, av, bv) = (dur.zd, dur.b, dur.a_val, dur.b_val);

            // 3. extract, detached: the library sees tau_bar as data (docs/model.md).
            // Its values go to the encoder and the VAE term as they are (change 20).
            let tau_bar = std::rc::Rc::new(self.extract(x, &rows, &av, &bv));
            let tau_bar_t = dev.tensor_from_vec(tau_bar.to_vec(), (m, dims.sub * dims.dim));

            // 4. skill library: encoder, conditioning, Gumbel-softmax, decoder.
            let prev = carry.zs.take();
            let prev_zs = prev.as_ref().filter(|_| mode.as_prior()).map(values);
            let read = match prev {
                Some(zs) if !mode.in_encoder() => {
                    unread.push(zs);
                    None
                }
                zs => zs,
            };
            let encoder = self.encoder(w);
            let logits = mlp_on(taped(tau_bar_t), tau_bar.clone(), read, &encoder, false);
            let (q_acc, q) = small::posterior(&logits, &weight, q_sum.take());
            q_sum = Some(q_acc);
            if let Some(prev) = prev_zs {
                let q_data = dev.tensor_from_vec(q, (m, s));
                let prior_logits =
                    taped(dev.tensor_from_vec(prev, (m, s))).matmul(w[l.cond].clone());
                let ll = transition_log_lik(prior_logits, &q_data) * mask_t();
                transition_ll = Some(match transition_ll {
                    Some(sum) => sum + ll,
                    None => ll,
                });
            }
            let (zs, skills) = self.sample_skill(logits, &mut sampling, &dev);

            let x_hat = self.decode(w, &zs);
            // The soft weight enters the VAE term as a value: the library's term
            // reaches no duration, as with the detached window (docs/model.md, "Soft stop").
            let (term, x_vals) = small::vae_term(
                x_hat.retaped::<layers::Tape>(),
                tau_bar,
                priors.vae_sigma,
                &weight,
                rec_vae.take(),
            );
            rec_vae = Some(term);
            // With the soft stop the canvas receives w_n · x̂ (the insert is linear in x̂).
            let (x_hat, x_vals) = match &soft {
                Some(w) => {
                    let shape = *x_hat.shape();
                    let wb = w().broadcast_like::<(usize, usize), Axis<1>>(&shape);
                    (x_hat * wb, None)
                }
                None => (x_hat, Some(x_vals)),
            };

            // 5. insert into the canvas.
            // Window edges: the first starts before step 0, one clipped at 1 ends after T−1.
            let edges: Vec<Edges> = bv
                .iter()
                .map(|&v| Edges {
                    open_start: n == 0,
                    open_end: v >= 1.0,
                })
                .collect();
            placed.push(st::Placed {
                x_hat,
                x_vals,
                a: carry.c,
                b: b.retaped::<layers::Tape>(),
                edges,
                scale: op_mask,
            });

            segments.push(
                (0..m)
                    .map(|r| Segment {
                        a: av[r],
                        b: bv[r],
                        active: mask[r] > 0.0,
                        skill: skills[r],
                    })
                    .collect(),
            );
            carry = Carry {
                h,
                hv,
                zd,
                c: b,
                zs: Some(zs),
                c_val: bv,
            };
        }
        // Tapes that reach no term (the last carry, the shared RNN input) join with weight 0.
        let mut anchor =
            xp.sum() * 0.0 + carry.h.sum() * 0.0 + carry.zd.sum() * 0.0 + carry.c.sum() * 0.0;
        for zs in carry.zs.into_iter().chain(unread) {
            anchor = anchor + zs.sum() * 0.0;
        }
        let (rec_canvas, canvas) = st::canvas_log_lik(placed, x, &rows, priors.p_sigma, dims);
        let none = "model.n_max is at least 1";
        let (rec_vae, kl_d, q_sum) = (rec_vae.expect(none), kl_d.expect(none), q_sum.expect(none));
        Pass {
            rows: m,
            k,
            canvas,
            rec_canvas,
            rec_vae,
            kl_d,
            q_sum,
            row_active,
            transition_ll,
            segments,
            soft_segments,
            anchor,
        }
    }

    /// Extracts every row's window from its trajectory (plain values, no tape).
    fn extract(&self, x: &[f32], rows: &[usize], a: &[f32], b: &[f32]) -> Vec<f32> {
        let dims = self.dims();
        let (row_in, row_out) = (dims.steps * dims.dim, dims.sub * dims.dim);
        let mut out = vec![0f32; rows.len() * row_out];
        for (r, &traj) in rows.iter().enumerate() {
            let tau = &x[traj * row_in..(traj + 1) * row_in];
            st::extract_f32(
                tau,
                a[r],
                b[r],
                dims,
                &mut out[r * row_out..(r + 1) * row_out],
            );
        }
        out
    }

    /// z_s: Gumbel-softmax sample in training, hard one-hot argmax in evaluation.
    /// Returns the sample and, per row, the skill it selects (its argmax).
    fn sample_skill<R: Rng>(
        &self,
        logits: T2,
        sampling: &mut Sampling<R>,
        dev: &Cpu,
    ) -> (T2, Vec<usize>) {
        let (m, s) = *logits.shape();
        match sampling {
            Sampling::Train {
                temperature, rng, ..
            } => {
                let g: Vec<f32> = (0..m * s)
                    .map(|_| -(-(rng.gen::<f32>().max(1e-20)).ln()).ln())
                    .collect();
                // One op (docs/performance.md, change 13); with straight-through the
                // forward value is y + (one-hot − y), the gradient y's.
                let straight = self.cfg.skill_sample == SkillSample::StraightThrough;
                small::gumbel_softmax(logits, &g, *temperature, straight)
            }
            Sampling::Eval | Sampling::Search { .. } => {
                let skills = argmax_rows(&values(&logits), s);
                let mut onehot = vec![0f32; m * s];
                skills
                    .iter()
                    .enumerate()
                    .for_each(|(r, &j)| onehot[r * s + j] = 1.0);
                (
                    dev.tensor_from_vec(onehot, (m, s))
                        .put_tape(layers::Tape::default()),
                    skills,
                )
            }
        }
    }

    /// The RNN output layer: linear size with ELU, then (mu, log sigma).
    fn out_layers<'a>(&self, w: &'a [C2]) -> [Dense<'a>; 2] {
        let l = &self.layout;
        [Dense::new(w, l.out1, true), Dense::new(w, l.out2, false)]
    }

    /// Encoder L·D → 30 → 15 → S logits; the conditioning layer on `z_s^{n-1}` is the last
    /// layer's skip weight (used only once there is a previous skill).
    fn encoder<'a>(&self, w: &'a [C2]) -> [Dense<'a>; 3] {
        let l = &self.layout;
        let mut last = Dense::new(w, l.enc[2], false);
        last.skip = Some(&w[l.cond]);
        [
            Dense::new(w, l.enc[0], true),
            Dense::new(w, l.enc[1], true),
            last,
        ]
    }

    /// Decoder S → 15 → 30 → L·D with `z_s` as the skip input of the last two layers.
    fn decode(&self, w: &[C2], zs: &T2) -> T2 {
        let l = &self.layout;
        let layers = [
            Dense::new(w, l.dec[0], true),
            Dense::new(w, l.dec[1], true),
            Dense::new(w, l.dec[2], false),
        ];
        mlp(
            zs.retaped::<layers::Tape>(),
            Some(zs.retaped::<layers::Tape>()),
            &layers,
            true,
        )
    }

    /// Decodes each skill's one-hot into its L × D sub-trajectory (standardised units).
    pub fn library(&self, w: &[C2]) -> Vec<Vec<f32>> {
        let dev = w[0].device().clone();
        let s = self.cfg.skills;
        let mut eye = vec![0f32; s * s];
        (0..s).for_each(|i| eye[i * s + i] = 1.0);
        let zs = dev
            .tensor_from_vec(eye, (s, s))
            .put_tape(layers::Tape::default());
        let x_hat = self.decode(w, &zs);
        x_hat
            .as_vec()
            .chunks(self.cfg.sub_steps * self.dim)
            .map(|c| c.to_vec())
            .collect()
    }

    /// The conditioning layer as a row-stochastic S × S matrix: row i = softmax of the
    /// logits it adds after skill i (row = previous skill, column = next).
    pub fn conditioning(&self) -> Vec<Vec<f64>> {
        let p = &self.store.params[self.layout.cond];
        p.data
            .chunks(p.cols)
            .map(|row| {
                let mx = row.iter().cloned().fold(f32::MIN, f32::max) as f64;
                let e: Vec<f64> = row.iter().map(|&v| (v as f64 - mx).exp()).collect();
                let z: f64 = e.iter().sum();
                e.iter().map(|v| v / z).collect()
            })
            .collect()
    }
}

/// Prior of z_d and the skill VAE's likelihood std (Table I).
#[derive(Clone, Copy, Debug)]
pub struct Priors {
    /// p_theta sigma, the likelihood std of the full trajectory.
    pub p_sigma: f64,
    pub mu_d: f64,
    pub sigma_d: f64,
    pub vae_sigma: f64,
}

impl Priors {
    /// The priors of a training config (Table I).
    pub fn of(t: &crate::config::TrainConfig) -> Self {
        Self {
            p_sigma: t.p_sigma,
            mu_d: t.mu_d,
            sigma_d: t.sigma_d,
            vae_sigma: t.vae_sigma,
        }
    }
}

fn argmax_rows(v: &[f32], s: usize) -> Vec<usize> {
    v.chunks(s)
        .map(|row| {
            row.iter()
                .enumerate()
                .fold(0, |best, (j, &x)| if x > row[best] { j } else { best })
        })
        .collect()
}

#[cfg(test)]
pub(crate) mod tests;
