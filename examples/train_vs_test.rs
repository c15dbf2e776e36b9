//! Issue 19, overfitting: a stored run's final test model scored on its own
//! training trajectories and on its test set, with the same evaluation
//! (test model, hard one-hot z_s, z_d at its mean). If the training
//! trajectories score well and the test set badly, the model overfits the
//! recordings it was cut from; if both score badly, the cause is elsewhere
//! (the test model itself). Prints one row per run and split.
//! Run: `cargo run --release --example train_vs_test -- RUN_DIR...`.

use std::path::PathBuf;

use rand::SeedableRng;
use rand_pcg::Pcg64;
use skid::apply::TrainedRun;
use skid::evaluation::{self, Segmentation};
use skid::model::Sampling;

/// Training trajectories scored, evenly spread over the training set.
const TRAIN_ROWS: usize = 1_000;

fn main() -> anyhow::Result<()> {
    println!("run | split | trajectories | test-model LL | F1 ±5 | rest-aware F1 | segment-count acc. | label acc. | missed skills");
    for dir in std::env::args().skip(1).map(PathBuf::from) {
        let run = TrainedRun::open(&dir)?;
        let n = run.data.train.len();
        let spread: Vec<_> = (0..TRAIN_ROWS.min(n))
            .map(|i| run.data.train[i * n / TRAIN_ROWS.min(n)].clone())
            .collect();
        let mut as_test = run.data.clone();
        as_test.test = spread;
        let name = dir.file_name().unwrap().to_string_lossy()[..8].to_string();
        let end = run.cfg.train.temperature.end;
        let splits = [
            ("train", &as_test, None),
            ("test", &run.data, None),
            ("test, best of 20", &run.data, Some(end)),
            ("test, best of 20 at 0.01", &run.data, Some(0.01)),
        ];
        for (split, data, sampled) in splits {
            let inputs = run.inputs(&data.test);
            let segs = match sampled {
                None => run.segment_inputs(&inputs),
                Some(t) => best_of_k(&run, &inputs, 20, t as f32),
            };
            let ll = evaluation::mean_reconstruction_log_lik(
                &segs,
                &inputs.x,
                inputs.steps * inputs.dim,
                run.cfg.train.p_sigma,
            );
            let rest = evaluation::rest_aware(&segs, data).map(|s| s.f1);
            let eval = evaluation::assemble(
                segs,
                ll,
                run.library(),
                run.model.conditioning(),
                run.skills(),
                data,
            );
            let m = &eval.metrics;
            let f = |v: Option<f64>| v.map_or("-".into(), |x| format!("{x:.3}"));
            println!(
                "{name} | {split} | {} | {:.1} | {} | {} | {} | {} | {}",
                data.test.len(),
                m.test_ll,
                f(m.boundary_f1),
                f(rest),
                f(m.segment_accuracy),
                f(m.label_accuracy),
                m.missed_skills.map_or("-".into(), |v| v.to_string())
            );
        }
    }
    Ok(())
}

/// The training-mode posterior at temperature `t`: K samples of z_d and the
/// Gumbel-softmax z_s per trajectory, the one whose reconstruction is most
/// likely kept (no labels: the trajectory alone picks it).
fn best_of_k(
    run: &TrainedRun,
    inputs: &skid::model::preprocess::Inputs,
    k: usize,
    t: f32,
) -> Vec<Segmentation> {
    let mut rng = Pcg64::seed_from_u64(5);
    let row = inputs.steps * inputs.dim;
    let mut out = Vec::with_capacity(inputs.n);
    for start in (0..inputs.n).step_by(25) {
        let idx: Vec<usize> = (start..(start + 25).min(inputs.n)).collect();
        let (x, p) = inputs.gather(&idx);
        let sampling = Sampling::Train {
            k,
            temperature: t,
            rng: &mut rng,
        };
        let pass = run
            .model
            .forward(&run.weights, &x, &p, idx.len(), sampling, run.priors());
        let ll = pass.rec_canvas.as_vec();
        for b in 0..idx.len() {
            let r = (b * k..(b + 1) * k)
                .max_by(|&i, &j| ll[i].total_cmp(&ll[j]))
                .expect("k >= 1");
            out.push(Segmentation {
                segments: pass
                    .segments
                    .iter()
                    .map(|it| it[r])
                    .filter(|s| s.active)
                    .map(|s| (s.a, s.b, s.skill))
                    .collect(),
                canvas: pass.canvas[r * row..(r + 1) * row].to_vec(),
            });
        }
    }
    out
}
