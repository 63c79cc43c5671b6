//! Fault injection as data: what goes wrong, from when to when.

use serde::{Deserialize, Serialize};

/// A sensor signal a fault can corrupt.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SensorSignal {
    /// Position.
    Position,
    /// Velocity.
    Velocity,
    /// Chamber P (a) pressure.
    PressureP,
    /// Chamber N (b) pressure.
    PressureN,
}

/// A chamber.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Chamber {
    /// P (a).
    P,
    /// N (b).
    N,
}

/// What goes wrong.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum FaultKind {
    /// The sensor reads NaN (a dropout).
    SensorNan {
        /// Which signal.
        signal: SensorSignal,
    },
    /// A servovalve ignores its command and stays at `voltage_v`.
    ValveStuck {
        /// Which valve.
        chamber: Chamber,
        /// The voltage it is stuck at (V).
        voltage_v: f64,
    },
    /// The supply pressure changes (Pa absolute).
    SupplyPressure {
        /// The new supply pressure (Pa).
        pressure_pa: f64,
    },
    /// The motor is commanded to this force (N), overriding the scenario.
    MotorForce {
        /// Force command (N).
        force_n: f64,
    },
    /// Chamber P leaks to atmosphere through this area (m²).
    Leak {
        /// Leak area (m²).
        area_m2: f64,
    },
}

/// A fault active over `[start_s, end_s)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FaultEvent {
    /// Start (s).
    pub start_s: f64,
    /// End (s).
    pub end_s: f64,
    /// What goes wrong.
    pub kind: FaultKind,
}

impl FaultEvent {
    /// `true` while active at `t_s`.
    pub fn active(&self, t_s: f64) -> bool {
        t_s >= self.start_s && t_s < self.end_s
    }
}
