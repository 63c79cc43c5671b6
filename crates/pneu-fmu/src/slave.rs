//! One FMU instance, as the FMI 2.0 co-simulation interface sees it, in safe Rust: the
//! variables and their values, the phase (instantiated, initialisation, stepping), and the
//! engine ([`BenchEngine`] or [`ControllerEngine`]) built when initialisation ends. The
//! library of `crates/pneu-fmi` only translates C calls into these methods; every error
//! here is a message that names the variable or the value at fault, which the library logs
//! and answers with `fmi2Error`.

use std::path::Path;

use pneu_core::control::{CommandKind, Measurement, Reference, References, SpringCommand};
use pneu_sim::bench::Bench;
use pneu_sim::scenario::profile::PositionProfile;

use crate::bench_slave::{BenchEngine, Drive};
use crate::controller_slave::ControllerEngine;
use crate::params::{LeafValue, Params};
use crate::variables::{Causality, Kind, Layout, Load, Ref, Role, Value, Variability, Variable, variables};

/// Where an instance is in its life.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// After instantiation (or a reset): parameters and inputs may be set.
    Instantiated,
    /// Between `fmi2EnterInitializationMode` and `fmi2ExitInitializationMode`.
    Initialization,
    /// Stepping.
    Stepping,
    /// A step failed (the plant diverged): only a reset or a restored state continues.
    Failed,
}

/// What an FMU is, fixed at export: enough to list its variables.
#[derive(Debug, Clone, PartialEq)]
pub struct Description {
    /// Which FMU.
    pub kind: Kind,
    /// The bench as exported.
    pub bench: Bench,
    /// Its content hash.
    pub hash: String,
    /// Its parameters.
    pub params: Params,
    /// The variables, in value-reference order.
    pub variables: Vec<Variable>,
    /// The sample period (s).
    pub sample_period_s: f64,
    /// The imposed motion carried by a bench FMU, if any.
    pub motion: Option<PositionProfile>,
}

impl Description {
    /// The FMU `kind` of `bench`, a bench FMU carrying the imposed motion `motion` if given
    /// (the bench's load must then be an imposed motion). Builds the bench once.
    /// `hash` is the content hash of the bench's resource text (its complete TOML).
    pub fn new(kind: Kind, bench: &Bench, motion: Option<PositionProfile>, hash: String) -> Result<Self, String> {
        let inst = bench.instantiate().map_err(|e| e.to_string())?;
        let params = Params::of(bench).map_err(|e| e.to_string())?;
        let ctl = ControllerEngine::new(bench, [0.0; 2]).map_err(|e| e.to_string())?;
        let ts = ctl.sample_period_s();
        let h = bench.plant_step_for(ts).map_err(|e| e.to_string())?;
        let idle = idle_values(&inst);
        let imposed = bench.load.motor().is_none();
        let load = match (kind, imposed, &motion) {
            (Kind::Controller, _, Some(_)) => return Err("a controller FMU carries no motion".into()),
            (_, false, Some(_)) => {
                return Err("the bench's load is a motor (load.kind = \"motor\"): it takes no imposed motion".into());
            }
            (_, false, None) => Load::Motor,
            (_, true, None) => Load::MotionInputs,
            (_, true, Some(m)) => {
                m.check().map_err(|e| format!("the imposed motion: {e}"))?;
                Load::MotionProfile
            }
        };
        let command_range = command_range(bench, ctl.kind());
        let layout = Layout {
            params: &params,
            hash: &hash,
            command: ctl.kind(),
            idle,
            sample_period_s: ts,
            plant_step_s: h,
            terms: ctl.term_names(),
            tuning: ctl.tuning(),
            load,
            command_range,
        };
        let variables = variables(kind, &layout);
        Ok(Description { kind, bench: bench.clone(), hash, params, variables, sample_period_s: ts, motion })
    }

    /// The variable named `name`, with its value reference.
    pub fn variable(&self, name: &str) -> Option<(u32, &Variable)> {
        self.variables.iter().enumerate().find(|(_, v)| v.name == name).map(|(i, v)| (i as u32, v))
    }

    /// The GUID that ties the model description to the resources the library reads.
    pub fn guid(&self) -> String {
        let motion = self.motion.as_ref().map_or(String::new(), |m| format!("{m:?}"));
        let h = pneu_sim::report::content_hash(&format!("{}|{}|{motion}", self.kind.name(), self.hash));
        format!("pneu-{}-{}-{h}", env!("CARGO_PKG_VERSION"), self.kind.name())
    }

