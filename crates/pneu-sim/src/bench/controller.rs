//! The controller of a bench (`[controller] kind = ...`) and how it is built from the bench.
//! Its model of the actuator derives from the plant; `[controller.model]` lists only what the
//! controller believes differently. This file is where a controller is registered: a spec
//! variant, a [`Built`] variant and its construction.

use pneu_core::CylinderParams;
use pneu_core::control::{
    Backstepping, BacksteppingParams, CommandKind, Horizon, PidParams, PidSpring, PidSpringParams,
    PredictiveController, PredictiveParams, Pva, PvaParams, ServoController, SingleValveController,
};
use pneu_core::flow::{FlowTable, default_table};
use pneu_core::spring::{SpringParams, StiffnessAt};
use pneu_core::thermal::ChamberThermal;
use serde::{Deserialize, Serialize};

use crate::SimError;
use crate::error::within;
use crate::plant::valves::Valves;

/// Where a servo controller's flow table comes from: `table = "characterised"`, `"default"`,
/// or `{ csv = "measured.csv" }` (a file in the `pneu table` format, relative to the bench
/// file; `pneu table fit` writes one from a measured characterisation).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum TableSource {
    /// Measured on the bench's simulated servovalve at steady state, from the atmosphere to the
    /// bench's supply (13 pressures) × the valve's voltage range (21 voltages), as \[Abry16\]
    /// Sec. III-C measured its valves. The interpolation error is then realistic.
    #[default]
    Characterised,
    /// Core's generated default table (the \[Abry16\] valve at 7 bar).
    Default,
    /// A table file (`pressure_pa,voltage_v,mass_flow_kg_s`); the controller's neutral
    /// voltage is the valve's.
    Csv(String),
}

/// What the controller believes differently from the plant (each field `None`: as the plant).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelOverrides {
    /// Moving mass `M` (kg).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass_kg: Option<f64>,
    /// Viscous friction `b` (N·s/m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub viscous_n_s_per_m: Option<f64>,
    /// Dry friction level `Fs` (N) of (5).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dry_friction_n: Option<f64>,
    /// Velocity `vL` (m/s) of the dry-friction ramp (5).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction_velocity_m_s: Option<f64>,
    /// Polytropic index `k` of (1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub polytropic_index: Option<f64>,
}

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

/// The \[Zheng16\] predictive on/off valve controller. Its spring, nozzle, valve area and
/// delays come from the bench's cylinder and valves.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PredictiveSpec {
    /// Control period (s). Default 1e-3.
    pub control_period_s: f64,
    /// RK4 steps of the unchoked prediction. Default 8.
    pub substeps: u32,
    /// The paper's fixed horizon `Ts` (s); absent: the delay-aware horizon (erratum Z8).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fixed_horizon_s: Option<f64>,
    /// Relative mass dead-band. Default 0.01.
    pub mass_deadband: f64,
    /// Where the stiffness row of the inverse is evaluated (erratum Z7). Default `Equilibrium`.
    pub stiffness_at: StiffnessAt,
    /// Close at the sample nearest the target. Default `true`; the paper's rule is `false`.
    pub nearest_sample: bool,
    /// Largest plausible velocity (m/s); beyond it both valves close. Default 2.
    pub max_velocity_m_s: f64,
    /// `hA` (W/K) of the chamber energy balance the controller closes on (erratum Z9: the
    /// air heats as it fills); absent: the paper's isothermal prediction.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub heat_transfer_w_k: Option<f64>,
}

impl Default for PredictiveSpec {
    fn default() -> Self {
        let p = PredictiveParams::<f64>::default();
        PredictiveSpec {
            control_period_s: p.control_period_s,
            substeps: p.substeps,
            fixed_horizon_s: None,
            mass_deadband: p.mass_deadband,
            stiffness_at: p.stiffness_at,
            nearest_sample: p.nearest_sample,
            max_velocity_m_s: p.max_velocity_m_s,
            heat_transfer_w_k: None,
        }
    }
}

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

/// The controller of a bench.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ControllerSpec {
    /// \[Abry16\] backstepping (servovalves: with the table inverse; ideal valves: flows).
    Backstepping(BacksteppingSpec),
    /// Industrial PVA state feedback on servovalves.
    Pva(PvaSpec),
    /// \[Zheng16\] predictive switching of on/off valves.
    Predictive(PredictiveSpec),
    /// \[Zheng16\] PID spring on a proportional valve.
    PidSpring(PidSpringSpec),
}

