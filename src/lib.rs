//! SKID: skill discovery from raw trajectories (Tanneberg et al., RA-L 2021).
//!
//! One concept per module: `data` (data sets and ground truth), `model` (Sec. II-A,
//! Fig. 2b), `objective` (Eq. elbo_capacities), `training` (the loop), `evaluation`
//! (metrics), `config` (Table I), `peers` (the classical methods SKID is compared
//! with), `apply` (a trained model used on recordings), and `cli` (a thin layer
//! over the rest).
pub mod apply;
pub mod bench;
pub mod cli;
pub mod config;
pub mod data;
pub mod evaluation;
pub mod figures;
pub mod harness;
pub mod malloc;
pub mod model;
pub mod objective;
pub mod peers;
pub mod provenance;
pub mod tables;
pub mod training;
