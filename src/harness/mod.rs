//! The experiment harness: YAML specs expand into seeded jobs that run in
//! parallel, are cached by the SHA-256 of their resolved config, resume after a
//! crash, and are hashed so that a stored result can be checked later.
//!
//! Stages, one module each: [`node`] and [`spec`] parse a spec, [`plan`]
//! expands it into jobs, [`run`] executes them through an [`executor::Executor`]
//! with [`lock`]s and [`atomic`] writes, stops cleanly on a signal
//! ([`interrupt`]) and marks unfinished jobs ([`status`]), [`record`] writes `job.yaml`,
//! [`hashes`] keeps `SHA256SUMS`, [`gzip`] compresses long tables, [`rerun`] reproduces stored jobs, [`rescore`]
//! adds scores introduced after a job finished, [`distribution`]
//! compares seeds across numeric platforms, and
//! [`slurm`] plans a spec's jobs as Slurm job arrays.
//! `docs/harness.md` describes the spec format and the results layout.
pub mod atomic;
pub mod diagnose;
pub mod distribution;
pub mod executor;
pub mod gzip;
pub mod hashes;
pub mod interrupt;
pub mod journal;
pub mod lock;
pub mod node;
pub mod plan;
pub mod progress;
pub mod record;
pub mod rerun;
pub mod rescore;
pub mod run;
pub mod slurm;
pub mod spec;
pub mod status;

pub use plan::{Job, Plan, PlanOptions, SeedRange, Shard};
pub use run::{Layout, Report, Settings};
pub use spec::{Spec, SpecError};

/// Loads a spec and expands it into its checked plan; nothing is written.
pub fn load_plan(path: &std::path::Path, opts: &PlanOptions) -> Result<Plan, SpecError> {
    Plan::new(&Spec::load(path)?, opts)
}