/// A built, validated controller.
#[derive(Debug, Clone)]
pub enum Built {
    /// Backstepping with the servovalve table inverse.
    Servo(ServoController<f64, Vec<f64>>),
    /// Backstepping alone, on ideal flow sources.
    Law(Backstepping<f64>),
    /// Backstepping on one 5/3 proportional valve with the coupled table inverse.
    SingleValve(SingleValveController<f64, Vec<f64>>),
    /// PVA with the servovalve table inverse.
    Pva(Pva<f64, Vec<f64>>),
    /// Predictive on/off valve control.
    Predictive(PredictiveController<f64>),
    /// PID spring.
    PidSpring(PidSpring<f64>),
}

/// What building a controller needs from the bench.
pub struct Context<'a> {
    /// The controller's model of the symmetric cylinder, derived from the plant (before
    /// overrides); `None` when the cylinder is not symmetric.
    pub model: Result<CylinderParams<f64>, String>,
    /// The spring model of the cylinder (\[Zheng16\] (1)-(19)).
    pub spring: SpringParams<f64>,
    /// The plant's validated valves.
    pub valves: &'a Valves,
}

fn apply(mut c: CylinderParams<f64>, o: &ModelOverrides) -> CylinderParams<f64> {
    c.mass_kg = o.mass_kg.unwrap_or(c.mass_kg);
    c.viscous_n_s_per_m = o.viscous_n_s_per_m.unwrap_or(c.viscous_n_s_per_m);
    c.dry_friction_n = o.dry_friction_n.unwrap_or(c.dry_friction_n);
    c.friction_velocity_m_s = o.friction_velocity_m_s.unwrap_or(c.friction_velocity_m_s);
    c.polytropic_index = o.polytropic_index.unwrap_or(c.polytropic_index);
    c
}

fn mismatch(controller: &str, wants: &str, valves: &Valves) -> SimError {
    SimError::Mismatch(format!(
        "controller {controller} needs {wants}, but the bench's valves are {} (they take {} commands)",
        valve_name(valves),
        valves.kind().name()
    ))
}

/// The bench-file name of validated valves.
pub fn valve_name(v: &Valves) -> &'static str {
    match v {
        Valves::Servo(_) => "servovalves",
        Valves::OnOff(_) => "on_off",
        Valves::Proportional(_) => "proportional",
        Valves::Ideal(_) => "ideal",
    }
}

fn table(src: &Option<TableSource>, valves: &Valves) -> Result<FlowTable<f64, Vec<f64>>, SimError> {
    // the servovalve model the table describes: each servovalve, or one side of the 5/3 valve
    // (chamber P at +x; N is its mirror image)
    let valve = match valves {
        Valves::Servo(v) => Some(v),
        Valves::Proportional(v) => Some(v.valve()),
        _ => None,
    };
    match (src.clone().unwrap_or_default(), valve) {
        (TableSource::Characterised, Some(v)) => crate::characterise::characterise(v),
        (TableSource::Default, _) => Ok(default_table::<f64>().to_owned_table()),
        (TableSource::Csv(path), Some(v)) => {
            let p = std::path::Path::new(&path);
            let text = crate::bench::read_text(p)?;
            let u0 = v.model().params().neutral_voltage_v;
            FlowTable::from_csv(&text, u0).map_err(|e| SimError::Parse {
                path: p.into(),
                line: None,
                message: e.to_string(),
            })
        }
        _ => Err(SimError::Mismatch("a characterised flow table needs servovalves or a proportional valve".into())),
    }
}

