//! Which true boundaries a trained stand-in model misses, and how it miscounts
//! (issue 19): reopens a run folder, segments its test set, and prints a few
//! miscounted trajectories per (true, predicted) count, (1) true against
//! predicted segment count, with a markdown row of the share counted right
//! per true count (docs/reproduction.md, "Which test trajectories are
//! miscounted"), (2) how many trajectories have their last true boundary past
//! t_eps, (3) for each pair of consecutive true skills (goal a → b → c), how
//! often a predicted boundary falls inside the rest between them (±5 steps)
//! and the rest's length, and for the rests missed, where the nearest
//! predicted boundary lies (steps before the rest's start or after its end),
//! (4) on the HRI stand-in, rests found and missed by whether the move into
//! the rest hesitated (`data::human::Performance::hesitated`, through
//! `data::hri::test_origins`), with the nearest predicted boundary of each
//! rest missed, (5) for the trajectories counted right, how far each
//! predicted boundary lies from its true one (steps, by true count and skill
//! pair), the picture where cuts are counted right and placed wrong, and (6)
//! for the trajectories cut into more segments than they have, how many of
//! them repeat one skill in consecutive segments (a move drawn in pieces).
//! Run: `cargo run --release --example missed_boundaries -- results/<spec>/<job>`
//! (optionally `params-selected.safetensors` as the second argument).

use std::collections::BTreeMap;
use std::path::Path;

use skid::apply::load::TrainedRun;
use skid::data::{hri, DataSource};
use skid::evaluation::{boundaries, BOUNDARY_TOLERANCE};

/// Miscounted trajectories printed per (true count, predicted count).
const EXAMPLES_PER_COUNT: usize = 3;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let dir = args
        .get(1)
        .ok_or("usage: missed_boundaries RUN_DIR [PARAMS_FILE]")?;
    let file = args.get(2).map_or("params.safetensors", String::as_str);
    let run = TrainedRun::open_with(Path::new(dir), file)?;
    let segs = run.segment_inputs(&run.test);
    let mut counts: BTreeMap<(usize, usize), usize> = BTreeMap::new();
    // (goal before, goal at the boundary, goal after) -> (hit, total, rest steps summed)
    let mut pairs: BTreeMap<(usize, usize, usize), (usize, usize, usize)> = BTreeMap::new();
    // (goal before, goal at the boundary, goal after) -> signed offsets of the
    // nearest predicted boundary from each rest missed (< 0: before its start)
    let mut offsets: BTreeMap<(usize, usize, usize), Vec<f64>> = BTreeMap::new();
    // (true count, predicted count) -> examples printed so far
    let mut shown: BTreeMap<(usize, usize), usize> = BTreeMap::new();
    let last_step = (run.data.steps - 1) as f32;
    let t_eps = run.model.cfg.t_eps;
    // true count -> (last true boundary at or past t_eps, all)
    let mut late: BTreeMap<usize, (usize, usize)> = BTreeMap::new();
    let origins = match &run.cfg.data.source {
        DataSource::HriStandin(h) => Some(hri::test_origins(&run.cfg.data, h)),
        _ => None,
    };
    // move into the rest hesitated -> (found, all, offsets of the rests missed)
    let mut by_hesitation: BTreeMap<bool, (usize, usize, Vec<f64>)> = BTreeMap::new();
    // (skill before, skill after) -> predicted − true boundary, counted-right trajectories
    let mut placed: BTreeMap<(usize, usize), Vec<f64>> = BTreeMap::new();
    // true count -> (overcut trajectories, of them with a skill repeated in a row)
    let mut repeats: BTreeMap<usize, (usize, usize)> = BTreeMap::new();
    for (n, (seg, traj)) in segs.iter().zip(&run.data.test).enumerate() {
        let gt = traj
            .truth
            .as_ref()
            .ok_or("test trajectory without ground truth")?;
        let seen = shown
            .entry((gt.skills.len(), seg.segments.len()))
            .or_default();
        if seg.segments.len() != gt.skills.len() && *seen < EXAMPLES_PER_COUNT {
            *seen += 1;
            let cuts: Vec<String> = seg
                .segments
                .iter()
                .map(|s| {
                    format!(
                        "[{:.0}, {:.0}) skill {}",
                        s.0 * last_step,
                        s.1 * last_step,
                        s.2
                    )
                })
                .collect();
            println!(
                "{}: true boundaries {:?} rests {:?} skills {:?}; predicted {}",
                if seg.segments.len() < gt.skills.len() {
                    "undercut"
                } else {
                    "overcut"
                },
                gt.boundaries,
                gt.rests.clone().unwrap_or_default(),
                gt.skills,
                cuts.join(" ")
            );
        }
        *counts
            .entry((gt.skills.len(), seg.segments.len()))
            .or_default() += 1;
        let last = gt
            .boundaries
            .last()
            .map_or(0.0, |&b| b as f64 / last_step as f64);
        let e = late.entry(gt.skills.len()).or_default();
        e.0 += (last >= t_eps) as usize;
        e.1 += 1;
        let pred = boundaries(seg, run.data.steps);
        if seg.segments.len() > gt.skills.len() {
            let e = repeats.entry(gt.skills.len()).or_default();
            e.0 += 1;
            e.1 += seg.segments.windows(2).any(|w| w[0].2 == w[1].2) as usize;
        }
        if pred.len() == gt.boundaries.len() {
            for (i, (&p, &b)) in pred.iter().zip(&gt.boundaries).enumerate() {
                let key = (gt.skills[i], gt.skills[i + 1]);
                placed.entry(key).or_default().push(p - b as f64);
            }
        }
        let rests = gt.rests.clone().unwrap_or_default();
        for (i, r) in rests.iter().enumerate() {
            let tol = BOUNDARY_TOLERANCE;
            let (lo, hi) = (r[0] as f64 - tol, r[1] as f64 + tol);
            let hit = pred.iter().any(|&p| p >= lo && p <= hi);
            let key = (gt.goals[i], gt.goals[i + 1], gt.goals[i + 2]);
            let e = pairs.entry(key).or_default();
            e.0 += hit as usize;
            e.1 += 1;
            e.2 += r[1] - r[0] + 1;
            let off = pred
                .iter()
                .map(|&p| outside(p, r[0] as f64, r[1] as f64))
                .min_by(|a, b| a.abs().total_cmp(&b.abs()));
            if let (false, Some(off)) = (hit, off) {
                offsets.entry(key).or_default().push(off);
            }
            if let Some((runs, cuts)) = &origins {
                // Boundary i of a cut is the rest after its move first + i.
                let c = cuts[n];
                let h = by_hesitation
                    .entry(runs[c.run].hesitated[c.first + i])
                    .or_default();
                h.0 += hit as usize;
                h.1 += 1;
                if let (false, Some(off)) = (hit, off) {
                    h.2.push(off);
                }
            }
        }
    }
    println!("true segments -> predicted segments: trajectories");
    for ((t, p), n) in &counts {
        println!("  {t} -> {p}: {n}");
    }
    println!("{}", count_row(&counts));
    println!("last true boundary at or past t_eps = {t_eps}, by true count: {late:?}");
    println!("goals a -> b -> c: boundaries found / true, mean rest (steps)");
    for ((a, b, c), (hit, total, rest)) in &pairs {
        println!(
            "  {a} -> {b} -> {c}: {hit} / {total} ({:.2}), rest {:.1}",
            *hit as f64 / *total as f64,
            *rest as f64 / *total as f64
        );
    }
    println!("rests missed: nearest predicted boundary, steps outside the rest (median; before its start / after its end)");
    for ((a, b, c), off) in &mut offsets {
        off.sort_by(f64::total_cmp);
        let before = off.iter().filter(|&&o| o < 0.0).count();
        println!(
            "  {a} -> {b} -> {c}: {} missed, median {:+.0}, {before} before / {} after",
            off.len(),
            off[off.len() / 2],
            off.len() - before
        );
    }
    if !by_hesitation.is_empty() {
        println!("rests by the move into them: found / all; rests missed: nearest predicted boundary (median, before / after)");
    }
    for (hesitated, (hit, all, off)) in &mut by_hesitation {
        off.sort_by(f64::total_cmp);
        let before = off.iter().filter(|&&o| o < 0.0).count();
        println!(
            "  {}: {hit} / {all} ({:.2}); {} missed with a boundary nearby, median {:+.0}, {before} before / {} after",
            if *hesitated { "hesitating move" } else { "smooth move" },
            *hit as f64 / *all as f64,
            off.len(),
            off.get(off.len() / 2).copied().unwrap_or(f64::NAN),
            off.len() - before
        );
    }
    print_placed(&mut placed);
    println!(
        "overcut, by true count: trajectories, of them with one skill in consecutive segments"
    );
    for (t, (all, rep)) in &repeats {
        println!("  {t}: {all}, {rep} ({:.2})", *rep as f64 / *all as f64);
    }
    Ok(())
}

