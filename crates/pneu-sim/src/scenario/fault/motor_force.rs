//! A motor fault: the load motor is commanded to a force while the fault is active.

use serde::{Deserialize, Serialize};

use super::FaultAction;
use crate::bench::Bench;

/// The motor is commanded to `force_n` (N), overriding the scenario's force.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorForce {
    /// Force command (N).
    pub force_n: f64,
}

impl FaultAction for MotorForce {
    fn check(&self, _bench: &Bench) -> Result<(), String> {
        if !self.force_n.is_finite() {
            return Err(format!("force_n = {} must be finite", self.force_n));
        }
        Ok(())
    }

    fn motor(&self, _command_n: f64) -> f64 {
        self.force_n
    }
}
