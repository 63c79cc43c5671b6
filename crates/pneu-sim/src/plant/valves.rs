//! The valves of the plant: the proportional servovalve with second-order spool dynamics, the
//! three-position on/off valve with a finite opening time, and the ideal flow source. All
//! flows go through core's nozzle law ([Zheng16] (21)-(26)), evaluated through its flow-function
//! table ([`FluxTable`], 5e-6 of the choked flux from the exact law, 4× cheaper); the
//! servovalve orifice areas
//! through core's [`ServovalveModel`], the model the default flow table is generated from.

use pneu_core::ParamError;
use pneu_core::flow::{FluxTable, Nozzle, NozzleParams, ServovalveModel, ServovalveParams};
use pneu_core::predictor::ValvePosition;
use serde::{Deserialize, Serialize};

/// A proportional servovalve of the plant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ServovalvePlantParams {
    /// Steady-state orifice model (areas, overlap, voltage map, nozzle law).
    pub model: ServovalveParams<f64>,
    /// Spool natural frequency (Hz). Default 100: the MPYE is about ten times faster than
    /// the roughly 100 ms pressure response ([Abry16] Sec. II).
    pub natural_frequency_hz: f64,
    /// Spool damping ratio. Default 0.7.
    pub damping_ratio: f64,
    /// Leakage area always open on both orifices (m²). Default 2e-8 (*assumption:* about
    /// 1 % of full flow at neutral, typical of a zero-lap spool valve).
    pub leakage_area_m2: f64,
}

impl Default for ServovalvePlantParams {
    fn default() -> Self {
        ServovalvePlantParams {
            model: ServovalveParams::default(),
            natural_frequency_hz: 100.0,
            damping_ratio: 0.7,
            leakage_area_m2: 2e-8,
        }
    }
}

/// Flows of one valve into one chamber.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ValveFlows {
    /// Net mass flow into the chamber (kg/s).
    pub net_kg_s: f64,
    /// Part drawn from the supply (kg/s, >= 0 unless the chamber is above supply).
    pub from_supply_kg_s: f64,
}

/// A validated servovalve of the plant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Servovalve {
    p: ServovalvePlantParams,
    model: ServovalveModel<f64>,
    nozzle: FluxTable<f64>,
    wn: f64,
}

impl Servovalve {
    /// Validates the orifice model, frequency `> 0`, damping `> 0`, leakage `>= 0`.
    pub fn new(p: ServovalvePlantParams) -> Result<Self, ParamError> {
        let model = ServovalveModel::new(p.model)?;
        let nozzle = FluxTable::new(Nozzle::new(p.model.nozzle)?);
        crate::check::positive("natural_frequency_hz", p.natural_frequency_hz)?;
        crate::check::positive("damping_ratio", p.damping_ratio)?;
        crate::check::non_negative("leakage_area_m2", p.leakage_area_m2)?;
        Ok(Servovalve { p, model, nozzle, wn: 2.0 * std::f64::consts::PI * p.natural_frequency_hz })
    }

    /// The parameters.
    pub fn params(&self) -> &ServovalvePlantParams {
        &self.p
    }

    /// The steady-state orifice model.
    pub fn model(&self) -> &ServovalveModel<f64> {
        &self.model
    }

    /// Spool acceleration (1/s²) of the normalised spool `x` toward the position commanded by
    /// `u_v`: `x'' = wn²*(x_cmd - x) - 2*zeta*wn*x'`.
    #[inline]
    pub fn spool_acceleration(&self, x: f64, xdot: f64, u_v: f64) -> f64 {
        let target = self.model.spool_position(u_v);
        self.wn * self.wn * (target - x) - 2.0 * self.p.damping_ratio * self.wn * xdot
    }

    /// Flows into a chamber at pressure `p_pa`, temperature `t_k`, with the spool at `x`.
    /// Outflow flux is scaled by `sqrt(T_nozzle/T)` for the chamber's own temperature.
    #[inline]
    pub fn flows(&self, p_pa: f64, t_k: f64, x: f64) -> ValveFlows {
        let (a_s, a_e) = self.model.orifice_areas(x.clamp(-1.0, 1.0));
        let leak = self.p.leakage_area_m2;
        let m = self.model.params();
        let temp_scale = (m.nozzle.temperature_k / t_k).sqrt();
        let q_s = self.nozzle.mass_flow(a_s + leak, m.supply_pressure_pa, p_pa);
        let q_s = if q_s < 0.0 { q_s * temp_scale } else { q_s };
        let q_e = self.nozzle.mass_flow(a_e + leak, p_pa, m.exhaust_pressure_pa);
        let q_e = if q_e > 0.0 { q_e * temp_scale } else { q_e };
        ValveFlows { net_kg_s: q_s - q_e, from_supply_kg_s: q_s }
    }

    /// Steady-state flow (kg/s) into a chamber at `p_pa` (at the nozzle temperature) for
    /// voltage `u_v`: what a bench characterisation measures.
    pub fn steady_flow(&self, p_pa: f64, u_v: f64) -> f64 {
        self.flows(p_pa, self.model.params().nozzle.temperature_k, self.model.spool_position(u_v)).net_kg_s
    }
}

