//! A run folder (written by `skid train --out` or by a harness job) back into
//! the test model: its config from `summary.json`, its parameters from
//! `params.safetensors`, and its standardisation and p(tau) scale refitted on
//! its training data, which the config regenerates bit for bit (a run is a pure
//! function of its config; for recordings, of the config and the file).

use std::path::{Path, PathBuf};

use dfdx::prelude::Cpu;
use thiserror::Error;

use crate::config::RunConfig;
use crate::data::resample::Recording;
use crate::data::{recordings, DataSource, Dataset, Standardizer};
use crate::evaluation::{self, Segmentation};
use crate::model::layers::C2;
use crate::model::preprocess::{Inputs, VelocityScale};
use crate::model::{Priors, Skid};
use crate::training::{Setup, Summary};

/// Why a trained model cannot be used as asked; each says the fix.
#[derive(Debug, Error)]
pub enum ApplyError {
    #[error("{dir}: not a run folder: {problem}; point --run at a folder written by `skid train --out DIR` or at a job folder results/<spec>/<job id>/")]
    NotARun { dir: PathBuf, problem: String },
    #[error("{path}: the parameters cannot be read ({reason}); the file is corrupt or from another model: retrain, or restore it (`skid verify` checks stored results)")]
    Params { path: PathBuf, reason: String },
    #[error("{path}: {reason}")]
    Data { path: PathBuf, reason: String },
    #[error("{file}: the recordings have {has} dimension(s) but the run was trained on {want}; segment recordings of the same dimensions as the training data")]
    Dimensions {
        file: String,
        has: usize,
        want: usize,
    },
    #[error("skill {skill} is not in the library: its {count} skills are numbered 1 to {count} (`skid library --run DIR` lists them)")]
    Skill { skill: usize, count: usize },
    #[error("{what}: {problem}; {fix}")]
    Argument {
        what: String,
        problem: String,
        fix: String,
    },
    #[error(transparent)]
    Csv(#[from] recordings::CsvError),
}

/// A trained model with everything needed to apply it to raw recordings.
pub struct TrainedRun {
    pub dir: PathBuf,
    pub cfg: RunConfig,
    /// The run's data set, regenerated from its config.
    pub data: Dataset,
    pub stdz: Standardizer,
    pub vel: VelocityScale,
    pub model: Skid,
    pub weights: Vec<C2>,
    /// The test set in model units (for the library's usage and the defaults).
    pub test: Inputs,
}

impl TrainedRun {
    /// Opens `dir`; checks every file before regenerating the data.
    pub fn open(dir: &Path) -> Result<Self, ApplyError> {
        Self::open_with(dir, "params.safetensors")
    }

    /// [`TrainedRun::open`] with the parameters of `params_file` in `dir`
    /// instead of the final ones (e.g. `params-selected.safetensors`).
    pub fn open_with(dir: &Path, params_file: &str) -> Result<Self, ApplyError> {
        let not_a_run = |problem: String| ApplyError::NotARun {
            dir: dir.to_path_buf(),
            problem,
        };
        if !dir.is_dir() {
            return Err(not_a_run("no such folder".into()));
        }
        let summary_path = dir.join("summary.json");
        let text = std::fs::read_to_string(&summary_path)
            .map_err(|e| not_a_run(format!("cannot read summary.json ({e})")))?;
        let summary: Summary = serde_json::from_str(&text)
            .map_err(|e| not_a_run(format!("summary.json is not a run summary ({e})")))?;
        let params_path = dir.join(params_file);
        let bytes = std::fs::read(&params_path).map_err(|e| ApplyError::Params {
            path: params_path.clone(),
            reason: e.to_string(),
        })?;
        let cfg = summary.config;
        check_data_source(&cfg)?;
        let (setup, _) = Setup::new(&cfg).map_err(|e| ApplyError::Data {
            path: summary_path.clone(),
            reason: format!("regenerating the run's data: {e:#}"),
        })?;
        let Setup {
            data,
            stdz,
            test,
            mut model,
            vel,
            ..
        } = setup;
        model
            .store
            .load_safetensors(&bytes)
            .map_err(|e| ApplyError::Params {
                path: params_path,
                reason: format!("{e:#}"),
            })?;
        // The threshold the model ended training with (`train.t_eps_late`).
        model.cfg.t_eps = cfg.t_eps_at(cfg.train.iterations);
        let weights = model.tensors(&Cpu::default());
        Ok(Self {
            dir: dir.to_path_buf(),
            cfg,
            data,
            stdz,
            vel,
            model,
            weights,
            test,
        })
    }

