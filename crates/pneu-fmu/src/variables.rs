//! The variables of the two FMUs, listed once: the model description is written from this
//! list, and the FMU's library dispatches its `fmi2Get*`/`fmi2Set*` calls on it. A variable's
//! value reference is its index in the list.
//!
//! **The bench FMU** (`Kind::Bench`): the bench's plant, valves and sensors.
//! - inputs: the valve commands in the order and units of the valves' command columns
//!   (servovalve volts, on/off codes 1 supply / 0 closed / -1 exhaust, a proportional volt,
//!   ideal-source kg/s), and the external (motor) force command `force_command_n`;
//! - outputs: the sensor readings the controller sees (`meas_*`) and the true states, named
//!   as the columns of a `pneu run` trace;
//! - parameters: every number and switch of the bench ([`crate::params`]), the initial
//!   position, and (calculated) the sample period and the plant step.
//!
//! **The controller FMU** (`Kind::Controller`): the bench's controller.
//! - inputs: the four `meas_*` readings (named as the bench FMU's outputs, so tools connect
//!   them by name), the references, and the spring command of \[Zheng16\];
//! - outputs: the command (named as the bench FMU's command inputs), the fault bits and the
//!   controller's terms (named as in a trace);
//! - parameters: the bench's values, and, for a controller tuned by `(Kcl, Bcl)`
//!   (\[Abry16\] (36)-(50)), `kcl_n_per_m`, `bcl_n_s_per_m` and `bcl_minimum` (use the (43)
//!   minimum), tunable between steps.

use pneu_core::control::CommandKind;
use pneu_sim::run::signals as sig;

use crate::params::{LeafValue, Params};
use crate::units::unit_of;

/// Which FMU.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// The bench's plant, valves and sensors.
    Bench,
    /// The bench's controller.
    Controller,
}

impl Kind {
    /// Its name in the archive's resources and in messages.
    pub fn name(self) -> &'static str {
        match self {
            Kind::Bench => "bench",
            Kind::Controller => "controller",
        }
    }

    /// The kind named `name`.
    pub fn named(name: &str) -> Option<Kind> {
        [Kind::Bench, Kind::Controller].into_iter().find(|k| k.name() == name)
    }
}

/// FMI 2.0 causality.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// Set before initialisation (fixed) or between steps (tunable).
    Parameter,
    /// Computed from the parameters at initialisation.
    CalculatedParameter,
    /// Set by the master before each step.
    Input,
    /// Read by the master after each step.
    Output,
    /// Internal (a constant of the FMU).
    Local,
}

/// FMI 2.0 variability.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    /// Never changes.
    Constant,
    /// Changes only before initialisation ends.
    Fixed,
    /// Changes between steps.
    Tunable,
    /// Changes at communication points only.
    Discrete,
    /// Continuous in time (sampled at the communication points).
    Continuous,
}

/// A variable's value (its start value, or what it reads).
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// `fmi2Real`.
    Real(f64),
    /// `fmi2Integer`.
    Integer(i32),
    /// `fmi2Boolean`.
    Boolean(bool),
    /// `fmi2String`.
    String(String),
}

/// The true state a bench FMU outputs, in trace-column order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    /// `position_m`.
    Position,
    /// `velocity_m_s`.
    Velocity,
    /// `pressure_p_pa`.
    PressureP,
    /// `pressure_n_pa`.
    PressureN,
    /// `temperature_p_k`.
    TemperatureP,
    /// `temperature_n_k`.
    TemperatureN,
    /// `pneumatic_force_n`.
    PneumaticForce,
    /// `external_force_n`: the motor's force on the piston (after its lag).
    ExternalForce,
    /// `chamber_mass_p_kg`.
    MassP,
    /// `chamber_mass_n_kg`.
    MassN,
    /// `supply_air_kg`: air drawn from the supply since the start.
    SupplyAir,
    /// `supply_pressure_pa`: the supply's pressure at the valves (a regulator's reservoir).
    SupplyPressure,
}