/// A three-position closed-centre on/off valve of the plant (SMC VQ1300K-like).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OnOffValveParams {
    /// Nozzle law.
    pub nozzle: NozzleParams<f64>,
    /// Opening area when fully open (m²). Default 2.5e-6.
    pub area_m2: f64,
    /// Dead time from a command to the start of the opening or closing (s). Default 5e-3.
    /// Applied by the runner as a whole number of controller periods.
    pub delay_s: f64,
    /// Time constant of the opening and closing once it starts (s). Default 1e-3.
    pub opening_time_s: f64,
    /// Supply pressure (Pa absolute).
    pub supply_pressure_pa: f64,
    /// Exhaust pressure (Pa absolute).
    pub exhaust_pressure_pa: f64,
}

impl Default for OnOffValveParams {
    fn default() -> Self {
        OnOffValveParams {
            nozzle: NozzleParams::default(),
            area_m2: 2.5e-6,
            delay_s: 5e-3,
            opening_time_s: 1e-3,
            supply_pressure_pa: 653e3,
            exhaust_pressure_pa: 101_325.0,
        }
    }
}

/// A validated on/off valve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OnOffValve {
    p: OnOffValveParams,
    nozzle: FluxTable<f64>,
}

impl OnOffValve {
    /// Validates area `> 0`, delay `>= 0`, opening time `> 0`, pressures.
    pub fn new(p: OnOffValveParams) -> Result<Self, ParamError> {
        let nozzle = FluxTable::new(Nozzle::new(p.nozzle)?);
        crate::check::positive("area_m2", p.area_m2)?;
        crate::check::non_negative("delay_s", p.delay_s)?;
        crate::check::positive("opening_time_s", p.opening_time_s)?;
        crate::check::positive("exhaust_pressure_pa", p.exhaust_pressure_pa)?;
        crate::check::greater("supply_pressure_pa", p.supply_pressure_pa, p.exhaust_pressure_pa)?;
        Ok(OnOffValve { p, nozzle })
    }

    /// The parameters.
    pub fn params(&self) -> &OnOffValveParams {
        &self.p
    }

    /// Rates `(d a_supply/dt, d a_exhaust/dt)` of the openings (1/s) toward the position
    /// `pos` that reached the valve.
    #[inline]
    pub fn opening_rates(&self, a_supply: f64, a_exhaust: f64, pos: ValvePosition) -> (f64, f64) {
        let (ts, te) = match pos {
            ValvePosition::Closed => (0.0, 0.0),
            ValvePosition::Supply => (1.0, 0.0),
            ValvePosition::Exhaust => (0.0, 1.0),
        };
        let tau = self.p.opening_time_s;
        ((ts - a_supply) / tau, (te - a_exhaust) / tau)
    }

    /// Flows into a chamber at `p_pa`, `t_k` with openings `a_supply`, `a_exhaust` ∈ [0, 1].
    #[inline]
    pub fn flows(&self, p_pa: f64, t_k: f64, a_supply: f64, a_exhaust: f64) -> ValveFlows {
        let av = self.p.area_m2;
        let temp_scale = (self.p.nozzle.temperature_k / t_k).sqrt();
        let q_s = self.nozzle.mass_flow(av * a_supply.clamp(0.0, 1.0), self.p.supply_pressure_pa, p_pa);
        let q_s = if q_s < 0.0 { q_s * temp_scale } else { q_s };
        let q_e = self.nozzle.mass_flow(av * a_exhaust.clamp(0.0, 1.0), p_pa, self.p.exhaust_pressure_pa);
        let q_e = if q_e > 0.0 { q_e * temp_scale } else { q_e };
        ValveFlows { net_kg_s: q_s - q_e, from_supply_kg_s: q_s }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn servovalve_steady_state_matches_core_model_plus_leakage() {
        let v = Servovalve::new(ServovalvePlantParams { leakage_area_m2: 0.0, ..Default::default() }).unwrap();
        for &(p, u) in &[(1e5, 10.0), (7e5, 0.0), (4e5, 6.3), (2e5, 3.1)] {
            // the flux table is within 2e-5 of the exact law's choked flux (25 g/s here)
            assert!((v.steady_flow(p, u) - v.model().flow(p, u)).abs() < 2e-5 * 0.025);
        }
        let leaky = Servovalve::new(ServovalvePlantParams::default()).unwrap();
        // at neutral a leaky valve settles the chamber between supply and exhaust
        assert!(leaky.steady_flow(1.5e5, 5.0) > 0.0 && leaky.steady_flow(6.5e5, 5.0) < 0.0);
    }

    #[test]
    fn spool_settles_on_its_command() {
        let v = Servovalve::new(ServovalvePlantParams::default()).unwrap();
        let (mut x, mut xd) = (0.0, 0.0);
        // 0.1 s = 43 time constants 1/(zeta*wn) of semi-implicit Euler at 1 us
        for _ in 0..100_000 {
            let a = v.spool_acceleration(x, xd, 7.5);
            xd += 1e-6 * a;
            x += 1e-6 * xd;
        }
        assert!((x - 0.5).abs() < 1e-6);
    }
}
