//! A sensor dropout: the signal reads NaN while the fault is active.

use pneu_core::control::Measurement;
use serde::{Deserialize, Serialize};

use super::{FaultAction, SensorSignal};
use crate::bench::Bench;

/// The sensor of `signal` reads NaN (a dropout).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorNan {
    /// Which signal.
    pub signal: SensorSignal,
}

impl FaultAction for SensorNan {
    fn check(&self, _bench: &Bench) -> Result<(), String> {
        Ok(())
    }

    fn sensors(&self, m: &mut Measurement<f64>) {
        match self.signal {
            SensorSignal::Position => m.position_m = f64::NAN,
            SensorSignal::Velocity => m.velocity_m_s = f64::NAN,
            SensorSignal::PressureP => m.pressure_p_pa = f64::NAN,
            SensorSignal::PressureN => m.pressure_n_pa = f64::NAN,
        }
    }
}
