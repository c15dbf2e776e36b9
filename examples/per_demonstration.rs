//! Which demonstrations are cut wrong? (issue 19, teaching's held-out split.)
//! Reopens a run, segments its test set as every stored metric does (the test
//! model, with the spec's posterior search), and groups the test trajectories
//! by the demonstration they were augmented from
//! (`data::teaching::test_demonstration`).
//! Prints one row per demonstration, worst first: its true segment count, how
//! many of its augmentations are counted right, the predicted counts, and the
//! median step of the first extra or missing cut. If a few demonstrations
//! hold all the miscounted trajectories, the gap is theirs (what makes them
//! unlike the training demonstrations), not spread over the test set.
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
        });
        g.counts.push(seg.segments.len());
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
    println!("| held-out demonstration | goals | true segments | trajectories | counted right | predicted counts (n: trajectories) | median extra cut (step) |");
    println!("|---|---|---|---|---|---|---|");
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
        println!(
            "| {demo} | {:?} | {} | {} | {:.2} | {} | {median} |",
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
}

impl Demo {
    /// Share of the augmentations cut into the true number of segments.
    fn right(&self) -> f64 {
        let right = self.counts.iter().filter(|&&k| k == self.segments).count();
        right as f64 / self.counts.len() as f64
    }
}
