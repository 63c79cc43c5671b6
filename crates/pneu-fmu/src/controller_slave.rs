//! The controller FMU's engine: the bench's own controller (the one `pneu run` builds from
//! the bench), stepped once per communication step on the inputs at its start.
//!
//! A step at the communication point `t` computes the command from the readings and
//! references set for `t`; the command is then the output until the next step, the command
//! for `[t, t + Ts)`. So a master that steps the controller before the bench in each
//! communication step (Gauss-Seidel) runs the loop of `pneu run`; a Jacobi master adds one
//! sample of delay.

use pneu_core::ParamError;
use pneu_core::control::{CommandKind, Control, Controller, Measurement, References};
use pneu_sim::SimError;
use pneu_sim::bench::Bench;
use pneu_sim::bench::controller::ControllerVisitor;

/// A controller of any type behind one interface.
trait Stepper {
    fn step(&mut self, m: &Measurement<f64>, r: &References<f64>, terms: &mut [f64]) -> Control<f64>;
    fn set_tuning(&mut self, kcl: f64, bcl: Option<f64>) -> Result<(), ParamError>;
    fn tuning(&self) -> Option<(f64, f64)>;
    fn period(&self) -> f64;
    fn kind(&self) -> CommandKind;
    fn terms(&self) -> &'static [&'static str];
    fn clone_box(&self) -> Box<dyn Stepper>;
}

impl<C: Controller<f64> + Clone + 'static> Stepper for C {
    fn step(&mut self, m: &Measurement<f64>, r: &References<f64>, terms: &mut [f64]) -> Control<f64> {
        Controller::step(self, m, r, terms)
    }
    fn set_tuning(&mut self, kcl: f64, bcl: Option<f64>) -> Result<(), ParamError> {
        Controller::set_tuning(self, kcl, bcl)
    }
    fn tuning(&self) -> Option<(f64, f64)> {
        Controller::tuning(self)
    }
    fn period(&self) -> f64 {
        self.sample_period_s()
    }
    fn kind(&self) -> CommandKind {
        C::COMMAND
    }
    fn terms(&self) -> &'static [&'static str] {
        C::TERM_NAMES
    }
    fn clone_box(&self) -> Box<dyn Stepper> {
        Box::new(self.clone())
    }
}

struct Boxed;

impl ControllerVisitor for Boxed {
    type Output = Box<dyn Stepper>;
    fn visit<C: Controller<f64> + Clone + 'static>(self, c: C) -> Box<dyn Stepper> {
        Box::new(c)
    }
}

/// The bench's controller with the output of its last step.
pub struct ControllerEngine {
    ctl: Box<dyn Stepper>,
    /// The command values of the last step (the valves' idle command before the first).
    pub command: [f64; 2],
    /// Its fault bits.
    pub fault: u8,
    /// Its terms, in the order of [`ControllerEngine::term_names`].
    pub terms: Vec<f64>,
}

impl Clone for ControllerEngine {
    fn clone(&self) -> Self {
        ControllerEngine {
            ctl: self.ctl.clone_box(),
            command: self.command,
            fault: self.fault,
            terms: self.terms.clone(),
        }
    }
}

impl std::fmt::Debug for ControllerEngine {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ControllerEngine").field("command", &self.command).field("fault", &self.fault).finish()
    }
}

impl ControllerEngine {
    /// The controller `bench` builds (validated as `pneu run` validates it), its command
    /// starting at `idle`.
    pub fn new(bench: &Bench, idle: [f64; 2]) -> Result<Self, SimError> {
        let inst = bench.instantiate()?;
        let ctl = inst.controller.accept(Boxed);
        let terms = vec![0.0; ctl.terms().len()];
        Ok(ControllerEngine { ctl, command: idle, fault: 0, terms })
    }

    /// Its sample period (s).
    pub fn sample_period_s(&self) -> f64 {
        self.ctl.period()
    }

    /// Its command kind.
    pub fn kind(&self) -> CommandKind {
        self.ctl.kind()
    }

    /// Its term names (trace columns).
    pub fn term_names(&self) -> &'static [&'static str] {
        self.ctl.terms()
    }

    /// Its `(Kcl, Bcl)`, if it is tuned by them.
    pub fn tuning(&self) -> Option<(f64, f64)> {
        self.ctl.tuning()
    }

    /// Retunes it (\[Abry16\] (36)-(50)); `bcl = None` takes the (43) minimum.
    pub fn set_tuning(&mut self, kcl: f64, bcl: Option<f64>) -> Result<(), ParamError> {
        self.ctl.set_tuning(kcl, bcl)
    }

    /// One sample on `m` and `r`: the command, fault bits and terms become the outputs.
    pub fn step(&mut self, m: &Measurement<f64>, r: &References<f64>) {
        let out = self.ctl.step(m, r, &mut self.terms);
        self.command = out.command.values();
        self.fault = out.fault.bits();
    }
}
