//! Where a trained model ends each segment, by the true number of segments
//! (issue 19, teaching's segment counts). Reopens a run folder, segments its
//! test set, and prints for each true count the quantiles of c_n (the
//! explained fraction at the end of segment n, the window end b of
//! iteration n) over the trajectories that reach iteration n, with the
//! stop threshold t_eps the model ends training with. A c_n below t_eps
//! turns on iteration n + 1; a last c_n below 1 leaves the canvas tail
//! empty (docs/model.md, "Masking").
//! Run: `cargo run --release --example cut_positions -- RUN_DIR [PARAMS_FILE]`.

use std::collections::BTreeMap;
use std::path::Path;

use skid::apply::load::TrainedRun;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let dir = args
        .get(1)
        .ok_or("usage: cut_positions RUN_DIR [PARAMS_FILE]")?;
    let file = args.get(2).map_or("params.safetensors", String::as_str);
    let run = TrainedRun::open_with(Path::new(dir), file)?;
    let segs = run.segment_inputs(&run.test);
    // true count -> iteration n -> c_n of every trajectory that reached n
    let mut ends: BTreeMap<usize, Vec<Vec<f32>>> = BTreeMap::new();
    for (seg, traj) in segs.iter().zip(&run.data.test) {
        let gt = traj
            .truth
            .as_ref()
            .ok_or("test trajectory without ground truth")?;
        let per = ends.entry(gt.skills.len()).or_default();
        for (n, s) in seg.segments.iter().enumerate() {
            if per.len() <= n {
                per.push(Vec::new());
            }
            per[n].push(s.1);
        }
    }
    println!("t_eps {}", run.model.cfg.t_eps);
    println!("true segments | n | trajectories | c_n q10 | median | q90 | max");
    for (count, per) in &mut ends {
        for (n, v) in per.iter_mut().enumerate() {
            v.sort_by(f32::total_cmp);
            let q = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
            println!(
                "{count} | {} | {} | {:.3} | {:.3} | {:.3} | {:.3}",
                n + 1,
                v.len(),
                q(0.1),
                q(0.5),
                q(0.9),
                q(1.0)
            );
        }
    }
    Ok(())
}
