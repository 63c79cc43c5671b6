//! The PID artificial-spring baseline of \[Zheng16\] Sec. 4: a force loop on one proportional
//! 5/3 valve that makes the cylinder follow `Fd = -K*(x - xe) - B*v`.

use crate::Real;
use crate::control::controller::{Controller, write_state, write_terms};
use crate::control::fault::Fault;
use crate::control::pid::{Pid, PidOutput, PidParams};
use crate::control::signals::{
    Command, CommandKind, Control, Measurement, MeasurementBounds, References, SpringCommand,
};
use crate::error::{ParamError, non_negative, positive};
use crate::spring::{Spring, SpringParams};

/// Parameters of the PID spring.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields))]
pub struct PidSpringParams<T> {
    /// The cylinder (for the force (1)).
    pub spring: SpringParams<T>,
    /// The force PID: error in N, output the normalised valve command in `[-1, 1]`
    /// (+1: chamber a to supply, b to exhaust). Default `Kp` = 2e-3 1/N, `Ki` = 0.1 1/(N·s),
    /// `Kd` = 0, 1 kHz. *Assumption:* \[Zheng16\] gives no gains; these were chosen on the
    /// simulated bench for a stable loop with a few ms valve lag.
    pub pid: PidParams<T>,
    /// Spring damping `B` (N·s/m) of the desired force. Default 0 (a pure spring, (33)).
    pub damping_n_s_per_m: T,
    /// Valve voltage at command 0 (V). Default 5 (Festo MPYE 0-10 V).
    pub neutral_voltage_v: T,
    /// Voltage swing from neutral to command ±1 (V). Default 5.
    pub half_span_v: T,
    /// Largest plausible velocity magnitude (m/s); beyond it the sample is a fault. Default 2.
    pub max_velocity_m_s: T,
}

impl<T: Real> Default for PidSpringParams<T> {
    fn default() -> Self {
        PidSpringParams {
            spring: SpringParams::default(),
            pid: PidParams {
                kp: T::from_f64(2e-3),
                ki: T::from_f64(0.1),
                kd: T::ZERO,
                derivative_filter_s: T::from_f64(2e-3),
                output_min: -T::ONE,
                output_max: T::ONE,
                sample_period_s: T::from_f64(1e-3),
            },
            damping_n_s_per_m: T::ZERO,
            neutral_voltage_v: T::from_f64(5.0),
            half_span_v: T::from_f64(5.0),
            max_velocity_m_s: T::from_f64(2.0),
        }
    }
}

/// One sample of the PID spring.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PidSpringOutput<T> {
    /// Normalised valve command in `[-1, 1]` (+1: chamber a to supply).
    pub command: T,
    /// The same as a valve voltage (V): `neutral + half_span*command`.
    pub voltage_v: T,
    /// Desired force `Fd = -K*(x - xe) - B*v` (N).
    pub desired_force_n: T,
    /// Measured force (1) (N).
    pub force_n: T,
    /// PID terms.
    pub pid: PidOutput<T>,
    /// Fault flags; on a fault the command is 0 (valve centred).
    pub fault: Fault,
}

/// The closed-loop artificial spring of \[Zheng16\] Sec. 4.
///
/// ```
/// use pneu_core::control::{PidSpring, PidSpringParams, SpringCommand, Measurement};
/// let mut c = PidSpring::new(PidSpringParams::<f64>::default()).unwrap();
/// let m = Measurement { position_m: 0.01, velocity_m_s: 0.0, pressure_p_pa: 3e5, pressure_n_pa: 3e5 };
/// let out = c.step(&m, &SpringCommand { stiffness_n_per_m: 5e3, equilibrium_m: 0.0 });
/// assert_eq!(out.desired_force_n, -50.0);
/// assert!(out.command < 0.0); // push back toward xe: vent a, fill b
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PidSpring<T> {
    spring: Spring<T>,
    bounds: MeasurementBounds<T>,
    pid: Pid<T>,
    b: T,
    u0: T,
    span: T,
}

