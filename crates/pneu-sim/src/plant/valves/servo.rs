//! The proportional servovalve of the plant (\[Abry16\] Sec. II, Festo MPYE-class): core's
//! steady-state orifice model [`ServovalveModel`] (the model the default flow table is
//! generated from) behind second-order spool dynamics, with leakage. Flows go through core's
//! nozzle law (\[Zheng16\] (21)-(26)) evaluated through its flow-function table ([`FluxTable`],
//! 5e-6 of the choked flux from the exact law, 4× cheaper), or, for a valve described by its
//! datasheet (`[valves.datasheet]`), through the ISO 6358 law ([`super::datasheet`]).

use pneu_core::ParamError;
use pneu_core::flow::{FluxTable, Nozzle, ServovalveModel, ServovalveParams};
use serde::{Deserialize, Serialize};

use pneu_core::control::{Command, CommandKind};

use super::datasheet::{Iso6358Orifices, Iso6358Valve, SPOOL_LEAKAGE_RATIO, ValveDatasheet, refuse_beside_datasheet};
use super::{Supply, ValveFlows, ValveMode, ValveModel, ValveUnit, Valves};
use crate::fit::FitParameter;

/// A servovalve as a bench describes it: the valve's own properties. The supply, the exhaust
/// (atmosphere) and the gas come from the bench. Written out, a spec with a datasheet leaves
/// the nozzle-law fields out (see [`ServovalveSpec::datasheet`]).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ServovalveSpec {
    /// Supply orifice area at full opening (m²). Default 1.891e-5 (25 g/s choked from 7 bar).
    pub supply_area_m2: f64,
    /// Exhaust orifice area at full opening (m²). Default 1.134e-5 (15 g/s from 7 bar).
    pub exhaust_area_m2: f64,
    /// Spool overlap as a fraction of the half travel, [0, 1). Default 0.06.
    pub overlap: f64,
    /// Voltage at which the spool is centred (V). Default 5.
    pub neutral_voltage_v: f64,
    /// Voltage from neutral to full opening (V). Default 5.
    pub half_span_v: f64,
    /// Discharge coefficient `Cf` of the orifices, (0, 1]. Default 0.8.
    pub discharge_coefficient: f64,
    /// Critical pressure ratio `Cr` of the orifices, (0, 1). Default 0.5.
    pub critical_ratio: f64,
    /// Spool natural frequency (Hz). Default 100.
    pub natural_frequency_hz: f64,
    /// Spool damping ratio. Default 0.7.
    pub damping_ratio: f64,
    /// Leakage area always open on both orifices (m²). Default 2e-8.
    pub leakage_area_m2: f64,
    /// Dead time (s) between a command and the spool's response: a fieldbus or a driver's
    /// latency, rounded to whole controller periods by the loop. Default 0 (left out of the
    /// file).
    pub dead_time_s: f64,
    /// The flow as the valve's datasheet gives it (ISO 6358 `C` and `b`, or `Cv`, `Kv`,
    /// `Qn`): the orifices then follow the ISO 6358 law, and the nozzle-law fields above
    /// (`supply_area_m2`, `exhaust_area_m2`, `discharge_coefficient`, `critical_ratio`,
    /// `leakage_area_m2`) must be left out. Default none (left out of the file).
    pub datasheet: Option<ValveDatasheet>,
}

impl Serialize for ServovalveSpec {
    fn serialize<S: serde::Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let orifices = self.datasheet.is_none();
        let mut st = ser.serialize_struct("ServovalveSpec", 12)?;
        let nozzle_field = |st: &mut S::SerializeStruct, key: &'static str, v: f64| {
            if orifices { st.serialize_field(key, &v) } else { st.skip_field(key) }
        };
        nozzle_field(&mut st, "supply_area_m2", self.supply_area_m2)?;
        nozzle_field(&mut st, "exhaust_area_m2", self.exhaust_area_m2)?;
        st.serialize_field("overlap", &self.overlap)?;
        st.serialize_field("neutral_voltage_v", &self.neutral_voltage_v)?;
        st.serialize_field("half_span_v", &self.half_span_v)?;
        nozzle_field(&mut st, "discharge_coefficient", self.discharge_coefficient)?;
        nozzle_field(&mut st, "critical_ratio", self.critical_ratio)?;
        st.serialize_field("natural_frequency_hz", &self.natural_frequency_hz)?;
        st.serialize_field("damping_ratio", &self.damping_ratio)?;
        nozzle_field(&mut st, "leakage_area_m2", self.leakage_area_m2)?;
        if is_zero(&self.dead_time_s) {
            st.skip_field("dead_time_s")?;
        } else {
            st.serialize_field("dead_time_s", &self.dead_time_s)?;
        }
        match &self.datasheet {
            Some(d) => st.serialize_field("datasheet", d)?,
            None => st.skip_field("datasheet")?,
        }
        st.end()
    }
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl Default for ServovalveSpec {
    fn default() -> Self {
        let p = ServovalvePlantParams::default();
        let m = p.model;
        ServovalveSpec {
            supply_area_m2: m.supply_area_m2,
            exhaust_area_m2: m.exhaust_area_m2,
            overlap: m.overlap,
            neutral_voltage_v: m.neutral_voltage_v,
            half_span_v: m.half_span_v,
            discharge_coefficient: m.nozzle.discharge_coefficient,
            critical_ratio: m.nozzle.critical_ratio,
            natural_frequency_hz: p.natural_frequency_hz,
            damping_ratio: p.damping_ratio,
            leakage_area_m2: p.leakage_area_m2,
            dead_time_s: p.dead_time_s,
            datasheet: None,
        }
    }
}

