//! One training run: data, model, the loop, evaluation, checkpoints and outputs.
//!
//! The loop (Sec. III-A): each iteration draws a batch, sets the schedules
//! (capacities C_d, C_s linear; Gumbel temperature omega cosine), runs the
//! model with K importance samples per trajectory, minimises the negative of
//! Eq. (elbo_capacities) with AdamW, and every `eval_every` iterations scores
//! the test model. A run is a pure function of its [`RunConfig`]: every random
//! draw comes from generators seeded by it, and the loop runs on one thread.

mod checkpoint;
pub mod digits;
mod guard;
pub(crate) mod outputs;
pub mod reinit;
pub mod revive;
pub mod split;
pub mod step;

use std::path::Path;

use anyhow::{Context, Result};
use rand::SeedableRng;
use rand_pcg::Pcg64;
use serde::{Deserialize, Serialize};

use crate::config::{Method, RunConfig};
use crate::data::{self, Batcher, Dataset, Standardizer};
use crate::evaluation::{self, Metrics};
use crate::harness::interrupt::{self, Interrupted};
use crate::model::preprocess::{Inputs, VelocityScale};
use crate::model::{AdamW, Priors, Skid};
pub use checkpoint::CHECKPOINT_FILE;
pub use guard::{NonFinite, Term, INJECT_ENV};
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
    /// Final outputs: curve.csv, summary.json, params.safetensors, segments.csv.gz, library.csv.gz.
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
    /// Moving average of `params` (`train.ema` > 0): the parameters of the test model.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ema: Option<crate::model::ParamStore>,
    /// Which restart candidate this run continues (`train.restarts`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub restarts: Option<RestartRecord>,
    /// With `train.restarts.at_phases`: the candidates of each phase change.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub phase_restarts: Vec<RestartRecord>,
    /// With `train.revive_unused`: what each phase change revived.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub revived: Vec<revive::Revival>,
    /// With `train.validation`: the test model's parameters at the evaluation
    /// [`selected`] picks so far (written as `params-selected.safetensors`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub selected: Option<crate::model::ParamStore>,
}

/// The restart candidates' scores (test-model log-likelihood on the scoring
/// trajectories) and the index of the one kept.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RestartRecord {
    pub scores: Vec<f64>,
    pub chosen: usize,
}

impl State {
    /// The parameters the test model uses: the moving average if there is one.
    pub fn test_params(&self) -> &crate::model::ParamStore {
        self.ema.as_ref().unwrap_or(&self.params)
    }

    /// After an evaluation was added to the curve: if [`selected`] now picks
    /// it, keeps the test model's parameters as the selected model.
    fn keep_if_selected(&mut self) {
        if selected_index(&self.curve).is_some_and(|i| i + 1 == self.curve.len()) {
            self.selected = Some(self.test_params().clone());
        }
    }

    /// Folds the current parameters into the moving average, with the usual
    /// warm-up `min(decay, (1 + t) / (10 + t))` so early values fade quickly.
    fn update_average(&mut self, decay: f64) {
        if decay <= 0.0 {
            return;
        }
        let t = self.iteration as f64;
        let d = decay.min((1.0 + t) / (10.0 + t)) as f32;
        match &mut self.ema {
            Some(avg) => avg.average_toward(&self.params, d),
            None => self.ema = Some(self.params.clone()),
        }
    }
}

/// A tiny synthetic-1d config for unit tests of the training pieces.
#[cfg(test)]
pub(crate) fn tiny_config() -> RunConfig {
    let mut j = serde_json::to_value(RunConfig::preset("synthetic-1d").unwrap()).unwrap();
    j["data"]["source"]["train_per_count"] = 10.into();
    j["data"]["source"]["test_per_count"] = 2.into();
    j["train"]["batch"] = 4.into();
    serde_json::from_value(j).unwrap()
}

