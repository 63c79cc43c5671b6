//! Loads: the force-controlled linear motor of the \[Abry16\] bench (Tecmotion TB30N) pushing the
//! moving mass, and the imposed (hand-moved) piston motion of \[Zheng16\], whose trajectory the
//! scenario gives.

use serde::{Deserialize, Serialize};

/// The disturbance motor: a first-order force response with saturation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorParams {
    /// Electric time constant (s). Default 8e-3 (\[Abry16\] Table II).
    pub time_constant_s: f64,
    /// Largest force magnitude (N). Default 4500 (TB30N peak force).
    pub max_force_n: f64,
}

impl Default for MotorParams {
    fn default() -> Self {
        MotorParams { time_constant_s: 8e-3, max_force_n: 4500.0 }
    }
}

impl MotorParams {
    /// `dF/dt` (N/s) of the motor force toward the (saturated) command.
    #[inline]
    pub fn force_rate(&self, force_n: f64, command_n: f64) -> f64 {
        (command_n.clamp(-self.max_force_n, self.max_force_n) - force_n) / self.time_constant_s
    }
}

/// A source of imposed piston motion (the scenario's): `(x, v, a)` at a time.
pub trait MotionSource {
    /// Position (m), velocity (m/s) and acceleration (m/s²) at `t_s`.
    fn motion_at(&self, t_s: f64) -> (f64, f64, f64);
}

/// A recorded load force (N, positive toward `-y`): its value and rate at a time.
pub trait ForceSource {
    /// Force (N) and its rate (N/s) at `t_s`.
    fn force_at(&self, t_s: f64) -> (f64, f64);
}

/// What moves the piston besides the air, as a bench describes it (`kind = "motor"` or
/// `"imposed"`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum LoadKind {
    /// A mass pushed by a force-controlled motor (positive force toward `-y`, erratum A8);
    /// the scenario's force profile is its command.
    Motor {
        /// Electric time constant (s). Default 8e-3 (\[Abry16\] Table II).
        #[serde(default = "default_tau")]
        time_constant_s: f64,
        /// Largest force magnitude (N). Default 4500 (TB30N peak force).
        #[serde(default = "default_fmax")]
        max_force_n: f64,
    },
    /// The piston follows the scenario's imposed motion (a hand, \[Zheng16\] Sec. 4); the
    /// pneumatic force is what is measured.
    Imposed,
}

fn default_tau() -> f64 {
    MotorParams::default().time_constant_s
}

fn default_fmax() -> f64 {
    MotorParams::default().max_force_n
}

impl LoadKind {
    /// The motor, if the load is one.
    pub fn motor(&self) -> Option<MotorParams> {
        match *self {
            LoadKind::Motor { time_constant_s, max_force_n } => Some(MotorParams { time_constant_s, max_force_n }),
            LoadKind::Imposed => None,
        }
    }
}

/// The load's input over one integration step.
#[derive(Clone, Copy)]
pub enum LoadDrive<'a> {
    /// The motor's force command (N).
    Force(f64),
    /// The imposed motion.
    Motion(&'a dyn MotionSource),
    /// A force applied to the piston as recorded, without the motor's lag (a replay of a
    /// log whose load force was measured).
    Applied(&'a dyn ForceSource),
}
