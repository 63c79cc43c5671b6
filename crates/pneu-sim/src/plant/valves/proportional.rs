//! The single 5/3 proportional valve of the plant (\[Zheng16\] PID baseline, Festo MPYE-class):
//! one spool, the servovalve's orifice model on each side, P fed with spool position `x` and
//! N with `-x`. Its state is the one spool (`x`, `x'`).

use super::{Servovalve, ValveFlows};

/// A validated 5/3 proportional valve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProportionalValve {
    valve: Servovalve,
}

impl ProportionalValve {
    /// A 5/3 valve from one validated servovalve model.
    pub fn new(valve: Servovalve) -> Self {
        ProportionalValve { valve }
    }

    /// The orifice model and spool dynamics.
    pub fn valve(&self) -> &Servovalve {
        &self.valve
    }

    /// Flows into P and N with the spool at `x`.
    #[inline]
    pub fn flows(&self, pp: f64, tp: f64, pn: f64, tn: f64, x: f64) -> (ValveFlows, ValveFlows) {
        (self.valve.flows(pp, tp, x), self.valve.flows(pn, tn, -x))
    }
}
