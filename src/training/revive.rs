//! `train.revive_unused` and `train.revive_every` (issue 19, continuous
//! learning; docs/model.md, "Reviving unused skills"). Not in the paper.
//!
//! With the canvas IWAE, continuous learning segments every phase right but
//! leaves library slots that no segment uses while phase 3's new skills are
//! drawn by slots that already hold others. At a phase change each unused slot
//! becomes a copy of the slot whose segments fit worst, the empty-cluster
//! remedy of k-means and of vector-quantised codebooks: the two copies then
//! split what the one covered, as the Gumbel noise sends segments to either.
//! `revive_every` makes the same check every N iterations, for slots that fall
//! out of use after a phase has started (or, without phases, never had one).
//! `revive_redundant` also frees a *used* slot whose segments the other
//! skills would draw almost as well: the slot that is cheapest to remove.

use serde::{Deserialize, Serialize};

use super::{split, Setup, State, RESTART_SCORE_ROWS};
use crate::evaluation::{self, Segmentation};
use crate::model::slots::{copy_in_buffers, copy_in_store};

/// What one phase change (or one `train.revive_every` check) revived.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Revival {
    /// Index (from 0) of the `train.phases` entry that starts here (or runs:
    /// 0 without phases).
    pub phase: usize,
    /// The iteration of a `train.revive_every` check; none at a phase change.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub iteration: Option<u64>,
    /// (unused slot, the slot it became a copy of), in the order applied.
    pub copies: Vec<(usize, usize)>,
    /// Segments of the scoring trajectories per slot, before the copies.
    pub uses: Vec<usize>,
    /// With `train.revive_redundant`: per slot, the share of all segments'
    /// squared error its removal would add ([`removal_cost`]).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub removal_cost: Vec<f64>,
    /// With `train.revive_split`: per copy, the source's segments in the far
    /// cluster its logit was tilted toward (0: not tilted).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub far: Vec<usize>,
}

/// Whether `train.revive_every` (0: off) checks before the step after
/// `iteration` iterations. Checked at the top of the training loop, as phase
/// changes are, so a run resumed from a checkpoint revives where it would have.
pub fn due(every: u64, iteration: u64) -> bool {
    every > 0 && iteration > 0 && iteration.is_multiple_of(every)
}

/// Whether a `train.revive_every` check after `iteration` iterations leaves a
/// copy its `train.revive_grace` before training ends (always, with no grace).
pub fn in_time(grace: u64, iterations: u64, iteration: u64) -> bool {
    grace == 0 || iteration + grace <= iterations
}

/// Per slot of `skills`: whether a `train.revive_every` check fewer than
/// `grace` iterations before `iteration` copied from it or into it, so it is not
/// freed now (`train.revive_grace`; phase changes record no iteration and
/// protect nothing).
pub fn in_grace(revived: &[Revival], grace: u64, iteration: u64, skills: usize) -> Vec<bool> {
    let mut held = vec![false; skills];
    let recent = revived.iter().filter(|r| {
        r.iteration
            .is_some_and(|i| i < iteration && iteration < i + grace)
    });
    for &(to, from) in recent.flat_map(|r| &r.copies) {
        held[to] = true;
        held[from] = true;
    }
    held
}

