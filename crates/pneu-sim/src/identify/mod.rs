//! Identification: from a recorded log of an actuator to a bench that predicts it.
//! - [`log`]: reading logs (CSV, MCAP), their issues, resampling to the controller period;
//! - [`replay`]: the plant driven by the recorded valve commands and load, against the log;
//! - [`friction`]: friction from the force balance along the recorded motion;
//! - [`subsets`]: the named parameter groups a fit can free, as bench paths;
//! - [`plan`]: an excitation scenario for a chosen set of groups;
//! - [`flow_fit`]: a measured valve characterisation projected onto a valid flow table.
//!
//! The least-squares fits themselves run in Python (`pneu.identify`, SciPy's
//! `least_squares`) on [`replay::Replayer::residuals`] and
//! [`friction::ForceBalance::residuals`]; this module holds everything they evaluate.

pub mod flow_fit;
pub mod friction;
pub mod log;
pub mod plan;
pub mod replay;
pub mod subsets;
