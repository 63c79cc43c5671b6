//! The one sampled-data loop. It steps the plant through the one stepper
//! ([`SampledPlant`]: sensors, the valves' dead time, RK4 sub-steps), adds fault injection
//! and recording, and runs any [`Controller`] on any plant whose valves take its commands
//! (checked when the bench is built). Per controller sample: retune, build the references,
//! sense, inject sensor faults, step the controller, inject valve faults, delay the command
//! by the valves' dead time, record, integrate.

pub mod drive;
pub mod external;
pub mod faults;
pub mod logged;
pub mod signals;

use pneu_core::control::{Command, CommandKind, Controller, Measurement, References};

use external::{ExternalController, Stopped};

use crate::bench::controller::ControllerVisitor;
use crate::bench::{Bench, BuiltPlant, Instance};
use crate::error::SimError;
use crate::plant::SimPlant;
use crate::plant::load::{LoadDrive, MotionSource};
use crate::plant::sampled::SampledPlant;
use crate::record::{Recorder, Trace};
use crate::scenario::check::check;
use crate::scenario::{Scenario, TuningStep};

/// Most controller samples one run may have (28 h at 500 Hz): a longer run is refused
/// before it starts.
pub const MAX_SAMPLES: usize = 50_000_000;
/// Most rows a trace may record (5e6 rows of 40 signals are 1.6 GB); record every n-th
/// sample (`RunOptions::record_every`) for longer runs.
pub const MAX_ROWS: usize = 5_000_000;
/// Most plant steps per controller sample.
pub const MAX_SUBSTEPS: usize = 100_000;
pub use crate::plant::sampled::MAX_DELAY_SAMPLES;

/// How to run a scenario.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunOptions {
    /// Run a scenario that asks for more than the bench can do (saturation studies).
    pub allow_infeasible: bool,
    /// Record every n-th sample (1: all).
    pub record_every: usize,
    /// A constant `(Kcl, Bcl or None for the minimum)` that replaces the scenario's tuning
    /// schedule (`pneu run --kcl --bcl`).
    pub tuning: Option<(f64, Option<f64>)>,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions { allow_infeasible: false, record_every: 1, tuning: None }
    }
}

/// A finished run.
#[derive(Debug, Clone)]
pub struct Run {
    /// The recorded signals, one row per (recorded) controller sample.
    pub trace: Trace,
    /// Notes on scenario parts this bench's controller does not use.
    pub notes: Vec<String>,
    /// Where the run stopped early, if a run-time controller failed
    /// ([`external`]); the trace ends at the sample before.
    pub stopped: Option<Stopped>,
}

/// Runs `scenario` on `bench`: builds and checks both, then the loop.
pub fn run(bench: &Bench, scenario: &Scenario, opt: &RunOptions) -> Result<Run, SimError> {
    run_built(bench, bench.instantiate()?, scenario, opt)
}

/// [`run`] on a bench already built: `inst` must be `bench`'s own instance
/// ([`Bench::instantiate`], [`Bench::from_toml_built`]), which the run consumes.
pub fn run_built(bench: &Bench, inst: Instance, scenario: &Scenario, opt: &RunOptions) -> Result<Run, SimError> {
    let (sc, notes) = check_scenario(bench, &inst, scenario, opt)?;
    let mut trace = Trace::default();
    let stopped = run_recorded(bench, inst, &sc, opt, &mut trace)?;
    Ok(Run { trace, notes, stopped })
}

/// [`run_built`] on a scenario already checked ([`check_scenario`]), its rows given to `rec`
/// as the run goes: where it stopped early, if it did.
pub(crate) fn run_recorded(
    bench: &Bench,
    inst: Instance,
    sc: &Scenario,
    opt: &RunOptions,
    rec: &mut dyn Recorder,
) -> Result<Option<Stopped>, SimError> {
    let env = Env::new(bench, sc, opt, &inst);
    inst.controller.accept(Loop { plant: inst.plant, env: &env, rec })
}

