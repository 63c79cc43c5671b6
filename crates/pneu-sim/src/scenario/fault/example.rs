//! The worked example of `docs/extending.md`: a fault kind in one file, registered by one
//! entry of `faults!` (compiled in test builds only; `src/tests/extending.rs` runs it).
//!
//! A chamber pressure sensor drifts: while the fault is active it reads `offset_pa` more than
//! it should, on top of its calibration offset and noise.

use pneu_core::control::Measurement;
use serde::{Deserialize, Serialize};

use super::{Chamber, FaultAction};
use crate::bench::Bench;

/// The pressure sensor of `chamber` reads `offset_pa` high.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PressureDrift {
    /// Which chamber's sensor.
    pub chamber: Chamber,
    /// The added offset (Pa); negative reads low.
    pub offset_pa: f64,
}

impl FaultAction for PressureDrift {
    fn check(&self, _bench: &Bench) -> Result<(), String> {
        if !self.offset_pa.is_finite() {
            return Err(format!("offset_pa = {} must be finite", self.offset_pa));
        }
        Ok(())
    }

    fn sensors(&self, m: &mut Measurement<f64>) {
        match self.chamber {
            Chamber::P => m.pressure_p_pa += self.offset_pa,
            Chamber::N => m.pressure_n_pa += self.offset_pa,
        }
    }
}
