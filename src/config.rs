//! Run configuration: data set, model sizes and training hyperparameters.
//!
//! Defaults are the paper's Table I (`table:params`), per data set. A config
//! file (`--config FILE`, or a harness spec) states only what it changes; every
//! struct denies unknown fields so a typo is an error, not a silent default.
//! [`RunConfig::validate`] rejects impossible values before any work starts.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::data::DataConfig;

/// A (start, end, iterations) schedule of the paper's Table I, e.g. `C_d = (0, 1, 30k)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Schedule {
    pub start: f64,
    pub end: f64,
    pub iterations: u64,
}

impl Schedule {
    pub const fn new(start: f64, end: f64, iterations: u64) -> Self {
        Self {
            start,
            end,
            iterations,
        }
    }

    /// Linear ramp from `start` to `end` over `iterations`, then flat (capacities C_d, C_s).
    pub fn linear(&self, it: u64) -> f64 {
        let f = progress(it, self.iterations);
        self.start + (self.end - self.start) * f
    }

    /// Cosine decay from `start` to `end` over `iterations`, then flat (temperature omega).
    pub fn cosine(&self, it: u64) -> f64 {
        let f = progress(it, self.iterations);
        self.end + (self.start - self.end) * 0.5 * (1.0 + (std::f64::consts::PI * f).cos())
    }
}

fn progress(it: u64, iterations: u64) -> f64 {
    if iterations == 0 {
        1.0
    } else {
        (it as f64 / iterations as f64).min(1.0)
    }
}

/// Model sizes (paper Sec. II-A and III-A). All are run-time values: one binary serves every S.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ModelConfig {
    /// RNN size H of the inference network.
    pub hidden: usize,
    /// Width of the output layer between the RNN and (mu, log sigma) of z_d ("linear size").
    pub linear: usize,
    /// N_max: maximum number of segmentation iterations.
    pub n_max: usize,
    /// S: size of the skill library (latent dimension of z_s).
    pub skills: usize,
    /// L: steps of each extracted sub-trajectory.
    pub sub_steps: usize,
    /// Encoder hidden widths of the skill VAE; the decoder mirrors them ([30, 15] in the paper).
    pub vae_hidden: Vec<usize>,
    /// t_eps: iterations stop once the explained fraction c reaches this threshold.
    pub t_eps: f64,
    /// Where the conditioning layer acts. Left out of the serialised config
    /// while it is the paper's reading, so job ids stay as they were.
    #[serde(skip_serializing_if = "Conditioning::is_paper")]
    pub conditioning: Conditioning,
    /// How z_s is drawn in training. Left out of the serialised config while
    /// it is the paper's reading (`relaxed`), so job ids stay as they were.
    #[serde(skip_serializing_if = "SkillSample::is_paper")]
    pub skill_sample: SkillSample,
    /// The RNN's preprocessing p(tau) (Sec. II-A). Left out of the serialised
    /// config while it is the paper's choice (`mean-velocity`), so job ids stay.
    #[serde(skip_serializing_if = "Preprocess::is_paper")]
    pub preprocess: Preprocess,
    /// Soft stop (not the paper's): in training, iteration n's terms (canvas
    /// insert, VAE term, KL_d) are weighted by `sigmoid((t_eps − c_{n−1}) / tau)`
    /// with this tau instead of the 0/1 mask `c_{n−1} < t_eps`, so the number
    /// of segments gets a gradient. 0 (the default, left out of the serialised
    /// config): the paper's hard stop. Evaluation always stops hard.
    /// docs/model.md, "Soft stop".
    #[serde(skip_serializing_if = "is_zero")]
    pub soft_stop: f64,
    /// Posterior search in every evaluation (not the paper's): the test
    /// model keeps, per trajectory, the best-fitting (least squared error
    /// canvas) of its segmentation with z_d at the mean of q(z_d) and this
    /// many more with z_d drawn from q(z_d); no label is read
    /// (`evaluation::segment_all_search`). 0 (the default, left out of the
    /// serialised config): the paper's test model, z_d at its mean.
    /// docs/model.md, "Posterior search".
    #[serde(skip_serializing_if = "is_zero_draws")]
    pub search: usize,
    /// Price per segment of the posterior search (not the paper's): the
    /// search keeps the candidate with the highest log p(tau | z) − lambda N
    /// (N its segments) instead of the highest log p(tau | z), the geometric
    /// prior that `train.segment_cost` puts on the count in training. 0 (the
    /// default, left out of the serialised config): the best fit alone.
    /// docs/model.md, "Posterior search".
    #[serde(skip_serializing_if = "is_zero")]
    pub search_cost: f64,
}

fn is_zero_draws(v: &usize) -> bool {
    *v == 0
}

/// The preprocessing p(tau) of the inference RNN's input (paper Sec. II-A: "we
/// tested with p as the identity function and p outputting the mean velocity of
/// tau over all dimensions for each timestep. The mean velocity performed
/// slightly better and was used in all evaluations"). docs/model.md,
/// "Preprocessing p(tau)", has when the identity is worth trying.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Preprocess {
    /// The paper's evaluations: the mean absolute velocity over the D
    /// dimensions, T values per trajectory, standardised with one scalar.
    #[default]
    MeanVelocity,
    /// The paper's other option: the standardised trajectory itself, T·D
    /// values, so the RNN sees every dimension (not only the speed).
    Identity,
}

impl Preprocess {
    pub fn is_paper(&self) -> bool {
        *self == Self::MeanVelocity
    }

    /// Values of p(tau) per trajectory of `steps` × `dim`.
    pub fn width(self, steps: usize, dim: usize) -> usize {
        match self {
            Self::MeanVelocity => steps,
            Self::Identity => steps * dim,
        }
    }
}

/// How a training pass draws the skill z_s (paper Sec. II-A: Gumbel-softmax).
/// docs/model.md, "Straight-through skills", has the reason and the runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SkillSample {
    /// The paper: the relaxed Gumbel-softmax sample at temperature omega, so
    /// the decoder may read a mixture of skills (the paper's "Limitations").
    #[default]
    Relaxed,
    /// The one-hot of the relaxed sample's argmax in the forward pass, the
    /// relaxed sample's gradient in the backward pass (straight-through
    /// Gumbel-softmax, Jang et al. 2017): the decoder reads one skill, as the
    /// test model does. Not the paper's.
    StraightThrough,
}

impl SkillSample {
    pub fn is_paper(&self) -> bool {
        *self == Self::Relaxed
    }
}

/// Where the conditioning layer W (S × S, no bias) acts on z_s^{n-1}.
/// docs/model.md, "Conditional prior", has the reasons and the runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Conditioning {
    /// Sec. II-B as written: `z_s^{n-1} W` is added to the encoder's logits.
    #[default]
    Encoder,
    /// As `encoder`, and W is also fitted as the conditional prior of `prior`.
    EncoderAndPrior,
    /// W is only the conditional prior p(z_s^n | z_s^{n-1}) = softmax(z_s^{n-1} W)
    /// of Eq. (1), fitted by maximum likelihood to the posterior's skill
    /// transitions; the encoder reads the segment alone. Not the paper's text.
    Prior,
}

impl Conditioning {
    pub fn is_paper(&self) -> bool {
        *self == Self::Encoder
    }

    /// Whether `z_s^{n-1} W` is added to the encoder's logits.
    pub fn in_encoder(self) -> bool {
        self != Self::Prior
    }

    /// Whether W is fitted as the conditional prior.
    pub fn as_prior(self) -> bool {
        self != Self::Encoder
    }
}

impl Default for ModelConfig {
    fn default() -> Self {
        Self {
            hidden: 64,
            linear: 16,
            n_max: 3,
            skills: 6,
            sub_steps: 50,
            vae_hidden: vec![30, 15],
            t_eps: 0.85,
            conditioning: Conditioning::Encoder,
            skill_sample: SkillSample::Relaxed,
            preprocess: Preprocess::MeanVelocity,
            soft_stop: 0.0,
            search: 0,
            search_cost: 0.0,
        }
    }
}