/// The data and fixed pieces a run needs besides its [`State`].
pub struct Setup {
    pub cfg: RunConfig,
    pub data: Dataset,
    pub stdz: Standardizer,
    pub train: Inputs,
    pub test: Inputs,
    pub model: Skid,
    /// The velocity scale of p(tau), fitted on the whole training set.
    pub vel: VelocityScale,
    /// Index of the current `train.phases` entry (0 without phases).
    pub phase: usize,
    /// With `train.validation`: the held-out training trajectories (not in `train`).
    pub validation: Option<Inputs>,
}

/// `rows` without the entries at the indices `drop`.
fn without_rows<T: Clone>(rows: &[T], drop: &[usize]) -> Vec<T> {
    let mut keep = vec![true; rows.len()];
    drop.iter().for_each(|&i| keep[i] = false);
    let kept = rows.iter().zip(keep).filter(|(_, k)| *k);
    kept.map(|(r, _)| r.clone()).collect()
}

/// Training trajectories (spread over the training set) that score restarts.
const RESTART_SCORE_ROWS: usize = 600;

impl Setup {
    /// Generates the data and builds the model with freshly initialised parameters.
    pub fn new(cfg: &RunConfig) -> Result<(Self, State)> {
        cfg.validate()?;
        let mut data = data::generate(&cfg.data).context("generating the data set")?;
        let stdz = Standardizer::fit(&data);
        let pre = cfg.model.preprocess;
        let (train, vel) = Inputs::new(&data.train, data.steps, data.dim, &stdz, None, pre);
        let (test, _) = Inputs::new(&data.test, data.steps, data.dim, &stdz, Some(vel), pre);
        let (train, validation) = match cfg.train.validation {
            0 => (train, None),
            v => {
                anyhow::ensure!(
                    v < train.n,
                    "train.validation: {v} held-out trajectories of {} training ones leave none to train on; use fewer (e.g. 1000)",
                    train.n
                );
                let (rest, held) = train.hold_out(v);
                if !cfg.train.phases.is_empty() {
                    // Each phase rebuilds `train` from `data.train`: without the
                    // held-out trajectories, or they would train there.
                    data.train = without_rows(&data.train, &train.spread_rows(v));
                }
                (rest, Some(held))
            }
        };
        let mut init_rng = Pcg64::seed_from_u64(derive_seed(cfg.train.seed, 1));
        let model = Skid::new(&cfg.model, data.steps, data.dim, &mut init_rng);
        let mut setup = Self {
            cfg: cfg.clone(),
            data,
            stdz,
            train,
            test,
            model,
            vel,
            phase: 0,
            validation,
        };
        if !cfg.train.phases.is_empty() {
            setup.enter_phase(0)?;
        }
        let state = setup.fresh_state(0)?;
        Ok((setup, state))
    }

    /// A fresh state for restart candidate `candidate`; candidate 0 is the run
    /// without restarts. Each candidate has its own init, batching and noise streams.
    pub fn fresh_state(&mut self, candidate: u64) -> Result<State> {
        let t = &self.cfg.train;
        let stream = |s: u64| derive_seed(t.seed, s + 16 * candidate);
        let mut init_rng = Pcg64::seed_from_u64(stream(1));
        let model = Skid::new(
            &self.cfg.model,
            self.data.steps,
            self.data.dim,
            &mut init_rng,
        );
        let batcher = Batcher::new(self.train.n, t.batch, stream(2))?;
        Ok(State {
            iteration: 0,
            optimiser: AdamW::new(&model.store, t.lr, t.weight_decay),
            params: model.store,
            rng: Pcg64::seed_from_u64(stream(3)),
            batcher: batcher.state(),
            curve: Vec::new(),
            window: [0.0; 4],
            ema: None,
            restarts: None,
            phase_restarts: Vec::new(),
            revived: Vec::new(),
            selected: None,
        })
    }

    /// The `train.phases` entry that iteration `it` belongs to (None without phases).
    pub fn phase_for(&self, it: u64) -> Option<usize> {
        let phases = &self.cfg.train.phases;
        phases.iter().rposition(|p| p.start <= it)
    }

