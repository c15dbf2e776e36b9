//! Is it the inference or the library? (issue 19, teaching's 5-segment
//! demonstrations.) Reopens a run, segments its test set with the test model,
//! and reconstructs every test trajectory from the learned library three
//! ways, with the same resampling (each skill's L points stretched linearly
//! over its segment's steps, in data units):
//! (a) the model's cuts and the model's skills (what it segments);
//! (b) the model's cuts, each segment given the library skill that fits it best;
//! (c) the true cuts, each segment given the library skill that fits it best.
//! (d) the true cuts, each segment given its true skill's mean path over the
//! test set (the floor of any library with one path per skill, stretched in time).
//! If (c) fits far better than (b), the library holds skills for the true
//! segments and the inference does not propose those cuts; if not, the library
//! has no skills for them. Prints the mean squared error per step and
//! dimension by true segment count, and how often (c) beats (b).
//! Run: `cargo run --release --example oracle_cuts -- RUN_DIR [PARAMS_FILE]`.

use std::collections::BTreeMap;
use std::path::Path;

use skid::apply::load::TrainedRun;
use skid::data::resample::resample;
use skid::training::revive::stretched_error;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let dir = args
        .get(1)
        .ok_or("usage: oracle_cuts RUN_DIR [PARAMS_FILE]")?;
    let file = args.get(2).map_or("params.safetensors", String::as_str);
    let run = TrainedRun::open_with(Path::new(dir), file)?;
    let segs = run.segment_inputs(&run.test);
    let library = run.library();
    let (steps, dim) = (run.data.steps, run.data.dim);
    let truth_library = templates(&run.data.test, dim, library[0].len() / dim)?;
    let last = (steps - 1) as f32;
    // true count -> (trajectories, sums of (a), (b), (c), times (c) < (b))
    let mut rows: BTreeMap<usize, (usize, [f64; 5], usize)> = BTreeMap::new();
    for (seg, traj) in segs.iter().zip(&run.data.test) {
        let gt = traj
            .truth
            .as_ref()
            .ok_or("test trajectory without ground truth")?;
        let tau = &traj.values;
        let model_cuts: Vec<(usize, usize, usize)> = seg
            .segments
            .iter()
            .map(|s| {
                (
                    (s.0 * last).round() as usize,
                    (s.1 * last).round() as usize,
                    s.2,
                )
            })
            .collect();
        let a: f64 = model_cuts
            .iter()
            .map(|&(s, e, k)| stretched_error(tau, dim, (s, e), e as f32 >= last, &library[k]))
            .sum();
        let b = best_fit(
            tau,
            dim,
            last,
            &library,
            model_cuts.iter().map(|c| (c.0, c.1)),
        );
        let mut edges = vec![0];
        edges.extend(&gt.boundaries);
        edges.push(steps - 1);
        let c = best_fit(
            tau,
            dim,
            last,
            &library,
            edges.windows(2).map(|w| (w[0], w[1])),
        );
        let d: f64 = edges
            .windows(2)
            .zip(&gt.skills)
            .map(|(w, &k)| {
                stretched_error(tau, dim, (w[0], w[1]), w[1] + 1 >= steps, &truth_library[k])
            })
            .sum();
        let canvas = run.stdz.invert(&seg.canvas);
        let own: f64 = canvas
            .iter()
            .zip(tau)
            .map(|(&v, &x)| (v as f64 - x as f64).powi(2))
            .sum();
        let row = rows.entry(gt.skills.len()).or_insert((0, [0.0; 5], 0));
        row.1[3] += own;
        row.1[4] += d;
        row.0 += 1;
        for (sum, v) in row.1.iter_mut().zip([a, b, c]) {
            *sum += v;
        }
        row.2 += (c < b) as usize;
    }
    let per = (steps * dim) as f64;
    println!("true segments | trajectories | MSE (a) model cuts, model skills | (b) model cuts, best skills | (c) true cuts, best skills | (c) < (b) | the model's own canvas | (d) true cuts, each true skill's mean path");
    for (count, (n, sums, wins)) in rows {
        let m = |v: f64| v / n as f64 / per;
        println!(
            "{count} | {n} | {:.4} | {:.4} | {:.4} | {:.2} | {:.4} | {:.4}",
            m(sums[0]),
            m(sums[1]),
            m(sums[2]),
            wins as f64 / n as f64,
            m(sums[3]),
            m(sums[4])
        );
    }
    Ok(())
}

/// The floor of any one-template-per-skill library: each true skill's mean
/// path over the given trajectories, its segments resampled to `l` points.
fn templates(
    trajs: &[skid::data::Trajectory],
    dim: usize,
    l: usize,
) -> Result<Vec<Vec<f32>>, Box<dyn std::error::Error>> {
    let mut sums: Vec<(Vec<f64>, usize)> = Vec::new();
    for traj in trajs {
        let gt = traj
            .truth
            .as_ref()
            .ok_or("test trajectory without ground truth")?;
        let steps = traj.values.len() / dim;
        let times: Vec<f64> = (0..steps).map(|t| t as f64).collect();
        let values: Vec<f64> = traj.values.iter().map(|&v| v as f64).collect();
        let mut edges = vec![0];
        edges.extend(&gt.boundaries);
        edges.push(steps - 1);
        let mut path = Vec::new();
        for (w, &k) in edges.windows(2).zip(&gt.skills) {
            if sums.len() <= k {
                sums.resize(k + 1, (vec![0.0; l * dim], 0));
            }
            resample(
                &times,
                &values,
                dim,
                [w[0] as f64, w[1] as f64],
                l,
                &mut path,
            );
            let (sum, n) = &mut sums[k];
            *n += 1;
            sum.iter_mut().zip(&path).for_each(|(s, v)| *s += v);
        }
    }
    Ok(sums
        .into_iter()
        .map(|(sum, n)| sum.iter().map(|v| (v / n.max(1) as f64) as f32).collect())
        .collect())
}

/// Sum over segments of the squared error of the library skill that fits each best.
fn best_fit(
    tau: &[f32],
    dim: usize,
    last: f32,
    library: &[Vec<f32>],
    cuts: impl Iterator<Item = (usize, usize)>,
) -> f64 {
    cuts.map(|(s, e)| {
        library
            .iter()
            .map(|skill| stretched_error(tau, dim, (s, e), e as f32 >= last, skill))
            .fold(f64::INFINITY, f64::min)
    })
    .sum()
}