/// Runs `scenario` on `bench`'s plant, sensors and valves with a controller of your own in
/// place of the bench's (a firmware's controller, a variant under test). Its command kind must
/// be what the bench's valves take; the bench's own controller is still built and checked.
pub fn run_controller<C: Controller<f64> + Clone>(
    bench: &Bench,
    scenario: &Scenario,
    opt: &RunOptions,
    controller: C,
) -> Result<Run, SimError> {
    let inst = bench.instantiate()?;
    let (sc, notes) = check_scenario(bench, &inst, scenario, opt)?;
    check_kind(C::COMMAND, &inst)?;
    let env = Env::new(bench, &sc, opt, &inst);
    let mut trace = Trace::default();
    let stopped = loop_on(inst.plant, Native(controller), &env, &mut trace)?;
    Ok(Run { trace, notes, stopped })
}

/// Refuses a controller whose command kind is not what the bench's valves take.
fn check_kind(kind: CommandKind, inst: &Instance) -> Result<(), SimError> {
    if kind == inst.controller.kind() {
        return Ok(());
    }
    Err(SimError::Mismatch(format!(
        "the controller commands {}, the bench's valves take {}",
        kind.name(),
        inst.controller.kind().name()
    )))
}

/// The loop of `ctl` on whichever plant the bench built.
fn loop_on<C: LoopCtl>(
    plant: BuiltPlant,
    ctl: C,
    env: &Env<'_>,
    rec: &mut dyn Recorder,
) -> Result<Option<Stopped>, SimError> {
    match plant {
        BuiltPlant::Realistic(p) => simulate::<_, _, { crate::plant::STATE_LEN }>(p, ctl, env, rec),
        BuiltPlant::Model(p) => simulate::<_, _, { crate::plant::model_plant::MODEL_STATE_LEN }>(p, ctl, env, rec),
        BuiltPlant::Tubed(p) => simulate::<_, _, { crate::plant::tubed::TUBED_STATE_LEN }>(p, ctl, env, rec),
    }
}

/// Runs `scenario` on `bench`'s plant, sensors and valves with a controller given at run time
/// ([`external`]) in place of the bench's. Its command kind must be what the bench's valves
/// take. A step that fails stops the run there: the trace holds the samples before it and
/// [`Run::stopped`] says where and why. A tuning schedule the controller does not take is
/// noted.
pub fn run_external(
    bench: &Bench,
    scenario: &Scenario,
    opt: &RunOptions,
    controller: &mut dyn ExternalController,
) -> Result<Run, SimError> {
    let inst = bench.instantiate()?;
    let (sc, mut notes) = check_scenario(bench, &inst, scenario, opt)?;
    check_kind(controller.command_kind(), &inst)?;
    let period = controller.sample_period_s();
    if !(period > 0.0 && period.is_finite()) {
        return Err(SimError::Mismatch(format!("the controller's sample_period_s = {period} must be > 0 s")));
    }
    let env = Env::new(bench, &sc, opt, &inst);
    let mut ctl = External { ctl: controller, tuning: None, untuned: false };
    if let Err(reason) = ctl.ctl.reset() {
        return Err(SimError::Mismatch(format!("the controller's reset failed: {reason}")));
    }
    let mut trace = Trace::default();
    let stopped = loop_on(inst.plant, &mut ctl, &env, &mut trace)?;
    if ctl.untuned {
        notes.push("the scenario's tuning schedule was not used: the controller has no set_tuning(kcl, bcl)".into());
    }
    Ok(Run { trace, notes, stopped })
}

/// What the loop needs of a controller: a built-in one ([`Native`], which cannot fail) or one
/// given at run time ([`External`]).
trait LoopCtl {
    fn kind(&self) -> CommandKind;
    fn term_names(&self) -> Result<Vec<&'static str>, SimError>;
    fn period(&self) -> f64;
    fn tuning(&self) -> Option<(f64, f64)>;
    fn retune(&mut self, kcl: f64, bcl: Option<f64>) -> Result<(), SimError>;
    fn reset(&mut self) -> Result<(), String>;
    fn step(
        &mut self,
        t: f64,
        m: &Measurement<f64>,
        r: &References<f64>,
        terms: &mut [f64],
    ) -> Result<Command<f64>, String>;
}

/// A built-in controller in the loop.
struct Native<C>(C);

