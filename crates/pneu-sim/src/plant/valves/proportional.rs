//! The single 5/3 proportional valve of the plant (\[Zheng16\] PID baseline, Festo MPYE-class):
//! one spool, the servovalve's orifice model on each side, P fed with spool position `x` and
//! N with `-x`. Its state is the one spool (`x`, `x'`).

use pneu_core::ParamError;
use pneu_core::control::{Command, CommandKind};
use serde::{Deserialize, Serialize};

use super::servo::{Servovalve, ServovalveSpec};
use super::{Supply, ValveFlows, ValveMode, ValveModel, ValveUnit, Valves};
use crate::fit::FitParameter;

/// A 5/3 proportional valve as a bench describes it: the servovalve's fields, for its one
/// spool (the file's `[valves]` table reads as a servovalve's).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(transparent)]
pub struct ProportionalSpec(pub ServovalveSpec);

impl ValveUnit for ProportionalSpec {
    fn build(&self, supply: &Supply) -> Result<Valves, ParamError> {
        Ok(Valves::Proportional(ProportionalValve::new(Servovalve::new(self.0.plant_params(supply)?)?)))
    }

    fn kind(&self) -> CommandKind {
        CommandKind::Proportional
    }

    fn modes(&self) -> Vec<ValveMode> {
        self.0.modes()
    }

    fn fit_parameters(&self, group: &str, plant_step_s: f64) -> Result<Vec<FitParameter>, String> {
        self.0.spool_fit_parameters(group, plant_step_s)
    }

    fn pulse(&self, u: f64) -> Option<(Vec<f64>, Vec<f64>)> {
        let (u0, d) = (self.0.neutral_voltage_v, u * self.0.half_span_v);
        Some((vec![u0 + d], vec![u0]))
    }

    fn linearisable(&mut self) {
        self.0.overlap = 0.0;
    }

    fn datasheet(&self) -> Option<&super::ValveDatasheet> {
        self.0.datasheet.as_ref()
    }
}

/// A validated 5/3 proportional valve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProportionalValve {
    valve: Servovalve,
}

impl ProportionalValve {
    /// A 5/3 valve from one validated servovalve model.
    pub fn new(valve: Servovalve) -> Self {
        ProportionalValve { valve }
    }

    /// The orifice model and spool dynamics.
    pub fn valve(&self) -> &Servovalve {
        &self.valve
    }
}

impl ValveModel for ProportionalValve {
    fn kind(&self) -> CommandKind {
        CommandKind::Proportional
    }

    fn dead_time_s(&self) -> f64 {
        self.valve.dead_time_s()
    }

    fn idle_command(&self) -> Command<f64> {
        Command::Proportional { voltage_v: self.valve.model().params().neutral_voltage_v }
    }

    fn with_supply(&self, pressure_pa: f64) -> Result<Valves, ParamError> {
        Ok(Valves::Proportional(ProportionalValve::new(self.valve.with_supply(pressure_pa)?)))
    }

    fn max_flows(&self, p_pa: [f64; 2], t_k: f64) -> [(f64, f64); 2] {
        p_pa.map(|p| (self.valve.flows(p, t_k, 1.0).net_kg_s, -self.valve.flows(p, t_k, -1.0).net_kg_s))
    }

    fn supply_pressure_pa(&self) -> Option<f64> {
        Some(self.valve.model().params().supply_pressure_pa)
    }

    /// Flows into P and N with the spool at `s[0]`: P sees `x`, N sees `-x`.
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
        let x = s[0];
        (self.valve.flows_from(ps, pp, tp, x), self.valve.flows_from(ps, pn, tn, -x))
    }

    #[inline]
    fn rates(&self, s: &[f64; 4], cmd: &Command<f64>, ds: &mut [f64; 4]) {
        *ds = [0.0; 4];
        if let Command::Proportional { voltage_v } = cmd {
            ds[0] = s[1];
            ds[1] = self.valve.spool_acceleration(s[0], s[1], *voltage_v);
        }
    }
}