/// Objective and optimiser hyperparameters (Eq. elbo_capacities, Sec. III-A).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainConfig {
    pub iterations: u64,
    /// Mini-batch size B.
    pub batch: usize,
    /// K importance samples per trajectory (IWAE).
    pub k_samples: usize,
    /// alpha: AdamW learning rate.
    pub lr: f64,
    /// lambda: decoupled weight decay.
    pub weight_decay: f64,
    pub c_d: Schedule,
    pub c_s: Schedule,
    pub gamma_d: f64,
    pub gamma_s: f64,
    /// omega: Gumbel-softmax temperature, cosine schedule.
    pub temperature: Schedule,
    /// mu_d, sigma_d: Gaussian prior of the duration latent before the sigmoid.
    pub mu_d: f64,
    pub sigma_d: f64,
    /// Likelihood std of the skill VAE on each extracted sub-trajectory.
    pub vae_sigma: f64,
    /// Likelihood std p_theta sigma of the full reconstructed trajectory.
    pub p_sigma: f64,
    /// Global gradient-norm clip; 0 disables it.
    pub grad_clip: f64,
    /// Evaluate on the test set every this many iterations.
    pub eval_every: u64,
    /// Run seed: parameter init, batching and latent noise. The data have their own seed.
    pub seed: u64,
    /// Decay of the exponential moving average of the parameters that the test
    /// model uses (Polyak averaging); 0 evaluates the raw parameters. Not in
    /// the paper: docs/model.md, "Averaged test model".
    #[serde(skip_serializing_if = "is_zero")]
    pub ema: f64,
    /// Restarts: train several initialisations briefly and keep the one the
    /// held-out likelihood prefers. Not in the paper: docs/model.md, "Restarts".
    /// Left out of the serialised config while off, so configs that do not
    /// use it keep their job ids.
    #[serde(skip_serializing_if = "Restarts::is_off")]
    pub restarts: Restarts,
    /// A data schedule for continuous learning (Sec. III-C); empty = all data
    /// from the start. Left out of the serialised config while empty.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub phases: Vec<DataPhase>,
    /// Model selection without labels (issue 19, "overfitting"): this many
    /// training trajectories, spread evenly, are held out of the gradient
    /// steps; every evaluation also scores the test model's log-likelihood on
    /// them (`validation_ll` in curve.csv), and the run reports the evaluation
    /// where it was highest as `selected` beside `final`. Never the test set.
    /// 0 (off) is left out of the serialised config. Not in the paper:
    /// docs/model.md, "Selected model".
    #[serde(skip_serializing_if = "is_zero_count")]
    pub validation: usize,
    /// How the duration KL of the iterations of one trajectory enters the
    /// capacity term `gamma_d |KL_d − C_d|` (issue 19): `sum` (the stored
    /// runs' reading, the KL of the joint z_d) or `per-segment` (its mean over
    /// the trajectory's active iterations, the reading under which Table I's
    /// capacities are of the size of the KL). Left out of the serialised
    /// config while `sum`. docs/model.md, "KL_d per segment".
    #[serde(skip_serializing_if = "KlD::is_paper")]
    pub kl_d: KlD,
    /// Which reconstruction terms the IWAE's log-mean-exp over the K samples
    /// weighs (issue 19): `joint` (the stored runs: canvas and skill-library
    /// terms together, so the library's per-segment term sets the importance
    /// weights) or `canvas` (Eq. elbo_capacities' E[log p(tau|z)] alone, the
    /// library term averaged over the samples beside it). Left out of the
    /// serialised config while `joint`. docs/model.md, "IWAE on the canvas".
    #[serde(skip_serializing_if = "Iwae::is_paper")]
    pub iwae: Iwae,
    /// Continuous learning (issue 19, question 5): at each change of
    /// `train.phases`, every library slot that the test model gives to fewer
    /// than `revive_below` (1 %) of the segments of the new phase's training trajectories
    /// becomes a copy of the slot whose segments are reconstructed worst, so
    /// the two can split what that slot covers. Left out of the serialised
    /// config while off. Not in the paper: docs/model.md, "Reviving unused skills".
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub revive_unused: bool,
    /// Every this many iterations (0: never), the same revival as
    /// `revive_unused` on the current training data, phases or not: a slot
    /// that falls out of use late in a phase (continuous learning's phase 3)
    /// or was never used (teaching's dead slots) is given a copy of the
    /// worst-fitting skill. Left out of the serialised config while 0. Not in
    /// the paper: docs/model.md, "Reviving unused skills".
    #[serde(skip_serializing_if = "is_zero_iterations")]
    pub revive_every: u64,
    /// A slot given fewer than this share of the segments counts as unused by
    /// `revive_unused` and `revive_every` (default 0.01). Left out of the
    /// serialised config at the default. docs/model.md, "Reviving unused skills".
    #[serde(skip_serializing_if = "is_default_revive_below")]
    pub revive_below: f64,
    /// With `revive_unused` or `revive_every`: also revive the *used* slot
    /// that costs least, if redrawing each of its segments with the best other
    /// skill would add less than this share to the squared error of all
    /// segments (0, the default, is off; one such slot per check). A piece of
    /// a move that draws a few segments holds a slot a criterion of use cannot
    /// free. Left out of the serialised config while 0. docs/model.md,
    /// "Reviving unused skills".
    #[serde(skip_serializing_if = "is_zero_share")]
    pub revive_redundant: f64,
    /// With `revive_every`: the iterations a copy is given to split what its
    /// source held. For this long after a `revive_every` check copies slot
    /// `from` into `to`, neither is freed by a later check, and no check runs
    /// in the last this many iterations of training (issue 19, teaching: at
    /// a warm Gumbel temperature a copy and its source are still alike 1,000
    /// iterations on, so the next check frees one of them again, and copies
    /// made at the last checks end the run as duplicates, i.e. missed
    /// skills). 0 (the default, left out of the serialised config): off.
    /// It made teaching worse (more skills missed), so no spec but its probe
    /// sets it. Not in the paper: docs/model.md, "Reviving unused skills".
    #[serde(skip_serializing_if = "is_zero_iterations")]
    pub revive_grace: u64,
    /// With `revive_unused` or `revive_every`: the logit gap by which each
    /// revived copy is tilted toward the far half of its source's segments
    /// (2-means of their windows; the encoder's last layer gains a direction
    /// that is +gap there and −gap at the near half), so the copy and its
    /// source part at once instead of by the Gumbel noise alone (issue 19,
    /// teaching: a copy still like its source 1,000 iterations on is freed
    /// again). 0 (the default, left out of the serialised config): an exact
    /// copy. Not in the paper: docs/model.md, "Directed splits".
    #[serde(skip_serializing_if = "is_zero_share")]
    pub revive_split: f64,
    /// At this iteration (0: never), the inference network (the RNN and its
    /// output layers, `rnn.*` and `out.*`) is drawn afresh while the skill
    /// library and the conditioning keep what they learned: does a
    /// segmentation learned while the library was poor stay in a local
    /// optimum once the library is good (issue 19, teaching)? Left out of the
    /// serialised config while 0. Not in the paper: docs/model.md,
    /// "Re-initialising the inference network".
    #[serde(skip_serializing_if = "is_zero_iterations")]
    pub reinit_inference: u64,
    /// From iteration `from` on (0: never), the stop threshold t_eps is
    /// `t_eps` instead of `model.t_eps`, in training and in every evaluation
    /// after it (issue 19, teaching: the hard stop gives the segment count no
    /// gradient; a threshold raised once the library has learned whole moves
    /// lets a trajectory gain a segment across a narrower empty tail). Left
    /// out of the serialised config while off. Not in the paper:
    /// docs/model.md, "Raising t_eps late".
    #[serde(skip_serializing_if = "TEpsLate::is_off")]
    pub t_eps_late: TEpsLate,
    /// A prior on the segment count, p(N) ∝ exp(−lambda N): lambda nats per
    /// expected segment beyond the first (the soft stop's weights summed),
    /// added to the loss. Needs `model.soft_stop` (with the hard stop the count
    /// has no gradient). 0 (the default, left out of the serialised config):
    /// none, as in the paper. docs/model.md, "Soft stop".
    #[serde(skip_serializing_if = "is_zero")]
    pub segment_cost: f64,
    /// The soft stop's tau narrowed to 0 in training: `model.soft_stop` until
    /// iteration `from`, then linearly to 0 at `until`, and from there the
    /// paper's hard stop, so training ends on the rule evaluation uses (issue
    /// 19, teaching: single moves kept at c_1 just below t_eps counted half a
    /// segment in training and a whole one in the hard test). Left out of the
    /// serialised config while off. Not in the paper: docs/model.md, "Soft stop".
    #[serde(skip_serializing_if = "SoftStopAnneal::is_off")]
    pub soft_stop_anneal: SoftStopAnneal,
}

