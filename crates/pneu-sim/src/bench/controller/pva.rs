//! The industrial PVA baseline as a bench controller (`[controller] kind = "pva"`), on
//! servovalves with the table inverse.

use pneu_core::control::{Pva, PvaParams};
use serde::{Deserialize, Serialize};

use super::table::{TableSource, table};
use super::{Built, Capabilities, Context, ControllerUnit, ModelOverrides, ReferenceKind, mismatch};
use crate::error::SimError;
use crate::error::within;
use crate::plant::valves::{ValveSpec, Valves};


/// The industrial PVA baseline. Gains from pole placement at `bandwidth_rad_s` unless given.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PvaSpec {
    /// Triple closed-loop pole `w` (rad/s) of the gain design (P4). Default 40.
    pub bandwidth_rad_s: f64,
    /// Position gain (N/(m·s)); absent: from (P4).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kp_n_per_m_s: Option<f64>,
    /// Velocity gain (N/m); absent: from (P4).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kv_n_per_m: Option<f64>,
    /// Acceleration gain (N·s/m); absent: from (P4).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ka_n_s_per_m: Option<f64>,
    /// Use the feedforward (P3). Default `true`.
    pub feedforward: bool,
    /// Acceleration-estimate cut-off (Hz). Default 50.
    pub acceleration_filter_hz: f64,
    /// Rate (1/s) of the mean-pressure loop (P5) on the total flow; 0: `qmT = 0`. Default 5.
    pub mean_pressure_rate_per_s: f64,
    /// Largest mass flow per chamber (kg/s). Default 0.025.
    pub max_flow_kg_s: f64,
    /// Sample period (s). Default 0.002.
    pub sample_period_s: f64,
    /// Largest plausible velocity (m/s). Default 5.
    pub max_velocity_m_s: f64,
    /// The flow table it inverts. Default `characterised`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub table: Option<TableSource>,
    /// Model errors of the controller.
    pub model: ModelOverrides,
}

impl Default for PvaSpec {
    fn default() -> Self {
        let p = PvaParams::<f64>::default();
        PvaSpec {
            bandwidth_rad_s: 40.0,
            kp_n_per_m_s: None,
            kv_n_per_m: None,
            ka_n_s_per_m: None,
            feedforward: p.feedforward,
            acceleration_filter_hz: p.acceleration_filter_hz,
            mean_pressure_rate_per_s: p.mean_pressure_rate_per_s,
            max_flow_kg_s: p.max_flow_kg_s,
            sample_period_s: p.sample_period_s,
            max_velocity_m_s: p.max_velocity_m_s,
            table: None,
            model: ModelOverrides::default(),
        }
    }
}

impl ControllerUnit for PvaSpec {
    fn sample_period_s(&self) -> f64 {
        self.sample_period_s
    }

    /// Position references; no `(Kcl, Bcl)` tuning and no `Kpneu` tracking.
    fn capabilities(&self, _valves: &ValveSpec) -> Capabilities {
        Capabilities { reference: ReferenceKind::Position, tuning: false, tracks_stiffness: false }
    }

    fn model_overrides(&self) -> Option<&ModelOverrides> {
        Some(&self.model)
    }

    fn table_source_mut(&mut self) -> Option<&mut Option<TableSource>> {
        Some(&mut self.table)
    }

    fn max_flow_kg_s(&self) -> f64 {
        self.max_flow_kg_s
    }

    fn build(&self, ctx: &Context<'_>) -> Result<Built, SimError> {
        let s = self;
        let ctl = within("controller");
        let cylinder = s.model.apply(ctx.model);
        let mut p = PvaParams::pole_placement(cylinder, s.bandwidth_rad_s);
        p.kp_n_per_m_s = s.kp_n_per_m_s.unwrap_or(p.kp_n_per_m_s);
        p.kv_n_per_m = s.kv_n_per_m.unwrap_or(p.kv_n_per_m);
        p.ka_n_s_per_m = s.ka_n_s_per_m.unwrap_or(p.ka_n_s_per_m);
        p.feedforward = s.feedforward;
        p.acceleration_filter_hz = s.acceleration_filter_hz;
        p.mean_pressure_rate_per_s = s.mean_pressure_rate_per_s;
        p.max_flow_kg_s = s.max_flow_kg_s;
        p.sample_period_s = s.sample_period_s;
        p.max_velocity_m_s = s.max_velocity_m_s;
        pneu_core::check::positive("bandwidth_rad_s", s.bandwidth_rad_s).map_err(&ctl)?;
        match ctx.valves {
            Valves::Servo(_) => Ok(Built::Pva(Pva::new(p, table(&s.table, ctx.valves)?).map_err(&ctl)?)),
            v => Err(mismatch("pva", "servovalves", v)),
        }
    }
}