    /// Reads the description a library finds in its resources folder: `bench.toml`,
    /// `fmu.json` (`{"kind": ..}`) and, for a bench FMU that carries one, `motion.json`.
    pub fn from_resources(dir: &Path) -> Result<Self, String> {
        let read = |name: &str| {
            let bytes =
                crate::resources::read_bounded(&dir.join(name)).map_err(|e| format!("the FMU's resources: {e}"))?;
            String::from_utf8(bytes).map_err(|_| format!("the FMU's resources: {name} is not UTF-8"))
        };
        let meta: serde_json::Value = serde_json::from_str(&read(crate::resources::META)?)
            .map_err(|e| format!("{}: {e}", crate::resources::META))?;
        let kind = meta
            .get("kind")
            .and_then(|k| k.as_str())
            .and_then(Kind::named)
            .ok_or_else(|| format!("{}: no kind \"bench\" or \"controller\"", crate::resources::META))?;
        let path = dir.join(crate::resources::BENCH);
        let text = read(crate::resources::BENCH)?;
        let hash = pneu_sim::report::content_hash(&text);
        let bench = Bench::from_toml(&text, &path).map_err(|e| e.to_string())?;
        let motion = if dir.join(crate::resources::MOTION).exists() {
            let text = read(crate::resources::MOTION)?;
            Some(serde_json::from_str(&text).map_err(|e| format!("{}: {e}", crate::resources::MOTION))?)
        } else {
            None
        };
        Description::new(kind, &bench, motion, hash)
    }
}

/// The range of each command value of a bench whose valves take voltages: the span from the
/// valve fully open one way to fully open the other (the servovalve's or the proportional
/// valve's `neutral ± half span`).
fn command_range(bench: &Bench, kind: CommandKind) -> Option<[(f64, f64); 2]> {
    if !matches!(kind, CommandKind::Servo | CommandKind::Proportional) {
        return None;
    }
    let unit = bench.valves.unit();
    let (a, _) = unit.pulse(1.0)?;
    let (b, _) = unit.pulse(-1.0)?;
    let r = |i: usize| {
        let (x, y) = (a.get(i).copied().unwrap_or(0.0), b.get(i).copied().unwrap_or(0.0));
        (x.min(y), x.max(y))
    };
    Some([r(0), r(1)])
}

/// The valves' idle command values of a built bench (the command before the first step).
fn idle_values(inst: &pneu_sim::bench::Instance) -> [f64; 2] {
    use pneu_sim::plant::SimPlant;
    match &inst.plant {
        pneu_sim::bench::BuiltPlant::Realistic(p) => p.idle_command().values(),
        pneu_sim::bench::BuiltPlant::Model(p) => p.idle_command().values(),
        pneu_sim::bench::BuiltPlant::Tubed(p) => p.idle_command().values(),
    }
}

#[derive(Debug, Clone)]
enum Engine {
    Bench(BenchEngine),
    Controller(ControllerEngine),
}

/// One FMU instance.
#[derive(Debug, Clone)]
pub struct Slave {
    desc: std::sync::Arc<Description>,
    values: Vec<Value>,
    params: Params,
    phase: Phase,
    engine: Option<Engine>,
    start_time: f64,
    stop_time: Option<f64>,
    /// The tuning the controller runs with: `(Kcl, Bcl or None for the minimum)`.
    applied: Option<(f64, Option<f64>)>,
    /// Controller steps taken since the start.
    samples_done: u64,
}

/// Relative tolerance on communication points and steps (of the sample period).
const TIME_TOL: f64 = 1e-9;

impl Slave {
    /// A new instance of `desc`, every variable at its start value.
    pub fn new(desc: Description) -> Self {
        let values = desc.variables.iter().map(|v| v.start.clone()).collect();
        let params = desc.params.clone();
        Slave {
            desc: std::sync::Arc::new(desc),
            values,
            params,
            phase: Phase::Instantiated,
            engine: None,
            start_time: 0.0,
            stop_time: None,
            applied: None,
            samples_done: 0,
        }
    }

    /// Its description.
    pub fn description(&self) -> &Description {
        &self.desc
    }

    /// Its phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// Back to the state after instantiation: every variable at its start value.
    pub fn reset(&mut self) {
        *self = Slave::new((*self.desc).clone());
    }

