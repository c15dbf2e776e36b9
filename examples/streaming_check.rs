//! The streaming check of docs/apply.md: a stored run's test trajectories
//! segmented one by one, and the same trajectories chained into long recordings
//! of 10–20 skills segmented by streaming; prints both rows of the table.
//! Run: `cargo run --release --example streaming_check -- RUN_DIR [OUT_DIR]`.

use std::path::PathBuf;

use skid::apply::{chain, segment_file, SegmentRequest, TrainedRun, DEFAULT_TOLERANCE};
use skid::data::recordings::write_csv;

/// Chained recordings made, and the seed that draws them.
const CHAINS: usize = 150;
const SEED: u64 = 17;

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let run_dir = PathBuf::from(
        args.next()
            .expect("usage: streaming_check RUN_DIR [OUT_DIR]"),
    );
    let out = PathBuf::from(
        args.next()
            .unwrap_or_else(|| "scratch/streaming-check".into()),
    );
    std::fs::create_dir_all(&out)?;
    let run = TrainedRun::open(&run_dir)?;
    let dim = run.dim();
    let names: Vec<String> = run.dim_names();
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let pace = Some(run.steps() / 2);
    let single = chain::as_recordings(&run.data.test, dim, None);
    let paced = chain::as_recordings(&run.data.test, dim, pace);
    let long = chain::chains(&run.data.test, dim, CHAINS, (10, 20), pace, SEED);
    let mixed = chain::chains(&run.data.test, dim, CHAINS, (10, 20), None, SEED);
    println!("| recordings | count | skills each | boundary F1 | label accuracy | segment-count accuracy | segments found / true |");
    println!("|---|---|---|---|---|---|---|");
    let sets = [
        ("test trajectories", &single),
        ("paced test trajectories", &paced),
        ("paced chains", &long),
        ("unpaced chains", &mixed),
    ];
    for (name, recs) in sets {
        let csv = out.join(format!("{}.csv", name.replace(' ', "-")));
        std::fs::write(&csv, write_csv(recs, &names))?;
        let report = segment_file(&SegmentRequest {
            run: run_dir.clone(),
            csv,
            out: out.join(name.replace(' ', "-")),
            window: None,
            tolerance: DEFAULT_TOLERANCE,
        })?;
        let s = report.scores.expect("the test set has ground truth");
        let skills: Vec<usize> = recs
            .iter()
            .map(|r| r.truth.as_ref().map_or(0, |t| t.skills.len()))
            .collect();
        println!(
            "| {name} | {} | {}–{} | {:.3} | {:.3} | {:.3} | {} / {} |",
            recs.len(),
            skills.iter().min().unwrap_or(&0),
            skills.iter().max().unwrap_or(&0),
            s.boundary_f1,
            s.label_accuracy,
            s.segment_count_accuracy,
            s.segments_found,
            s.segments_true
        );
    }
    Ok(())
}