/// The states, with their names and descriptions.
pub const STATES: [(State, &str, &str); 12] = [
    (State::Position, sig::POSITION, "true piston position (0 at mid-stroke)"),
    (State::Velocity, sig::VELOCITY, "true piston velocity"),
    (State::PressureP, sig::PRESSURE_P, "true chamber P pressure (absolute)"),
    (State::PressureN, sig::PRESSURE_N, "true chamber N pressure (absolute)"),
    (State::TemperatureP, sig::TEMPERATURE_P, "chamber P air temperature"),
    (State::TemperatureN, sig::TEMPERATURE_N, "chamber N air temperature"),
    (State::PneumaticForce, sig::PNEUMATIC_FORCE, "pneumatic force on the piston"),
    (State::ExternalForce, sig::EXTERNAL_FORCE, "external (motor) force on the piston, after the motor's lag"),
    (State::MassP, sig::CHAMBER_MASS_P, "air mass in chamber P"),
    (State::MassN, sig::CHAMBER_MASS_N, "air mass in chamber N"),
    (State::SupplyAir, sig::SUPPLY_AIR, "air drawn from the supply since the start"),
    (
        State::SupplyPressure,
        sig::SUPPLY_PRESSURE,
        "supply pressure at the valves (absolute; sags under flow with a regulator)",
    ),
];

/// The four sensor readings, shared by the bench's outputs and the controller's inputs.
pub const READINGS: [(&str, &str); 4] = [
    (sig::MEAS_POSITION, "measured piston position, as the controller sees it"),
    (sig::MEAS_VELOCITY, "measured piston velocity"),
    (sig::MEAS_PRESSURE_P, "measured chamber P pressure (absolute)"),
    (sig::MEAS_PRESSURE_N, "measured chamber N pressure (absolute)"),
];

/// A controller reference input.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ref {
    /// `yd` (m).
    Position,
    /// `vd` (m/s).
    Velocity,
    /// `ad` (m/s²).
    Acceleration,
    /// `jd` (m/s³).
    Jerk,
    /// `Kpneu` reference (N/m).
    Stiffness,
    /// Its rate (N/(m·s)).
    StiffnessRate,
    /// Spring stiffness command (N/m).
    SpringStiffness,
    /// Spring equilibrium command (m).
    SpringEquilibrium,
}

/// The reference inputs, with their names and descriptions.
pub const REFERENCES: [(Ref, &str, &str); 8] = [
    (Ref::Position, sig::REF_POSITION, "position reference yd ([Abry16] Sec. V)"),
    (Ref::Velocity, "ref_velocity_m_s", "its first derivative vd"),
    (Ref::Acceleration, "ref_acceleration_m_s2", "its second derivative ad"),
    (Ref::Jerk, "ref_jerk_m_s3", "its third derivative jd"),
    (Ref::Stiffness, sig::REF_STIFFNESS, "pneumatic stiffness reference Kpneu,d ([Abry16] Sec. VI)"),
    (Ref::StiffnessRate, "ref_stiffness_rate_n_per_m_s", "its rate dKpneu,d/dt"),
    (Ref::SpringStiffness, sig::SPRING_STIFFNESS, "spring stiffness command ([Zheng16]), read when spring_command"),
    (
        Ref::SpringEquilibrium,
        sig::SPRING_EQUILIBRIUM,
        "spring equilibrium command ([Zheng16]), read when spring_command",
    ),
];

/// What a variable is, for the FMU's dispatch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Role {
    /// Bench parameter `i` of [`Params::leaves`].
    Param(usize),
    /// The bench's content hash (FNV-1a 64 of its complete TOML), as in run reports.
    BenchHash,
    /// The initial piston position (m).
    InitialPosition,
    /// The sample period `Ts` (s): the bench's controller period.
    SamplePeriod,
    /// The plant's RK4 step (s).
    PlantStep,
    /// Command value `i` (bench input, controller output).
    Command(usize),
    /// The external force command (N), bench input (a motor load).
    ForceCommand,
    /// The imposed motion's position (0), velocity (1) or acceleration (2), bench input (an
    /// imposed load whose motion the FMU does not carry).
    Motion(usize),
    /// Sensor reading `i` of [`READINGS`] (bench output, controller input).
    Reading(usize),
    /// A true state (bench output).
    State(State),
    /// A reference (controller input).
    Reference(Ref),
    /// Whether the spring command is given (controller input).
    SpringCommand,
    /// The controller's fault bits of the last step (controller output).
    Fault,
    /// Controller term `i` (controller output).
    Term(usize),
    /// `Kcl` (N/m), tunable.
    Kcl,
    /// `Bcl` (N·s/m), tunable.
    Bcl,
    /// Use the (43) minimum `Bcl` at the current `Kcl`, tunable.
    BclMinimum,
}

