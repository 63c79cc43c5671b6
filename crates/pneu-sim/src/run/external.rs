//! A controller given at run time, in place of the bench's: a Python object through the
//! bindings (`pneu.simulate(..., controller=obj)`), or any other [`ExternalController`]. It
//! runs in the same loop as a built-in controller, so its runs get the same trace, report,
//! verdict, figures and logs.
//!
//! Unlike a [`pneu_core::control::Controller`], its step may fail (the Python code raised,
//! returned the wrong shape or a non-finite command). The run then stops at that sample:
//! the trace keeps every sample before it, and [`super::Run::stopped`] names the sample, its
//! time and the controller's error. Nothing recorded is lost, and no plant step runs on a
//! command that was not given.

use pneu_core::control::{CommandKind, Measurement, References};

/// A controller supplied at run time.
pub trait ExternalController {
    /// The command kind it produces; the run refuses a bench whose valves take another.
    fn command_kind(&self) -> CommandKind;
    /// Its sample period (s).
    fn sample_period_s(&self) -> f64;
    /// Names, with unit suffixes, of the terms its step writes (trace columns after the
    /// command).
    fn term_names(&self) -> Vec<String>;
    /// Clears its state (before the run, and when an open-loop window ends).
    fn reset(&mut self) -> Result<(), String>;
    /// Takes the scenario's `(Kcl (N/m), Bcl (N·s/m) or None for the (43) minimum)` when its
    /// tuning schedule changes. `Ok(false)`: this controller has no such tuning, and the run
    /// notes that the schedule was not used.
    fn set_tuning(&mut self, kcl_n_per_m: f64, bcl_n_s_per_m: Option<f64>) -> Result<bool, String>;
    /// One sample at `t_s` (s): the command values in the order of
    /// [`CommandKind::column_names`] (a second value is ignored for one-value kinds), with the
    /// terms written into `terms` (as many as [`ExternalController::term_names`]).
    fn step(
        &mut self,
        t_s: f64,
        m: &Measurement<f64>,
        r: &References<f64>,
        terms: &mut [f64],
    ) -> Result<[f64; 2], String>;
}

/// Where and why a run stopped before its end.
#[derive(Debug, Clone, PartialEq)]
pub struct Stopped {
    /// The controller sample (0-based) whose step failed; the trace holds the ones before.
    pub sample: usize,
    /// Its time (s).
    pub time_s: f64,
    /// The controller's error.
    pub reason: String,
}

impl std::fmt::Display for Stopped {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "the controller failed at sample {} (t = {} s): {}", self.sample, self.time_s, self.reason)
    }
}
