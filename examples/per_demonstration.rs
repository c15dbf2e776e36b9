//! Which demonstrations are cut wrong? (issue 19, teaching's held-out split.)
//! Reopens a run, segments its test set as every stored metric does (the test
//! model, with the spec's posterior search), and groups the test trajectories
//! by the demonstration they were augmented from
//! (`data::teaching::test_demonstration`).
//! Prints one row per demonstration, worst first: its true segment count, how
//! many of its augmentations are counted right, the predicted counts, the
//! median step of the first extra or missing cut, and for a single move its
//! speed profile (where it moves, how far the speed drops on the way). If a
//! few demonstrations hold all the miscounted trajectories, the gap is theirs
//! (what makes them unlike the training demonstrations), not spread over the
//! test set.
//! Run: `cargo run --release --example per_demonstration -- RUN_DIR [PARAMS_FILE]`.

use std::collections::BTreeMap;
use std::path::Path;

use skid::apply::load::TrainedRun;
use skid::data::{teaching, DataSource};
use skid::evaluation;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let dir = args
        .get(1)
        .ok_or("usage: per_demonstration RUN_DIR [PARAMS_FILE]")?;
    let file = args.get(2).map_or("params.safetensors", String::as_str);
    let run = TrainedRun::open_with(Path::new(dir), file)?;
    let DataSource::TeachingStandin(teach) = &run.cfg.data.source else {
        return Err("per_demonstration reads the teaching stand-in's test layout".into());
    };
    let segs = run.segment_inputs(&run.test);
    let mut groups: BTreeMap<usize, Demo> = BTreeMap::new();
    for (i, (traj, seg)) in run.data.test.iter().zip(&segs).enumerate() {
        let truth = traj
            .truth
            .as_ref()
            .ok_or("the test set has no ground truth")?;
        let demo = teaching::test_demonstration(teach, i);
        let g = groups.entry(demo).or_insert_with(|| Demo {
            goals: truth.goals.clone(),
            segments: truth.boundaries.len() + 1,
            counts: Vec::new(),
            extra: Vec::new(),
            sum: vec![0.0; traj.values.len()],
        });
        g.counts.push(seg.segments.len());
        for (s, &v) in g.sum.iter_mut().zip(&traj.values) {
            *s += f64::from(v);
        }
        let cuts = evaluation::boundaries(seg, run.data.steps);
        if cuts.len() != truth.boundaries.len() {
            // The first predicted cut with no true boundary within 10 steps.
            if let Some(&c) = cuts.iter().find(|&&c| {
                truth
                    .boundaries
                    .iter()
                    .all(|&b| (b as f64 - c).abs() > 10.0)
            }) {
                g.extra.push(c.round() as usize);
            }
        }
    }
    let mut rows: Vec<_> = groups.into_iter().collect();
    rows.sort_by(|a, b| a.1.right().total_cmp(&b.1.right()).then(a.0.cmp(&b.0)));
    println!("| held-out demonstration | goals | true segments | trajectories | counted right | predicted counts (n: trajectories) | median extra cut (step) | moving (steps) | speed valley (/ lower peak, at step) |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for (demo, d) in &rows {
        let mut hist: BTreeMap<usize, usize> = BTreeMap::new();
        for &k in &d.counts {
            *hist.entry(k).or_default() += 1;
        }
        let hist: Vec<String> = hist.iter().map(|(k, m)| format!("{k}: {m}")).collect();
        let mut extra = d.extra.clone();
        extra.sort_unstable();
        let median = extra
            .get(extra.len() / 2)
            .map_or("-".into(), |c| c.to_string());
        let (moving, dip) = match d.segments {
            1 => d.profile(run.data.dim),
            _ => ("-".into(), "-".into()),
        };
        println!(
            "| {demo} | {:?} | {} | {} | {:.2} | {} | {median} | {moving} | {dip} |",
            d.goals,
            d.segments,
            d.counts.len(),
            d.right(),
            hist.join(", ")
        );
    }
    Ok(())
}

/// One held-out demonstration's augmentations in the test set.
struct Demo {
    goals: Vec<usize>,
    /// True segment count.
    segments: usize,
    /// Predicted segment count of each augmentation.
    counts: Vec<usize>,
    /// Per miscounted augmentation, its first cut with no true boundary within 10 steps.
    extra: Vec<usize>,
    /// Sum of the augmentations' values (step-major): their mean is the
    /// demonstration without the augmentation noise.
    sum: Vec<f64>,
}

impl Demo {
    /// A single move's speed profile, from the mean of its augmentations (the
    /// demonstration with its tracking noise): the speed over 8 steps (so the
    /// noise does not dominate), smoothed over 5. Gives the steps where the
    /// speed is above a fifth of its peak, and the deepest valley between two
    /// speed peaks, as speed / the lower of the two peaks (1: one smooth bell;
    /// low: the move slows or stops on the way, e.g. a hesitation, `data::human`).
    fn profile(&self, dim: usize) -> (String, String) {
        const LAG: usize = 4;
        let n = self.counts.len() as f64;
        let mean: Vec<f64> = self.sum.iter().map(|s| s / n).collect();
        let steps = mean.len() / dim;
        let at = |t: usize| &mean[t * dim..(t + 1) * dim];
        let raw: Vec<f64> = (0..steps)
            .map(|t| {
                let (i, j) = (t.saturating_sub(LAG), (t + LAG).min(steps - 1));
                let d: f64 = at(i).iter().zip(at(j)).map(|(x, y)| (y - x).powi(2)).sum();
                d.sqrt() / (j - i) as f64
            })
            .collect();
        let speed: Vec<f64> = (0..steps)
            .map(|t| {
                let w = &raw[t.saturating_sub(2)..(t + 3).min(steps)];
                w.iter().sum::<f64>() / w.len() as f64
            })
            .collect();
        let peak = speed.iter().copied().fold(0.0, f64::max);
        let start = speed.iter().position(|&v| v > 0.2 * peak).unwrap_or(0);
        let end = speed.iter().rposition(|&v| v > 0.2 * peak).unwrap_or(0);
        // Highest speed up to and from each step: a valley is low against both.
        let mut left = speed.clone();
        for t in 1..steps {
            left[t] = left[t].max(left[t - 1]);
        }
        let mut right = speed.clone();
        for t in (0..steps - 1).rev() {
            right[t] = right[t].max(right[t + 1]);
        }
        let (valley_at, valley) = (start..=end)
            .map(|t| (t, speed[t] / left[t].min(right[t])))
            .min_by(|x, y| x.1.total_cmp(&y.1))
            .unwrap_or((start, 1.0));
        (
            format!("{start}–{end}"),
            format!("{valley:.2} at {valley_at}"),
        )
    }

    /// Share of the augmentations cut into the true number of segments.
    fn right(&self) -> f64 {
        let right = self.counts.iter().filter(|&&k| k == self.segments).count();
        right as f64 / self.counts.len() as f64
    }
}