impl<C: Controller<f64>> LoopCtl for Native<C> {
    fn kind(&self) -> CommandKind {
        C::COMMAND
    }
    fn term_names(&self) -> Result<Vec<&'static str>, SimError> {
        Ok(C::TERM_NAMES.to_vec())
    }
    fn period(&self) -> f64 {
        self.0.sample_period_s()
    }
    fn tuning(&self) -> Option<(f64, f64)> {
        self.0.tuning()
    }
    fn retune(&mut self, kcl: f64, bcl: Option<f64>) -> Result<(), SimError> {
        self.0.set_tuning(kcl, bcl).map_err(crate::error::within("tuning"))
    }
    fn reset(&mut self) -> Result<(), String> {
        self.0.reset();
        Ok(())
    }
    #[inline]
    fn step(
        &mut self,
        _t: f64,
        m: &Measurement<f64>,
        r: &References<f64>,
        terms: &mut [f64],
    ) -> Result<Command<f64>, String> {
        Ok(self.0.step(m, r, terms).command)
    }
}

/// A run-time controller in the loop, with the tuning it accepted.
struct External<'a> {
    ctl: &'a mut dyn ExternalController,
    tuning: Option<(f64, f64)>,
    untuned: bool,
}

impl LoopCtl for &mut External<'_> {
    fn kind(&self) -> CommandKind {
        self.ctl.command_kind()
    }
    fn term_names(&self) -> Result<Vec<&'static str>, SimError> {
        let names = self.ctl.term_names();
        if names.len() > signals::MAX_EXTERNAL_TERMS {
            return Err(SimError::Mismatch(format!(
                "the controller names {} terms (at most {})",
                names.len(),
                signals::MAX_EXTERNAL_TERMS
            )));
        }
        let mut out: Vec<&'static str> = Vec::with_capacity(names.len());
        for n in &names {
            let s = signals::external_term(n).map_err(SimError::Mismatch)?;
            if out.contains(&s) {
                return Err(SimError::Mismatch(format!("the controller names the term {n:?} twice")));
            }
            out.push(s);
        }
        Ok(out)
    }
    fn period(&self) -> f64 {
        self.ctl.sample_period_s()
    }
    fn tuning(&self) -> Option<(f64, f64)> {
        self.tuning
    }
    fn retune(&mut self, kcl: f64, bcl: Option<f64>) -> Result<(), SimError> {
        match self.ctl.set_tuning(kcl, bcl) {
            Ok(true) => self.tuning = Some((kcl, bcl.unwrap_or(f64::NAN))),
            Ok(false) => self.untuned = true,
            Err(reason) => return Err(SimError::Mismatch(format!("the controller's set_tuning failed: {reason}"))),
        }
        Ok(())
    }
    fn reset(&mut self) -> Result<(), String> {
        self.ctl.reset()
    }
    fn step(
        &mut self,
        t: f64,
        m: &Measurement<f64>,
        r: &References<f64>,
        terms: &mut [f64],
    ) -> Result<Command<f64>, String> {
        let v = self.ctl.step(t, m, r, terms)?;
        let kind = self.ctl.command_kind();
        kind.from_values(v).ok_or_else(|| {
            let n = kind.column_names().len();
            format!("the command {:?} ({}) is not a {} command", &v[..n], kind.column_names().join(", "), kind.name())
        })
    }
}

/// The loop on the bench's plant, waiting for its controller.
struct Loop<'a> {
    plant: BuiltPlant,
    env: &'a Env<'a>,
    rec: &'a mut dyn Recorder,
}

impl ControllerVisitor for Loop<'_> {
    type Output = Result<Option<Stopped>, SimError>;
    fn visit<C: Controller<f64> + Clone>(self, c: C) -> Self::Output {
        loop_on(self.plant, Native(c), self.env, self.rec)
    }
}

struct Env<'a> {
    bench: &'a Bench,
    sc: &'a Scenario,
    record_every: usize,
    geometry: crate::bench::cylinder::Geometry,
    p0: [f64; 2],
}

impl<'a> Env<'a> {
    fn new(bench: &'a Bench, sc: &'a Scenario, opt: &RunOptions, inst: &Instance) -> Self {
        Env { bench, sc, record_every: opt.record_every.max(1), geometry: inst.geometry, p0: inst.initial_pressure_pa }
    }
}