impl ServovalveSpec {
    /// The plant valve at the bench's supply and gas. With a datasheet, its orifices are
    /// resolved, and a nozzle-law field set beside it is refused by name.
    pub fn plant_params(&self, supply: &Supply) -> Result<ServovalvePlantParams, ParamError> {
        let iso6358 = match &self.datasheet {
            None => None,
            Some(d) => {
                let n = ServovalveSpec::default();
                refuse_beside_datasheet(&[
                    ("supply_area_m2", self.supply_area_m2 == n.supply_area_m2),
                    ("exhaust_area_m2", self.exhaust_area_m2 == n.exhaust_area_m2),
                    ("discharge_coefficient", self.discharge_coefficient == n.discharge_coefficient),
                    ("critical_ratio", self.critical_ratio == n.critical_ratio),
                    ("leakage_area_m2", self.leakage_area_m2 == n.leakage_area_m2),
                ])?;
                Some(d.orifices(SPOOL_LEAKAGE_RATIO)?)
            }
        };
        Ok(ServovalvePlantParams {
            model: ServovalveParams {
                supply_pressure_pa: supply.pressure_pa,
                exhaust_pressure_pa: supply.atmosphere_pa,
                supply_area_m2: self.supply_area_m2,
                exhaust_area_m2: self.exhaust_area_m2,
                overlap: self.overlap,
                neutral_voltage_v: self.neutral_voltage_v,
                half_span_v: self.half_span_v,
                nozzle: supply.nozzle(self.discharge_coefficient, self.critical_ratio),
            },
            natural_frequency_hz: self.natural_frequency_hz,
            damping_ratio: self.damping_ratio,
            leakage_area_m2: self.leakage_area_m2,
            dead_time_s: self.dead_time_s,
            iso6358,
        })
    }
}

/// A proportional servovalve of the plant, with the supply it is connected to.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ServovalvePlantParams {
    /// Steady-state orifice model (areas, overlap, voltage map, nozzle law).
    pub model: ServovalveParams<f64>,
    /// Spool natural frequency (Hz). Default 100: the MPYE is about ten times faster than
    /// the roughly 100 ms pressure response (\[Abry16\] Sec. II).
    pub natural_frequency_hz: f64,
    /// Spool damping ratio. Default 0.7.
    pub damping_ratio: f64,
    /// Leakage area always open on both orifices (m²). Default 2e-8 (*assumption:* about
    /// 1 % of full flow at neutral, typical of a zero-lap spool valve).
    pub leakage_area_m2: f64,
    /// Dead time (s) before the spool responds to a command. Default 0.
    pub dead_time_s: f64,
    /// ISO 6358 orifices from a datasheet, in place of the nozzle law and `leakage_area_m2`
    /// (the model's areas and nozzle are then not used for flows). Default none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub iso6358: Option<Iso6358Orifices>,
}

impl Default for ServovalvePlantParams {
    fn default() -> Self {
        ServovalvePlantParams {
            model: ServovalveParams::default(),
            natural_frequency_hz: 100.0,
            damping_ratio: 0.7,
            leakage_area_m2: 2e-8,
            dead_time_s: 0.0,
            iso6358: None,
        }
    }
}

/// A validated servovalve of the plant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Servovalve {
    p: ServovalvePlantParams,
    model: ServovalveModel<f64>,
    nozzle: FluxTable<f64>,
    iso6358: Option<Iso6358Valve>,
    wn: f64,
}

