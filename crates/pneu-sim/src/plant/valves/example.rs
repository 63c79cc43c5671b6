//! The worked example of `docs/extending.md`: a valve kind in one file, registered by one
//! entry of `valves!` (compiled in test builds only; `src/tests/extending.rs` runs it).
//!
//! Flow sources that pass the commanded mass flow up to a largest flow `qmax` per chamber,
//! `qm = clamp(q_cmd, -qmax, qmax)`: an ideal source with a valve's saturation, stateless.

use pneu_core::ParamError;
use pneu_core::control::{Command, CommandKind};
use serde::{Deserialize, Serialize};

use super::{Supply, ValveFlows, ValveModel, ValveUnit, Valves};
use crate::fit::FitParameter;

/// `[valves] kind = "example"`: the bench-file fields and their defaults.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LimitedSpec {
    /// Largest flow per chamber `qmax` (kg/s). Default 1e-4.
    pub max_flow_kg_s: f64,
}

impl Default for LimitedSpec {
    fn default() -> Self {
        LimitedSpec { max_flow_kg_s: 1e-4 }
    }
}

impl ValveUnit for LimitedSpec {
    fn build(&self, _supply: &Supply) -> Result<Valves, ParamError> {
        pneu_core::check::positive("max_flow_kg_s", self.max_flow_kg_s)?;
        Ok(Valves::Limited(LimitedSource { max_flow_kg_s: self.max_flow_kg_s }))
    }

    fn kind(&self) -> CommandKind {
        CommandKind::Flows
    }

    fn fit_parameters(&self, group: &str, _plant_step_s: f64) -> Result<Vec<FitParameter>, String> {
        match group {
            "valve" => Ok(vec![FitParameter::new(&["valves.max_flow_kg_s"], self.max_flow_kg_s, 1e-9, 1.0)]),
            _ => Err(format!("the example valve has no {group} parameters")),
        }
    }

    fn pulse(&self, u: f64) -> Option<(Vec<f64>, Vec<f64>)> {
        let q = u * self.max_flow_kg_s;
        Some((vec![q, -q], vec![0.0, 0.0]))
    }
}

/// The validated limited flow sources.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimitedSource {
    max_flow_kg_s: f64,
}

impl ValveModel for LimitedSource {
    fn kind(&self) -> CommandKind {
        CommandKind::Flows
    }

    fn idle_command(&self) -> Command<f64> {
        Command::Flows { qm_p_kg_s: 0.0, qm_n_kg_s: 0.0 }
    }

    fn with_supply(&self, _pressure_pa: f64) -> Result<Valves, ParamError> {
        Ok(Valves::Limited(*self))
    }

    fn max_flows(&self, _p_pa: [f64; 2], _t_k: f64) -> [(f64, f64); 2] {
        [(self.max_flow_kg_s, self.max_flow_kg_s); 2]
    }

    fn supply_pressure_pa(&self) -> Option<f64> {
        None
    }

    fn flows(
        &self,
        _s: &[f64; 4],
        _ps: f64,
        _pp: f64,
        _tp: f64,
        _pn: f64,
        _tn: f64,
        cmd: &Command<f64>,
    ) -> (ValveFlows, ValveFlows) {
        let (qp, qn) = match *cmd {
            Command::Flows { qm_p_kg_s, qm_n_kg_s } => (qm_p_kg_s, qm_n_kg_s),
            _ => (0.0, 0.0),
        };
        let at = |q: f64| {
            let q = q.clamp(-self.max_flow_kg_s, self.max_flow_kg_s);
            ValveFlows { net_kg_s: q, from_supply_kg_s: q.max(0.0) }
        };
        (at(qp), at(qn))
    }

    fn rates(&self, _s: &[f64; 4], _cmd: &Command<f64>, ds: &mut [f64; 4]) {
        *ds = [0.0; 4];
    }
}
