//! # pneu-sim
//!
//! The simulated test bench of pneu, open to any two-chamber pneumatic actuator:
//! - [`bench`](mod@bench): an actuator described once (cylinder from bore, rod, stroke and dead volumes;
//!   supply; gas; valves; load; sensors; controller), loaded from TOML;
//! - [`scenario`]: an experiment as data (position profiles, tuning schedules, forces,
//!   stiffness references, spring commands, imposed motion, faults, measurement windows),
//!   checked against the bench before it runs;
//! - [`run`](mod@run): the one sampled-data loop that runs any core [`Controller`](pneu_core::control::Controller)
//!   on the realistic plant ([`plant`]: energy balance with heat exchange, valve dynamics,
//!   friction, end stops, leakage, noisy sensors) or on the controller's own model;
//! - [`batch`]: `n` copies of a bench stepped together from arrays of valve commands, for
//!   learning controllers;
//! - [`identify`]: from a recorded log to a bench that predicts it (logs, replay, friction
//!   force balance, fit groups, excitation plans, measured flow tables);
//! - [`catalogue`]: the papers' benches and scenarios as shipped TOML files, and
//!   [`reproduce`] their tables; [`metrics`] and typed [`report`]s with their [`verdict`] and
//!   [`judge`]d warnings; MCAP/CSV [`record`]s.
//!
//! Erratum A10 (`EQUATIONS.md`): when the plant equals the controller's model, the integral
//! term makes the measured closed-loop stiffness exactly the requested one; the paper's few
//! percent come from what the model leaves out. The realistic benches have those effects; the
//! `abry16_ideal` bench is the sanity check.
#![deny(missing_docs)]

pub mod batch;
pub mod bench;
pub mod catalogue;
pub mod characterise;
pub mod design;
mod error;
pub mod files;
pub mod fit;
pub mod identify;
pub mod integrate;
pub mod judge;
pub mod metrics;
pub mod plant;
pub mod record;
pub mod report;
pub mod reproduce;
pub mod run;
pub mod scenario;
pub mod shipped;
pub mod sweep;
pub mod tally;
pub mod tracking;
pub mod verdict;

#[cfg(test)]
mod tests;

pub use error::SimError;
pub use run::{Run, RunOptions, run, run_built, run_controller};
