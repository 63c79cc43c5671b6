//! # pneu-sim
//!
//! The simulated test bench of pneu: a plant richer than any controller's model (energy
//! balance with heat exchange, valve dynamics, Stribeck friction, end stops, leakage,
//! sensors with noise and delay), the [Abry16] and [Zheng16] benches as parameter sets, their
//! experiments as data, the multirate runner, metrics, sweeps and MCAP/CSV logs.
//!
//! Erratum A10 (`EQUATIONS.md`): when the plant equals the controller's model, the integral
//! term makes the measured closed-loop stiffness exactly the requested one; the paper's few
//! percent come from what the model leaves out. The realistic bench here has those effects;
//! the ideal bench ([`bench::Abry16Bench::ideal`]) is the sanity check.
#![deny(missing_docs)]

pub mod bench;
pub mod characterise;
pub mod check;
pub mod integrate;
pub mod metrics;
pub mod model_plant;
pub mod plant;
pub mod record;
pub mod reproduce;
pub mod run;
pub mod scenario;
pub mod sweep;

pub use run::{SimError, run_abry16, run_abry16_every, run_zheng16};
