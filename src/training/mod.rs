//! One training run: data, model, the loop, evaluation, checkpoints and outputs.
//!
//! The loop (Sec. III-A): each iteration draws a batch, sets the schedules
//! (capacities C_d, C_s linear; Gumbel temperature omega cosine), runs the
//! model with K importance samples per trajectory, minimises the negative of
//! Eq. (elbo_capacities) with AdamW, and every `eval_every` iterations scores
//! the test model. A run is a pure function of its [`RunConfig`]: every random
//! draw comes from generators seeded by it, and the loop runs on one thread.

mod checkpoint;
mod outputs;
pub mod step;

use std::path::Path;

use anyhow::{Context, Result};
use rand::SeedableRng;
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

use crate::config::RunConfig;
use crate::data::{self, Batcher, Dataset, Standardizer};
use crate::evaluation::{self, Metrics};
use crate::model::preprocess::Inputs;
use crate::model::{AdamW, Priors, Skid};
pub use checkpoint::CHECKPOINT_FILE;
pub use outputs::{CurveRow, Summary};

/// Reported to the caller after every iteration.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    pub iteration: u64,
    pub total: u64,
    pub test_ll: Option<f64>,
}

/// Where a run writes and how it reports.
pub struct RunOptions<'a> {
    /// Final outputs: curve.csv, summary.json, params.safetensors, segments.csv, library.csv.
    pub out_dir: &'a Path,
    /// Scratch folder for checkpoints; a run resumes from the checkpoint it finds there.
    pub checkpoint_dir: Option<&'a Path>,
    pub checkpoint_every: u64,
    pub progress: Option<&'a (dyn Fn(Progress) + Sync)>,
}

/// Everything that changes during training; a checkpoint is exactly this value.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct State {
    pub iteration: u64,
    pub params: crate::model::ParamStore,
    pub optimiser: AdamW,
    pub rng: Pcg64,
    pub batcher: data::BatcherState,
    pub curve: Vec<CurveRow>,
    /// Sums of the training terms since the last evaluation (train LL, KL_d, KL_s, count).
    pub window: [f64; 4],
}

/// The data and fixed pieces a run needs besides its [`State`].
pub struct Setup {
    pub cfg: RunConfig,
    pub data: Dataset,
    pub stdz: Standardizer,
    pub train: Inputs,
    pub test: Inputs,
    pub model: Skid,
}

impl Setup {
    /// Generates the data and builds the model with freshly initialised parameters.
    pub fn new(cfg: &RunConfig) -> Result<(Self, State)> {
        cfg.validate()?;
        let data = data::generate(&cfg.data).context("generating the data set")?;
        let stdz = Standardizer::fit(&data);
        let (train, vel) = Inputs::new(&data.train, data.steps, data.dim, &stdz, None);
        let (test, _) = Inputs::new(&data.test, data.steps, data.dim, &stdz, Some(vel));
        let mut init_rng = Pcg64::seed_from_u64(derive_seed(cfg.train.seed, 1));
        let model = Skid::new(&cfg.model, data.steps, data.dim, &mut init_rng);
        let optimiser = AdamW::new(&model.store, cfg.train.lr, cfg.train.weight_decay);
        let batcher = Batcher::new(train.n, cfg.train.batch, derive_seed(cfg.train.seed, 2))?;
        let state = State {
            iteration: 0,
            params: model.store.clone(),
            optimiser,
            rng: Pcg64::seed_from_u64(derive_seed(cfg.train.seed, 3)),
            batcher: batcher.state(),
            curve: Vec::new(),
            window: [0.0; 4],
        };
        Ok((
            Self {
                cfg: cfg.clone(),
                data,
                stdz,
                train,
                test,
                model,
            },
            state,
        ))
    }

    pub fn priors(&self) -> Priors {
        let t = &self.cfg.train;
        Priors {
            p_sigma: t.p_sigma,
            mu_d: t.mu_d,
            sigma_d: t.sigma_d,
            vae_sigma: t.vae_sigma,
        }
    }

