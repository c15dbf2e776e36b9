//! The experiment harness: YAML specs expand into seeded jobs that run in
//! parallel, are cached by the SHA-256 of their resolved config, resume after a
//! crash, and are hashed so that a stored result can be checked later.
//!
//! Stages, one module each: [`node`] and [`spec`] parse a spec, [`plan`]
//! expands it into jobs, [`run`] executes them through an [`executor::Executor`].
pub mod node;
pub mod plan;
pub mod spec;

pub use plan::{Job, Plan, PlanOptions, SeedRange, Shard};
pub use spec::{Spec, SpecError};
