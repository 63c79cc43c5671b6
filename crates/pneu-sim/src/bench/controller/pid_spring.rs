//! The \[Zheng16\] PID spring on a proportional valve as a bench controller
//! (`[controller] kind = "pid_spring"`).

use pneu_core::control::{PidParams, PidSpring, PidSpringParams};
use serde::{Deserialize, Serialize};

use super::{Built, Capabilities, Context, ControllerUnit, ReferenceKind, mismatch};
use crate::error::SimError;
use crate::error::within;
use crate::plant::valves::{ValveSpec, Valves};

/// The \[Zheng16\] PID spring on a proportional valve; the voltage map comes from the valve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PidSpringSpec {
    /// The force PID (error in N, output the normalised valve command).
    pub pid: PidParams<f64>,
    /// Spring damping `B` (N·s/m). Default 0.
    pub damping_n_s_per_m: f64,
    /// Largest plausible velocity (m/s); beyond it the valve centres. Default 2.
    pub max_velocity_m_s: f64,
}

impl Default for PidSpringSpec {
    fn default() -> Self {
        let p = PidSpringParams::<f64>::default();
        PidSpringSpec { pid: p.pid, damping_n_s_per_m: p.damping_n_s_per_m, max_velocity_m_s: p.max_velocity_m_s }
    }
}

impl ControllerUnit for PidSpringSpec {
    fn sample_period_s(&self) -> f64 {
        self.pid.sample_period_s
    }

    /// Spring commands `(K, xe)`.
    fn capabilities(&self, _valves: &ValveSpec) -> Capabilities {
        Capabilities { reference: ReferenceKind::Spring, tuning: false, tracks_stiffness: false }
    }

    fn build(&self, ctx: &Context<'_>) -> Result<Built, SimError> {
        let s = self;
        let ctl = within("controller");
        let Valves::Proportional(v) = ctx.valves else {
            return Err(mismatch("pid_spring", "a proportional valve", ctx.valves));
        };
        let m = v.valve().model().params();
        let p = PidSpringParams {
            spring: ctx.spring,
            pid: s.pid,
            damping_n_s_per_m: s.damping_n_s_per_m,
            neutral_voltage_v: m.neutral_voltage_v,
            half_span_v: m.half_span_v,
            max_velocity_m_s: s.max_velocity_m_s,
        };
        Ok(Built::PidSpring(PidSpring::new(p).map_err(&ctl)?))
    }
}