    /// The iteration the current phase started at: the temperature schedule
    /// restarts there (Sec. III-C, "the temperature decay is reset").
    pub fn phase_start(&self) -> u64 {
        self.cfg.train.phases.get(self.phase).map_or(0, |p| p.start)
    }

    /// Training inputs of phase `k`: the trajectories that use only its skills,
    /// in the units (standardisation, velocity scale) of the whole training set.
    fn enter_phase(&mut self, k: usize) -> Result<()> {
        let phase = &self.cfg.train.phases[k];
        let g = self.data.true_skills;
        if let Some(&bad) = phase.skills.iter().find(|&&s| s >= g) {
            anyhow::bail!(
                "train.phases[{k}].skills: skill id {bad} does not exist; {} has ids 0..{}",
                self.data.name,
                g - 1
            );
        }
        let subset = self.data.filter_train(|gt| gt.uses_only(&phase.skills));
        anyhow::ensure!(
            !subset.train.is_empty(),
            "train.phases[{k}]: no training trajectory uses only skills {:?} \
             (the data need ground truth and such trajectories)",
            phase.skills
        );
        let (d, stdz, pre) = (&self.data, &self.stdz, self.cfg.model.preprocess);
        self.train = Inputs::new(&subset.train, d.steps, d.dim, stdz, Some(self.vel), pre).0;
        self.phase = k;
        Ok(())
    }

    /// How many true skills the current phase shows (None without phases).
    fn shown_skills(&self) -> Option<usize> {
        self.cfg
            .train
            .phases
            .get(self.phase)
            .map(|p| p.skills.len())
    }

    pub fn priors(&self) -> Priors {
        Priors::of(&self.cfg.train)
    }

    /// The test model's log-likelihood on the held-out training trajectories
    /// (`train.validation`); `None` without them.
    fn validation_ll(&mut self, state: &State) -> Option<f64> {
        let rows = self.validation.as_ref()?;
        self.model.store = state.test_params().clone();
        let w = self.model.tensors(&dfdx::prelude::Cpu::default());
        Some(evaluation::log_likelihood(
            &self.model,
            &w,
            rows,
            self.cfg.train.p_sigma,
            self.priors(),
        ))
    }