impl ControllerSpec {
    /// The name used in bench files.
    pub fn name(&self) -> &'static str {
        match self {
            ControllerSpec::Backstepping(_) => "backstepping",
            ControllerSpec::Pva(_) => "pva",
            ControllerSpec::Predictive(_) => "predictive",
            ControllerSpec::PidSpring(_) => "pid_spring",
        }
    }

    /// The controller's sample period (s).
    pub fn sample_period_s(&self) -> f64 {
        match self {
            ControllerSpec::Backstepping(s) => s.sample_period_s,
            ControllerSpec::Pva(s) => s.sample_period_s,
            ControllerSpec::Predictive(s) => s.control_period_s,
            ControllerSpec::PidSpring(s) => s.pid.sample_period_s,
        }
    }

    /// `true` for controllers that track the pneumatic-stiffness reference `Kd` on valves
    /// `valves`: backstepping on two valves (or ideal flow sources); on one 5/3 valve only its
    /// force channel is controllable.
    pub fn tracks_stiffness(&self, valves: &crate::plant::valves::ValveSpec) -> bool {
        matches!(self, ControllerSpec::Backstepping(_))
            && !matches!(valves, crate::plant::valves::ValveSpec::Proportional(_))
    }

    /// The controller's model of the cylinder, derived from the plant with the overrides
    /// applied (position controllers only).
    pub fn model(&self, ctx: &Context<'_>) -> Result<Option<CylinderParams<f64>>, SimError> {
        let o = match self {
            ControllerSpec::Backstepping(s) => &s.model,
            ControllerSpec::Pva(s) => &s.model,
            _ => return Ok(None),
        };
        let m = ctx.model.clone().map_err(|e| SimError::Mismatch(format!("controller {}: {e}", self.name())))?;
        Ok(Some(apply(m, o)))
    }

    /// Builds the controller for the bench's valves.
    pub fn build(&self, ctx: &Context<'_>) -> Result<Built, SimError> {
        let ctl = within("controller");
        match self {
            ControllerSpec::Backstepping(s) => {
                let cylinder = self.model(ctx)?.ok_or_else(|| SimError::Mismatch("no model".into()))?;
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
                    Valves::Proportional(_) => Ok(Built::SingleValve(
                        SingleValveController::new(law, table(&s.table, ctx.valves)?).map_err(&ctl)?,
                    )),
                    Valves::Ideal(_) if s.table.is_some() => Err(SimError::Mismatch(
                        "controller backstepping: a flow table is used only with servovalves; remove `table` for ideal valves".into(),
                    )),
                    Valves::Ideal(_) => Ok(Built::Law(law)),
                    v => Err(mismatch("backstepping", "servovalves, a proportional valve or ideal flow sources", v)),
                }
            }
            ControllerSpec::Pva(s) => {
                let cylinder = self.model(ctx)?.ok_or_else(|| SimError::Mismatch("no model".into()))?;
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
                crate::check::positive("bandwidth_rad_s", s.bandwidth_rad_s).map_err(&ctl)?;
                match ctx.valves {
                    Valves::Servo(_) => Ok(Built::Pva(Pva::new(p, table(&s.table, ctx.valves)?).map_err(&ctl)?)),
                    v => Err(mismatch("pva", "servovalves", v)),
                }
            }
            ControllerSpec::Predictive(s) => {
                let Valves::OnOff(v) = ctx.valves else {
                    return Err(mismatch("predictive", "on/off valves", ctx.valves));
                };
                let vp = v.params();
                let horizon = match s.fixed_horizon_s {
                    Some(h) => Horizon::Fixed { horizon_s: h },
                    None => Horizon::DelayAware,
                };
                let p = PredictiveParams {
                    spring: ctx.spring,
                    nozzle: vp.nozzle,
                    valve_area_m2: vp.area_m2,
                    substeps: s.substeps,
                    control_period_s: s.control_period_s,
                    open_delay_s: vp.delay_s,
                    close_delay_s: vp.delay_s,
                    opening_time_s: vp.opening_time_s,
                    horizon,
                    mass_deadband: s.mass_deadband,
                    stiffness_at: s.stiffness_at,
                    nearest_sample: s.nearest_sample,
                    max_velocity_m_s: s.max_velocity_m_s,
                    thermal: match s.heat_transfer_w_k {
                        Some(heat_transfer_w_k) => ChamberThermal::EnergyBalance { heat_transfer_w_k },
                        None => ChamberThermal::Isothermal,
                    },
                };
                Ok(Built::Predictive(PredictiveController::new(p).map_err(&ctl)?))
            }
            ControllerSpec::PidSpring(s) => {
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
    }
}

/// Something done with a built controller of any type: [`Built::accept`] calls
/// [`ControllerVisitor::visit`] with the concrete controller, so that code generic over
/// [`Controller`](pneu_core::control::Controller) (the simulator's loop) needs no list of
/// controllers of its own.
pub trait ControllerVisitor {
    /// What the visit returns.
    type Output;
    /// Does it with controller `c`.
    fn visit<C: pneu_core::control::Controller<f64> + Clone>(self, c: C) -> Self::Output;
}

impl Built {
    /// Hands the concrete controller to `v`.
    pub fn accept<V: ControllerVisitor>(self, v: V) -> V::Output {
        match self {
            Built::Servo(c) => v.visit(c),
            Built::Law(c) => v.visit(c),
            Built::SingleValve(c) => v.visit(c),
            Built::Pva(c) => v.visit(c),
            Built::Predictive(c) => v.visit(c),
            Built::PidSpring(c) => v.visit(c),
        }
    }

    /// The command kind it produces.
    pub fn kind(&self) -> CommandKind {
        use pneu_core::control::Controller;
        match self {
            Built::Servo(_) => <ServoController<f64, Vec<f64>> as Controller<f64>>::COMMAND,
            Built::Law(_) => <Backstepping<f64> as Controller<f64>>::COMMAND,
            Built::SingleValve(_) => <SingleValveController<f64, Vec<f64>> as Controller<f64>>::COMMAND,
            Built::Pva(_) => <Pva<f64, Vec<f64>> as Controller<f64>>::COMMAND,
            Built::Predictive(_) => <PredictiveController<f64> as Controller<f64>>::COMMAND,
            Built::PidSpring(_) => <PidSpring<f64> as Controller<f64>>::COMMAND,
        }
    }
}
