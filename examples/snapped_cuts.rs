//! How much of continuous learning's boundary-F1 gap is the constant offset
//! of the cuts (issue 19, cause 1 in docs/reproduction.md)? Reopens a run,
//! segments its test set with the stored model, and scores the internal cuts
//! three ways with the project's metric (`boundary_f1`, ±5 steps):
//! (a) as the model places them;
//! (b) each moved to the step of lowest speed within ±W steps of it (the
//! trajectory's own central-difference speed, `velocity_minima::smoothed_speed`
//! unsmoothed; no label is read), a
//! post-processing the paper does not have;
//! (c) as placed, scored at ±W steps instead of ±5 (how many cuts lie within W);
//! (d) the true cuts snapped as in (b): where the speed minima are not at the
//! true boundaries, (d) falls below 1 and bounds (b).
//! Run: `cargo run --release --example snapped_cuts -- RUN_DIR [PARAMS_FILE] [W]`.

use std::path::Path;

use skid::apply::load::TrainedRun;
use skid::evaluation::metrics::boundary_f1;
use skid::evaluation::{boundaries, BOUNDARY_TOLERANCE};
use skid::peers::velocity_minima::smoothed_speed;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let dir = args
        .get(1)
        .ok_or("usage: snapped_cuts RUN_DIR [PARAMS_FILE] [W]")?;
    let file = args.get(2).map_or("params.safetensors", String::as_str);
    let window: usize = args.get(3).map_or(Ok(10), |w| w.parse())?;
    let run = TrainedRun::open_with(Path::new(dir), file)?;
    let (steps, dim) = (run.data.steps, run.data.dim);
    let segs = run.segment_inputs(&run.test);
    let mut truth = Vec::new();
    let (mut placed, mut snapped, mut true_snapped) = (Vec::new(), Vec::new(), Vec::new());
    for (seg, traj) in segs.iter().zip(&run.data.test) {
        let gt = traj
            .truth
            .as_ref()
            .ok_or("test trajectory without ground truth")?;
        let cuts = boundaries(seg, steps);
        let x: Vec<f64> = traj.values.iter().map(|&v| f64::from(v)).collect();
        let speed = smoothed_speed(&x, dim, 0.0);
        snapped.push(cuts.iter().map(|&b| snap(&speed, b, window)).collect());
        placed.push(cuts);
        true_snapped.push(
            gt.boundaries
                .iter()
                .map(|&b| snap(&speed, b as f64, window))
                .collect(),
        );
        truth.push(gt.boundaries.clone());
    }
    let w = window as f64;
    let a = boundary_f1(&placed, &truth, BOUNDARY_TOLERANCE);
    let b = boundary_f1(&snapped, &truth, BOUNDARY_TOLERANCE);
    let c = boundary_f1(&placed, &truth, w);
    let d = boundary_f1(&true_snapped, &truth, BOUNDARY_TOLERANCE);
    println!(
        "run {dir} ({file}), {} test trajectories, W = {window}",
        truth.len()
    );
    println!("(a) placed, ±5:           F1 {:.3}", a.f1);
    println!("(b) snapped within ±W, ±5: F1 {:.3}", b.f1);
    println!("(c) placed, ±W:           F1 {:.3}", c.f1);
    println!("(d) true cuts snapped, ±5: F1 {:.3}", d.f1);
    Ok(())
}

/// The step of lowest speed within ±`window` of the cut `b` (the first of equals).
fn snap(speed: &[f64], b: f64, window: usize) -> f64 {
    let centre = b.round().clamp(0.0, (speed.len() - 1) as f64) as usize;
    let lo = centre.saturating_sub(window);
    let hi = (centre + window).min(speed.len() - 1);
    let best = (lo..=hi).fold(lo, |best, t| if speed[t] < speed[best] { t } else { best });
    best as f64
}
