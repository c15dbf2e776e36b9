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
}