/// `train.soft_stop_anneal`: where the soft stop's tau falls to 0.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SoftStopAnneal {
    /// The last iteration at the full `model.soft_stop`.
    pub from: u64,
    /// The first iteration with the hard stop (0: off).
    pub until: u64,
}

impl SoftStopAnneal {
    fn is_off(&self) -> bool {
        self.until == 0
    }

    /// tau after `it` iterations, from `tau` at `from` linearly to 0 at `until`.
    pub fn tau_at(&self, tau: f64, it: u64) -> f64 {
        if self.is_off() || it <= self.from {
            tau
        } else if it >= self.until {
            0.0
        } else {
            tau * (self.until - it) as f64 / (self.until - self.from) as f64
        }
    }
}

/// `train.t_eps_late`: the stop threshold from one iteration on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TEpsLate {
    /// The first iteration with the new threshold (0: off).
    pub from: u64,
    /// The threshold from then on, in (0, 1].
    pub t_eps: f64,
}

impl TEpsLate {
    fn is_off(&self) -> bool {
        self.from == 0
    }
}

fn is_zero_share(v: &f64) -> bool {
    *v == 0.0
}

/// The terms inside the IWAE bound (`train.iwae`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Iwae {
    /// log-mean-exp_k (log p(tau | z_k) + Σ_n log p(tau_bar_n | z_s,k^n)).
    #[default]
    Joint,
    /// log-mean-exp_k log p(tau | z_k) + mean_k Σ_n log p(tau_bar_n | z_s,k^n).
    Canvas,
}

impl Iwae {
    pub fn is_paper(&self) -> bool {
        *self == Self::Joint
    }
}

/// The reduction of KL(q(z_d^n) || p(z_d)) over a trajectory's active
/// iterations n in the capacity term (`train.kl_d`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum KlD {
    /// Σ_n KL_n: the KL of all of a trajectory's durations together.
    #[default]
    Sum,
    /// (1/N) Σ_n KL_n over the N active iterations: one duration's KL.
    PerSegment,
}

impl KlD {
    pub fn is_paper(&self) -> bool {
        *self == Self::Sum
    }
}

/// One phase of a data schedule (continuous learning, Sec. III-C): from
/// iteration `start` on, training batches come only from trajectories whose
/// every segment is one of `skills` (ground-truth skill ids, goal a to goal b
/// has id a·(G−1) + b − [b > a]), and the Gumbel temperature schedule restarts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DataPhase {
    pub start: u64,
    pub skills: Vec<usize>,
}

/// `candidates` initialisations, each trained `iterations` steps; the one with
/// the highest test-model log-likelihood on a spread of training trajectories
/// continues. One candidate means no restarts.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Restarts {
    pub candidates: usize,
    pub iterations: u64,
    /// Also at every phase change of `train.phases` (issue 19, continuous
    /// learning): candidate 0 continues as it is, candidate c >= 1 with its
    /// skill library (encoder, decoder, conditioning layer) drawn afresh; each
    /// trains `iterations` steps on the new phase's data, scored on the new
    /// phase's training trajectories. Not in the paper; left out of the
    /// serialised config while off. docs/model.md, "Continuous learning".
    #[serde(skip_serializing_if = "is_false")]
    pub at_phases: bool,
}

impl Default for Restarts {
    fn default() -> Self {
        Self {
            candidates: 1,
            iterations: 1000,
            at_phases: false,
        }
    }
}

fn is_false(v: &bool) -> bool {
    !*v
}

impl Restarts {
    pub fn is_off(&self) -> bool {
        self.candidates <= 1
    }

    /// Iterations trained by the candidates that are dropped at the start
    /// (at each phase change too, see [`Restarts::at_phases`]: [`Restarts::phase_extra`]).
    pub fn extra_iterations(&self) -> u64 {
        self.candidates.saturating_sub(1) as u64 * self.iterations
    }

    /// Iterations of the dropped candidates over `phase_changes` phase changes.
    pub fn phase_extra(&self, phase_changes: usize) -> u64 {
        if self.at_phases {
            self.extra_iterations() * phase_changes as u64
        } else {
            0
        }
    }
}

/// `train.soft_stop_anneal` narrows a soft stop that is on, and ends in the run.
fn validate_soft_stop_anneal(t: &TrainConfig, soft_stop: f64) -> Result<(), ConfigError> {
    let a = t.soft_stop_anneal;
    if a.is_off() && a.from == 0 {
        return Ok(());
    }
    if soft_stop == 0.0 {
        return Err(bad(
            "train.soft_stop_anneal",
            format!("{{from: {}, until: {}}}", a.from, a.until),
            "narrows the soft stop, which is off: set model.soft_stop > 0 (e.g. 0.05) or leave soft_stop_anneal out",
        ));
    }
    if !(a.from < a.until && a.until <= t.iterations) {
        return Err(bad(
            "train.soft_stop_anneal.until",
            a.until,
            "give from < until <= train.iterations (tau falls to 0 between them), e.g. {from: 20000, until: 27000}",
        ));
    }
    Ok(())
}

/// `train.t_eps_late` acts before the end of the run, with a threshold in (0, 1].
fn validate_t_eps_late(t: &TrainConfig) -> Result<(), ConfigError> {
    let late = t.t_eps_late;
    if late.from == 0 && late.t_eps != 0.0 {
        return Err(bad(
            "train.t_eps_late.from",
            late.from,
            "t_eps_late acts from this iteration: give one before train.iterations, or leave t_eps_late out",
        ));
    }
    if late.from == 0 {
        return Ok(());
    }
    if late.from >= t.iterations {
        return Err(bad(
            "train.t_eps_late.from",
            late.from,
            "is not before the end of train.iterations, so it never acts: give an earlier iteration",
        ));
    }
    if !(late.t_eps > 0.0 && late.t_eps <= 1.0) {
        return Err(bad(
            "train.t_eps_late.t_eps",
            late.t_eps,
            "t_eps must lie in (0, 1], e.g. 0.95",
        ));
    }
    Ok(())
}

