//! The skill library's slots: which parameter entries belong to skill k, so a
//! slot can take a copy of another (`train.revive_unused`, docs/model.md,
//! "Reviving unused skills"). Not in the paper.
//!
//! Skill k of the library (Fig. 2b) is the k-th one-hot of z_s: the encoder's
//! k-th output logit (`enc.w3` column k, `enc.b3` entry k), the conditioning
//! layer's row k (z_s^{n-1} = k into every logit) and column k (every previous
//! skill into logit k), and the decoder's inputs from z_s (row k of `dec.w1`,
//! `dec.w2_skip`, `dec.w3_skip`).

use super::{ParamStore, Skid};

/// One entry of the source slot and its counterpart in the target slot, both in
/// parameter `param`; applied in order, each reads what the earlier ones wrote.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SlotCopy {
    pub param: usize,
    pub from: usize,
    pub to: usize,
}

impl Skid {
    /// The entries that make slot `to` a copy of slot `from`. The conditioning
    /// layer's row is copied before its column, so the copy's self-transition
    /// is the source's (`cond[to][to] = cond[from][from]`).
    pub fn slot_copies(&self, from: usize, to: usize) -> Vec<SlotCopy> {
        let s = self.cfg.skills;
        assert!(from < s && to < s, "skill slots are 0..{s}");
        let l = &self.layout;
        let shape = |p: usize| (self.store.params[p].rows, self.store.params[p].cols);
        // Column k of a (rows × S) parameter, row k of an (S × cols) one.
        let column = |p: usize| {
            (0..shape(p).0).map(move |r| SlotCopy {
                param: p,
                from: r * s + from,
                to: r * s + to,
            })
        };
        let row = |p: usize| {
            let cols = shape(p).1;
            (0..cols).map(move |c| SlotCopy {
                param: p,
                from: from * cols + c,
                to: to * cols + c,
            })
        };
        let mut out: Vec<SlotCopy> = column(l.enc[2].w).chain(column(l.enc[2].b)).collect();
        let by_row = [Some(l.cond), Some(l.dec[0].w), l.dec[1].skip, l.dec[2].skip];
        for p in by_row.into_iter().flatten() {
            out.extend(row(p));
        }
        out.extend(column(l.cond));
        out
    }
}

impl Skid {
    /// Window [a, b] (fractions) of one trajectory `tau` (T × D, standardised
    /// units) resampled to the library's L points, as the spatial transformer
    /// gives it to the encoder (Sec. III-B).
    pub fn window(&self, tau: &[f32], a: f32, b: f32) -> Vec<f32> {
        let dims = self.dims();
        let mut out = vec![0f32; dims.sub * dims.dim];
        super::st::extract_f32(tau, a, b, dims, &mut out);
        out
    }

    /// The encoder's last hidden layer (the 15 ELU units before the skill
    /// logits) for each window of `windows` (L·D values each), from the
    /// parameters of `store`: the logit of skill k is this times column k of
    /// `enc.w3` plus `enc.b3[k]` (and the conditioning term).
    pub fn encoder_hidden(&self, store: &ParamStore, windows: &[Vec<f32>]) -> Vec<Vec<f32>> {
        let l = &self.layout;
        let layer = |x: &[f32], lin: super::Lin| -> Vec<f32> {
            let (w, b) = (&store.params[lin.w], &store.params[lin.b]);
            (0..w.cols)
                .map(|j| {
                    let z =
                        (0..w.rows).fold(b.data[j], |acc, i| acc + x[i] * w.data[i * w.cols + j]);
                    super::fastmath::elu(z)
                })
                .collect()
        };
        windows
            .iter()
            .map(|x| layer(&layer(x, l.enc[0]), l.enc[1]))
            .collect()
    }

    /// Adds `dw` (one entry per hidden unit) to slot `k`'s column of the
    /// encoder's last weight and `db` to its bias in `store`: logit k gains
    /// `h · dw + db` for hidden layer `h` ([`Skid::encoder_hidden`]).
    pub fn tilt_logit(&self, store: &mut ParamStore, k: usize, dw: &[f32], db: f32) {
        let l = &self.layout;
        let s = self.cfg.skills;
        let w = &mut store.params[l.enc[2].w];
        assert_eq!(w.rows, dw.len(), "one entry per hidden unit");
        for (r, d) in dw.iter().enumerate() {
            w.data[r * s + k] += d;
        }
        store.params[l.enc[2].b].data[k] += db;
    }
}

/// Applies `copies` to the parameter values of `store`.
pub fn copy_in_store(store: &mut ParamStore, copies: &[SlotCopy]) {
    for c in copies {
        let data = &mut store.params[c.param].data;
        data[c.to] = data[c.from];
    }
}