    /// Scores the test model with the parameters in `state`.
    pub fn evaluate(&mut self, state: &State) -> evaluation::Evaluation {
        self.model.store = state.params.clone();
        let w = self.model.tensors(&dfdx::prelude::Cpu::default());
        evaluation::evaluate(
            &self.model,
            &w,
            &self.test,
            &self.data,
            &self.stdz,
            self.cfg.train.p_sigma,
            self.priors(),
        )
    }
}

/// A seed for stream `stream` of a run, so init, batching and noise never share draws.
pub fn derive_seed(seed: u64, stream: u64) -> u64 {
    let mut z = seed ^ stream.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Trains one run to completion and writes its outputs into `opts.out_dir`.
pub fn train(cfg: &RunConfig, opts: &RunOptions) -> Result<()> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    pool.install(|| train_single_threaded(cfg, opts))
}

fn train_single_threaded(cfg: &RunConfig, opts: &RunOptions) -> Result<()> {
    std::fs::create_dir_all(opts.out_dir)
        .with_context(|| format!("creating output folder {}", opts.out_dir.display()))?;
    let (mut setup, fresh) = Setup::new(cfg)?;
    let mut state = match opts.checkpoint_dir {
        Some(dir) => checkpoint::load(dir, cfg)?.unwrap_or(fresh),
        None => fresh,
    };
    let mut batcher = Batcher::restore(state.batcher.clone())?;
    let t = &cfg.train;
    let dev = dfdx::prelude::Cpu::default();
    let mut last_eval = None;
    while state.iteration < t.iterations {
        // Forward, backward, update.
        let idx = batcher.next_batch().to_vec();
        setup.model.store = std::mem::take(&mut state.params);
        let terms = step::train_step(&mut setup, &mut state, &idx, &dev)
            .with_context(|| format!("training iteration {}", state.iteration))?;
        state.params = std::mem::take(&mut setup.model.store);
        state.batcher = batcher.state();
        state.iteration += 1;
        state.window[0] += terms.train_ll;
        state.window[1] += terms.kl_d;
        state.window[2] += terms.kl_s;
        state.window[3] += 1.0;

        // Evaluate and log.
        let mut test_ll = None;
        if state.iteration % t.eval_every == 0 || state.iteration == t.iterations {
            let eval = setup.evaluate(&state);
            test_ll = Some(eval.metrics.test_ll);
            state.curve.push(CurveRow::new(
                state.iteration,
                &state.window,
                terms.temperature,
                &eval.metrics,
            ));
            state.window = [0.0; 4];
            // The curve so far, for anyone watching a long run; rewritten at the end.
            outputs::write_atomic(
                &opts.out_dir.join("curve.csv"),
                outputs::curve_csv(&state.curve).as_bytes(),
            )?;
            last_eval = Some(eval);
        }

        // Checkpoint.
        if let Some(dir) = opts.checkpoint_dir {
            if opts.checkpoint_every > 0
                && state.iteration % opts.checkpoint_every == 0
                && state.iteration < t.iterations
            {
                checkpoint::save(dir, cfg, &state)?;
            }
        }
        if let Some(report) = opts.progress {
            report(Progress {
                iteration: state.iteration,
                total: t.iterations,
                test_ll,
            });
        }
    }
    let eval = last_eval.unwrap_or_else(|| setup.evaluate(&state));
    outputs::write_all(opts.out_dir, &setup, &state, &eval)
}

/// The metrics of the curve row with the highest test log-likelihood, and of the last one.
pub fn best_and_final(curve: &[CurveRow]) -> Option<(&CurveRow, &CurveRow)> {
    let best = curve.iter().fold(None::<&CurveRow>, |b, r| match b {
        Some(b) if b.test_ll >= r.test_ll => Some(b),
        _ => Some(r),
    })?;
    Some((best, curve.last()?))
}

impl CurveRow {
    fn new(iteration: u64, window: &[f64; 4], temperature: f64, m: &Metrics) -> Self {
        let n = window[3].max(1.0);
        Self {
            iteration,
            train_ll: window[0] / n,
            test_ll: m.test_ll,
            kl_d: window[1] / n,
            kl_s: window[2] / n,
            temperature,
            missed_skills: m.missed_skills,
            boundary_f1: m.boundary_f1,
            segment_accuracy: m.segment_accuracy,
            label_accuracy: m.label_accuracy,
            conditioning_error: m.conditioning_error,
        }
    }
}