/// Phases start at 0, in increasing order, before the end of training, each
/// with at least one skill; restart candidates stay inside the first phase.
fn validate_phases(t: &TrainConfig) -> Result<(), ConfigError> {
    if !(t.revive_below > 0.0 && t.revive_below < 1.0) {
        return Err(bad(
            "train.revive_below",
            t.revive_below,
            "is a share of the segments: give a number in (0, 1), e.g. 0.01 (the default)",
        ));
    }
    if !(0.0..1.0).contains(&t.revive_redundant) {
        return Err(bad(
            "train.revive_redundant",
            t.revive_redundant,
            "is a share of the squared error: give a number in [0, 1), e.g. 0.02, or 0 (off)",
        ));
    }
    if t.revive_redundant > 0.0 && !t.revive_unused && t.revive_every == 0 {
        return Err(bad(
            "train.revive_redundant",
            t.revive_redundant,
            "acts only at revival checks: set train.revive_every (or revive_unused with phases), or 0 (off)",
        ));
    }
    if t.reinit_inference >= t.iterations {
        return Err(bad(
            "train.reinit_inference",
            t.reinit_inference,
            "is not before the end of train.iterations, so it never acts: give an earlier iteration, or 0 (off)",
        ));
    }
    validate_t_eps_late(t)?;
    if t.revive_grace > 0 && t.revive_every == 0 {
        return Err(bad(
            "train.revive_grace",
            t.revive_grace,
            "acts only at train.revive_every checks: set revive_every, or 0 (off)",
        ));
    }
    if !(0.0..=20.0).contains(&t.revive_split) {
        return Err(bad(
            "train.revive_split",
            t.revive_split,
            "is a logit gap: give a number in [0, 20], e.g. 2, or 0 (off)",
        ));
    }
    if t.revive_split > 0.0 && !t.revive_unused && t.revive_every == 0 {
        return Err(bad(
            "train.revive_split",
            t.revive_split,
            "acts only at revival checks: set train.revive_every (or revive_unused with phases), or 0 (off)",
        ));
    }
    if t.revive_grace >= t.iterations {
        return Err(bad(
            "train.revive_grace",
            t.revive_grace,
            "leaves no iteration for a revival check: give fewer iterations than train.iterations, or 0 (off)",
        ));
    }
    if t.revive_every > t.iterations {
        return Err(bad(
            "train.revive_every",
            t.revive_every,
            "is longer than train.iterations, so it never acts: give fewer iterations, or 0 (off)",
        ));
    }
    if t.revive_unused && t.phases.len() < 2 {
        return Err(bad(
            "train.revive_unused",
            true,
            "acts at a change of train.phases: give at least two phases, or leave it out",
        ));
    }
    let Some(first) = t.phases.first() else {
        return Ok(());
    };
    let starts: Vec<u64> = t.phases.iter().map(|p| p.start).collect();
    if first.start != 0
        || starts.windows(2).any(|w| w[0] >= w[1])
        || starts.last().is_some_and(|&s| s >= t.iterations)
    {
        return Err(bad(
            "train.phases",
            format!("starts {starts:?}"),
            "the first phase starts at 0, later ones in increasing order before train.iterations",
        ));
    }
    if let Some(i) = t.phases.iter().position(|p| p.skills.is_empty()) {
        return Err(bad(
            &format!("train.phases[{i}].skills"),
            "[]",
            "list the skill ids this phase shows",
        ));
    }
    if t.restarts.at_phases {
        let ends = starts.iter().skip(2).copied().chain([t.iterations]);
        let short = starts
            .iter()
            .skip(1)
            .zip(ends)
            .find(|(s, e)| e - *s < t.restarts.iterations);
        if t.restarts.is_off() || short.is_some() {
            return Err(bad(
                "train.restarts.at_phases",
                true,
                "needs candidates >= 2 and every later phase at least train.restarts.iterations long",
            ));
        }
    }
    let first_end = starts.get(1).copied().unwrap_or(t.iterations);
    if !t.restarts.is_off() && t.restarts.iterations > first_end {
        return Err(bad(
            "train.restarts.iterations",
            t.restarts.iterations,
            "restart candidates must finish within the first phase",
        ));
    }
    Ok(())
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

fn is_zero_count(v: &usize) -> bool {
    *v == 0
}

fn is_zero_iterations(v: &u64) -> bool {
    *v == 0
}

/// `train.revive_below`'s default: under 1 % of the segments.
pub const REVIVE_BELOW: f64 = 0.01;

fn is_default_revive_below(v: &f64) -> bool {
    *v == REVIVE_BELOW
}

impl Default for TrainConfig {
    fn default() -> Self {
        Self {
            iterations: 30_000,
            batch: 64,
            k_samples: 20,
            lr: 1e-3,
            weight_decay: 5e-2,
            c_d: Schedule::new(0.0, 1.0, 30_000),
            c_s: Schedule::new(0.0, 1.0, 30_000),
            gamma_d: 5.0,
            gamma_s: 5.0,
            temperature: Schedule::new(1.0, 0.2, 30_000),
            mu_d: 0.0,
            sigma_d: 1.0,
            vae_sigma: 0.02,
            p_sigma: 0.1,
            grad_clip: 0.0,
            eval_every: 500,
            seed: 0,
            ema: 0.0,
            restarts: Restarts::default(),
            phases: Vec::new(),
            validation: 0,
            kl_d: KlD::Sum,
            iwae: Iwae::Joint,
            revive_unused: false,
            revive_every: 0,
            revive_below: REVIVE_BELOW,
            revive_redundant: 0.0,
            revive_grace: 0,
            revive_split: 0.0,
            reinit_inference: 0,
            t_eps_late: TEpsLate::default(),
            soft_stop_anneal: SoftStopAnneal::default(),
            segment_cost: 0.0,
        }
    }
}

/// Which method turns the data set into segments and skill labels: SKID, or
/// one of the classical peers of `crate::peers` (docs/peers.md).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// The paper's model, trained by `crate::training`.
    #[default]
    Skid,
    /// Boundaries at minima of smoothed speed, k-means labels.
    VelocityMinima,
    /// A sticky AR(1) hidden Markov model fit by EM, Viterbi labels.
    ArHmm,
}

impl Method {
    pub fn is_skid(&self) -> bool {
        *self == Self::Skid
    }
}

/// Parameters of the peer methods; docs/peers.md gives the reason for each default.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PeersConfig {
    pub velocity_minima: VelocityMinimaConfig,
    pub ar_hmm: ArHmmConfig,
}

impl PeersConfig {
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }
}

/// `method: velocity-minima` (docs/peers.md, "Velocity minima").
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct VelocityMinimaConfig {
    /// Standard deviation in steps of the Gaussian kernel that smooths the velocity.
    pub smoothing: f64,
    /// Shortest segment in steps: minima closer than this to a trajectory end
    /// or to a more prominent kept minimum are dropped.
    pub min_segment: usize,
    /// A minimum is kept if its prominence is at least this fraction of the
    /// trajectory's range of smoothed speed.
    pub prominence: f64,
    /// k-means restarts (k-means++ initialisations); the lowest inertia is kept.
    pub restarts: usize,
    /// Training trajectories (spread over the set) whose segments k-means fits.
    pub fit_trajectories: usize,
}

impl Default for VelocityMinimaConfig {
    fn default() -> Self {
        Self {
            smoothing: 5.0,
            min_segment: 15,
            prominence: 0.2,
            restarts: 10,
            fit_trajectories: 1000,
        }
    }
}

/// `method: ar-hmm` (docs/peers.md, "Sticky AR-HMM").
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ArHmmConfig {
    /// Self-transition bonus: a prior count added to each diagonal entry of the
    /// transition counts in the M-step (Fox et al.'s sticky kappa).
    pub kappa: f64,
    /// EM restarts; the highest training log-likelihood is kept.
    pub restarts: usize,
    /// Most EM iterations of one restart.
    pub iterations: usize,
    /// EM stops when the log-likelihood per step improves by less than this.
    pub tolerance: f64,
    /// Training trajectories (spread over the set) that EM fits.
    pub fit_trajectories: usize,
    /// Shortest segment in steps: shorter Viterbi runs join a neighbour.
    pub min_segment: usize,
}

impl Default for ArHmmConfig {
    fn default() -> Self {
        Self {
            kappa: 200.0,
            restarts: 5,
            iterations: 100,
            tolerance: 1e-5,
            fit_trajectories: 300,
            min_segment: 15,
        }
    }
}

/// Everything one training run needs; a run is a pure function of this value.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunConfig {
    /// Left out of the serialised config while it is SKID, so job ids stay as they were.
    #[serde(default, skip_serializing_if = "Method::is_skid")]
    pub method: Method,
    pub data: DataConfig,
    #[serde(default)]
    pub model: ModelConfig,
    #[serde(default)]
    pub train: TrainConfig,
    /// Parameters of the peers; left out while they are the defaults.
    #[serde(default, skip_serializing_if = "PeersConfig::is_default")]
    pub peers: PeersConfig,
}

/// A hyperparameter that cannot work, named by its config path, with the fix.
#[derive(Debug, Error, PartialEq)]
#[error("invalid config: `{field}` = {value}: {fix}")]
pub struct ConfigError {
    pub field: String,
    pub value: String,
    pub fix: String,
}