/// At the change to `phase` (`iteration`: none), or at a `train.revive_every`
/// check inside it: the test model segments the phase's scoring trajectories;
/// each unused slot takes a copy of a used one in the parameters, Adam's
/// moments and the average of `state`.
pub fn revive_unused(
    setup: &mut Setup,
    state: &mut State,
    phase: usize,
    iteration: Option<u64>,
) -> Revival {
    setup.model.store = state.test_params().clone();
    let w = setup.model.tensors(&dfdx::prelude::Cpu::default());
    let rows = setup.train.spread(RESTART_SCORE_ROWS);
    let segs = evaluation::segment_all(&setup.model, &w, &rows, setup.priors());
    let (uses, error) = slot_use(&segs, &rows.x, rows.dim, setup.cfg.model.skills);
    let t = &setup.cfg.train;
    let removal = if t.revive_redundant > 0.0 {
        removal_cost(&segs, &rows.x, rows.dim, &setup.model.library(&w))
    } else {
        Vec::new()
    };
    let held = match iteration {
        Some(i) => in_grace(&state.revived, t.revive_grace, i, uses.len()),
        None => vec![false; uses.len()],
    };
    let extra = cheapest(&uses, t.revive_below, &removal, t.revive_redundant, &held);
    let copies = plan(&uses, &error, t.revive_below, extra, &held);
    let library = (t.revive_split > 0.0).then(|| setup.model.library(&w));
    let mut far = Vec::new();
    for &(to, from) in &copies {
        let entries = setup.model.slot_copies(from, to);
        copy_in_store(&mut state.params, &entries);
        copy_in_buffers(&mut state.optimiser.m, &entries);
        copy_in_buffers(&mut state.optimiser.v, &entries);
        if let Some(avg) = &mut state.ema {
            copy_in_store(avg, &entries);
        }
        if let Some(library) = &library {
            far.push(split_copy(
                setup,
                state,
                (&segs, &rows.x),
                &library[from],
                (to, from),
            ));
        }
    }
    // Said as `skid library` numbers skills and as the docs number phases, from 1.
    let said: Vec<String> = copies
        .iter()
        .enumerate()
        .map(|(i, (to, from))| {
            let split = far
                .get(i)
                .map(|n| format!(" (split toward {n} of its segments)"))
                .unwrap_or_default();
            format!("skill {} as a copy of skill {}{split}", to + 1, from + 1)
        })
        .collect();
    let when = match iteration {
        None => format!("start of phase {}", phase + 1),
        Some(i) => format!("iteration {i}"),
    };
    let costs = if removal.is_empty() {
        String::new()
    } else {
        let c: Vec<String> = removal.iter().map(|c| format!("{c:.3}")).collect();
        format!("; removal cost [{}]", c.join(", "))
    };
    eprintln!(
        "{when}: segments per skill (1..{}) {uses:?}{costs}; revived {}",
        uses.len(),
        if said.is_empty() {
            "none".into()
        } else {
            said.join(", ")
        }
    );
    Revival {
        phase,
        iteration,
        copies,
        uses,
        removal_cost: removal,
        far,
    }
}

/// `train.revive_split`: tilts copy `to`'s encoder logit (in the parameters
/// and their average) toward the far cluster of `from`'s segment windows in
/// `segs` of the trajectories `x` ([`split`]); `skill` is `from`'s decoded
/// skill. Returns how many of `from`'s segments are in the far cluster (0:
/// no tilt, e.g. a source with fewer than two segments).
fn split_copy(
    setup: &Setup,
    state: &mut State,
    (segs, x): (&[Segmentation], &[f32]),
    skill: &[f32],
    (to, from): (usize, usize),
) -> usize {
    let model = &setup.model;
    let windows: Vec<Vec<f32>> = segs
        .iter()
        .enumerate()
        .flat_map(|(r, seg)| {
            let row = seg.canvas.len();
            let tau = &x[r * row..(r + 1) * row];
            seg.segments
                .iter()
                .filter(move |s| s.2 == from)
                .map(move |&(a, b, _)| model.window(tau, a, b))
        })
        .collect();
    let member = split::far_cluster(&windows, skill);
    let gap = setup.cfg.train.revive_split;
    let hidden = model.encoder_hidden(&state.params, &windows);
    let Some((dw, db)) = split::tilt(&hidden, &member, gap) else {
        return 0;
    };
    model.tilt_logit(&mut state.params, to, &dw, db);
    if let Some(avg) = &mut state.ema {
        model.tilt_logit(avg, to, &dw, db);
    }
    member.iter().filter(|&&m| m).count()
}