/// One scalar variable of an FMU.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    /// Its name (a trace column's or a bench field's).
    pub name: String,
    /// What it is.
    pub role: Role,
    /// Causality.
    pub causality: Causality,
    /// Variability.
    pub variability: Variability,
    /// Start value (also fixes its type).
    pub start: Value,
    /// What it is, for a reader of the model description.
    pub description: String,
    /// The range `(min, max)` a Real must lie in, if it has one.
    pub range: Option<(f64, f64)>,
}

impl Variable {
    /// Its FMI unit (from its name's suffix), if it has one.
    pub fn unit(&self) -> Option<&'static str> {
        match self.start {
            Value::Real(_) => unit_of(&self.name).map(|u| u.0),
            _ => None,
        }
    }
}

/// What the variable list is built from.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout<'a> {
    /// The bench's parameters.
    pub params: &'a Params,
    /// The bench's content hash.
    pub hash: &'a str,
    /// The valves' command kind.
    pub command: CommandKind,
    /// The valves' idle command values (the command inputs' start).
    pub idle: [f64; 2],
    /// The sample period (s).
    pub sample_period_s: f64,
    /// The plant step (s).
    pub plant_step_s: f64,
    /// The controller's term names.
    pub terms: &'a [&'static str],
    /// The controller's `(Kcl, Bcl)`, if it is tuned by them.
    pub tuning: Option<(f64, f64)>,
    /// What moves the piston besides the air.
    pub load: Load,
    /// The range of each command value (a valve's voltage span), if it has one.
    pub command_range: Option<[(f64, f64); 2]>,
}

/// What moves a bench FMU's piston besides the air.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Load {
    /// The motor, commanded by the `force_command_n` input.
    Motor,
    /// An imposed motion given by the inputs `motion_position_m`, `motion_velocity_m_s` and
    /// `motion_acceleration_m_s2` at each communication point, and extrapolated at constant
    /// acceleration over the step.
    MotionInputs,
    /// An imposed motion the FMU carries (a scenario's `[motion]`, given at export).
    MotionProfile,
}

/// The imposed-motion inputs, with their descriptions.
pub const MOTION: [(&str, &str); 3] = [
    ("motion_position_m", "imposed piston position at the communication point"),
    ("motion_velocity_m_s", "imposed piston velocity at the communication point"),
    ("motion_acceleration_m_s2", "imposed piston acceleration, held over the step"),
];

/// The doc of bench field `path` (`initial_pressure_pa[1]` is `initial_pressure_pa`'s).
pub fn field_doc(path: &str) -> Option<&'static str> {
    let base = path.split('[').next().unwrap_or(path);
    crate::field_docs::FIELD_DOCS.iter().find(|(p, _)| *p == base).map(|(_, d)| *d)
}

fn var(name: &str, role: Role, c: Causality, v: Variability, start: Value, description: String) -> Variable {
    Variable { name: name.to_string(), role, causality: c, variability: v, start, description, range: None }
}

