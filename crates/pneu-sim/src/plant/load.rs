//! Loads: the force-controlled linear motor of the [Abry16] bench (Tecmotion TB30N) pushing the
//! moving mass, and the imposed (hand-moved) piston motion of [Zheng16].

use serde::{Deserialize, Serialize};

/// The disturbance motor: a first-order force response with saturation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorParams {
    /// Electric time constant (s). Default 8e-3 ([Abry16] Table II).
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

/// An imposed piston motion `x(t) = centre - amplitude*cos(2π f (t - start))` (a hand moving
/// the piston back and forth, [Zheng16] Sec. 4). It starts from rest at `centre - amplitude`,
/// so position and velocity are continuous.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImposedMotion {
    /// Centre of the motion (m).
    pub centre_m: f64,
    /// Amplitude (m).
    pub amplitude_m: f64,
    /// Frequency (Hz).
    pub frequency_hz: f64,
    /// Time at which the motion starts (s); the piston rests at `centre - amplitude` before.
    pub start_s: f64,
}

impl ImposedMotion {
    /// `(x, v, a)` at time `t_s`.
    #[inline]
    pub fn sample(&self, t_s: f64) -> (f64, f64, f64) {
        let a = self.amplitude_m;
        if t_s < self.start_s {
            return (self.centre_m - a, 0.0, 0.0);
        }
        let w = 2.0 * std::f64::consts::PI * self.frequency_hz;
        let th = w * (t_s - self.start_s);
        (self.centre_m - a * th.cos(), a * w * th.sin(), a * w * w * th.cos())
    }
}
