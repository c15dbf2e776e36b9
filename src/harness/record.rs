//! `job.yaml`: the resolved config of a finished job with its provenance and
//! wall time. It is the only output that may differ between two runs of one
//! job, which is why `SHA256SUMS` leaves it out.

use std::path::Path;

use anyhow::Context;
use serde::{Deserialize, Serialize};

use super::plan::Job;
use crate::config::RunConfig;
use crate::provenance::Provenance;

pub const JOB_FILE: &str = "job.yaml";

/// One sweep coordinate of a job.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepValue {
    pub path: String,
    pub value: serde_json::Value,
}

/// The schema of `job.yaml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JobRecord {
    pub id: String,
    pub spec: String,
    pub seed_index: u64,
    pub sweep: Vec<SweepValue>,
    pub config: RunConfig,
    pub provenance: Provenance,
    /// Seconds this process spent on the job (after a resume: since the resume).
    pub wall_time_s: f64,
    /// True if the job resumed from a checkpoint of an interrupted run.
    pub resumed: bool,
}

impl JobRecord {
    pub fn new(job: &Job, wall_time_s: f64, resumed: bool) -> Self {
        Self {
            id: job.id.clone(),
            spec: job.spec.clone(),
            seed_index: job.seed_index,
            sweep: job
                .point
                .iter()
                .map(|(path, value)| SweepValue {
                    path: path.clone(),
                    value: value.clone(),
                })
                .collect(),
            config: job.config.clone(),
            provenance: Provenance::detect(),
            wall_time_s,
            resumed,
        }
    }

    pub fn write(&self, dir: &Path) -> anyhow::Result<()> {
        let text = serde_saphyr::to_string(self).context("serialising job.yaml")?;
        super::atomic::write_atomic(&dir.join(JOB_FILE), text.as_bytes())
            .with_context(|| format!("writing {}", dir.join(JOB_FILE).display()))
    }

    pub fn read(dir: &Path) -> anyhow::Result<Self> {
        let path = dir.join(JOB_FILE);
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("reading {}", path.display()))?;
        serde_saphyr::from_str(&text).with_context(|| format!("parsing {}", path.display()))
    }
}