    /// `fmi2SetupExperiment`: the start time must be 0 (the scenario clock of `pneu run`), a
    /// stop time bounds the steps.
    pub fn setup_experiment(&mut self, start_time: f64, stop_time: Option<f64>) -> Result<(), String> {
        self.before_stepping("fmi2SetupExperiment")?;
        if start_time != 0.0 {
            return Err(format!("startTime = {start_time}: the FMU starts at 0 s, as pneu run does"));
        }
        if let Some(s) = stop_time
            && !(s >= start_time && s.is_finite())
        {
            return Err(format!("stopTime = {s} must be finite and >= startTime"));
        }
        self.start_time = start_time;
        self.stop_time = stop_time;
        Ok(())
    }

    fn before_stepping(&self, what: &str) -> Result<(), String> {
        match self.phase {
            Phase::Instantiated | Phase::Initialization => Ok(()),
            _ => Err(format!("{what} is allowed only before initialisation ends")),
        }
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization(&mut self) -> Result<(), String> {
        if self.phase != Phase::Instantiated {
            return Err("fmi2EnterInitializationMode: the FMU is not in the instantiated state".into());
        }
        self.phase = Phase::Initialization;
        Ok(())
    }

    /// `fmi2ExitInitializationMode`: builds the bench from the parameters as set (refusing a
    /// value the bench refuses, with its message) and, for the bench FMU, samples the sensors
    /// at the initial state.
    pub fn exit_initialization(&mut self) -> Result<(), String> {
        if self.phase != Phase::Initialization {
            return Err("fmi2ExitInitializationMode: the FMU is not in initialisation mode".into());
        }
        let bench = self.params.bench().map_err(|e| e.to_string())?;
        let engine = match self.desc.kind {
            Kind::Bench => {
                let ts = self.desc.sample_period_s;
                let y0 = self.real_of(Role::InitialPosition).unwrap_or(0.0);
                let motion0 = self.motion_inputs();
                let e = BenchEngine::new(&bench, ts, y0, motion0, self.desc.motion.clone())
                    .map_err(|e| format!("the bench: {e}"))?;
                Engine::Bench(e)
            }
            Kind::Controller => {
                let idle =
                    [self.real_of(Role::Command(0)).unwrap_or(0.0), self.real_of(Role::Command(1)).unwrap_or(0.0)];
                let mut e = ControllerEngine::new(&bench, idle).map_err(|e| format!("the controller: {e}"))?;
                if (e.sample_period_s() - self.desc.sample_period_s).abs() > TIME_TOL * self.desc.sample_period_s {
                    return Err(format!(
                        "bench.controller sample period {} s differs from the exported {} s: the period is fixed at export",
                        e.sample_period_s(),
                        self.desc.sample_period_s
                    ));
                }
                self.applied = e.tuning().map(|(k, b)| (k, Some(b)));
                self.apply_tuning(&mut e)?;
                Engine::Controller(e)
            }
        };
        self.engine = Some(engine);
        self.phase = Phase::Stepping;
        self.publish();
        Ok(())
    }

    /// The motion inputs, if the bench FMU takes them.
    fn motion_inputs(&self) -> Option<[f64; 3]> {
        let y = self.real_of(Role::Motion(0))?;
        Some([y, self.real_of(Role::Motion(1)).unwrap_or(0.0), self.real_of(Role::Motion(2)).unwrap_or(0.0)])
    }

    fn index_of(&self, role: Role) -> Option<usize> {
        self.desc.variables.iter().position(|v| v.role == role)
    }

    fn real_of(&self, role: Role) -> Option<f64> {
        match self.values.get(self.index_of(role)?)? {
            Value::Real(v) => Some(*v),
            _ => None,
        }
    }

    fn bool_of(&self, role: Role) -> Option<bool> {
        match self.values.get(self.index_of(role)?)? {
            Value::Boolean(v) => Some(*v),
            _ => None,
        }
    }

    /// Copies the engine's outputs (and the calculated parameters) into the values.
    fn publish(&mut self) {
        let Some(engine) = &self.engine else { return };
        let mut out: Vec<(usize, Value)> = Vec::new();
        for (i, var) in self.desc.variables.iter().enumerate() {
            let v = match (engine, var.role) {
                (Engine::Bench(e), Role::Reading(j)) => {
                    let r = e.readings();
                    [r.position_m, r.velocity_m_s, r.pressure_p_pa, r.pressure_n_pa][j]
                }
                (Engine::Bench(e), Role::State(s)) => e.state(s),
                (Engine::Controller(e), Role::Command(j)) => e.command[j],
                (Engine::Controller(e), Role::Fault) => {
                    out.push((i, Value::Integer(i32::from(e.fault))));
                    continue;
                }
                (Engine::Controller(e), Role::Term(j)) => e.terms.get(j).copied().unwrap_or(f64::NAN),
                _ => continue,
            };
            out.push((i, Value::Real(v)));
        }
        for (i, v) in out {
            self.values[i] = v;
        }
    }

    fn var(&self, vr: u32) -> Result<&Variable, String> {
        self.desc.variables.get(vr as usize).ok_or_else(|| {
            format!("no variable with value reference {vr} (this FMU has {})", self.desc.variables.len())
        })
    }

    /// The value of variable `vr`.
    pub fn get(&self, vr: u32) -> Result<&Value, String> {
        self.var(vr)?;
        Ok(&self.values[vr as usize])
    }

    /// Sets variable `vr` (an input, or a parameter while it may change). A value of the
    /// wrong type, a non-finite real, a variable that cannot be set now: an error naming it.
    pub fn set(&mut self, vr: u32, value: Value) -> Result<(), String> {
        let var = self.var(vr)?.clone();
        let name = &var.name;
        if std::mem::discriminant(&value) != std::mem::discriminant(&var.start) {
            return Err(format!("{name} is not of the type set"));
        }
        if let Value::Real(x) = value {
            if !x.is_finite() {
                return Err(format!("{name} = {x} is not finite"));
            }
            if let Some((lo, hi)) = var.range
                && !(lo <= x && x <= hi)
            {
                return Err(format!("{name} = {x} is outside its range [{lo}, {hi}]"));
            }
        }
        match (var.causality, var.variability) {
            (Causality::Input, _) => {}
            (Causality::Parameter, Variability::Tunable) => {}
            (Causality::Parameter, Variability::Fixed) => {
                if self.phase != Phase::Instantiated && self.phase != Phase::Initialization {
                    return Err(format!("{name} is a fixed parameter: set it before initialisation ends"));
                }
            }
            (c, _) => return Err(format!("{name} cannot be set: it is {c:?}").to_lowercase()),
        }
        if let Role::Param(i) = var.role {
            let leaf = match value {
                Value::Real(x) => LeafValue::Real(x),
                Value::Integer(x) => LeafValue::Integer(x),
                Value::Boolean(x) => LeafValue::Boolean(x),
                Value::String(_) => return Err(format!("{name} is not a String")),
            };
            self.params.set(i, leaf)?;
        }
        self.values[vr as usize] = value;
        Ok(())
    }

    /// Applies a changed `(Kcl, Bcl)` to the controller; refused values keep the old tuning.
    fn apply_tuning(&mut self, e: &mut ControllerEngine) -> Result<(), String> {
        let Some(kcl) = self.real_of(Role::Kcl) else { return Ok(()) };
        let bcl = if self.bool_of(Role::BclMinimum) == Some(true) { None } else { self.real_of(Role::Bcl) };
        let same = self
            .applied
            .is_some_and(|(k, b)| k.to_bits() == kcl.to_bits() && b.map(f64::to_bits) == bcl.map(f64::to_bits));
        if same {
            return Ok(());
        }
        e.set_tuning(kcl, bcl).map_err(|err| format!("kcl_n_per_m = {kcl}, bcl_n_s_per_m = {bcl:?}: {err}"))?;
        // the parameters read back the tuning in force (Bcl resolved where the minimum is asked)
        if let Some((k, b)) = e.tuning() {
            for (role, x) in [(Role::Kcl, k), (Role::Bcl, b)] {
                if let Some(i) = self.index_of(role) {
                    self.values[i] = Value::Real(x);
                }
            }
            self.applied = Some((k, if bcl.is_none() { None } else { Some(b) }));
        }
        Ok(())
    }

    /// `fmi2DoStep` from communication point `t` (s) over `h` (s).
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        match self.phase {
            Phase::Stepping => {}
            Phase::Failed => return Err("an earlier step failed: reset the FMU or restore a saved state".into()),
            _ => return Err("fmi2DoStep before initialisation ended".into()),
        }
        let ts = self.desc.sample_period_s;
        if !(h > 0.0 && h.is_finite()) {
            return Err(format!("communicationStepSize = {h} must be > 0"));
        }
        let n = (h / ts).round();
        if n < 1.0 || ((n * ts - h) / ts).abs() > TIME_TOL {
            return Err(format!("communicationStepSize = {h} s must be a whole number of the sample period {ts} s"));
        }
        if n > pneu_sim::run::MAX_SAMPLES as f64 {
            return Err(format!(
                "communicationStepSize = {h} s is {n} sample periods; at most {} in one step",
                pneu_sim::run::MAX_SAMPLES
            ));
        }
        if self.desc.kind == Kind::Controller && n != 1.0 {
            return Err(format!("communicationStepSize = {h} s: the controller steps once per sample period, {ts} s"));
        }
        let k = match &self.engine {
            Some(Engine::Bench(e)) => e.sample(),
            Some(Engine::Controller(_)) => self.controller_samples(),
            None => return Err("no engine".into()),
        };
        let now = self.start_time + k as f64 * ts;
        if (t - now).abs() > TIME_TOL * ts.max(now.abs()) {
            return Err(format!("currentCommunicationPoint = {t} s, but the FMU is at {now} s"));
        }
        if let Some(stop) = self.stop_time
            && t + h > stop * (1.0 + TIME_TOL) + TIME_TOL * ts
        {
            return Err(format!("a step to {} s passes the stop time {stop} s", t + h));
        }
        let Some(mut engine) = self.engine.take() else { return Err("no engine".into()) };
        let r = match &mut engine {
            Engine::Bench(e) => self.step_bench(e, n as u64),
            Engine::Controller(e) => self.step_controller(e),
        };
        self.engine = Some(engine);
        match r {
            Ok(()) => {
                self.publish();
                Ok(())
            }
            Err(e) => Err(e),
        }
    }