    /// Scores the test model with the parameters in `state`.
    pub fn evaluate(&mut self, state: &State) -> evaluation::Evaluation {
        self.model.cfg.t_eps = self.cfg.t_eps_at(state.iteration);
        self.model.store = state.test_params().clone();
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

    /// The test model's log-likelihood on a fixed spread of training trajectories:
    /// the unsupervised score that picks among restart candidates.
    fn restart_score(&mut self, state: &State) -> f64 {
        self.model.store = state.test_params().clone();
        let w = self.model.tensors(&dfdx::prelude::Cpu::default());
        let rows = self.train.spread(RESTART_SCORE_ROWS);
        evaluation::log_likelihood(
            &self.model,
            &w,
            &rows,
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
///
/// The one place that dispatches on `method`: SKID trains here, a peer
/// (`crate::peers`) fits and writes the same output files.
pub fn train(cfg: &RunConfig, opts: &RunOptions) -> Result<()> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    pool.install(|| match cfg.method {
        Method::Skid => {
            train_single_threaded(cfg, opts)?;
            if let Some(scores) = crate::apply::whole::score_run(cfg, opts.out_dir)? {
                outputs::add_whole(opts.out_dir, scores)?;
            }
            add_rest_aware(cfg, opts.out_dir)
        }
        Method::VelocityMinima | Method::ArHmm => run_peer(cfg, opts),
    })
}

/// Adds the rest-aware boundary score to a finished SKID run in `dir` whose
/// data know their rests (`crate::apply::rests`); other runs are left as they are.
pub fn add_rest_aware(cfg: &RunConfig, dir: &std::path::Path) -> Result<()> {
    if !crate::apply::rests::has_rests(cfg) {
        return Ok(());
    }
    let summary = outputs::read_summary(dir)?;
    if let Some(score) = crate::apply::rests::score_run(cfg, dir, summary.last.boundary_f1)? {
        outputs::add_rest_aware(dir, score)?;
    }
    // With `train.validation`: the selected model too, checked against its record.
    let (file, selected) = (outputs::SELECTED_PARAMS, summary.selected.as_ref());
    if let (true, Some(point)) = (dir.join(file).is_file(), selected) {
        let stored = point.boundary_f1;
        if let Some(score) = crate::apply::rests::score_params(cfg, dir, file, stored)? {
            outputs::add_selected_rest_aware(dir, score)?;
        }
    }
    Ok(())
}

/// A peer method: fit, segment and evaluate in one go (no checkpoints: a
/// peer job takes seconds), then the same outputs as a SKID run.
fn run_peer(cfg: &RunConfig, opts: &RunOptions) -> Result<()> {
    std::fs::create_dir_all(opts.out_dir)
        .with_context(|| format!("creating output folder {}", opts.out_dir.display()))?;
    let run = crate::peers::run(cfg)?;
    outputs::write_peer(opts.out_dir, cfg, &run)?;
    if let Some(score) = crate::evaluation::rest_aware(&run.eval.segmentations, &run.data) {
        outputs::add_rest_aware(opts.out_dir, score)?;
    }
    if let Some(recs) = crate::apply::whole::recordings_of(cfg)? {
        let scores = crate::apply::whole::score_recordings(
            &run.segmenter,
            &run.data,
            cfg.model.skills,
            &recs,
            opts.out_dir,
        )?;
        outputs::add_whole(opts.out_dir, scores)?;
    }
    if let Some(report) = opts.progress {
        report(Progress {
            iteration: cfg.train.iterations,
            total: cfg.train.iterations,
            test_ll: Some(run.eval.metrics.test_ll),
        });
    }
    Ok(())
}

/// Where progress is reported from: iterations already done before this phase, and the run's total.
#[derive(Clone, Copy)]
struct Phase {
    offset: u64,
    total: u64,
    checkpoints: bool,
}

fn train_single_threaded(cfg: &RunConfig, opts: &RunOptions) -> Result<()> {
    std::fs::create_dir_all(opts.out_dir)
        .with_context(|| format!("creating output folder {}", opts.out_dir.display()))?;
    let (mut setup, fresh) = Setup::new(cfg)?;
    let resumed = match opts.checkpoint_dir {
        Some(dir) => checkpoint::load(dir, cfg)?,
        None => None,
    };
    let t = &cfg.train;
    let r = t.restarts;
    let extra = r.extra_iterations() + r.phase_extra(t.phases.len().saturating_sub(1));
    let mut state = match resumed {
        Some(state) => state,
        None if r.is_off() => fresh,
        None => pick_restart(&mut setup, fresh, r.candidates, r.iterations, opts)?,
    };
    // A resumed run continues in the phase of its last finished iteration.
    if let Some(k) = setup.phase_for(state.iteration.saturating_sub(1)) {
        setup.enter_phase(k)?;
    }
    let phase = Phase {
        offset: extra,
        total: t.iterations + extra,
        checkpoints: true,
    };
    let last_eval = run_until(&mut setup, &mut state, t.iterations, opts, phase)?;
    let eval = last_eval.unwrap_or_else(|| setup.evaluate(&state));
    if !t.phases.is_empty() {
        outputs::write_phase(opts.out_dir, setup.phase, &setup, &eval)?;
    }
    outputs::write_all(opts.out_dir, &setup, &state, &eval)
}

/// The candidates of a restart, scored as they finish; the best is kept.
struct Contest {
    scores: Vec<f64>,
    best: Option<(f64, usize, State)>,
}

impl Contest {
    fn new(candidates: usize) -> Self {
        Self {
            scores: Vec::with_capacity(candidates),
            best: None,
        }
    }

    /// Scores candidate `c` by its test model on the scoring trajectories; a
    /// candidate whose likelihood is not a number ranks last.
    fn enter(&mut self, setup: &mut Setup, c: usize, state: State) {
        let score = Some(setup.restart_score(&state)).filter(|s| !s.is_nan());
        let score = score.unwrap_or(f64::NEG_INFINITY);
        self.scores.push(score);
        if self.best.as_ref().is_none_or(|(b, _, _)| score > *b) {
            self.best = Some((score, c, state));
        }
    }

    /// The kept candidate and the record, said on stderr after `what`.
    fn winner(self, what: &str) -> (State, RestartRecord) {
        let (_, chosen, state) = self.best.expect("at least one candidate");
        eprintln!(
            "{what}: candidate {chosen} of {} continues (scores {})",
            self.scores.len(),
            self.scores
                .iter()
                .map(|s| format!("{s:.1}"))
                .collect::<Vec<_>>()
                .join(", ")
        );
        let scores = self.scores;
        (state, RestartRecord { scores, chosen })
    }
}

/// Trains each restart candidate for `iterations` steps and returns the one
/// whose test model explains the scoring trajectories best (docs/model.md, "Restarts").
fn pick_restart(
    setup: &mut Setup,
    first: State,
    candidates: usize,
    iterations: u64,
    opts: &RunOptions,
) -> Result<State> {
    let total = setup.cfg.train.iterations + setup.cfg.train.restarts.extra_iterations();
    let mut contest = Contest::new(candidates);
    let mut next = Some(first);
    for c in 0..candidates as u64 {
        let mut state = match next.take() {
            Some(s) => s,
            None => setup.fresh_state(c)?,
        };
        let phase = Phase {
            offset: c * iterations,
            total,
            checkpoints: false,
        };
        run_until(setup, &mut state, iterations, opts, phase)
            .with_context(|| format!("restart candidate {c}"))?;
        contest.enter(setup, c as usize, state);
    }
    let (mut state, record) = contest.winner("restarts");
    state.restarts = Some(record);
    Ok(state)
}

/// `train.restarts.at_phases`: at the change to phase `k`, candidate 0 is
/// `state` as it is, candidate c >= 1 the same with its skill library drawn
/// afresh (its Adam moments and average reset), each with its own batches and
/// noise; each trains `restarts.iterations` steps on the new phase's data and
/// the one whose test model explains the new phase's scoring trajectories best
/// continues (docs/model.md, "Continuous learning").
fn restart_at_phase(
    setup: &mut Setup,
    state: State,
    k: usize,
    opts: &RunOptions,
    phase: Phase,
) -> Result<State> {
    let r = setup.cfg.train.restarts;
    let seed = setup.cfg.train.seed;
    let until = state.iteration + r.iterations;
    let mut contest = Contest::new(r.candidates);
    for c in 0..r.candidates {
        let mut cand = state.clone();
        if c > 0 {
            let stream = |s: u64| derive_seed(seed, 4096 + 64 * k as u64 + 4 * c as u64 + s);
            setup.model.store = std::mem::take(&mut cand.params);
            let drawn = setup
                .model
                .fresh_library(&mut Pcg64::seed_from_u64(stream(0)));
            cand.params = std::mem::take(&mut setup.model.store);
            for &i in &drawn {
                cand.optimiser.m[i].iter_mut().for_each(|v| *v = 0.0);
                cand.optimiser.v[i].iter_mut().for_each(|v| *v = 0.0);
                if let Some(avg) = &mut cand.ema {
                    avg.params[i] = cand.params.params[i].clone();
                }
            }
            cand.rng = Pcg64::seed_from_u64(stream(1));
            cand.batcher = Batcher::new(setup.train.n, setup.cfg.train.batch, stream(2))?.state();
        }
        let inner = Phase {
            checkpoints: false,
            ..phase
        };
        run_until(setup, &mut cand, until, opts, inner)
            .with_context(|| format!("phase {k} restart candidate {c}"))?;
        contest.enter(setup, c, cand);
    }
    let (mut kept, record) = contest.winner(&format!("phase {k} restarts"));
    kept.phase_restarts.push(record);
    Ok(kept)
}

/// The training loop from `state.iteration` to `until`: forward, backward,
/// update, and every `eval_every` iterations an evaluation appended to the curve.
fn run_until(
    setup: &mut Setup,
    state: &mut State,
    until: u64,
    opts: &RunOptions,
    phase: Phase,
) -> Result<Option<evaluation::Evaluation>> {
    let mut batcher = Batcher::restore(state.batcher.clone())?;
    let t = setup.cfg.train.clone();
    let dev = dfdx::prelude::Cpu::default();
    let mut last_eval = None;
    while state.iteration < until {
        stop_if_interrupted(setup, state, opts, phase)?;
        setup.model.cfg.t_eps = setup.cfg.t_eps_at(state.iteration);
        setup.model.cfg.soft_stop = setup.cfg.soft_stop_at(state.iteration);
        // Continuous learning: at a phase change, store the finished phase's
        // model and switch the training data.
        let change = setup
            .phase_for(state.iteration)
            .filter(|&k| k != setup.phase);
        if change.is_none()
            && revive::due(t.revive_every, state.iteration)
            && revive::in_time(t.revive_grace, t.iterations, state.iteration)
        {
            let revival = revive::revive_unused(setup, state, setup.phase, Some(state.iteration));
            state.revived.push(revival);
        }
        if t.reinit_inference > 0 && state.iteration == t.reinit_inference {
            let names = reinit::reinit_inference(setup, state);
            eprintln!(
                "iteration {}: inference network drawn afresh ({})",
                state.iteration,
                names.join(", ")
            );
        }
        if let Some(k) = change {
            let eval = setup.evaluate(state);
            outputs::write_phase(opts.out_dir, setup.phase, setup, &eval)?;
            setup.enter_phase(k)?;
            batcher = Batcher::new(setup.train.n, t.batch, derive_seed(t.seed, 1000 + k as u64))?;
            if t.revive_unused || revive::due(t.revive_every, state.iteration) {
                let revival = revive::revive_unused(setup, state, k, None);
                state.revived.push(revival);
            }
            if t.restarts.at_phases {
                state.batcher = batcher.state();
                *state = restart_at_phase(setup, state.clone(), k, opts, phase)?;
                batcher = Batcher::restore(state.batcher.clone())?;
                continue;
            }
        }
        // Forward, backward, update.
        let idx = batcher.next_batch().to_vec();
        setup.model.store = std::mem::take(&mut state.params);
        let terms = step::train_step(setup, state, &idx, &dev)
            .with_context(|| format!("training iteration {}", state.iteration + 1))?;
        state.params = std::mem::take(&mut setup.model.store);
        state.batcher = batcher.state();
        state.iteration += 1;
        state.update_average(t.ema);
        state.window[0] += terms.train_ll;
        state.window[1] += terms.kl_d;
        state.window[2] += terms.kl_s;
        state.window[3] += 1.0;

        // Evaluate and log.
        let mut test_ll = None;
        if state.iteration.is_multiple_of(t.eval_every) || state.iteration == t.iterations {
            let eval = setup.evaluate(state);
            guard::check(Term::TestLl, eval.metrics.test_ll, state.iteration)
                .with_context(|| format!("evaluation after iteration {}", state.iteration))?;
            test_ll = Some(eval.metrics.test_ll);
            let mut row = CurveRow::new(
                state.iteration,
                &state.window,
                terms.temperature,
                &eval.metrics,
            );
            row.shown_skills = setup.shown_skills();
            row.validation_ll = setup.validation_ll(state);
            state.curve.push(row);
            state.keep_if_selected();
            state.window = [0.0; 4];
            // The curve so far, for anyone watching a long run; rewritten at the end.
            outputs::write_atomic(
                &opts.out_dir.join("curve.csv"),
                outputs::curve_csv(&state.curve).as_bytes(),
            )?;
            last_eval = Some(eval);
        }

        // Checkpoint.
        if let (Some(dir), true) = (opts.checkpoint_dir, phase.checkpoints) {
            if opts.checkpoint_every > 0
                && state.iteration.is_multiple_of(opts.checkpoint_every)
                && state.iteration < t.iterations
            {
                checkpoint::save(dir, &setup.cfg, state)?;
            }
        }
        if let Some(report) = opts.progress {
            report(Progress {
                iteration: phase.offset + state.iteration,
                total: phase.total,
                test_ll,
            });
        }
    }
    Ok(last_eval)
}

/// Between two iterations: if a stop signal arrived, writes a checkpoint of
/// `state` (where this part of the run keeps them) and fails with [`Interrupted`].
fn stop_if_interrupted(
    setup: &Setup,
    state: &State,
    opts: &RunOptions,
    phase: Phase,
) -> Result<()> {
    let Some(signal) = interrupt::requested() else {
        return Ok(());
    };
    let kept = match (opts.checkpoint_dir, phase.checkpoints) {
        (Some(dir), true) => {
            checkpoint::save(dir, &setup.cfg, state)?;
            state.iteration
        }
        // Restart candidates keep no checkpoints: the run starts them again.
        _ => 0,
    };
    Err(Interrupted {
        signal,
        iteration: kept,
    }
    .into())
}

/// The metrics of the curve row with the highest test log-likelihood, and of the last one.
pub fn best_and_final(curve: &[CurveRow]) -> Option<(&CurveRow, &CurveRow)> {
    let best = curve.iter().fold(None::<&CurveRow>, |b, r| match b {
        Some(b) if b.test_ll >= r.test_ll => Some(b),
        _ => Some(r),
    })?;
    Some((best, curve.last()?))
}

/// With `train.validation`: the curve row whose validation log-likelihood is
/// highest (the first of equal ones; a NaN is never chosen).
pub fn selected(curve: &[CurveRow]) -> Option<&CurveRow> {
    selected_index(curve).map(|i| &curve[i])
}

fn selected_index(curve: &[CurveRow]) -> Option<usize> {
    curve
        .iter()
        .enumerate()
        .filter(|(_, r)| r.validation_ll.is_some_and(|v| !v.is_nan()))
        .fold(None::<(usize, &CurveRow)>, |b, (i, r)| match b {
            Some(b) if b.1.validation_ll >= r.validation_ll => Some(b),
            _ => Some((i, r)),
        })
        .map(|(i, _)| i)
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
            shown_skills: None,
            validation_ll: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn without_rows_drops_exactly_the_given_indices() {
        assert_eq!(without_rows(&[10, 11, 12, 13, 14], &[0, 2, 4]), [11, 13]);
        assert_eq!(without_rows(&[10, 11], &[]), [10, 11]);
    }

    /// With `train.validation` and `train.phases`, no held-out trajectory is
    /// among the training trajectories of any phase (each phase rebuilds
    /// `train` from the data set).
    #[test]
    fn held_out_trajectories_train_in_no_phase() {
        let mut j = serde_json::to_value(RunConfig::preset("synthetic-1d").unwrap()).unwrap();
        j["data"]["source"]["train_per_count"] = 30.into();
        j["data"]["source"]["test_per_count"] = 2.into();
        j["train"]["validation"] = 20.into();
        j["train"]["phases"] = serde_json::json!([
            {"start": 0, "skills": [0, 2]},
            {"start": 8, "skills": [0, 1, 2, 3, 4, 5]}
        ]);
        let cfg: RunConfig = serde_json::from_value(j).unwrap();
        let (mut setup, _) = Setup::new(&cfg).unwrap();
        let held = setup.validation.clone().unwrap();
        let row = |x: &Inputs, i: usize| x.gather(&[i]).0;
        let held_rows: Vec<Vec<f32>> = (0..held.n).map(|i| row(&held, i)).collect();
        for k in 0..2 {
            setup.enter_phase(k).unwrap();
            let n = setup.train.n;
            assert!(n > 0, "phase {k} trains on something");
            for i in 0..n {
                assert!(
                    !held_rows.contains(&row(&setup.train, i)),
                    "phase {k}: training row {i} is a held-out trajectory"
                );
            }
        }
        // The last phase shows every skill: all but the held-out trajectories.
        let all = data::generate(&cfg.data).unwrap().train.len();
        assert_eq!(setup.train.n, all - held.n);
    }
}
