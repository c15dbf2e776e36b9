//! What `train.revive_redundant` would see in a stored run (issue 19): the
//! test model segments the run's test set, then per library slot: segments,
//! and the share of all segments' squared error that redrawing its segments
//! with the best other skill would add (`training::revive::removal_cost`).
//! Run: `cargo run --release --example removal_cost -- RUN_DIR [PARAMS_FILE]`.

use std::path::Path;

use skid::apply::load::TrainedRun;
use skid::training::revive::{removal_cost, slot_use};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let dir = args
        .get(1)
        .ok_or("usage: removal_cost RUN_DIR [PARAMS_FILE]")?;
    let file = args.get(2).map_or("params.safetensors", String::as_str);
    let run = TrainedRun::open_with(Path::new(dir), file)?;
    let segs = run.segment_inputs(&run.test);
    let library = run.model.library(&run.weights);
    let (x, dim) = (&run.test.x, run.test.dim);
    let (uses, _) = slot_use(&segs, x, dim, library.len());
    let cost = removal_cost(&segs, x, dim, &library);
    let total: usize = uses.iter().sum();
    println!("skill (from 1): segments (share), removal cost");
    for (k, (u, c)) in uses.iter().zip(&cost).enumerate() {
        println!("  {}: {u} ({:.3}), {c:.4}", k + 1, *u as f64 / total as f64);
    }
    Ok(())
}