/// Section (5): per true skill pair, predicted − true boundary in steps over
/// the trajectories counted right: median, share within ±5 steps.
fn print_placed(placed: &mut BTreeMap<(usize, usize), Vec<f64>>) {
    println!("counted right: predicted − true boundary (steps) by true skills a -> b: n, median, share within ±5, 10th / 90th percentile");
    for ((a, b), off) in placed.iter_mut() {
        off.sort_by(f64::total_cmp);
        let near = off.iter().filter(|o| o.abs() <= BOUNDARY_TOLERANCE).count();
        let q = |f: f64| off[((off.len() - 1) as f64 * f).round() as usize];
        println!(
            "  {a} -> {b}: {}, median {:+.1}, within ±5 {:.2}, {:+.0} / {:+.0}",
            off.len(),
            q(0.5),
            near as f64 / off.len() as f64,
            q(0.1),
            q(0.9)
        );
    }
}

/// Signed distance of step `p` from the rest [lo, hi]: negative before it,
/// positive after it, 0 inside.
fn outside(p: f64, lo: f64, hi: f64) -> f64 {
    if p < lo {
        p - lo
    } else if p > hi {
        p - hi
    } else {
        0.0
    }
}

/// A markdown row: per true segment count, the share of test trajectories
/// counted right (and how many there are), then the most segments placed.
fn count_row(counts: &BTreeMap<(usize, usize), usize>) -> String {
    let mut per: BTreeMap<usize, (usize, usize)> = BTreeMap::new();
    for (&(t, p), &n) in counts {
        let e = per.entry(t).or_default();
        e.0 += if t == p { n } else { 0 };
        e.1 += n;
    }
    let cells: Vec<String> = per
        .iter()
        .map(|(t, (right, all))| format!("{t}: {:.2} ({all})", *right as f64 / *all as f64))
        .collect();
    let most = counts.keys().map(|k| k.1).max().unwrap_or(0);
    format!("| {} | {most} |", cells.join(" | "))
}