    fn controller_samples(&self) -> u64 {
        self.samples_done
    }

    fn step_bench(&mut self, e: &mut BenchEngine, n: u64) -> Result<(), String> {
        let kind = e.kind();
        let vals = [self.real_of(Role::Command(0)).unwrap_or(0.0), self.real_of(Role::Command(1)).unwrap_or(0.0)];
        let cmd = kind.from_values(vals).ok_or_else(|| command_error(kind, vals))?;
        let drive = if let Some(f) = self.real_of(Role::ForceCommand) {
            Drive::Force(f)
        } else if let Some(m) = self.motion_inputs() {
            Drive::Motion(m)
        } else {
            Drive::Profile
        };
        for _ in 0..n {
            if let Err(err) = e.step(cmd, drive) {
                self.phase = Phase::Failed;
                return Err(format!("the plant: {err}"));
            }
        }
        Ok(())
    }

    fn step_controller(&mut self, e: &mut ControllerEngine) -> Result<(), String> {
        self.apply_tuning(e)?;
        let r = |x: Role| self.real_of(x).unwrap_or(0.0);
        let m = Measurement::from_array([
            r(Role::Reading(0)),
            r(Role::Reading(1)),
            r(Role::Reading(2)),
            r(Role::Reading(3)),
        ]);
        let spring = (self.bool_of(Role::SpringCommand) == Some(true)).then(|| SpringCommand {
            stiffness_n_per_m: r(Role::Reference(Ref::SpringStiffness)),
            equilibrium_m: r(Role::Reference(Ref::SpringEquilibrium)),
        });
        let refs = References {
            motion: Reference {
                position_m: r(Role::Reference(Ref::Position)),
                velocity_m_s: r(Role::Reference(Ref::Velocity)),
                acceleration_m_s2: r(Role::Reference(Ref::Acceleration)),
                jerk_m_s3: r(Role::Reference(Ref::Jerk)),
                stiffness_n_per_m: r(Role::Reference(Ref::Stiffness)),
                stiffness_rate_n_per_m_s: r(Role::Reference(Ref::StiffnessRate)),
            },
            spring,
        };
        e.step(&m, &refs);
        self.samples_done += 1;
        Ok(())
    }
}

/// Why command values are not a command of `kind`.
fn command_error(kind: CommandKind, v: [f64; 2]) -> String {
    let names = kind.column_names();
    let shown: Vec<String> = names.iter().zip(v).map(|(n, x)| format!("{n} = {x}")).collect();
    match kind {
        CommandKind::OnOff => {
            format!("{}: an on/off valve takes the codes 1 (supply), 0 (closed) and -1 (exhaust)", shown.join(", "))
        }
        _ => format!("{} is not a {} command", shown.join(", "), kind.name()),
    }
}
