//! The \[Abry16\] backstepping law as a bench controller (`[controller] kind = "backstepping"`):
//! on two servovalves with the table inverse, on one 5/3 proportional valve with the coupled
//! inverse, or alone on ideal flow sources.

use pneu_core::control::{Backstepping, BacksteppingParams, ServoController, SingleValveController};
use serde::{Deserialize, Serialize};

use super::table::{TableSource, table};
use super::{Built, Capabilities, Context, ControllerUnit, ModelOverrides, ReferenceKind, mismatch};
use crate::error::SimError;
use crate::error::within;
use crate::plant::valves::{ValveSpec, Valves};


/// The \[Abry16\] backstepping law. Defaults: core's [`BacksteppingParams`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BacksteppingSpec {
    /// Initial closed-loop stiffness `Kcl` (N/m), (36); a scenario's tuning schedule may
    /// change it. Default 5e5.
    pub kcl_n_per_m: f64,
    /// Initial closed-loop damping `Bcl` (N·s/m), (39); absent: the (43) minimum.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bcl_n_s_per_m: Option<f64>,
    /// Force-error gain `C3` (1/s), (28). Default 200.
    pub c3_per_s: f64,
    /// Force-error integral gain `Ki` (1/s²), (27). Default 1e4.
    pub ki_per_s2: f64,
    /// Stiffness-error gain `C4` (1/s), (31). Default 30.
    pub c4_per_s: f64,
    /// Largest mass flow per chamber (kg/s). Default 0.025.
    pub max_flow_kg_s: f64,
    /// Sample period (s). Default 0.002.
    pub sample_period_s: f64,
    /// Largest plausible velocity (m/s). Default 5.
    pub max_velocity_m_s: f64,
    /// Budget (1/s) of the force loop's gain `C1 + C2 + C3`; see core's
    /// `BacksteppingParams::force_gain_budget_per_s`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub force_gain_budget_per_s: Option<f64>,
    /// Bandwidth (rad/s) of the optional external-force observer (not in \[Abry16\]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub force_observer_rad_s: Option<f64>,
    /// The flow table the servo controller inverts (servovalve benches only; refused with
    /// other valves). Default `characterised`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub table: Option<TableSource>,
    /// Model errors of the controller.
    pub model: ModelOverrides,
}

impl Default for BacksteppingSpec {
    fn default() -> Self {
        let p = BacksteppingParams::<f64>::default();
        BacksteppingSpec {
            kcl_n_per_m: p.kcl_n_per_m,
            bcl_n_s_per_m: None,
            c3_per_s: p.c3_per_s,
            ki_per_s2: p.ki_per_s2,
            c4_per_s: p.c4_per_s,
            max_flow_kg_s: p.max_flow_kg_s,
            sample_period_s: p.sample_period_s,
            max_velocity_m_s: p.max_velocity_m_s,
            force_gain_budget_per_s: None,
            force_observer_rad_s: None,
            table: None,
            model: ModelOverrides::default(),
        }
    }
}

impl ControllerUnit for BacksteppingSpec {
    fn sample_period_s(&self) -> f64 {
        self.sample_period_s
    }

    /// Position references with a real-time `(Kcl, Bcl)` tuning; the `Kpneu` reference is
    /// tracked on two valves or ideal flow sources (on one 5/3 valve only the force channel
    /// is controllable).
    fn capabilities(&self, valves: &ValveSpec) -> Capabilities {
        Capabilities {
            reference: ReferenceKind::Position,
            tuning: true,
            // one command for both chambers (one 5/3 valve): the total flow is not free
            tracks_stiffness: valves.kind() != pneu_core::control::CommandKind::Proportional,
        }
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

    /// The law's dry-friction compensation (44) uses its model's `Fs`: set to 0.
    fn without_dry_friction(&mut self) {
        self.model.dry_friction_n = Some(0.0);
    }

    fn build(&self, ctx: &Context<'_>) -> Result<Built, SimError> {
        let s = self;
        let ctl = within("controller");
        let cylinder = s.model.apply(ctx.model);
        let mut p = BacksteppingParams {
            cylinder,
            kcl_n_per_m: s.kcl_n_per_m,
            bcl_n_s_per_m: s.bcl_n_s_per_m.unwrap_or(f64::NAN),
            c3_per_s: s.c3_per_s,
            ki_per_s2: s.ki_per_s2,
            c4_per_s: s.c4_per_s,
            max_flow_kg_s: s.max_flow_kg_s,
            sample_period_s: s.sample_period_s,
            max_velocity_m_s: s.max_velocity_m_s,
            force_gain_budget_per_s: s.force_gain_budget_per_s,
            force_observer_rad_s: s.force_observer_rad_s,
        };
        if s.bcl_n_s_per_m.is_none() {
            p.bcl_n_s_per_m = pneu_core::control::min_damping(cylinder.mass_kg, s.kcl_n_per_m);
        }
        let mut law = Backstepping::new(p).map_err(&ctl)?;
        if s.bcl_n_s_per_m.is_none() {
            law.set_tuning_min_damping(s.kcl_n_per_m).map_err(&ctl)?;
        }
        match ctx.valves {
            Valves::Servo(_) => Ok(Built::Servo(ServoController::new(law, table(&s.table, ctx.valves)?))),
            Valves::Proportional(_) => {
                Ok(Built::SingleValve(SingleValveController::new(law, table(&s.table, ctx.valves)?).map_err(&ctl)?))
            }
            Valves::Ideal(_) if s.table.is_some() => Err(SimError::Mismatch(
                "controller backstepping: a flow table is used only with servovalves; remove `table` for ideal valves"
                    .into(),
            )),
            Valves::Ideal(_) => Ok(Built::Law(law)),
            v => Err(mismatch("backstepping", "servovalves, a proportional valve or ideal flow sources", v)),
        }
    }
}