impl<T: Real> PidSpring<T> {
    /// Validates the spring, the PID, `B >= 0` and the voltage map.
    pub fn new(p: PidSpringParams<T>) -> Result<Self, ParamError> {
        let bounds = MeasurementBounds::of(
            p.spring.stroke_m * T::HALF,
            p.spring.supply_pressure_pa,
            p.spring.atmospheric_pressure_pa,
            positive("max_velocity_m_s", p.max_velocity_m_s)?,
        );
        Ok(PidSpring {
            bounds,
            spring: Spring::new(p.spring)?,
            pid: Pid::new(p.pid)?,
            b: non_negative("damping_n_s_per_m", p.damping_n_s_per_m)?,
            u0: crate::error::finite("neutral_voltage_v", p.neutral_voltage_v)?,
            span: positive("half_span_v", p.half_span_v)?,
        })
    }

    /// The spring model.
    #[inline]
    pub fn spring(&self) -> &Spring<T> {
        &self.spring
    }

    /// Clears the PID state.
    pub fn reset(&mut self) {
        self.pid.reset();
    }

    /// One sample. Never panics, never allocates. A measurement outside
    /// [`MeasurementBounds`] (non-finite, a pressure outside `(0, 2*supply]`, `|x| >=` half
    /// the stroke, `|v|` above `max_velocity_m_s`) or a command that is non-finite, negative
    /// or has its equilibrium outside the stroke gives command 0 (valve centred) with the
    /// fault flags; the next valid sample resumes.
    pub fn step(&mut self, m: &Measurement<T>, cmd: &SpringCommand<T>) -> PidSpringOutput<T> {
        let mut fault = self.bounds.check(m);
        if !(cmd.stiffness_n_per_m.is_finite()
            && cmd.stiffness_n_per_m >= T::ZERO
            && cmd.equilibrium_m.abs() < self.bounds.half_stroke_m)
        {
            fault |= Fault::INVALID_REFERENCE;
        }
        if fault.is_fault() {
            return PidSpringOutput { voltage_v: self.u0, fault, ..PidSpringOutput::default() };
        }
        let fd = -cmd.stiffness_n_per_m * (m.position_m - cmd.equilibrium_m) - self.b * m.velocity_m_s;
        let f = self.spring.force(m.pressure_p_pa, m.pressure_n_pa);
        let pid = self.pid.step(fd, f);
        if !(pid.output.is_finite() && fd.is_finite() && f.is_finite()) {
            let fault = Fault::NON_FINITE_OUTPUT;
            return PidSpringOutput { voltage_v: self.u0, fault, ..PidSpringOutput::default() };
        }
        PidSpringOutput {
            command: pid.output,
            voltage_v: self.u0 + self.span * pid.output,
            desired_force_n: fd,
            force_n: f,
            pid,
            fault,
        }
    }
}

/// The PID spring on a proportional valve. Before the first spring command the valve stays
/// centred (its neutral voltage) and the PID is not run.
impl<T: Real> Controller<T> for PidSpring<T> {
    const COMMAND: CommandKind = CommandKind::Proportional;
    const TERM_NAMES: &'static [&'static str] =
        &["valve_command", "desired_force_n", "force_n", "pid_p", "pid_i", "pid_d", "fault_bits"];

    #[inline]
    fn sample_period_s(&self) -> T {
        self.pid.params().sample_period_s
    }

    fn step(&mut self, m: &Measurement<T>, r: &References<T>, terms: &mut [T]) -> Control<T> {
        let out = match r.spring {
            Some(cmd) => PidSpring::step(self, m, &cmd),
            None => PidSpringOutput { voltage_v: self.u0, ..PidSpringOutput::default() },
        };
        let fault = T::from_f64(f64::from(out.fault.bits()));
        write_terms(terms, &[out.command, out.desired_force_n, out.force_n, out.pid.p, out.pid.i, out.pid.d, fault]);
        Control { command: Command::Proportional { voltage_v: out.voltage_v }, fault: out.fault }
    }

    fn reset(&mut self) {
        PidSpring::reset(self);
    }

    /// The force PID's `[integral, derivative filter, previous force (N)]`.
    fn state(&self, out: &mut [T]) -> Option<usize> {
        write_state(out, &self.pid.state())
    }

    fn set_state(&mut self, s: &[T]) {
        if let Some(s) = s.get(..3) {
            self.pid.set_state([s[0], s[1], s[2]]);
        }
    }
}