/// Applies `copies` to per-parameter buffers laid out as the parameters (Adam's moments).
pub fn copy_in_buffers(buffers: &mut [Vec<f32>], copies: &[SlotCopy]) {
    for c in copies {
        let data = &mut buffers[c.param];
        data[c.to] = data[c.from];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::RunConfig;
    use crate::model::layers::values;
    use rand::SeedableRng;
    use rand_pcg::Pcg64;

    /// After the copy, slot 4's decoded skill is slot 1's to the bit, and the
    /// encoder gives both the same logit for any input; the other slots are untouched.
    #[test]
    fn a_copied_slot_decodes_and_scores_as_its_source() {
        let cfg = RunConfig::preset("synthetic-1d").unwrap();
        let mut model = Skid::new(&cfg.model, 200, 1, &mut Pcg64::seed_from_u64(3));
        let dev = dfdx::prelude::Cpu::default();
        let before = model.library(&model.tensors(&dev));
        assert_ne!(before[1], before[4]);
        let copies = model.slot_copies(1, 4);
        copy_in_store(&mut model.store, &copies);
        let w = model.tensors(&dev);
        let after = model.library(&w);
        assert_eq!(after[4], after[1]);
        for k in [0, 1, 2, 3, 5] {
            assert_eq!(after[k], before[k], "slot {k} changed");
        }
        let s = cfg.model.skills;
        let c = values(&w[model.layout.cond]);
        assert_eq!(c[4 * s + 4], c[s + 1], "self-transition");
        assert_eq!(c[2 * s + 4], c[2 * s + 1], "column");
        assert_eq!(c[4 * s + 2], c[s + 2], "row");
        let b = values(&w[model.layout.enc[2].b]);
        assert_eq!(b[4], b[1]);
        let e3 = values(&w[model.layout.enc[2].w]);
        let e2 = e3.len() / s;
        assert!((0..e2).all(|r| e3[r * s + 4] == e3[r * s + 1]));
    }

    /// `encoder_hidden` is the encoder's: its logits pick the skill the test
    /// model picks for every first segment, and a tilt of slot k by
    /// `tilt_logit` adds `h · dw + db` to logit k, so a large one moves every
    /// pick to k.
    #[test]
    fn encoder_hidden_gives_the_logits_the_test_model_picks_by() {
        use crate::model::{Priors, Sampling};
        use rand::Rng;
        let (rows, steps) = (64, crate::model::tests::STEPS);
        let mut model = crate::model::tests::small_model(1, |_| {});
        let mut rng = Pcg64::seed_from_u64(8);
        let x: Vec<f32> = (0..rows * steps)
            .map(|_| rng.gen_range(-1.0..1.0))
            .collect();
        let priors = Priors {
            p_sigma: 0.1,
            mu_d: 0.0,
            sigma_d: 1.0,
            vae_sigma: 0.02,
        };
        let dev = dfdx::prelude::Cpu::default();
        let picks = |model: &Skid| -> Vec<(Vec<f32>, usize)> {
            let w = model.tensors(&dev);
            let pass = model.forward::<Pcg64>(&w, &x, &x, rows, Sampling::Eval, priors);
            (0..rows)
                .map(|r| {
                    let s = pass.segments[0][r];
                    let tau = &x[r * steps..(r + 1) * steps];
                    (model.window(tau, s.a, s.b), s.skill)
                })
                .collect()
        };
        let before = picks(&model);
        let windows: Vec<Vec<f32>> = before.iter().map(|(w, _)| w.clone()).collect();
        let hidden = model.encoder_hidden(&model.store, &windows);
        let (l, s) = (&model.layout, model.cfg.skills);
        let (w3, b3) = (
            &model.store.params[l.enc[2].w],
            &model.store.params[l.enc[2].b],
        );
        for ((_, pick), h) in before.iter().zip(&hidden) {
            let logit = |k: usize| {
                h.iter()
                    .enumerate()
                    .fold(b3.data[k], |a, (i, v)| a + v * w3.data[i * s + k])
            };
            let best = (0..s).fold(0, |b, k| if logit(k) > logit(b) { k } else { b });
            assert_eq!(
                best,
                *pick,
                "logits {:?}",
                (0..s).map(logit).collect::<Vec<_>>()
            );
        }
        assert!(
            before.iter().any(|(_, k)| *k != 2),
            "slot 2 picked already everywhere"
        );
        let store = &mut model.store.clone();
        model.tilt_logit(store, 2, &vec![0.0; hidden[0].len()], 1e3);
        model.store = store.clone();
        assert!(picks(&model).iter().all(|(_, k)| *k == 2));
    }
}