/// Applies the tuning override and checks the scenario against the built bench.
fn check_scenario(
    bench: &Bench,
    inst: &Instance,
    scenario: &Scenario,
    opt: &RunOptions,
) -> Result<(Scenario, Vec<String>), SimError> {
    let mut sc = scenario.clone();
    if let Some((kcl, bcl)) = opt.tuning {
        sc.tuning = vec![TuningStep { time_s: 0.0, kcl_n_per_m: kcl, bcl_n_s_per_m: bcl, ramp_s: 0.0 }];
    }
    let notes = check(&sc, bench, &inst.geometry, opt.allow_infeasible)?;
    Ok((sc, notes))
}

/// The RK4 sub-steps per controller period `ts` (s) of a plant step `h` (s): `ts/h`, refused
/// unless a whole number (to 1e-9 relative) and at most [`MAX_SUBSTEPS`].
pub fn steps_per_sample(ts: f64, h: f64) -> Result<usize, SimError> {
    pneu_core::check::positive("plant_step_s", h).map_err(crate::error::within("bench"))?;
    let n = (ts / h).round().max(1.0);
    if ((n * h - ts) / ts).abs() > 1e-9 {
        return Err(SimError::Mismatch(format!(
            "the controller period {ts} s must be a whole number of plant steps ({h} s)"
        )));
    }
    if n > MAX_SUBSTEPS as f64 {
        return Err(SimError::Mismatch(format!(
            "plant_step_s = {h} gives {n} plant steps per controller sample (at most {MAX_SUBSTEPS})"
        )));
    }
    Ok(n as usize)
}

/// The loop, its rows given to `rec`: where it stopped early if the controller failed.
fn simulate<P, C, const N: usize>(
    mut plant: P,
    mut ctl: C,
    env: &Env<'_>,
    rec: &mut dyn Recorder,
) -> Result<Option<Stopped>, SimError>
where
    P: SimPlant<N>,
    C: LoopCtl,
{
    let sc = env.sc;
    let ts = ctl.period();
    let n_sub = steps_per_sample(ts, env.bench.plant_step_for(ts)?)?;
    let n_f = (sc.duration_s / ts).round();
    if !(n_f <= MAX_SAMPLES as f64) {
        return Err(SimError::Mismatch(format!(
            "duration_s / sample period = {n_f} samples; at most {MAX_SAMPLES} per run"
        )));
    }
    let n = n_f as usize;
    if n / env.record_every + 1 > MAX_ROWS {
        return Err(SimError::Mismatch(format!(
            "{n} samples recorded every {} would be more than {MAX_ROWS} trace rows; raise record_every",
            env.record_every
        )));
    }
    let motion: Option<&dyn MotionSource> = sc.motion.as_ref().map(|m| m as &dyn MotionSource);
    let x0 = plant.rest_state(0.0, env.p0, motion);
    let mut sp = SampledPlant::new(&plant, x0, env.bench.sensors, ts, n_sub)?;
    let base = plant.clone();
    let mut plant_key: (Option<u64>, Option<u64>) = (None, None);
    let kind = ctl.kind();
    let names = ctl.term_names()?;
    let signals = signals::columns(kind, &names);
    let width = signals.len();
    let n_cmd = kind.column_names().len();
    rec.begin(&signals, ts * env.record_every as f64, n / env.record_every + 1)?;
    let mut row = vec![0.0; width];
    let mut terms = vec![0.0; names.len()];
    let mut stopped = None;
    let mut tuned: Option<(u64, u64)> = None;
    let faults = faults::Faults::new(&sc.faults);
    let mut open = false;
    for k in 0..n {
        let t = k as f64 * ts;
        // real-time retuning, at the sample nearest each step
        if let Some((kcl, bcl)) = drive::tuning_at(sc, t, ts) {
            let key = (kcl.to_bits(), bcl.map_or(u64::MAX, f64::to_bits));
            if tuned != Some(key) {
                ctl.retune(kcl, bcl)?;
                tuned = Some(key);
            }
        }
        let d = drive::drive_at(env.bench, &env.geometry, sc, t);
        let refs = d.references;
        let (yd, kd) = (refs.motion.position_m, refs.motion.stiffness_n_per_m);
        let spring = refs.spring;
        let motor = faults.motor(t, d.external_force_n);
        let (supply, leak) = faults.plant(t);
        let key = (supply.map(f64::to_bits), leak.map(f64::to_bits));
        if key != plant_key {
            plant = base.faulted(supply, leak).map_err(crate::error::within("faults"))?;
            plant_key = key;
        }
        let mut m = sp.measure(&plant);
        faults.sensors(t, &mut m);
        let window = sc.open_loop_at(t);
        let reset = if open && window.is_none() { ctl.reset() } else { Ok(()) };
        open = window.is_some();
        let out = match reset.and_then(|()| ctl.step(t, &m, &refs, &mut terms)) {
            Ok(c) => c,
            Err(reason) => {
                stopped = Some(Stopped { sample: k, time_s: t, reason });
                break;
            }
        };
        // the command sent: the controller's, or the open-loop window's (checked beforehand)
        let sent = window
            .and_then(|w| kind.from_values([w.command[0], w.command.get(1).copied().unwrap_or(0.0)]))
            .unwrap_or(out);
        let mut cmd = sent;
        faults.valves(t, &mut cmd);
        let held = sp.hold(cmd);
        if k % env.record_every == 0 {
            let o = plant.observe(&sp.x, &held);
            let (kcl, bcl) = ctl.tuning().unwrap_or((f64::NAN, f64::NAN));
            let (ks, xe) = spring.map_or((0.0, 0.0), |c| (c.stiffness_n_per_m, c.equilibrium_m));
            let head = [
                o.position_m,
                o.velocity_m_s,
                o.pressure_p_pa,
                o.pressure_n_pa,
                o.temperature_p_k,
                o.temperature_n_k,
                o.pneumatic_force_n,
                o.external_force_n,
                m.position_m,
                m.velocity_m_s,
                m.pressure_p_pa,
                m.pressure_n_pa,
                yd,
                kd,
                kcl,
                bcl,
                ks,
                xe,
                -ks * (o.position_m - xe),
            ];
            let tail = [
                o.valve_flow_p_kg_s,
                o.valve_flow_n_kg_s,
                o.chamber_mass_p_kg,
                o.chamber_mass_n_kg,
                o.valve_mass_p_kg,
                o.valve_mass_n_kg,
                o.supply_air_kg,
                o.supply_pressure_pa,
            ];
            let (h0, rest) = row.split_at_mut(head.len());
            h0.copy_from_slice(&head);
            let (c0, rest) = rest.split_at_mut(n_cmd);
            c0.copy_from_slice(&sent.values()[..n_cmd]);
            let (t0, t1) = rest.split_at_mut(terms.len());
            t0.copy_from_slice(&terms);
            t1.copy_from_slice(&tail);
            rec.record(t, &row)?;
        }
        let load = match motion {
            Some(mo) => LoadDrive::Motion(mo),
            None => LoadDrive::Force(motor),
        };
        sp.integrate(&plant, t, held, load)?;
    }
    Ok(stopped)
}

