//! A supply fault: the supply pressure changes while the fault is active.

use serde::{Deserialize, Serialize};

use super::{FaultAction, PlantFaults};
use crate::bench::Bench;

/// The supply pressure becomes `pressure_pa` (Pa absolute).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SupplyPressure {
    /// The new supply pressure (Pa).
    pub pressure_pa: f64,
}

impl FaultAction for SupplyPressure {
    fn check(&self, bench: &Bench) -> Result<(), String> {
        let atm = bench.supply.atmosphere_pa;
        if !(self.pressure_pa > atm && self.pressure_pa.is_finite()) {
            return Err(format!(
                "pressure_pa = {} must be finite and above the atmosphere ({atm} Pa)",
                self.pressure_pa
            ));
        }
        Ok(())
    }

    fn plant(&self, faults: &mut PlantFaults) {
        faults.supply_pa = Some(self.pressure_pa);
    }
}
