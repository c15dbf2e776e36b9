//! Are long rests at the edges of a recording cut off as segments of their own?
//! (issue 19, teaching's held-out split: `per_demonstration` finds the extra
//! cuts of the single moves before the move starts or after it ends.)
//! Reopens runs, segments their test set and 3,000 of their training
//! trajectories as every stored metric does, and measures per trajectory its
//! start rest (steps before its smoothed speed first exceeds a fifth of its
//! peak) and end rest (steps after it last does). Prints where the
//! miscounted trajectories are cut wrong, then,
//! per split and rest length, the share of trajectories with a cut inside
//! that rest: no true boundary lies there, so each such cut is an extra one.
//! Run: `cargo run --release --example edge_rests -- RUN_DIR...`.

use std::path::PathBuf;

use skid::apply::TrainedRun;
use skid::data::Trajectory;
use skid::evaluation;
use skid::peers::velocity_minima::smoothed_speed;

/// Training trajectories scored, evenly spread over the training set.
const TRAIN_ROWS: usize = 3_000;
/// Upper ends of the rest-length bins (steps of T = 200).
const BINS: [usize; 6] = [20, 30, 40, 50, 60, usize::MAX];
/// Std of the speed's Gaussian smoothing, steps.
const SIGMA: f64 = 3.0;

fn main() -> anyhow::Result<()> {
    let dirs: Vec<PathBuf> = std::env::args().skip(1).map(PathBuf::from).collect();
    anyhow::ensure!(!dirs.is_empty(), "usage: edge_rests RUN_DIR...");
    // [split][edge][bin] = (trajectories, with a cut inside the rest)
    let mut tally = [[[(0usize, 0usize); BINS.len()]; 2]; 2];
    // [split] = (trajectories, miscounted by place, see `PLACES`)
    let mut counted = [(0usize, [0usize; PLACES.len()]); 2];
    // [split][tenth]: first extra cuts by their place in the motion, 0 = its first step
    let mut tenths = [[0usize; 10]; 2];
    for dir in &dirs {
        let run = TrainedRun::open(dir)?;
        let n = run.data.train.len();
        let train: Vec<Trajectory> = (0..TRAIN_ROWS.min(n))
            .map(|i| run.data.train[i * n / TRAIN_ROWS.min(n)].clone())
            .collect();
        for (s, split) in [&train, &run.data.test].into_iter().enumerate() {
            let segs = run.segment_inputs(&run.inputs(split));
            for (traj, seg) in split.iter().zip(&segs) {
                let cuts = evaluation::boundaries(seg, run.data.steps);
                let (start, end) = edge_rests(traj, run.data.dim);
                let steps = run.data.steps as f64;
                let inside = [
                    cuts.iter().any(|&c| c < start as f64),
                    cuts.iter().any(|&c| c > steps - 1.0 - end as f64),
                ];
                let truth = traj.truth.as_ref().expect("a stand-in has ground truth");
                counted[s].0 += 1;
                let moving = (start as f64, steps - 1.0 - end as f64);
                if let Some(p) = place(&cuts, &truth.boundaries, moving) {
                    counted[s].1[p] += 1;
                    if (2..=4).contains(&p) {
                        let c = first_extra(&cuts, &truth.boundaries).expect("an extra cut");
                        let f = (c - moving.0) / (moving.1 - moving.0);
                        tenths[s][((f * 10.0) as usize).min(9)] += 1;
                    }
                }
                for (e, rest) in [start, end].into_iter().enumerate() {
                    let b = BINS
                        .iter()
                        .position(|&hi| rest < hi)
                        .expect("last bin is open");
                    tally[s][e][b].0 += 1;
                    tally[s][e][b].1 += usize::from(inside[e]);
                }
            }
        }
    }
    println!("{} runs", dirs.len());
    println!(
        "| split | trajectories | miscounted | {} |",
        PLACES.join(" | ")
    );
    println!("|---|---|---|{}", "---|".repeat(PLACES.len()));
    for (s, split) in ["train", "test"].iter().enumerate() {
        let (n, by_place) = counted[s];
        let wrong: usize = by_place.iter().sum();
        let shares: Vec<String> = by_place
            .iter()
            .map(|&k| format!("{:.3}", k as f64 / wrong.max(1) as f64))
            .collect();
        println!(
            "| {split} | {n} | {:.3} | {} |",
            wrong as f64 / n as f64,
            shares.join(" | ")
        );
    }
    println!();
    println!("First extra cuts during the motion, by tenth of the motion (0: its first tenth):");
    for (s, split) in ["train", "test"].iter().enumerate() {
        println!("{split}: {:?}", tenths[s]);
    }
    println!();
    println!("| split | edge | rest (steps) | trajectories | with a cut in the rest |");
    println!("|---|---|---|---|---|");
    for (s, split) in ["train", "test"].iter().enumerate() {
        for (e, edge) in ["start", "end"].iter().enumerate() {
            let mut lo = 0;
            for (b, &hi) in BINS.iter().enumerate() {
                let (n, cut) = tally[s][e][b];
                let range = match hi {
                    usize::MAX => format!("≥ {lo}"),
                    _ => format!("{lo}–{}", hi - 1),
                };
                if n > 0 {
                    let share = cut as f64 / n as f64;
                    println!("| {split} | {edge} | {range} | {n} | {share:.3} |");
                }
                lo = hi;
            }
        }
    }
    Ok(())
}

/// Where a miscounted trajectory goes wrong: too few segments, or the place
/// of its first extra cut (no true boundary within 10 steps) against the
/// steps the hand moves: before, in the first or last 15 of them, between, after.
const PLACES: [&str; 6] = [
    "too few segments",
    "extra cut in the start rest",
    "in the first 15 steps of motion",
    "mid-motion",
    "in the last 15 steps of motion",
    "in the end rest",
];

/// The index into [`PLACES`] of a miscounted trajectory, None if counted right.
fn place(cuts: &[f64], truth: &[usize], (first, last): (f64, f64)) -> Option<usize> {
    if cuts.len() == truth.len() {
        return None;
    }
    if cuts.len() < truth.len() {
        return Some(0);
    }
    Some(match first_extra(cuts, truth)? {
        c if c < first => 1,
        c if c < first + 15.0 => 2,
        c if c <= last - 15.0 => 3,
        c if c <= last => 4,
        _ => 5,
    })
}

/// The first cut with no true boundary within 10 steps.
fn first_extra(cuts: &[f64], truth: &[usize]) -> Option<f64> {
    cuts.iter()
        .copied()
        .find(|&c| truth.iter().all(|&b| (b as f64 - c).abs() > 10.0))
}

/// Steps at the start before the speed first exceeds a fifth of its peak,
/// and at the end after it last does (speed smoothed with a Gaussian of
/// [`SIGMA`] steps, as the velocity-minima peer smooths it).
fn edge_rests(traj: &Trajectory, dim: usize) -> (usize, usize) {
    let x: Vec<f64> = traj.values.iter().map(|&v| f64::from(v)).collect();
    let speed = smoothed_speed(&x, dim, SIGMA);
    let peak = speed.iter().copied().fold(0.0, f64::max);
    let steps = speed.len();
    let start = speed.iter().position(|&v| v > 0.2 * peak).unwrap_or(steps);
    let end = speed
        .iter()
        .rposition(|&v| v > 0.2 * peak)
        .map_or(steps, |t| steps - 1 - t);
    (start, end)
}