#[cfg(test)]
mod tests {
    use super::steps_per_sample;

    #[test]
    fn the_period_must_be_a_whole_number_of_plant_steps_and_not_too_many() {
        assert_eq!(steps_per_sample(2e-3, 1e-3).unwrap(), 2);
        assert_eq!(steps_per_sample(2e-3, 2e-3).unwrap(), 1);
        assert_eq!(steps_per_sample(2e-3, 2e-3 / 7.0).unwrap(), 7);
        // 6.67 steps, 0.67 of one, 1.5 of one
        for h in [3e-4, 3e-3, 1.5e-3] {
            let e = steps_per_sample(2e-3, h).unwrap_err().to_string();
            assert!(e.contains("whole number of plant steps"), "{h}: {e}");
        }
        // the tolerance is relative to the period: 1e-11 s over 2 ms (5e-9) is refused, 1e-13
        // s (5e-11) is rounding
        assert!(steps_per_sample(2e-3, (2e-3 + 1e-11) / 2.0).is_err());
        assert_eq!(steps_per_sample(2e-3, (2e-3 + 1e-13) / 2.0).unwrap(), 2);
        // at most MAX_SUBSTEPS steps per sample, that many allowed
        assert_eq!(steps_per_sample(2e-3, 2e-3 / 100_000.0).unwrap(), super::MAX_SUBSTEPS);
        let e = steps_per_sample(2e-3, 2e-3 / 100_001.0).unwrap_err().to_string();
        assert!(e.contains("at most 100000"), "{e}");
        for h in [0.0, -1e-3, f64::NAN] {
            assert!(steps_per_sample(2e-3, h).unwrap_err().to_string().contains("plant_step_s"), "{h}");
        }
    }
}
