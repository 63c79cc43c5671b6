//! The worked example of `docs/extending.md`: a controller kind in one file, registered by one
//! entry of `controllers!` (compiled in test builds only; `src/tests/extending.rs` runs it
//! from a bench file).
//!
//! The controller holds both chamber pressures at a target `p*` with a proportional mass
//! flow per chamber, `qm_i = g (p* - p_i)` (kg/s), clamped to `±qmax`, on flow sources.
//! On a closed chamber of volume `V` the polytropic law (1) of \[Abry16\] gives
//! `dp/dt = k r T qm / V`, so each pressure settles to `p*` as a first-order lag of time
//! constant `tau = V / (k r T g)`.

use pneu_core::control::{Command, CommandKind, Control, Controller, Fault, Measurement, References};
use serde::{Deserialize, Serialize};

use super::{Built, Capabilities, Context, ControllerUnit, ReferenceKind, mismatch};
use crate::error::SimError;
use crate::error::within;
use crate::plant::valves::ValveSpec;

/// The core controller: `qm_i = clamp(g (p* - p_i), ±qmax)` per chamber (kg/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProportionalFlow {
    spec: ExampleSpec,
}

impl Controller<f64> for ProportionalFlow {
    const COMMAND: CommandKind = CommandKind::Flows;
    const TERM_NAMES: &'static [&'static str] = &["pressure_error_p_pa", "pressure_error_n_pa"];

    fn sample_period_s(&self) -> f64 {
        self.spec.sample_period_s
    }

    /// Safe command on a non-finite pressure: both flows 0 (chambers closed).
    fn step(&mut self, m: &Measurement<f64>, _r: &References<f64>, terms: &mut [f64]) -> Control<f64> {
        let s = &self.spec;
        let e = [s.target_pressure_pa - m.pressure_p_pa, s.target_pressure_pa - m.pressure_n_pa];
        if !(e[0].is_finite() && e[1].is_finite()) {
            let command = Command::Flows { qm_p_kg_s: 0.0, qm_n_kg_s: 0.0 };
            return Control { command, fault: Fault::NON_FINITE_MEASUREMENT };
        }
        for (t, v) in terms.iter_mut().zip(e) {
            *t = v;
        }
        let q = |e: f64| (s.gain_kg_s_per_pa * e).clamp(-s.max_flow_kg_s, s.max_flow_kg_s);
        Control { command: Command::Flows { qm_p_kg_s: q(e[0]), qm_n_kg_s: q(e[1]) }, fault: Fault::NONE }
    }

    fn reset(&mut self) {}
}

/// `[controller] kind = "example"`: the bench-file fields and their defaults.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExampleSpec {
    /// Target pressure `p*` of both chambers (Pa absolute). Default 5e5.
    pub target_pressure_pa: f64,
    /// Flow gain `g` (kg/(s·Pa)). Default 1e-8.
    pub gain_kg_s_per_pa: f64,
    /// Largest flow per chamber `qmax` (kg/s). Default 0.01.
    pub max_flow_kg_s: f64,
    /// Sample period (s). Default 1e-3.
    pub sample_period_s: f64,
}

impl Default for ExampleSpec {
    fn default() -> Self {
        ExampleSpec { target_pressure_pa: 5e5, gain_kg_s_per_pa: 1e-8, max_flow_kg_s: 0.01, sample_period_s: 1e-3 }
    }
}

impl ControllerUnit for ExampleSpec {
    fn sample_period_s(&self) -> f64 {
        self.sample_period_s
    }

    /// It follows no position or stiffness: a position scenario without a tuning schedule.
    fn capabilities(&self, _valves: &ValveSpec) -> Capabilities {
        Capabilities { reference: ReferenceKind::Position, tuning: false, tracks_stiffness: false }
    }

    fn max_flow_kg_s(&self) -> f64 {
        self.max_flow_kg_s
    }

    fn build(&self, ctx: &Context<'_>) -> Result<Built, SimError> {
        let ctl = within("controller");
        for (field, v) in [
            ("target_pressure_pa", self.target_pressure_pa),
            ("gain_kg_s_per_pa", self.gain_kg_s_per_pa),
            ("max_flow_kg_s", self.max_flow_kg_s),
            ("sample_period_s", self.sample_period_s),
        ] {
            pneu_core::check::positive(field, v).map_err(&ctl)?;
        }
        // any valves that take mass-flow commands
        match ctx.valves.kind() {
            CommandKind::Flows => Ok(Built::Example(ProportionalFlow { spec: *self })),
            _ => Err(mismatch("example", "flow sources (valves that take kg/s commands)", ctx.valves)),
        }
    }
}
