//! A supply that sags: a pressure regulator feeding a reservoir that every valve of the
//! bench draws from.
//!
//! The bench's `supply.pressure_pa` is the regulator's set pressure: its outlet pressure at
//! zero flow. Under flow the outlet falls below it; regulator datasheets give that fall as a
//! *droop*, the drop `Δp_r` at a rated flow `Q_r` (l/min ANR). Between the regulator and the
//! valves sits a reservoir of volume `V_r` (the receiver, the filter bowl and the supply line).
//! The reservoir's pressure `p_r` is a plant state:
//!
//! ```text
//! q_reg = G (p_set - p_r),       G = ρ0 Q_r / Δp_r                (kg/(s·Pa))
//! dp_r/dt = (r T_s / V_r) (q_reg - q_valves)                      (isothermal reservoir)
//! ```
//!
//! `ρ0 = 1.185 kg/m³` is ISO 8778's standard reference atmosphere (the ANR of the rating), and
//! `q_valves` is what the valves draw from the supply (negative when a chamber above the
//! reservoir pushes air back). The steady sag at a draw `q` is `q/G`: a straight-line droop.
//!
//! *Decisions*, each a stated limit:
//! - **Relieving.** `q_reg` changes sign when the reservoir is above the set pressure: the
//!   regulator vents (the precision regulators of servo-pneumatic rigs relieve). The law stays
//!   smooth, which suits RK4.
//! - **Linear droop.** One conductance `G` over the whole range: the flow characteristic of a
//!   regulator datasheet is close to a straight line up to its rated flow, and the bench does
//!   not model the regulator's own upstream supply (its choking near full flow).
//! - **Isothermal reservoir** at the supply temperature: a receiver's metal walls and its
//!   slow pressure changes keep it near its wall temperature.
//! - **No regulator dynamics** beyond the reservoir: a diaphragm regulator's own response
//!   (a few ms to tens of ms) is folded into `V_r`.
//!
//! Without a `[supply.regulator]` table the supply is the constant pressure it always was,
//! bit for bit: the valves see `supply.pressure_pa` and the state never moves.

use pneu_core::ParamError;
use pneu_core::check;
use pneu_core::flow::ISO6358_DENSITY_KG_M3;
use serde::{Deserialize, Serialize};

/// The regulator and reservoir of a bench's supply, as the bench file describes them
/// (`[supply.regulator]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegulatorSpec {
    /// Volume between the regulator and the valves (m³): receiver, filter bowl and supply
    /// line. A 1 l receiver is 1e-3.
    pub reservoir_volume_m3: f64,
    /// The regulator's droop: the fall of its outlet pressure below the set pressure at the
    /// rated flow (Pa).
    pub droop_pa: f64,
    /// The flow at which the droop is rated (l/min ANR, ISO 8778).
    pub rated_flow_l_min: f64,
}

impl RegulatorSpec {
    /// A `[supply.regulator]` table from its JSON form (as `pneu.Bench.new(regulator=...)`
    /// gives it), not yet validated.
    pub fn from_json(text: &str) -> Result<Self, crate::error::SimError> {
        crate::files::parse_json(text, "supply.regulator")
    }

    /// Validates the spec for a supply of gas constant `r` (J/(kg·K)) at `t_k` (K): every
    /// field positive and finite.
    pub fn build(&self, r: f64, t_k: f64) -> Result<Regulator, ParamError> {
        check::positive("reservoir_volume_m3", self.reservoir_volume_m3)?;
        check::positive("droop_pa", self.droop_pa)?;
        check::positive("rated_flow_l_min", self.rated_flow_l_min)?;
        let g = ISO6358_DENSITY_KG_M3 * self.rated_flow_l_min / 60_000.0 / self.droop_pa;
        Ok(Regulator { conductance_kg_s_pa: g, capacity_pa_per_kg: r * t_k / self.reservoir_volume_m3 })
    }
}

/// A validated regulator and reservoir.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Regulator {
    conductance_kg_s_pa: f64,
    capacity_pa_per_kg: f64,
}

impl Regulator {
    /// The regulator's flow conductance `G = ρ0 Q_r / Δp_r` (kg/(s·Pa)).
    pub fn conductance_kg_s_pa(&self) -> f64 {
        self.conductance_kg_s_pa
    }

    /// `dp_r/dt` (Pa/s) of the reservoir at `p_r_pa` under the set pressure `set_pa` while the
    /// valves draw `draw_kg_s` (kg/s).
    #[inline]
    pub fn pressure_rate(&self, set_pa: f64, p_r_pa: f64, draw_kg_s: f64) -> f64 {
        self.capacity_pa_per_kg * (self.conductance_kg_s_pa * (set_pa - p_r_pa) - draw_kg_s)
    }

    /// The reservoir's rate `G r T_s / V_r` (1/s): its one linear mode, for the plant-step
    /// check. Its time constant is the inverse.
    pub fn rate_per_s(&self) -> f64 {
        self.conductance_kg_s_pa * self.capacity_pa_per_kg
    }

    /// The steady sag (Pa) below the set pressure at a draw of `q_kg_s` (kg/s): `q/G`.
    pub fn sag_pa(&self, q_kg_s: f64) -> f64 {
        q_kg_s / self.conductance_kg_s_pa
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conductance_and_rate_by_hand() {
        // 0.3 bar at 1000 l/min ANR: 1.185 kg/m³ × (1/60) m³/s = 0.01975 kg/s over 3e4 Pa
        let s = RegulatorSpec { reservoir_volume_m3: 1e-3, droop_pa: 3e4, rated_flow_l_min: 1000.0 };
        let r = s.build(287.0, 293.0).unwrap();
        let g = 1.185 / 60.0 / 3e4;
        assert!((r.conductance_kg_s_pa() - g).abs() <= 1e-15 * g);
        assert!((r.rate_per_s() - g * 287.0 * 293.0 / 1e-3).abs() <= 1e-12 * r.rate_per_s());
        assert!((r.sag_pa(1.185 / 60.0) - 3e4).abs() < 1e-9);
        // at the set pressure with no draw the reservoir holds still; a draw lowers it
        assert_eq!(r.pressure_rate(6e5, 6e5, 0.0), 0.0);
        assert!(r.pressure_rate(6e5, 6e5, 0.01) < 0.0);
        // steady at the sag
        assert!(r.pressure_rate(6e5, 6e5 - r.sag_pa(0.01), 0.01).abs() < 1e-6);
    }

    #[test]
    fn refuses_by_name() {
        let ok = RegulatorSpec { reservoir_volume_m3: 1e-3, droop_pa: 3e4, rated_flow_l_min: 1000.0 };
        for (bad, name) in [
            (RegulatorSpec { reservoir_volume_m3: 0.0, ..ok }, "reservoir_volume_m3"),
            (RegulatorSpec { droop_pa: -1.0, ..ok }, "droop_pa"),
            (RegulatorSpec { rated_flow_l_min: f64::NAN, ..ok }, "rated_flow_l_min"),
            (RegulatorSpec { droop_pa: f64::INFINITY, ..ok }, "droop_pa"),
        ] {
            let e = bad.build(287.0, 293.0).unwrap_err().to_string();
            assert!(e.contains(name), "{e}");
        }
    }
}
