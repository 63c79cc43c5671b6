//! The three-position closed-centre on/off valve of the plant (\[Zheng16\], SMC VQ1300K-like):
//! a dead time before the valve moves, then a first-order opening or closing. The dead time is
//! applied to the command stream as a whole number of controller periods
//! ([`super::CommandDelay`]). The flows go through the nozzle law, or through the ISO 6358 law
//! for a valve given by its datasheet ([`super::datasheet`]).

use pneu_core::ParamError;
use pneu_core::flow::{FluxTable, Nozzle, NozzleParams};
use pneu_core::predictor::ValvePosition;
use serde::{Deserialize, Serialize};

use pneu_core::control::{Command, CommandKind};

use super::datasheet::{Iso6358Orifices, Iso6358Valve, ValveDatasheet, refuse_beside_datasheet};
use super::{Supply, ValveFlows, ValveMode, ValveModel, ValveUnit, Valves};
use crate::fit::FitParameter;

/// An on/off valve as a bench describes it; supply, exhaust and gas come from the bench.
/// Written out, a spec with a datasheet leaves the nozzle-law fields out.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OnOffSpec {
    /// Opening area when fully open (m²). Default 2.5e-6.
    pub area_m2: f64,
    /// Dead time from a command to the start of the opening or closing (s). Default 5e-3.
    pub delay_s: f64,
    /// Time constant of the opening and closing once it starts (s). Default 1e-3.
    pub opening_time_s: f64,
    /// Discharge coefficient `Cf`, (0, 1]. Default 0.8 (\[Zheng16\] Table 1).
    pub discharge_coefficient: f64,
    /// Critical pressure ratio `Cr`, (0, 1). Default 0.5 (\[Zheng16\] Table 1).
    pub critical_ratio: f64,
    /// The flow as the valve's datasheet gives it (ISO 6358 `C` and `b`, or `Cv`, `Kv`, `Qn`;
    /// no leak unless it gives `leakage_ratio`): the flows then follow the ISO 6358 law, and
    /// `area_m2`, `discharge_coefficient` and `critical_ratio` must be left out. The switching
    /// stays `delay_s` and `opening_time_s`. Default none (left out of the file).
    pub datasheet: Option<ValveDatasheet>,
}

impl Serialize for OnOffSpec {
    fn serialize<S: serde::Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let nozzle = self.datasheet.is_none();
        let mut st = ser.serialize_struct("OnOffSpec", 6)?;
        let nozzle_field = |st: &mut S::SerializeStruct, key: &'static str, v: f64| {
            if nozzle { st.serialize_field(key, &v) } else { st.skip_field(key) }
        };
        nozzle_field(&mut st, "area_m2", self.area_m2)?;
        st.serialize_field("delay_s", &self.delay_s)?;
        st.serialize_field("opening_time_s", &self.opening_time_s)?;
        nozzle_field(&mut st, "discharge_coefficient", self.discharge_coefficient)?;
        nozzle_field(&mut st, "critical_ratio", self.critical_ratio)?;
        match &self.datasheet {
            Some(d) => st.serialize_field("datasheet", d)?,
            None => st.skip_field("datasheet")?,
        }
        st.end()
    }
}

impl Default for OnOffSpec {
    fn default() -> Self {
        let p = OnOffValveParams::default();
        OnOffSpec {
            area_m2: p.area_m2,
            delay_s: p.delay_s,
            opening_time_s: p.opening_time_s,
            discharge_coefficient: p.nozzle.discharge_coefficient,
            critical_ratio: p.nozzle.critical_ratio,
            datasheet: None,
        }
    }
}

