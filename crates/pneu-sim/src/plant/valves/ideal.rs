//! Ideal flow sources: each chamber receives the commanded mass flow (sanity benches, erratum
//! A10), at once or through a first-order lag `tau*dq/dt = q_cmd - q` that stands for the
//! valve dynamics a control model neglects (\[Abry16\] Sec. VIII's third limit).

use pneu_core::ParamError;
use pneu_core::control::{Command, CommandKind};
use serde::{Deserialize, Serialize};

use super::{Supply, ValveFlows, ValveMode, ValveModel, ValveUnit, Valves};
use crate::fit::FitParameter;

/// Ideal flow sources as a bench describes them.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct IdealSpec {
    /// Lag time constant (s). Default 0: none.
    pub time_constant_s: f64,
}

impl ValveUnit for IdealSpec {
    fn build(&self, _supply: &Supply) -> Result<Valves, ParamError> {
        pneu_core::check::non_negative("time_constant_s", self.time_constant_s)?;
        Ok(Valves::Ideal(IdealSource { time_constant_s: self.time_constant_s }))
    }

    fn kind(&self) -> CommandKind {
        CommandKind::Flows
    }

    fn modes(&self) -> Vec<ValveMode> {
        if self.time_constant_s > 0.0 {
            vec![ValveMode { name: "ideal valve lag", rate_per_s: 1.0 / self.time_constant_s }]
        } else {
            Vec::new()
        }
    }

    fn fit_parameters(&self, group: &str, _plant_step_s: f64) -> Result<Vec<FitParameter>, String> {
        Err(match group {
            "valve" => "ideal flow sources have no valve parameters",
            "nozzle" => "ideal flow sources have no nozzle",
            "leakage" => "only servovalves and proportional valves have a leakage area",
            "switching" => "switching delay and opening time are the on/off valve's",
            _ => return Ok(Vec::new()),
        }
        .into())
    }

    fn pulse(&self, _u: f64) -> Option<(Vec<f64>, Vec<f64>)> {
        None
    }
}

/// The ideal flow source.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct IdealSource {
    /// Lag time constant `tau` (s); 0 for none (the flows are the command, stateless).
    pub time_constant_s: f64,
}

fn commanded(cmd: &Command<f64>) -> (f64, f64) {
    match *cmd {
        Command::Flows { qm_p_kg_s, qm_n_kg_s } => (qm_p_kg_s, qm_n_kg_s),
        _ => (0.0, 0.0),
    }
}

impl IdealSource {
    /// The flows: the command (zero for a command that is not [`Command::Flows`]), or with a
    /// lag the lagged flows held in the valve states `s[0]` (P), `s[1]` (N).
    #[inline]
    pub fn flows(&self, s: &[f64; 4], cmd: &Command<f64>) -> (ValveFlows, ValveFlows) {
        let (qp, qn) = if self.time_constant_s > 0.0 { (s[0], s[1]) } else { commanded(cmd) };
        (
            ValveFlows { net_kg_s: qp, from_supply_kg_s: qp.max(0.0) },
            ValveFlows { net_kg_s: qn, from_supply_kg_s: qn.max(0.0) },
        )
    }

    /// Rates of the lagged flows `(dqP/dt, dqN/dt)` (kg/s²) at states `(qP, qN)`; zero without
    /// a lag.
    #[inline]
    pub fn rates(&self, q: (f64, f64), cmd: &Command<f64>) -> (f64, f64) {
        if self.time_constant_s > 0.0 {
            let (cp, cn) = commanded(cmd);
            ((cp - q.0) / self.time_constant_s, (cn - q.1) / self.time_constant_s)
        } else {
            (0.0, 0.0)
        }
    }
}

impl ValveModel for IdealSource {
    fn kind(&self) -> CommandKind {
        CommandKind::Flows
    }

    fn idle_command(&self) -> Command<f64> {
        Command::Flows { qm_p_kg_s: 0.0, qm_n_kg_s: 0.0 }
    }

    fn with_supply(&self, _pressure_pa: f64) -> Result<Valves, ParamError> {
        Ok(Valves::Ideal(*self))
    }

    /// Ideal sources have no limit of their own.
    fn max_flows(&self, _p_pa: [f64; 2], _t_k: f64) -> [(f64, f64); 2] {
        [(f64::INFINITY, f64::INFINITY); 2]
    }

    /// Flow sources see no supply pressure.
    fn supply_pressure_pa(&self) -> Option<f64> {
        None
    }

    #[inline]
    fn flows(
        &self,
        s: &[f64; 4],
        _ps: f64,
        _pp: f64,
        _tp: f64,
        _pn: f64,
        _tn: f64,
        cmd: &Command<f64>,
    ) -> (ValveFlows, ValveFlows) {
        IdealSource::flows(self, s, cmd)
    }

    #[inline]
    fn rates(&self, s: &[f64; 4], cmd: &Command<f64>, ds: &mut [f64; 4]) {
        *ds = [0.0; 4];
        let (a, b) = IdealSource::rates(self, (s[0], s[1]), cmd);
        ds[0] = a;
        ds[1] = b;
    }
}