/// A price per segment in nats (`train.segment_cost`, `model.search_cost`):
/// finite and >= 0, and above 0 only where what it prices is on (`needed`).
fn check_price(
    field: &str,
    value: f64,
    range_fix: &str,
    needed: bool,
    needs_fix: &str,
) -> Result<(), ConfigError> {
    if !(value.is_finite() && value >= 0.0) {
        return Err(bad(field, value, range_fix));
    }
    if value > 0.0 && !needed {
        return Err(bad(field, value, needs_fix));
    }
    Ok(())
}

fn bad(field: &str, value: impl std::fmt::Display, fix: &str) -> ConfigError {
    ConfigError {
        field: field.into(),
        value: value.to_string(),
        fix: fix.into(),
    }
}

impl RunConfig {
    /// The stop threshold t_eps in force once `iteration` iterations are
    /// done: `model.t_eps`, or `train.t_eps_late.t_eps` from its iteration on.
    pub fn t_eps_at(&self, iteration: u64) -> f64 {
        let late = self.train.t_eps_late;
        if late.from > 0 && iteration >= late.from {
            late.t_eps
        } else {
            self.model.t_eps
        }
    }

    /// The soft stop's tau in training after `iteration` iterations:
    /// `model.soft_stop`, narrowed by `train.soft_stop_anneal` (0: hard stop).
    pub fn soft_stop_at(&self, iteration: u64) -> f64 {
        self.train
            .soft_stop_anneal
            .tau_at(self.model.soft_stop, iteration)
    }

    /// Train `iterations` iterations with every schedule shortened in proportion
    /// (Table I's schedules span the whole run), so a quick look is the same
    /// experiment compressed (`--iterations` of `skid run` and `skid train`).
    pub fn shorten(&mut self, iterations: u64) {
        let t = &mut self.train;
        let old = t.iterations.max(1) as f64;
        let scale = |n: u64| (n as f64 * iterations as f64 / old).round() as u64;
        for s in [&mut t.c_d, &mut t.c_s, &mut t.temperature] {
            s.iterations = scale(s.iterations);
        }
        t.restarts.iterations = scale(t.restarts.iterations).max(1);
        for p in &mut t.phases {
            p.start = scale(p.start);
        }
        if t.revive_every > 0 {
            t.revive_every = scale(t.revive_every).max(1);
        }
        if t.revive_grace > 0 {
            t.revive_grace = scale(t.revive_grace).clamp(1, iterations.saturating_sub(1).max(1));
        }
        if t.reinit_inference > 0 {
            t.reinit_inference = scale(t.reinit_inference).max(1);
        }
        if t.t_eps_late.from > 0 {
            t.t_eps_late.from = scale(t.t_eps_late.from).max(1);
        }
        if !t.soft_stop_anneal.is_off() {
            let a = &mut t.soft_stop_anneal;
            a.from = scale(a.from).min(iterations.saturating_sub(1));
            a.until = scale(a.until).clamp(a.from + 1, iterations.max(a.from + 1));
        }
        t.iterations = iterations;
    }

    /// The config as JSON with every key a spec may set, including the
    /// optional ones the plain serialisation leaves out while they are off.
    pub fn to_full_json(&self) -> serde_json::Value {
        let mut v = serde_json::to_value(self).expect("a RunConfig serialises to JSON");
        v["train"]["ema"] = serde_json::json!(self.train.ema);
        v["train"]["restarts"] =
            serde_json::to_value(self.train.restarts).expect("Restarts serialise to JSON");
        v["train"]["restarts"]["at_phases"] = serde_json::json!(self.train.restarts.at_phases);
        v["train"]["phases"] =
            serde_json::to_value(&self.train.phases).expect("phases serialise to JSON");
        v["model"]["conditioning"] =
            serde_json::to_value(self.model.conditioning).expect("Conditioning serialises to JSON");
        v["train"]["validation"] = serde_json::json!(self.train.validation);
        v["train"]["kl_d"] = serde_json::to_value(self.train.kl_d).expect("KlD serialises to JSON");
        v["train"]["iwae"] =
            serde_json::to_value(self.train.iwae).expect("Iwae serialises to JSON");
        v["train"]["revive_unused"] = serde_json::json!(self.train.revive_unused);
        v["train"]["revive_every"] = serde_json::json!(self.train.revive_every);
        v["train"]["revive_below"] = serde_json::json!(self.train.revive_below);
        v["train"]["revive_redundant"] = serde_json::json!(self.train.revive_redundant);
        v["train"]["revive_grace"] = serde_json::json!(self.train.revive_grace);
        v["train"]["revive_split"] = serde_json::json!(self.train.revive_split);
        v["train"]["reinit_inference"] = serde_json::json!(self.train.reinit_inference);
        v["train"]["t_eps_late"] =
            serde_json::to_value(self.train.t_eps_late).expect("TEpsLate serialises to JSON");
        v["model"]["skill_sample"] =
            serde_json::to_value(self.model.skill_sample).expect("SkillSample serialises to JSON");
        v["model"]["preprocess"] =
            serde_json::to_value(self.model.preprocess).expect("Preprocess serialises to JSON");
        v["model"]["soft_stop"] = serde_json::json!(self.model.soft_stop);
        v["model"]["search"] = serde_json::json!(self.model.search);
        v["model"]["search_cost"] = serde_json::json!(self.model.search_cost);
        v["train"]["segment_cost"] = serde_json::json!(self.train.segment_cost);
        v["train"]["soft_stop_anneal"] = serde_json::to_value(self.train.soft_stop_anneal)
            .expect("SoftStopAnneal serialises to JSON");
        v["method"] = serde_json::to_value(self.method).expect("Method serialises to JSON");
        v["peers"] = serde_json::to_value(&self.peers).expect("PeersConfig serialises to JSON");
        v
    }

    /// Table I defaults for a named data set (`synthetic-1d`, `synthetic-3d`,
    /// `hri-2d-standin`, `teaching-2d-standin`), and this project's choice for
    /// `mocap6`, which Table I has no column for.
    pub fn preset(dataset: &str) -> Result<Self, ConfigError> {
        let data = DataConfig::preset(dataset)?;
        let mut model = ModelConfig::default();
        let mut train = TrainConfig::default();
        match dataset {
            "synthetic-1d" => {}
            "synthetic-3d" => {
                train.weight_decay = 5e-1;
                train.c_d = Schedule::new(0.0, 2.0, 30_000);
                train.gamma_d = 3.0;
                train.gamma_s = 3.0;
                model.skills = 12;
            }
            "hri-2d-standin" => {
                model.n_max = 4;
                train.weight_decay = 5e-3;
                train.c_d = Schedule::new(0.0, 2.0, 30_000);
                train.gamma_d = 10.0;
                train.gamma_s = 10.0;
                train.mu_d = 0.5;
                train.p_sigma = 0.15;
            }
            "teaching-2d-standin" => {
                model.hidden = 32;
                model.n_max = 5;
                model.skills = 12;
                train.lr = 5e-4;
                train.weight_decay = 5e-1;
                train.c_d = Schedule::new(0.0, 2.0, 30_000);
                train.gamma_d = 3.0;
                train.gamma_s = 3.0;
                train.temperature = Schedule::new(2.0, 0.5, 30_000);
                train.mu_d = -0.5;
            }
            // No Table I column: docs/mocap6.md gives the reasons for each value.
            "mocap6" => {
                model.n_max = 4;
                model.skills = 12;
                train.weight_decay = 5e-1;
                train.c_d = Schedule::new(0.0, 2.0, 30_000);
                train.gamma_d = 3.0;
                train.gamma_s = 3.0;
            }
            _ => unreachable!("DataConfig::preset accepted an unknown name"),
        }
        Ok(Self {
            method: Method::Skid,
            data,
            model,
            train,
            peers: PeersConfig::default(),
        })
    }