/// Per slot: how many segments use it, and the squared error of the canvas
/// summed over their steps (`x`: the trajectories in the canvas's units).
pub fn slot_use(
    segs: &[Segmentation],
    x: &[f32],
    dim: usize,
    skills: usize,
) -> (Vec<usize>, Vec<f64>) {
    let mut uses = vec![0; skills];
    let mut error = vec![0.0; skills];
    for (seg, tau, steps, k, (s, e)) in spans(segs, x, dim) {
        let span = s * dim..((e + 1).min(steps)) * dim;
        uses[k] += 1;
        error[k] += span
            .map(|i| (seg.canvas[i] as f64 - tau[i] as f64).powi(2))
            .sum::<f64>();
    }
    (uses, error)
}

/// Every segment of `segs` with its trajectory (`x`, row by row): the
/// segmentation, the trajectory, its steps, the slot and the window's first
/// and last step (bounds rounded to steps).
fn spans<'a>(
    segs: &'a [Segmentation],
    x: &'a [f32],
    dim: usize,
) -> impl Iterator<Item = (&'a Segmentation, &'a [f32], usize, usize, (usize, usize))> + 'a {
    segs.iter().enumerate().flat_map(move |(r, seg)| {
        let row = seg.canvas.len();
        let steps = row / dim;
        let tau = &x[r * row..(r + 1) * row];
        let last = (steps - 1) as f32;
        seg.segments.iter().map(move |&(a, b, k)| {
            let window = ((a * last).round() as usize, (b * last).round() as usize);
            (seg, tau, steps, k, window)
        })
    })
}

/// Per slot, the squared error its segments would gain if each were drawn by
/// the best *other* skill of `library` (L × dim each, stretched linearly over
/// the segment's steps, as `examples/oracle_cuts`), as a share of the error
/// of all segments drawn by their own skill that way. 0 for an unused slot.
pub fn removal_cost(
    segs: &[Segmentation],
    x: &[f32],
    dim: usize,
    library: &[Vec<f32>],
) -> Vec<f64> {
    let mut gain = vec![0.0; library.len()];
    let mut total = 0.0;
    for (_, tau, steps, k, (s, e)) in spans(segs, x, dim) {
        let fit = |skill: &[f32]| stretched_error(tau, dim, (s, e.min(steps - 1)), true, skill);
        let own = fit(&library[k]);
        let other = (0..library.len())
            .filter(|&j| j != k)
            .map(|j| fit(&library[j]))
            .fold(f64::INFINITY, f64::min);
        total += own;
        gain[k] += (other - own).max(0.0);
    }
    gain.iter()
        .map(|g| g / total.max(f64::MIN_POSITIVE))
        .collect()
}

/// Squared error of `skill` (L × dim) stretched linearly over steps s..e of
/// `tau`, e included if `closed` (else a boundary step shared with the next
/// segment counts once, there).
pub fn stretched_error(
    tau: &[f32],
    dim: usize,
    (s, e): (usize, usize),
    closed: bool,
    skill: &[f32],
) -> f64 {
    let l = skill.len() / dim;
    let end = if closed { e + 1 } else { e };
    let span = (e.max(s + 1) - s) as f64;
    (s..end)
        .map(|t| {
            let u = ((t - s) as f64 / span * (l - 1) as f64).min((l - 1) as f64);
            let j = (u as usize).min(l - 2);
            let w = u - j as f64;
            (0..dim)
                .map(|d| {
                    let v =
                        skill[j * dim + d] as f64 * (1.0 - w) + skill[(j + 1) * dim + d] as f64 * w;
                    (tau[t * dim + d] as f64 - v).powi(2)
                })
                .sum::<f64>()
        })
        .sum()
}

/// The used slot (at least `below` of the segments) with the smallest
/// removal cost, if that is under `share`; none while `removal` is empty.
/// Slots `held` in their grace are left out.
fn cheapest(
    uses: &[usize],
    below: f64,
    removal: &[f64],
    share: f64,
    held: &[bool],
) -> Option<usize> {
    let total: usize = uses.iter().sum();
    (0..removal.len())
        .filter(|&k| !is_unused(uses[k], total, below) && !held[k])
        .min_by(|&a, &b| removal[a].total_cmp(&removal[b]).then(a.cmp(&b)))
        .filter(|&k| removal[k] < share)
}

