//! A stuck servovalve: it ignores its command and holds a voltage while the fault is active.

use pneu_core::control::Command;
use serde::{Deserialize, Serialize};

use super::{Chamber, FaultAction};
use crate::bench::Bench;

/// The servovalve of `chamber` stays at `voltage_v`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ValveStuck {
    /// Which valve.
    pub chamber: Chamber,
    /// The voltage it is stuck at (V).
    pub voltage_v: f64,
}

impl FaultAction for ValveStuck {
    /// A stuck valve needs servovalves (one valve per chamber, driven by a voltage).
    fn check(&self, bench: &Bench) -> Result<(), String> {
        if bench.valves.kind() != pneu_core::control::CommandKind::Servo {
            return Err(format!("valve_stuck acts on a servovalve; the bench's valves are {}", bench.valves.name()));
        }
        if !self.voltage_v.is_finite() {
            return Err(format!("voltage_v = {} must be finite", self.voltage_v));
        }
        Ok(())
    }

    fn valves(&self, cmd: &mut Command<f64>) {
        if let Command::Servo { voltage_p_v, voltage_n_v } = cmd {
            match self.chamber {
                Chamber::P => *voltage_p_v = self.voltage_v,
                Chamber::N => *voltage_n_v = self.voltage_v,
            }
        }
    }
}