    /// Rejects impossible values before any work starts.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let (m, t) = (&self.model, &self.train);
        if m.skills < 2 {
            return Err(bad(
                "model.skills",
                m.skills,
                "a skill library needs S >= 2",
            ));
        }
        if m.n_max < 1 {
            return Err(bad("model.n_max", m.n_max, "N_max must be at least 1"));
        }
        if m.hidden == 0 || m.linear == 0 {
            return Err(bad(
                "model.hidden/linear",
                format!("{}/{}", m.hidden, m.linear),
                "layer sizes must be >= 1",
            ));
        }
        if m.sub_steps < 2 {
            return Err(bad("model.sub_steps", m.sub_steps, "L must be at least 2"));
        }
        if m.vae_hidden.len() != 2 || m.vae_hidden.contains(&0) {
            return Err(bad(
                "model.vae_hidden",
                format!("{:?}", m.vae_hidden),
                "give two positive widths, e.g. [30, 15]",
            ));
        }
        if !(m.t_eps > 0.0 && m.t_eps <= 1.0) {
            return Err(bad("model.t_eps", m.t_eps, "t_eps must lie in (0, 1]"));
        }
        if !(m.soft_stop.is_finite() && (0.0..=0.5).contains(&m.soft_stop)) {
            return Err(bad(
                "model.soft_stop",
                m.soft_stop,
                "the soft stop's width tau must lie in [0, 0.5] (a fraction of the trajectory, e.g. 0.02; 0 = the paper's hard stop)",
            ));
        }
        if m.search > 4096 {
            return Err(bad(
                "model.search",
                m.search,
                "draws of z_d per test trajectory must be at most 4096 (each is a full test pass; 64 finds what 256 does on teaching)",
            ));
        }
        check_price(
            "model.search_cost",
            m.search_cost,
            "the search's price per segment is in nats and must be finite and >= 0 (e.g. train.segment_cost's value; 0 = the best fit alone)",
            m.search > 0,
            "a price per segment needs the posterior search: set model.search (e.g. 64), or leave model.search_cost out",
        )?;
        check_price(
            "train.segment_cost",
            t.segment_cost,
            "must be a finite number >= 0 (nats per segment; 0 = none)",
            m.soft_stop > 0.0,
            "a cost per segment needs the soft stop (model.soft_stop > 0, e.g. 0.05): with the hard stop the count has no gradient",
        )?;
        validate_soft_stop_anneal(t, m.soft_stop)?;
        if t.iterations == 0 {
            return Err(bad(
                "train.iterations",
                t.iterations,
                "train for at least 1 iteration",
            ));
        }
        if t.batch == 0 || t.k_samples == 0 {
            return Err(bad(
                "train.batch/k_samples",
                format!("{}/{}", t.batch, t.k_samples),
                "both must be >= 1",
            ));
        }
        if t.eval_every == 0 {
            return Err(bad("train.eval_every", 0, "evaluate every >= 1 iterations"));
        }
        for (name, v) in [
            ("train.lr", t.lr),
            ("train.sigma_d", t.sigma_d),
            ("train.vae_sigma", t.vae_sigma),
            ("train.p_sigma", t.p_sigma),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(bad(name, v, "must be a finite number > 0"));
            }
        }
        for (name, v) in [
            ("train.weight_decay", t.weight_decay),
            ("train.gamma_d", t.gamma_d),
            ("train.gamma_s", t.gamma_s),
            ("train.grad_clip", t.grad_clip),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(bad(name, v, "must be a finite number >= 0"));
            }
        }
        if !(t.ema >= 0.0 && t.ema < 1.0) {
            return Err(bad(
                "train.ema",
                t.ema,
                "the averaging decay must lie in [0, 1), e.g. 0.999; 0 turns it off",
            ));
        }
        let r = &t.restarts;
        if r.candidates == 0 || (!r.is_off() && (r.iterations == 0 || r.iterations >= t.iterations))
        {
            return Err(bad(
                "train.restarts",
                format!("{{candidates: {}, iterations: {}}}", r.candidates, r.iterations),
                "give >= 1 candidates (1 = no restarts), each trained >= 1 and fewer than train.iterations steps",
            ));
        }
        if r.at_phases && t.phases.is_empty() {
            return Err(bad(
                "train.restarts.at_phases",
                true,
                "restarts at phase changes need train.phases; use false",
            ));
        }
        validate_phases(t)?;
        if !t.mu_d.is_finite() {
            return Err(bad("train.mu_d", t.mu_d, "must be finite"));
        }
        let omega = &t.temperature;
        if !(omega.start > 0.0
            && omega.end > 0.0
            && omega.start.is_finite()
            && omega.end.is_finite())
        {
            return Err(bad(
                "train.temperature",
                format!("({}, {})", omega.start, omega.end),
                "Gumbel-softmax temperatures must be > 0",
            ));
        }
        for (name, c) in [("train.c_d", &t.c_d), ("train.c_s", &t.c_s)] {
            if !(c.start >= 0.0 && c.end >= 0.0 && c.start.is_finite() && c.end.is_finite()) {
                return Err(bad(
                    name,
                    format!("({}, {})", c.start, c.end),
                    "capacities must be finite and >= 0",
                ));
            }
        }
        self.validate_peers()?;
        self.data.validate()
    }

    /// The peers' parameters, checked only when a peer runs.
    fn validate_peers(&self) -> Result<(), ConfigError> {
        let (v, h) = (&self.peers.velocity_minima, &self.peers.ar_hmm);
        match self.method {
            Method::Skid => Ok(()),
            Method::VelocityMinima => {
                if !(v.smoothing.is_finite() && v.smoothing >= 0.0) {
                    return Err(bad(
                        "peers.velocity_minima.smoothing",
                        v.smoothing,
                        "give a kernel width in steps >= 0 (0 = no smoothing)",
                    ));
                }
                if !(v.prominence.is_finite() && (0.0..1.0).contains(&v.prominence)) {
                    return Err(bad(
                        "peers.velocity_minima.prominence",
                        v.prominence,
                        "give a fraction of the speed range in [0, 1)",
                    ));
                }
                for (name, n) in [
                    ("peers.velocity_minima.min_segment", v.min_segment),
                    ("peers.velocity_minima.restarts", v.restarts),
                    ("peers.velocity_minima.fit_trajectories", v.fit_trajectories),
                ] {
                    if n == 0 {
                        return Err(bad(name, n, "must be >= 1"));
                    }
                }
                Ok(())
            }
            Method::ArHmm => {
                if !(h.kappa.is_finite() && h.kappa >= 0.0) {
                    return Err(bad(
                        "peers.ar_hmm.kappa",
                        h.kappa,
                        "give a prior count >= 0 (0 = not sticky)",
                    ));
                }
                if !(h.tolerance.is_finite() && h.tolerance >= 0.0) {
                    return Err(bad(
                        "peers.ar_hmm.tolerance",
                        h.tolerance,
                        "give a log-likelihood change per step >= 0",
                    ));
                }
                for (name, n) in [
                    ("peers.ar_hmm.restarts", h.restarts),
                    ("peers.ar_hmm.iterations", h.iterations),
                    ("peers.ar_hmm.fit_trajectories", h.fit_trajectories),
                    ("peers.ar_hmm.min_segment", h.min_segment),
                ] {
                    if n == 0 {
                        return Err(bad(name, n, "must be >= 1"));
                    }
                }
                Ok(())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cosine_schedule_runs_from_start_to_end() {
        let s = Schedule::new(1.0, 0.2, 100);
        assert!((s.cosine(0) - 1.0).abs() < 1e-12);
        assert!((s.cosine(50) - 0.6).abs() < 1e-12);
        assert!((s.cosine(100) - 0.2).abs() < 1e-12);
        assert!((s.cosine(1000) - 0.2).abs() < 1e-12);
    }

    #[test]
    fn linear_schedule_ramps_then_holds() {
        let s = Schedule::new(0.0, 2.0, 10);
        assert_eq!(s.linear(5), 1.0);
        assert_eq!(s.linear(20), 2.0);
    }

    #[test]
    fn presets_follow_table_one() {
        let c = RunConfig::preset("synthetic-3d").unwrap();
        assert_eq!((c.model.hidden, c.model.n_max, c.model.skills), (64, 3, 12));
        assert_eq!((c.train.weight_decay, c.train.gamma_d), (5e-1, 3.0));
        assert_eq!(c.train.c_d, Schedule::new(0.0, 2.0, 30_000));
        let c = RunConfig::preset("synthetic-1d").unwrap();
        assert_eq!(
            (c.model.n_max, c.model.skills, c.train.gamma_d),
            (3, 6, 5.0)
        );
        c.validate().unwrap();
    }

    #[test]
    fn impossible_values_are_named() {
        let mut c = RunConfig::preset("synthetic-1d").unwrap();
        c.model.skills = 1;
        assert_eq!(c.validate().unwrap_err().field, "model.skills");
        let mut c = RunConfig::preset("synthetic-1d").unwrap();
        c.train.iterations = 0;
        assert_eq!(c.validate().unwrap_err().field, "train.iterations");
        let mut c = RunConfig::preset("synthetic-1d").unwrap();
        c.model.n_max = 0;
        assert_eq!(c.validate().unwrap_err().field, "model.n_max");
    }

    /// `train.t_eps_late`: off by default and then left out of the config;
    /// each impossible setting named by its field; the threshold in force
    /// switches at `from`, which `shorten` scales with the other schedules.
    #[test]
    fn t_eps_late_is_checked_and_switches_at_its_iteration() {
        let base = RunConfig::preset("teaching-2d-standin").unwrap();
        assert!(!serde_json::to_string(&base).unwrap().contains("t_eps_late"));
        let late = |from, t_eps| {
            let mut c = base.clone();
            c.train.t_eps_late = TEpsLate { from, t_eps };
            c
        };
        let field = |c: RunConfig| c.validate().unwrap_err().field;
        assert_eq!(field(late(0, 0.95)), "train.t_eps_late.from");
        assert_eq!(field(late(30_000, 0.95)), "train.t_eps_late.from");
        assert_eq!(field(late(20_000, 0.0)), "train.t_eps_late.t_eps");
        let mut c = late(20_000, 0.95);
        c.validate().unwrap();
        assert_eq!((c.t_eps_at(19_999), c.t_eps_at(20_000)), (0.85, 0.95));
        c.shorten(300);
        assert_eq!(c.train.t_eps_late.from, 200);
    }

    #[test]
    fn the_soft_stop_is_checked_and_left_out_of_the_job_id_when_off() {
        let base = RunConfig::preset("teaching-2d-standin").unwrap();
        assert!(!serde_json::to_string(&base).unwrap().contains("soft_stop"));
        let soft = |tau| {
            let mut c = base.clone();
            c.model.soft_stop = tau;
            c
        };
        for tau in [-0.01, 0.6, f64::NAN] {
            assert_eq!(soft(tau).validate().unwrap_err().field, "model.soft_stop");
        }
        let on = soft(0.02);
        on.validate().unwrap();
        assert!(serde_json::to_string(&on)
            .unwrap()
            .contains("\"soft_stop\":0.02"));
        let mut cost = base.clone();
        cost.train.segment_cost = 100.0;
        assert_eq!(cost.validate().unwrap_err().field, "train.segment_cost");
        cost.model.soft_stop = 0.05;
        cost.validate().unwrap();
        cost.train.segment_cost = -1.0;
        assert_eq!(cost.validate().unwrap_err().field, "train.segment_cost");
    }

    /// `model.search`: off and left out of the job id by default; at most 4096.
    #[test]
    fn the_posterior_search_is_checked_and_left_out_of_the_job_id_when_off() {
        let mut c = RunConfig::preset("teaching-2d-standin").unwrap();
        assert!(!serde_json::to_string(&c).unwrap().contains("search"));
        c.model.search = 64;
        c.validate().unwrap();
        assert!(serde_json::to_string(&c).unwrap().contains("\"search\":64"));
        c.model.search = 5000;
        assert_eq!(c.validate().unwrap_err().field, "model.search");
        // Its price per segment: left out at 0, needs the search, finite and >= 0.
        c.model.search = 0;
        assert!(!serde_json::to_string(&c).unwrap().contains("search_cost"));
        c.model.search_cost = 300.0;
        assert_eq!(c.validate().unwrap_err().field, "model.search_cost");
        c.model.search = 64;
        c.validate().unwrap();
        assert!(serde_json::to_string(&c)
            .unwrap()
            .contains("\"search_cost\":300.0"));
        for v in [-1.0, f64::NAN, f64::INFINITY] {
            c.model.search_cost = v;
            assert_eq!(c.validate().unwrap_err().field, "model.search_cost");
        }
    }

    /// `train.soft_stop_anneal`: off and left out of the job id by default;
    /// needs the soft stop and from < until <= iterations; tau is
    /// `model.soft_stop` up to `from`, falls linearly, and is 0 (hard) from `until`.
    #[test]
    fn the_soft_stop_anneal_is_checked_and_narrows_tau_to_the_hard_stop() {
        let base = RunConfig::preset("teaching-2d-standin").unwrap();
        assert!(!serde_json::to_string(&base)
            .unwrap()
            .contains("soft_stop_anneal"));
        let anneal = |tau, from, until| {
            let mut c = base.clone();
            c.model.soft_stop = tau;
            c.train.soft_stop_anneal = SoftStopAnneal { from, until };
            c
        };
        let field = |c: RunConfig| c.validate().unwrap_err().field;
        assert_eq!(field(anneal(0.0, 100, 200)), "train.soft_stop_anneal");
        assert_eq!(
            field(anneal(0.05, 200, 200)),
            "train.soft_stop_anneal.until"
        );
        assert_eq!(
            field(anneal(0.05, 100, 30_001)),
            "train.soft_stop_anneal.until"
        );
        assert_eq!(field(anneal(0.05, 100, 0)), "train.soft_stop_anneal.until");
        let c = anneal(0.05, 20_000, 25_000);
        c.validate().unwrap();
        assert!(serde_json::to_string(&c)
            .unwrap()
            .contains("\"soft_stop_anneal\""));
        let taus: Vec<f64> = [0, 20_000, 22_500, 24_999, 25_000, 30_000]
            .iter()
            .map(|&it| c.soft_stop_at(it))
            .collect();
        assert_eq!(&taus[..3], &[0.05, 0.05, 0.025]);
        assert!(taus[3] > 0.0 && taus[3] < 1e-4);
        assert_eq!(&taus[4..], &[0.0, 0.0]);
        assert_eq!(anneal(0.05, 0, 0).soft_stop_at(29_999), 0.05);
        let mut short = c.clone();
        short.shorten(3);
        short.validate().unwrap();
        assert_eq!(short.soft_stop_at(3), 0.0);
    }

    #[test]
    fn peer_parameters_out_of_range_are_named_only_when_the_peer_runs() {
        let mut c = RunConfig::preset("synthetic-1d").unwrap();
        c.peers.ar_hmm.restarts = 0;
        c.peers.velocity_minima.prominence = 1.5;
        assert_eq!(c.validate(), Ok(()));
        c.method = Method::ArHmm;
        assert_eq!(c.validate().unwrap_err().field, "peers.ar_hmm.restarts");
        c.method = Method::VelocityMinima;
        assert_eq!(
            c.validate().unwrap_err().field,
            "peers.velocity_minima.prominence"
        );
    }

    #[test]
    fn averaging_and_restarts_out_of_range_are_named() {
        let field = |edit: fn(&mut TrainConfig)| {
            let mut c = RunConfig::preset("synthetic-1d").unwrap();
            edit(&mut c.train);
            c.validate().err().map(|e| e.field)
        };
        assert_eq!(field(|t| t.ema = 1.0).as_deref(), Some("train.ema"));
        assert_eq!(field(|t| t.ema = -0.1).as_deref(), Some("train.ema"));
        assert_eq!(
            field(|t| t.restarts.candidates = 0).as_deref(),
            Some("train.restarts")
        );
        assert_eq!(
            field(|t| t.restarts = Restarts {
                candidates: 3,
                iterations: 30_000,
                at_phases: false,
            })
            .as_deref(),
            Some("train.restarts")
        );
        assert_eq!(field(|t| t.restarts.candidates = 3), None);
        let phased = |at: bool, candidates: usize| {
            move |t: &mut TrainConfig| {
                t.restarts = Restarts {
                    candidates,
                    iterations: 1000,
                    at_phases: at,
                };
                t.phases = vec![
                    DataPhase {
                        start: 0,
                        skills: vec![0],
                    },
                    DataPhase {
                        start: 3000,
                        skills: vec![0, 1],
                    },
                ];
            }
        };
        let check = |edit: &dyn Fn(&mut TrainConfig)| {
            let mut c = RunConfig::preset("synthetic-1d").unwrap();
            edit(&mut c.train);
            c.validate().err().map(|e| e.field)
        };
        assert_eq!(check(&phased(true, 3)), None);
        assert_eq!(
            check(&phased(true, 1)).as_deref(),
            Some("train.restarts.at_phases")
        );
        assert_eq!(
            field(|t| t.restarts.at_phases = true).as_deref(),
            Some("train.restarts.at_phases")
        );
        assert_eq!(
            field(|t| t.revive_unused = true).as_deref(),
            Some("train.revive_unused")
        );
        assert_eq!(
            check(&|t: &mut TrainConfig| {
                phased(false, 1)(t);
                t.revive_unused = true;
            }),
            None
        );
        assert_eq!(field(|t| t.revive_every = 1000), None);
        assert_eq!(field(|t| t.revive_below = 0.05), None);
        for bad_share in [0.0, 1.0, f64::NAN] {
            let mut c = RunConfig::preset("synthetic-1d").unwrap();
            c.train.revive_below = bad_share;
            assert_eq!(
                c.validate().err().map(|e| e.field).as_deref(),
                Some("train.revive_below")
            );
        }
        assert_eq!(
            field(|t| t.revive_every = 30_001).as_deref(),
            Some("train.revive_every")
        );
        assert_eq!(
            field(|t| {
                t.revive_every = 500;
                t.revive_redundant = 0.02;
            }),
            None
        );
        for bad_share in [-0.1, 1.0, f64::NAN] {
            let mut c = RunConfig::preset("synthetic-1d").unwrap();
            (c.train.revive_every, c.train.revive_redundant) = (500, bad_share);
            assert_eq!(
                c.validate().err().map(|e| e.field).as_deref(),
                Some("train.revive_redundant")
            );
        }
        assert_eq!(
            field(|t| t.revive_redundant = 0.02).as_deref(),
            Some("train.revive_redundant"),
            "without a revival check it never acts"
        );
        assert_eq!(
            field(|t| t.revive_grace = 3000).as_deref(),
            Some("train.revive_grace"),
            "without revive_every it never acts"
        );
        assert_eq!(
            field(|t| {
                t.revive_every = 1000;
                t.revive_grace = 3000;
            }),
            None
        );
        assert_eq!(
            field(|t| {
                t.revive_every = 1000;
                t.revive_grace = 30_000;
            })
            .as_deref(),
            Some("train.revive_grace")
        );
        assert_eq!(
            field(|t| t.revive_split = 2.0).as_deref(),
            Some("train.revive_split"),
            "without a revival check it never acts"
        );
        for (gap, ok) in [
            (2.0, true),
            (20.0, true),
            (-1.0, false),
            (21.0, false),
            (f64::NAN, false),
        ] {
            let mut c = RunConfig::preset("synthetic-1d").unwrap();
            (c.train.revive_every, c.train.revive_split) = (1000, gap);
            let res = c.validate().err().map(|e| e.field);
            assert_eq!(
                res.as_deref(),
                (!ok).then_some("train.revive_split"),
                "gap {gap}"
            );
        }
        let mut short = RunConfig::preset("synthetic-1d").unwrap();
        (short.train.revive_every, short.train.revive_grace) = (1000, 3000);
        short.shorten(300);
        assert_eq!(
            (short.train.revive_every, short.train.revive_grace),
            (10, 30)
        );
        short.validate().unwrap();
        assert_eq!(field(|t| t.validation = 1000), None);
        assert_eq!(
            field(|t| {
                t.validation = 1000;
                t.phases = vec![DataPhase {
                    start: 0,
                    skills: vec![0],
                }];
            })
            .as_deref(),
            None,
            "a validation split with phases is allowed (held out of every phase)"
        );
    }

    #[test]
    fn optional_training_keys_stay_out_of_the_json_while_off() {
        // Job ids hash the serialised config: adding a feature must not move them.
        let c = RunConfig::preset("synthetic-1d").unwrap();
        let plain = serde_json::to_value(&c).unwrap();
        assert!(plain["train"].get("ema").is_none());
        assert!(plain["train"].get("restarts").is_none());
        assert!(plain["model"].get("conditioning").is_none());
        assert!(plain["model"].get("skill_sample").is_none());
        assert!(plain["model"].get("preprocess").is_none());
        assert!(plain["train"].get("validation").is_none());
        assert!(plain["train"].get("kl_d").is_none());
        assert!(plain["train"].get("iwae").is_none());
        assert!(plain["train"].get("revive_unused").is_none());
        assert!(plain["train"].get("revive_every").is_none());
        assert!(plain["train"].get("revive_below").is_none());
        assert!(plain["train"].get("revive_redundant").is_none());
        assert!(plain["train"].get("revive_grace").is_none());
        assert!(plain["train"].get("revive_split").is_none());
        assert!(plain.get("method").is_none() && plain.get("peers").is_none());
        let full = c.to_full_json();
        assert_eq!(full["method"], "skid");
        assert_eq!(full["peers"]["ar_hmm"]["restarts"], 5);
        assert_eq!(full["train"]["restarts"]["candidates"], 1);
        assert_eq!(full["train"]["restarts"]["at_phases"], false);
        assert_eq!(full["model"]["conditioning"], "encoder");
        assert_eq!(full["model"]["skill_sample"], "relaxed");
        assert_eq!(full["model"]["preprocess"], "mean-velocity");
        assert_eq!(full["train"]["kl_d"], "sum");
        assert_eq!(full["train"]["iwae"], "joint");
        assert_eq!(full["train"]["revive_unused"], false);
        assert_eq!(full["train"]["revive_every"], 0);
        assert_eq!(full["train"]["revive_below"], 0.01);
        assert_eq!(full["train"]["revive_redundant"], 0.0);
        assert_eq!(full["train"]["revive_grace"], 0);
        assert_eq!(full["train"]["revive_split"], 0.0);
        let back: RunConfig = serde_json::from_value(full).unwrap();
        assert_eq!(back, c);
        let mut on = c.clone();
        on.train.restarts.candidates = 4;
        assert_eq!(
            serde_json::to_value(&on).unwrap()["train"]["restarts"]["candidates"],
            4
        );
        on.method = Method::ArHmm;
        assert_eq!(serde_json::to_value(&on).unwrap()["method"], "ar-hmm");
        on.model.conditioning = Conditioning::Prior;
        assert_eq!(
            serde_json::to_value(&on).unwrap()["model"]["conditioning"],
            "prior"
        );
        on.model.skill_sample = SkillSample::StraightThrough;
        assert_eq!(
            serde_json::to_value(&on).unwrap()["model"]["skill_sample"],
            "straight-through"
        );
        on.model.preprocess = Preprocess::Identity;
        assert_eq!(
            serde_json::to_value(&on).unwrap()["model"]["preprocess"],
            "identity"
        );
        on.train.kl_d = KlD::PerSegment;
        assert_eq!(
            serde_json::to_value(&on).unwrap()["train"]["kl_d"],
            "per-segment"
        );
        on.train.iwae = Iwae::Canvas;
        assert_eq!(
            serde_json::to_value(&on).unwrap()["train"]["iwae"],
            "canvas"
        );
        on.train.revive_unused = true;
        assert_eq!(
            serde_json::to_value(&on).unwrap()["train"]["revive_unused"],
            true
        );
        on.train.revive_every = 1000;
        assert_eq!(
            serde_json::to_value(&on).unwrap()["train"]["revive_every"],
            1000
        );
        on.train.revive_below = 0.05;
        assert_eq!(
            serde_json::to_value(&on).unwrap()["train"]["revive_below"],
            0.05
        );
        on.train.revive_redundant = 0.02;
        assert_eq!(
            serde_json::to_value(&on).unwrap()["train"]["revive_redundant"],
            0.02
        );
    }
}
