//! A leak: chamber P leaks to the atmosphere while the fault is active.

use serde::{Deserialize, Serialize};

use super::{FaultAction, PlantFaults};
use crate::bench::Bench;

/// Chamber P leaks to the atmosphere through `area_m2`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Leak {
    /// Leak area (m²).
    pub area_m2: f64,
}

impl FaultAction for Leak {
    fn check(&self, _bench: &Bench) -> Result<(), String> {
        if !(self.area_m2 >= 0.0 && self.area_m2.is_finite()) {
            return Err(format!("area_m2 = {} must be finite and >= 0", self.area_m2));
        }
        Ok(())
    }

    fn plant(&self, faults: &mut PlantFaults) {
        faults.leak_m2 = Some(self.area_m2);
    }
}