impl OnOffSpec {
    /// The plant valve at the bench's supply and gas. With a datasheet, its orifices are
    /// resolved (no leak by default: a closed-centre valve) and a nozzle-law field set beside
    /// it is refused by name.
    pub fn plant_params(&self, supply: &Supply) -> Result<OnOffValveParams, ParamError> {
        let iso6358 = match &self.datasheet {
            None => None,
            Some(d) => {
                let n = OnOffSpec::default();
                refuse_beside_datasheet(&[
                    ("area_m2", self.area_m2 == n.area_m2),
                    ("discharge_coefficient", self.discharge_coefficient == n.discharge_coefficient),
                    ("critical_ratio", self.critical_ratio == n.critical_ratio),
                ])?;
                Some(d.orifices(0.0)?)
            }
        };
        Ok(OnOffValveParams {
            nozzle: supply.nozzle(self.discharge_coefficient, self.critical_ratio),
            area_m2: self.area_m2,
            delay_s: self.delay_s,
            opening_time_s: self.opening_time_s,
            supply_pressure_pa: supply.pressure_pa,
            exhaust_pressure_pa: supply.atmosphere_pa,
            iso6358,
        })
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
    /// Applied to the command stream as a whole number of controller periods.
    pub delay_s: f64,
    /// Time constant of the opening and closing once it starts (s). Default 1e-3.
    pub opening_time_s: f64,
    /// Supply pressure (Pa absolute).
    pub supply_pressure_pa: f64,
    /// Exhaust pressure (Pa absolute).
    pub exhaust_pressure_pa: f64,
    /// ISO 6358 orifices from a datasheet, in place of the nozzle law and `area_m2` for the
    /// plant's flows. Default none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub iso6358: Option<Iso6358Orifices>,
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
            iso6358: None,
        }
    }
}

/// A validated on/off valve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OnOffValve {
    p: OnOffValveParams,
    nozzle: FluxTable<f64>,
    iso6358: Option<Iso6358Valve>,
}

impl OnOffValve {
    /// Validates area `> 0`, delay `>= 0`, opening time `> 0`, pressures.
    pub fn new(p: OnOffValveParams) -> Result<Self, ParamError> {
        let nozzle = FluxTable::new(Nozzle::new(p.nozzle)?);
        pneu_core::check::positive("area_m2", p.area_m2)?;
        pneu_core::check::non_negative("delay_s", p.delay_s)?;
        pneu_core::check::positive("opening_time_s", p.opening_time_s)?;
        pneu_core::check::positive("exhaust_pressure_pa", p.exhaust_pressure_pa)?;
        pneu_core::check::greater("supply_pressure_pa", p.supply_pressure_pa, p.exhaust_pressure_pa, "")?;
        let iso6358 = p.iso6358.map(Iso6358Valve::new).transpose()?;
        Ok(OnOffValve { p, nozzle, iso6358 })
    }

    /// The parameters.
    pub fn params(&self) -> &OnOffValveParams {
        &self.p
    }

    /// The same valve on another supply pressure (Pa absolute), for a supply fault.
    pub fn with_supply(&self, pressure_pa: f64) -> Result<Self, ParamError> {
        OnOffValve::new(OnOffValveParams { supply_pressure_pa: pressure_pa, ..self.p })
    }

    /// The nozzle law and area (m²) a controller's model of this valve takes: the valve's own,
    /// or for a datasheet valve the nozzle with its choked flow
    /// ([`Iso6358Orifices::nozzle_equivalent`]).
    pub fn controller_nozzle(&self) -> Result<(NozzleParams<f64>, f64), ParamError> {
        match &self.p.iso6358 {
            Some(o) => o.nozzle_equivalent(self.p.nozzle),
            None => Ok((self.p.nozzle, self.p.area_m2)),
        }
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
        self.flows_from(self.p.supply_pressure_pa, p_pa, t_k, a_supply, a_exhaust)
    }

    /// [`OnOffValve::flows`] fed from a supply at `supply_pa` (Pa absolute) in place of the
    /// pressure the valve was built for: a regulator's reservoir.
    #[inline]
    pub fn flows_from(&self, supply_pa: f64, p_pa: f64, t_k: f64, a_supply: f64, a_exhaust: f64) -> ValveFlows {
        if let Some(iso) = &self.iso6358 {
            let open = (a_supply.clamp(0.0, 1.0), a_exhaust.clamp(0.0, 1.0));
            let p = &self.p;
            return iso.flows(p_pa, t_k, open, supply_pa, p.exhaust_pressure_pa, p.nozzle.temperature_k);
        }
        let av = self.p.area_m2;
        let temp_scale = (self.p.nozzle.temperature_k / t_k).sqrt();
        let q_s = self.nozzle.mass_flow(av * a_supply.clamp(0.0, 1.0), supply_pa, p_pa);
        let q_s = if q_s < 0.0 { q_s * temp_scale } else { q_s };
        let q_e = self.nozzle.mass_flow(av * a_exhaust.clamp(0.0, 1.0), p_pa, self.p.exhaust_pressure_pa);
        let q_e = if q_e > 0.0 { q_e * temp_scale } else { q_e };
        ValveFlows { net_kg_s: q_s - q_e, from_supply_kg_s: q_s }
    }
}