/// The variables of FMU `kind`, in value-reference order.
pub fn variables(kind: Kind, l: &Layout<'_>) -> Vec<Variable> {
    use Causality as C;
    use Variability as V;
    let mut out = Vec::new();
    let cmd_names = l.command.column_names();
    let cmd_doc = |i: usize| {
        let what = match l.command {
            CommandKind::Servo => "servovalve control voltage",
            CommandKind::OnOff => "on/off valve position code (1 supply, 0 closed, -1 exhaust)",
            CommandKind::Proportional => "proportional valve control voltage",
            CommandKind::Flows => "ideal source mass flow into the chamber",
        };
        format!("{what}, {}", if i == 0 { "chamber P" } else { "chamber N" })
    };
    match kind {
        Kind::Bench => {
            for (i, n) in cmd_names.iter().enumerate() {
                let d = format!("{} (held over the step, after the valves' dead time)", cmd_doc(i));
                let mut v = var(n, Role::Command(i), C::Input, V::Continuous, Value::Real(l.idle[i]), d);
                v.range = l.command_range.map(|r| r[i]);
                out.push(v);
            }
            match l.load {
                Load::Motor => out.push(var(
                    "force_command_n",
                    Role::ForceCommand,
                    C::Input,
                    V::Continuous,
                    Value::Real(0.0),
                    "external (motor) force command on the piston, held over the step".into(),
                )),
                Load::MotionInputs => {
                    for (i, (n, d)) in MOTION.iter().enumerate() {
                        out.push(var(n, Role::Motion(i), C::Input, V::Continuous, Value::Real(0.0), (*d).into()));
                    }
                }
                Load::MotionProfile => {}
            }
            for (i, (n, d)) in READINGS.iter().enumerate() {
                out.push(var(n, Role::Reading(i), C::Output, V::Discrete, Value::Real(0.0), (*d).into()));
            }
            for (s, n, d) in STATES {
                out.push(var(n, Role::State(s), C::Output, V::Continuous, Value::Real(0.0), d.into()));
            }
            out.push(var(
                "initial_position_m",
                Role::InitialPosition,
                C::Parameter,
                V::Fixed,
                Value::Real(0.0),
                "piston position at rest at the start (0 at mid-stroke)".into(),
            ));
        }
        Kind::Controller => {
            for (i, (n, d)) in READINGS.iter().enumerate() {
                out.push(var(n, Role::Reading(i), C::Input, V::Discrete, Value::Real(0.0), (*d).into()));
            }
            for (r, n, d) in REFERENCES {
                out.push(var(n, Role::Reference(r), C::Input, V::Discrete, Value::Real(0.0), d.into()));
            }
            out.push(var(
                "spring_command",
                Role::SpringCommand,
                C::Input,
                V::Discrete,
                Value::Boolean(false),
                "a spring command (spring_stiffness_n_per_m, spring_equilibrium_m) is given".into(),
            ));
            for (i, n) in cmd_names.iter().enumerate() {
                let d = format!("{}, for the step that starts at this communication point", cmd_doc(i));
                let mut v = var(n, Role::Command(i), C::Output, V::Discrete, Value::Real(l.idle[i]), d);
                v.range = l.command_range.map(|r| r[i]);
                out.push(v);
            }
            out.push(var(
                "fault",
                Role::Fault,
                C::Output,
                V::Discrete,
                Value::Integer(0),
                "fault bits of the last step (0: none); with a fault the command is the controller's safe one".into(),
            ));
            for (i, n) in l.terms.iter().enumerate() {
                let d = format!("controller term {n} of the last step");
                out.push(var(n, Role::Term(i), C::Output, V::Discrete, Value::Real(0.0), d));
            }
            if let Some((kcl, bcl)) = l.tuning {
                out.push(var(
                    sig::KCL,
                    Role::Kcl,
                    C::Parameter,
                    V::Tunable,
                    Value::Real(kcl),
                    "closed-loop stiffness Kcl ([Abry16] (36)-(50)); applied at the next step, and reads the Kcl in force".into(),
                ));
                out.push(var(
                    sig::BCL,
                    Role::Bcl,
                    C::Parameter,
                    V::Tunable,
                    Value::Real(bcl),
                    "closed-loop damping Bcl, at least the minimum of (43); applied at the next step, and reads the Bcl in force".into(),
                ));
                out.push(var(
                    "bcl_minimum",
                    Role::BclMinimum,
                    C::Parameter,
                    V::Tunable,
                    Value::Boolean(false),
                    "use the minimum Bcl of (43) at the current Kcl instead of bcl_n_s_per_m".into(),
                ));
            }
        }
    }
    out.push(var(
        "sample_period_s",
        Role::SamplePeriod,
        C::CalculatedParameter,
        V::Fixed,
        Value::Real(l.sample_period_s),
        "sample period Ts: a communication step must be a whole number of it (the controller: exactly one)".into(),
    ));
    if kind == Kind::Bench {
        out.push(var(
            "plant_step_s",
            Role::PlantStep,
            C::CalculatedParameter,
            V::Fixed,
            Value::Real(l.plant_step_s),
            "RK4 step of the plant inside each sample period".into(),
        ));
    }
    out.push(var(
        "bench_hash",
        Role::BenchHash,
        C::Local,
        V::Constant,
        Value::String(l.hash.to_string()),
        "content hash of the bench as exported (FNV-1a 64 of its complete TOML, as in run reports)".into(),
    ));
    for (i, leaf) in l.params.leaves.iter().enumerate() {
        let start = match leaf.value {
            LeafValue::Real(v) => Value::Real(v),
            LeafValue::Integer(v) => Value::Integer(v),
            LeafValue::Boolean(v) => Value::Boolean(v),
        };
        let d = match field_doc(&leaf.name) {
            Some(doc) => format!("{doc} (bench field {})", leaf.name),
            None => format!("bench field {}", leaf.name),
        };
        out.push(var(&format!("bench.{}", leaf.name), Role::Param(i), C::Parameter, V::Fixed, start, d));
    }
    out
}