impl Servovalve {
    /// Validates the orifice model, frequency `> 0`, damping `> 0`, leakage `>= 0`.
    pub fn new(p: ServovalvePlantParams) -> Result<Self, ParamError> {
        let model = ServovalveModel::new(p.model)?;
        let nozzle = FluxTable::new(Nozzle::new(p.model.nozzle)?);
        pneu_core::check::positive("natural_frequency_hz", p.natural_frequency_hz)?;
        pneu_core::check::positive("damping_ratio", p.damping_ratio)?;
        pneu_core::check::non_negative("leakage_area_m2", p.leakage_area_m2)?;
        pneu_core::check::non_negative("dead_time_s", p.dead_time_s)?;
        let iso6358 = p.iso6358.map(Iso6358Valve::new).transpose()?;
        Ok(Servovalve { p, model, nozzle, iso6358, wn: 2.0 * std::f64::consts::PI * p.natural_frequency_hz })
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
    /// Outflow flux is scaled by `sqrt(T_nozzle/T)` for the chamber's own temperature (the ISO
    /// 6358 law takes the upstream side's temperature itself).
    #[inline]
    pub fn flows(&self, p_pa: f64, t_k: f64, x: f64) -> ValveFlows {
        self.flows_from(self.model.params().supply_pressure_pa, p_pa, t_k, x)
    }

    /// [`Servovalve::flows`] fed from a supply at `supply_pa` (Pa absolute) in place of the
    /// pressure the valve was built for: a regulator's reservoir.
    #[inline]
    pub fn flows_from(&self, supply_pa: f64, p_pa: f64, t_k: f64, x: f64) -> ValveFlows {
        if let Some(iso) = &self.iso6358 {
            let open = self.model.openings(x.clamp(-1.0, 1.0));
            let m = self.model.params();
            return iso.flows(p_pa, t_k, open, supply_pa, m.exhaust_pressure_pa, m.nozzle.temperature_k);
        }
        let (a_s, a_e) = self.model.orifice_areas(x.clamp(-1.0, 1.0));
        let leak = self.p.leakage_area_m2;
        let m = self.model.params();
        let temp_scale = (m.nozzle.temperature_k / t_k).sqrt();
        let q_s = self.nozzle.mass_flow(a_s + leak, supply_pa, p_pa);
        let q_s = if q_s < 0.0 { q_s * temp_scale } else { q_s };
        let q_e = self.nozzle.mass_flow(a_e + leak, p_pa, m.exhaust_pressure_pa);
        let q_e = if q_e > 0.0 { q_e * temp_scale } else { q_e };
        ValveFlows { net_kg_s: q_s - q_e, from_supply_kg_s: q_s }
    }

    /// The same valve on another supply pressure (Pa absolute), for a supply fault.
    pub fn with_supply(&self, pressure_pa: f64) -> Result<Self, ParamError> {
        let mut p = self.p;
        p.model.supply_pressure_pa = pressure_pa;
        Servovalve::new(p)
    }

    /// Steady-state flow (kg/s) into a chamber at `p_pa` (at the nozzle temperature) for
    /// voltage `u_v`: what a bench characterisation measures.
    pub fn steady_flow(&self, p_pa: f64, u_v: f64) -> f64 {
        self.flows(p_pa, self.model.params().nozzle.temperature_k, self.model.spool_position(u_v)).net_kg_s
    }
}

impl ValveUnit for ServovalveSpec {
    fn build(&self, supply: &Supply) -> Result<Valves, ParamError> {
        Ok(Valves::Servo(Servovalve::new(self.plant_params(supply)?)?))
    }

    fn kind(&self) -> CommandKind {
        CommandKind::Servo
    }

    fn modes(&self) -> Vec<ValveMode> {
        vec![ValveMode { name: "valve spool", rate_per_s: 2.0 * std::f64::consts::PI * self.natural_frequency_hz }]
    }

    fn fit_parameters(&self, group: &str, plant_step_s: f64) -> Result<Vec<FitParameter>, String> {
        self.spool_fit_parameters(group, plant_step_s)
    }

    fn pulse(&self, u: f64) -> Option<(Vec<f64>, Vec<f64>)> {
        let (u0, d) = (self.neutral_voltage_v, u * self.half_span_v);
        Some((vec![u0 + d, u0 - d], vec![u0, u0]))
    }

    fn linearisable(&mut self) {
        self.overlap = 0.0;
    }