fn is_unused(uses: usize, total: usize, below: f64) -> bool {
    (uses as f64) < below * total as f64
}

/// (unused slot, source) pairs: the used slots are sources in the order of
/// their error, largest first, cycling if more slots are unused than used.
/// A slot given fewer than `below` of all segments is unused; `extra`, a
/// used slot, is revived too (after the unused ones) and is no source. An
/// unused slot `held` in its grace is neither revived nor a source.
fn plan(
    uses: &[usize],
    error: &[f64],
    below: f64,
    extra: Option<usize>,
    held: &[bool],
) -> Vec<(usize, usize)> {
    let total: usize = uses.iter().sum();
    let unused = |k: &usize| is_unused(uses[*k], total, below);
    let (mut idle, mut used): (Vec<usize>, Vec<usize>) = (0..uses.len())
        .filter(|k| !(held[*k] && unused(k)))
        .partition(unused);
    if let Some(k) = extra {
        used.retain(|&j| j != k);
        idle.push(k);
    }
    used.sort_by(|&a, &b| error[b].total_cmp(&error[a]).then(a.cmp(&b)));
    idle.into_iter().zip(used.into_iter().cycle()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unused_slots_copy_the_worst_fitting_used_ones_in_turn() {
        // Slot 2 is unused, slot 4 is below 1 % (1 of 401), slot 5 has none.
        let uses = [100, 150, 0, 150, 1, 0];
        let error = [5.0, 30.0, 0.0, 12.0, 99.0, 0.0];
        assert_eq!(
            plan(&uses, &error, 0.01, None, &[false; 6]),
            vec![(2, 1), (4, 3), (5, 0)]
        );
        // At 30 %, slot 0 (100 of 401 = 25 %) is unused too, and takes the next source in turn.
        assert_eq!(
            plan(&uses, &error, 0.3, None, &[false; 6]),
            vec![(0, 1), (2, 3), (4, 1), (5, 3)]
        );
        // A redundant used slot is revived after the unused ones and is no source.
        assert_eq!(
            plan(&uses, &error, 0.01, Some(1), &[false; 6]),
            vec![(2, 3), (4, 0), (5, 3), (1, 0)]
        );
        // Everything used: nothing to revive; nothing used: nothing to copy from.
        assert!(plan(&[10, 10, 10], &[1.0, 2.0, 3.0], 0.01, None, &[false; 3]).is_empty());
        assert!(plan(&[0, 0], &[0.0, 0.0], 0.01, None, &[false; 2]).is_empty());
    }

    #[test]
    fn slots_copied_within_the_grace_are_not_freed_and_no_check_runs_at_the_end() {
        let check = |iteration, copies| Revival {
            phase: 0,
            iteration,
            copies,
            uses: Vec::new(),
            removal_cost: Vec::new(),
            far: Vec::new(),
        };
        // Copies at 1000 (slot 3 <- 1) and 2000 (slot 0 <- 2); a phase change copied 4 <- 5.
        let revived = [
            check(Some(1000), vec![(3, 1)]),
            check(None, vec![(4, 5)]),
            check(Some(2000), vec![(0, 2)]),
        ];
        let held = |i| in_grace(&revived, 1500, i, 6);
        assert_eq!(held(2000), [false, true, false, true, false, false]);
        assert_eq!(
            held(1000),
            [false; 6],
            "a check's own copies are not yet recorded"
        );
        let second = [true, false, true, false, false, false];
        assert_eq!(
            held(2500),
            second,
            "1000 + 1500 is past the first copy's grace"
        );
        assert_eq!(held(3499), second);
        assert_eq!(held(3500), [false; 6]);
        assert_eq!(in_grace(&revived, 0, 2000, 6), [false; 6], "off");
        // The held cheapest slot (3) is skipped for the next, and a held unused one is left alone.
        let (uses, removal) = ([100, 0, 80, 50], [0.30, 0.0, 0.05, 0.01]);
        let hold = [false, false, false, true];
        assert_eq!(cheapest(&uses, 0.01, &removal, 0.1, &hold), Some(2));
        assert_eq!(cheapest(&uses, 0.01, &removal, 0.02, &hold), None);
        let error = [5.0, 0.0, 9.0, 1.0];
        assert_eq!(plan(&uses, &error, 0.01, None, &hold), vec![(1, 2)]);
        let hold_unused = [false, true, false, false];
        assert!(plan(&uses, &error, 0.01, None, &hold_unused).is_empty());
        // A check must leave the grace before the end: at 30,000 iterations and 3,000, the last is at 27,000.
        assert!(in_time(3000, 30_000, 27_000));
        assert!(!in_time(3000, 30_000, 27_001));
        assert!(in_time(0, 30_000, 29_999), "off");
    }

    #[test]
    fn the_cheapest_used_slot_is_redundant_only_under_the_share() {
        let uses = [100, 0, 80, 50];
        let removal = [0.30, 0.0, 0.05, 0.01];
        assert_eq!(cheapest(&uses, 0.01, &removal, 0.02, &[false; 4]), Some(3));
        assert_eq!(
            cheapest(&uses, 0.01, &removal, 0.01, &[false; 4]),
            None,
            "0.01 is not under 0.01"
        );
        // Slot 3 (50 of 230) is unused at a 30 % line, so the cheapest used one is slot 2.
        assert_eq!(cheapest(&uses, 0.3, &removal, 0.1, &[false; 4]), Some(2));
        assert_eq!(cheapest(&uses, 0.01, &[], 0.5, &[false; 4]), None, "off");
    }

    #[test]
    fn removal_cost_is_what_the_best_other_skill_adds() {
        // T = 5, D = 1, L = 2: skills 0 (0 -> 1), 1 (0 -> 1.1, near 0) and 2 (1 -> 0).
        let library = vec![vec![0.0, 1.0], vec![0.0, 1.1], vec![1.0, 0.0]];
        let seg = Segmentation {
            segments: vec![(0.0, 0.5, 0), (0.5, 1.0, 2)],
            canvas: vec![0.0; 5],
        };
        // Steps 0..=2 rise 0, 0.5, 1 (skill 0 exact); steps 2..=4 fall 1, 0.5, 0 (skill 2 exact).
        let x = [0.0, 0.5, 1.0, 0.5, 0.0];
        let c = removal_cost(&[seg], &x, 1, &library);
        // Own error 0, so the share's denominator is the floor: compare the order only.
        assert!(c[1] == 0.0 && c[0] > 0.0 && c[2] > c[0], "{c:?}");
        // Skill 0 redrawn by skill 1: 0.05² + 0.1² at steps 1 and 2, against skill 2's 1 + 0 + 1.
        assert!((c[0] / c[2] / (0.0125 / 2.0) - 1.0).abs() < 1e-6, "{c:?}");
    }

    #[test]
    fn revive_every_is_due_at_its_multiples_after_the_start() {
        assert!(!due(0, 0) && !due(0, 1000));
        assert!(!due(500, 0) && !due(500, 499) && !due(500, 501));
        assert!(due(500, 500) && due(500, 1000));
    }

    #[test]
    fn slot_use_counts_segments_and_their_squared_error() {
        // T = 5, D = 1: segment [0, 0.5] (steps 0..=2) skill 1, [0.5, 1] (steps 2..=4) skill 0.
        let seg = Segmentation {
            segments: vec![(0.0, 0.5, 1), (0.5, 1.0, 0)],
            canvas: vec![0.0, 1.0, 1.0, 0.0, 0.0],
        };
        let x = [0.0, 0.0, 2.0, 0.0, 3.0];
        let (uses, error) = slot_use(&[seg], &x, 1, 3);
        assert_eq!(uses, vec![1, 1, 0]);
        assert_eq!(error, vec![1.0 + 0.0 + 9.0, 0.0 + 1.0 + 1.0, 0.0]);
    }
}