    pub fn steps(&self) -> usize {
        self.data.steps
    }

    pub fn dim(&self) -> usize {
        self.data.dim
    }

    pub fn skills(&self) -> usize {
        self.model.cfg.skills
    }

    pub fn priors(&self) -> Priors {
        Priors::of(&self.cfg.train)
    }

    /// Model inputs of T-step trajectories in data units, in the run's units.
    pub fn inputs(&self, trajectories: &[crate::data::Trajectory]) -> Inputs {
        Inputs::new(
            trajectories,
            self.steps(),
            self.dim(),
            &self.stdz,
            Some(self.vel),
            self.model.cfg.preprocess,
        )
        .0
    }

    /// The test model's segmentation of every row of `inputs`.
    pub fn segment_inputs(&self, inputs: &Inputs) -> Vec<Segmentation> {
        evaluation::segment_test(&self.model, &self.weights, inputs, self.priors())
    }

    /// The library decoded from one-hots, each skill L × D in data units.
    pub fn library(&self) -> Vec<Vec<f32>> {
        self.model
            .library(&self.weights)
            .iter()
            .map(|s| self.stdz.invert(s))
            .collect()
    }

    /// The run's training recordings as read from their file (CSV data only).
    pub fn training_recordings(&self) -> Option<Vec<Recording>> {
        match &self.cfg.data.source {
            DataSource::Csv(c) => recordings::load_csv(Path::new(&c.path))
                .ok()
                .map(|l| l.into_iter().map(|l| l.recording).collect()),
            _ => None,
        }
    }

    /// Names of the dimensions: the training file's header, or `x1`, `x2`, ….
    pub fn dim_names(&self) -> Vec<String> {
        let header = match &self.cfg.data.source {
            DataSource::Csv(c) => std::fs::read_to_string(&c.path)
                .ok()
                .and_then(|t| t.lines().next().map(str::to_string)),
            _ => None,
        };
        let names: Vec<String> = header
            .map(|h| {
                h.split(',')
                    .skip(2)
                    .map(|n| n.trim().to_string())
                    .filter(|n| {
                        !n.eq_ignore_ascii_case("segment") && !n.eq_ignore_ascii_case("skill")
                    })
                    .collect()
            })
            .unwrap_or_default();
        if names.len() == self.dim() {
            names
        } else {
            (1..=self.dim()).map(|d| format!("x{d}")).collect()
        }
    }

    /// Checks that recordings to segment have the run's dimensions.
    pub fn check_dimensions(&self, file: &str, recs: &[Recording]) -> Result<(), ApplyError> {
        match recs.iter().find(|r| r.dim != self.dim()) {
            Some(r) => Err(ApplyError::Dimensions {
                file: file.into(),
                has: r.dim,
                want: self.dim(),
            }),
            None => Ok(()),
        }
    }

    /// The library index of the skill a user numbers `skill` (from 1, as the
    /// figures and `skid library` do).
    pub fn skill_index(&self, skill: usize) -> Result<usize, ApplyError> {
        if (1..=self.skills()).contains(&skill) {
            Ok(skill - 1)
        } else {
            Err(ApplyError::Skill {
                skill,
                count: self.skills(),
            })
        }
    }
}

/// A recordings run needs its training file where it was (paths are relative to
/// the working directory it was trained in).
fn check_data_source(cfg: &RunConfig) -> Result<(), ApplyError> {
    if let DataSource::Csv(c) = &cfg.data.source {
        if !Path::new(&c.path).is_file() {
            return Err(ApplyError::Data {
                path: PathBuf::from(&c.path),
                reason: "the run's training recordings are not there, and its standardisation is fitted on them; run from the folder the model was trained in (paths are relative to it)".into(),
            });
        }
    }
    Ok(())
}