    fn datasheet(&self) -> Option<&super::ValveDatasheet> {
        self.datasheet.as_ref()
    }
}

impl ServovalveSpec {
    /// The fit parameters of a spool valve (this servovalve, or the 5/3 valve's spool): its
    /// gain (the areas), overlap and bandwidth, leakage, and nozzle.
    pub(super) fn spool_fit_parameters(&self, group: &str, plant_step_s: f64) -> Result<Vec<FitParameter>, String> {
        let par = FitParameter::new;
        if let Some(d) = &self.datasheet {
            // a datasheet valve: its rating, its b and its leakage, in place of the areas,
            // the discharge coefficient and the leakage area
            let spool = self.spool_fit_parameters_without_flow(group, plant_step_s);
            let (rating, b) = d.fit_parameters();
            return Ok(match group {
                "valve" => [vec![rating], spool].concat(),
                "leakage" => {
                    vec![par(&["valves.datasheet.leakage_ratio"], d.leakage_ratio_or(SPOOL_LEAKAGE_RATIO), 0.0, 0.1)]
                }
                "nozzle" => vec![b],
                "switching" => return Err("switching delay and opening time are the on/off valve's".into()),
                _ => Vec::new(),
            });
        }
        Ok(match group {
            "valve" => [
                vec![
                    par(&["valves.supply_area_m2"], self.supply_area_m2, 1e-9, 1e-2),
                    par(&["valves.exhaust_area_m2"], self.exhaust_area_m2, 1e-9, 1e-2),
                ],
                self.spool_fit_parameters_without_flow(group, plant_step_s),
            ]
            .concat(),
            "leakage" => vec![par(&["valves.leakage_area_m2"], self.leakage_area_m2, 0.0, 1e-4)],
            "nozzle" => vec![par(&["valves.discharge_coefficient"], self.discharge_coefficient, 0.05, 1.0)],
            "switching" => return Err("switching delay and opening time are the on/off valve's".into()),
            _ => Vec::new(),
        })
    }

    /// The spool's own fit parameters (overlap, bandwidth) of group `valve`.
    fn spool_fit_parameters_without_flow(&self, group: &str, plant_step_s: f64) -> Vec<FitParameter> {
        let par = FitParameter::new;
        match group {
            "valve" => vec![
                par(&["valves.overlap"], self.overlap, 0.0, 0.9),
                // (RK4 holds the spool for ω·h below 2.8: kept below 1.9)
                par(&["valves.natural_frequency_hz"], self.natural_frequency_hz, 1.0, 0.3 / plant_step_s),
            ],
            _ => Vec::new(),
        }
    }

    /// Scales the valve's flow capacity by `scale` (the areas, or the datasheet's rating),
    /// as a larger valve of the same family; returns the field changed and its new value.
    pub fn scale_flow(&mut self, scale: f64) -> (String, f64) {
        match &mut self.datasheet {
            Some(d) => {
                d.scale(scale);
                let (name, v) = d.rating();
                (format!("datasheet.{name}"), v)
            }
            None => {
                self.supply_area_m2 *= scale;
                self.exhaust_area_m2 *= scale;
                ("supply_area_m2".into(), self.supply_area_m2)
            }
        }
    }
}

impl ValveModel for Servovalve {
    fn kind(&self) -> CommandKind {
        CommandKind::Servo
    }

    fn dead_time_s(&self) -> f64 {
        self.p.dead_time_s
    }

    fn idle_command(&self) -> Command<f64> {
        let u0 = self.model.params().neutral_voltage_v;
        Command::Servo { voltage_p_v: u0, voltage_n_v: u0 }
    }

    fn with_supply(&self, pressure_pa: f64) -> Result<Valves, ParamError> {
        Ok(Valves::Servo(Servovalve::with_supply(self, pressure_pa)?))
    }

    fn max_flows(&self, p_pa: [f64; 2], t_k: f64) -> [(f64, f64); 2] {
        p_pa.map(|p| (self.flows(p, t_k, 1.0).net_kg_s, -self.flows(p, t_k, -1.0).net_kg_s))
    }

    fn supply_pressure_pa(&self) -> Option<f64> {
        Some(self.model.params().supply_pressure_pa)
    }

    #[inline]
    fn flows(
        &self,
        s: &[f64; 4],
        ps: f64,
        pp: f64,
        tp: f64,
        pn: f64,
        tn: f64,
        _cmd: &Command<f64>,
    ) -> (ValveFlows, ValveFlows) {
        (self.flows_from(ps, pp, tp, s[0]), self.flows_from(ps, pn, tn, s[2]))
    }

    #[inline]
    fn rates(&self, s: &[f64; 4], cmd: &Command<f64>, ds: &mut [f64; 4]) {
        *ds = match cmd {
            Command::Servo { voltage_p_v, voltage_n_v } => [
                s[1],
                self.spool_acceleration(s[0], s[1], *voltage_p_v),
                s[3],
                self.spool_acceleration(s[2], s[3], *voltage_n_v),
            ],
            _ => [0.0; 4],
        };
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
