//! Is it the amortised inference? (issue 19.) Reopens a run folder and scores
//! its test set twice: segmented by the test model (`z_d` at the mean of
//! q(z_d), as every stored metric is), and by posterior search
//! (`evaluation::segment_all_search`: that segmentation and `K` more drawn
//! from q(z_d), keeping per trajectory the one whose reconstruction fits best;
//! the labels are never looked at). If the search cuts far better, the
//! posterior holds the right cuts and its mean does not.
//! Prints one markdown row per setting: K, boundary F1 (±5), rest-aware F1,
//! segment-count accuracy, label accuracy, missed skills, test LL.
//! With COST (nats per segment, `model.search_cost`) a third row scores the
//! same K draws by log p(tau | z) − COST × segments.
//! Run: `cargo run --release --example search_cuts -- RUN_DIR [K] [PARAMS_FILE] [COST]`
//! (K defaults to 16; the draws are seeded, so a rerun prints the same).

use std::path::Path;

use skid::apply::load::TrainedRun;
use skid::evaluation::{self, Search, Segmentation};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let dir = args
        .get(1)
        .ok_or("usage: search_cuts RUN_DIR [K] [PARAMS_FILE] [COST]")?;
    let k: usize = args.get(2).map_or(Ok(16), |s| s.parse())?;
    let file = args.get(3).map_or("params.safetensors", String::as_str);
    let cost: Option<f64> = args.get(4).map(|s| s.parse()).transpose()?;
    let run = TrainedRun::open_with(Path::new(dir), file)?;
    println!("| K | boundary F1 | rest-aware F1 | segment-count accuracy | label accuracy | missed | test LL |");
    println!("|---|---|---|---|---|---|---|");
    let mut settings = vec![Search::best_fit(0), Search::best_fit(k)];
    settings.extend(cost.map(|c| Search::priced(k, c)));
    for search in settings {
        let segs = evaluation::segment_all_search(
            &run.model,
            &run.weights,
            &run.test,
            run.priors(),
            search,
        );
        let name = match search.segment_cost {
            0.0 => format!("{}", search.samples),
            c => format!("{} (price {c})", search.samples),
        };
        println!("| {name} | {} |", row(&run, segs));
    }
    Ok(())
}

/// The metrics of `segs` as the evaluation scores them, as table cells.
fn row(run: &TrainedRun, segs: Vec<Segmentation>) -> String {
    let rest = evaluation::rest_aware(&segs, &run.data).map(|s| s.f1);
    let ll = evaluation::mean_reconstruction_log_lik(
        &segs,
        &run.test.x,
        run.test.steps * run.test.dim,
        run.cfg.train.p_sigma,
    );
    let e = evaluation::assemble(
        segs,
        ll,
        run.library(),
        run.model.conditioning(),
        run.model.cfg.skills,
        &run.data,
    );
    let m = e.metrics;
    let f = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.3}"));
    format!(
        "{} | {} | {} | {} | {} | {:.0}",
        f(m.boundary_f1),
        f(rest),
        f(m.segment_accuracy),
        f(m.label_accuracy),
        m.missed_skills.map_or("-".to_string(), |v| v.to_string()),
        m.test_ll
    )
}