impl ValveUnit for OnOffSpec {
    fn build(&self, supply: &Supply) -> Result<Valves, ParamError> {
        Ok(Valves::OnOff(OnOffValve::new(self.plant_params(supply)?)?))
    }

    fn kind(&self) -> CommandKind {
        CommandKind::OnOff
    }

    fn modes(&self) -> Vec<ValveMode> {
        vec![ValveMode { name: "on/off valve opening", rate_per_s: 1.0 / self.opening_time_s }]
    }

    fn fit_parameters(&self, group: &str, plant_step_s: f64) -> Result<Vec<FitParameter>, String> {
        let par = FitParameter::new;
        let (valve, nozzle) = match &self.datasheet {
            Some(d) => d.fit_parameters(),
            None => (
                par(&["valves.area_m2"], self.area_m2, 1e-9, 1e-2),
                par(&["valves.discharge_coefficient"], self.discharge_coefficient, 0.05, 1.0),
            ),
        };
        Ok(match group {
            "valve" => vec![valve],
            "switching" => vec![
                par(&["valves.delay_s"], self.delay_s, 0.0, 1.0),
                // (RK4 holds the opening's first-order lag for h/τ below 2.8: kept below 0.5)
                par(&["valves.opening_time_s"], self.opening_time_s, 2.0 * plant_step_s, 1.0),
            ],
            "nozzle" => vec![nozzle],
            "leakage" => return Err("only servovalves and proportional valves have a leakage area".into()),
            _ => Vec::new(),
        })
    }

    fn pulse(&self, u: f64) -> Option<(Vec<f64>, Vec<f64>)> {
        let s = u.signum();
        Some((vec![s, -s], vec![0.0, 0.0]))
    }

    fn datasheet(&self) -> Option<&super::ValveDatasheet> {
        self.datasheet.as_ref()
    }
}

impl ValveModel for OnOffValve {
    fn kind(&self) -> CommandKind {
        CommandKind::OnOff
    }

    fn dead_time_s(&self) -> f64 {
        self.p.delay_s
    }

    fn idle_command(&self) -> Command<f64> {
        Command::OnOff { p: ValvePosition::Closed, n: ValvePosition::Closed }
    }

    fn with_supply(&self, pressure_pa: f64) -> Result<Valves, ParamError> {
        Ok(Valves::OnOff(OnOffValve::with_supply(self, pressure_pa)?))
    }

    /// Openings are fractions of the full area: fully open to the supply, or to the exhaust.
    fn max_flows(&self, p_pa: [f64; 2], t_k: f64) -> [(f64, f64); 2] {
        p_pa.map(|p| (self.flows(p, t_k, 1.0, 0.0).net_kg_s, -self.flows(p, t_k, 0.0, 1.0).net_kg_s))
    }

    fn supply_pressure_pa(&self) -> Option<f64> {
        Some(self.p.supply_pressure_pa)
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
        (self.flows_from(ps, pp, tp, s[0], s[1]), self.flows_from(ps, pn, tn, s[2], s[3]))
    }

    #[inline]
    fn rates(&self, s: &[f64; 4], cmd: &Command<f64>, ds: &mut [f64; 4]) {
        *ds = match cmd {
            Command::OnOff { p, n } => {
                let (sa, ea) = self.opening_rates(s[0], s[1], *p);
                let (sb, eb) = self.opening_rates(s[2], s[3], *n);
                [sa, ea, sb, eb]
            }
            _ => [0.0; 4],
        };
    }
}
