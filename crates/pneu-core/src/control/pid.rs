//! A discrete PID with the sample period in its parameters, derivative on the measurement
//! through a first-order filter, output limits and clamping anti-windup.

use crate::Real;
use crate::error::{ParamError, greater, non_negative, positive};

/// PID parameters (gains in output units per error unit, time constants in s).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields))]
pub struct PidParams<T> {
    /// Proportional gain `Kp` (output/error).
    pub kp: T,
    /// Integral gain `Ki` (output/(error·s)).
    pub ki: T,
    /// Derivative gain `Kd` (output·s/error).
    pub kd: T,
    /// Time constant of the derivative filter (s), > 0. Typical: a few sample periods.
    pub derivative_filter_s: T,
    /// Lower output limit.
    pub output_min: T,
    /// Upper output limit (> `output_min`).
    pub output_max: T,
    /// Sample period (s), > 0.
    pub sample_period_s: T,
}

/// The terms of one PID sample, for logging.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PidOutput<T> {
    /// The limited output.
    pub output: T,
    /// Proportional contribution.
    pub p: T,
    /// Integral contribution (after anti-windup).
    pub i: T,
    /// Derivative contribution (filtered, on the measurement: no derivative kick).
    pub d: T,
    /// `true` when the output hit a limit.
    pub saturated: bool,
}

/// A discrete PID controller.
///
/// Anti-windup by clamping: the integrator does not integrate an error that would push a
/// saturated output further into its limit, so the output leaves saturation as soon as the
/// error changes sign. The derivative acts on the measurement (no kick on setpoint steps),
/// filtered by `tau*dD/dt + D = -Kd*dy/dt` (backward Euler).
///
/// ```
/// use pneu_core::control::{Pid, PidParams};
/// let mut pid = Pid::new(PidParams { kp: 2.0_f64, ki: 10.0, kd: 0.0, derivative_filter_s: 0.01,
///     output_min: -1.0, output_max: 1.0, sample_period_s: 0.001 }).unwrap();
/// let o = pid.step(10.0, 0.0); // a huge error saturates
/// assert_eq!((o.output, o.saturated), (1.0, true));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pid<T> {
    p: PidParams<T>,
    integral: T,
    d_state: T,
    last_meas: Option<T>,
}

impl<T: Real> Pid<T> {
    /// Validates: gains `>= 0`, filter and period `> 0`, `output_max > output_min`.
    pub fn new(p: PidParams<T>) -> Result<Self, ParamError> {
        non_negative("kp", p.kp)?;
        non_negative("ki", p.ki)?;
        non_negative("kd", p.kd)?;
        positive("derivative_filter_s", p.derivative_filter_s)?;
        crate::error::finite("output_min", p.output_min)?;
        greater("output_max", p.output_max, p.output_min, "output_max > output_min")?;
        positive("sample_period_s", p.sample_period_s)?;
        Ok(Pid { p, integral: T::ZERO, d_state: T::ZERO, last_meas: None })
    }

    /// The validated parameters.
    #[inline]
    pub fn params(&self) -> &PidParams<T> {
        &self.p
    }

    /// The state `[integral, derivative filter, previous measurement]` (output units, output
    /// units, measurement units); the previous measurement reads as 0 before the first.
    #[inline]
    pub fn state(&self) -> [T; 3] {
        [self.integral, self.d_state, self.last_meas.unwrap_or(T::ZERO)]
    }

    /// Restores a [`Pid::state`] (the previous measurement counts as taken).
    #[inline]
    pub fn set_state(&mut self, s: [T; 3]) {
        self.integral = s[0];
        self.d_state = s[1];
        self.last_meas = Some(s[2]);
    }

    /// Clears the integrator and the derivative filter.
    pub fn reset(&mut self) {
        self.integral = T::ZERO;
        self.d_state = T::ZERO;
        self.last_meas = None;
    }

    /// One sample toward `setpoint` from `measurement`. Non-finite inputs leave the state as it
    /// was and return the output clamped from the last integral alone.
    pub fn step(&mut self, setpoint: T, measurement: T) -> PidOutput<T> {
        let (lo, hi) = (self.p.output_min, self.p.output_max);
        if !(setpoint.is_finite() && measurement.is_finite()) {
            let out = self.integral.clamp_to(lo, hi);
            return PidOutput { output: out, i: self.integral, saturated: true, ..PidOutput::default() };
        }
        let ts = self.p.sample_period_s;
        let e = setpoint - measurement;
        let p = self.p.kp * e;
        // derivative on measurement, first-order filtered (backward Euler)
        let dy = match self.last_meas {
            Some(y0) => (measurement - y0) / ts,
            None => T::ZERO,
        };
        self.last_meas = Some(measurement);
        let tau = self.p.derivative_filter_s;
        let d_new = (tau * self.d_state - ts * self.p.kd * dy) / (tau + ts);
        // a jump too large for f64 (0*inf, inf - inf) restarts the filter instead of latching NaN
        if d_new.is_finite() {
            self.d_state = d_new;
        } else {
            self.d_state = T::ZERO;
            self.last_meas = None;
        }
        let d = self.d_state;
        let candidate = self.integral + self.p.ki * e * ts;
        let unclamped = p + candidate + d;
        // clamping anti-windup: integrate only if it does not deepen a saturation
        let winds_up = (unclamped > hi && e > T::ZERO) || (unclamped < lo && e < T::ZERO);
        if !winds_up && candidate.is_finite() {
            self.integral = candidate;
        }
        let raw = p + self.integral + d;
        let output = raw.clamp_to(lo, hi);
        PidOutput { output, p, i: self.integral, d, saturated: output != raw }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pid() -> Pid<f64> {
        Pid::new(PidParams {
            kp: 0.5,
            ki: 50.0,
            kd: 0.01,
            derivative_filter_s: 0.005,
            output_min: -1.0,
            output_max: 1.0,
            sample_period_s: 1e-3,
        })
        .unwrap()
    }

    #[test]
    fn anti_windup_keeps_the_integral_bounded_and_recovers_fast() {
        let mut c = pid();
        for _ in 0..10_000 {
            let o = c.step(100.0, 0.0); // unreachable setpoint for 10 s
            assert!(o.output <= 1.0 && o.output >= -1.0);
        }
        // without anti-windup the integral would be 50*100*10 = 5e4
        assert!(c.integral.abs() <= 1.0 + 1e-12, "integral {}", c.integral);
        // after the error reverses, the output leaves saturation within a few samples
        let mut n = 0;
        while c.step(-1.0, 0.0).output > 0.0 {
            n += 1;
            assert!(n < 50, "stuck in saturation");
        }
    }

    #[test]
    fn no_derivative_kick_on_setpoint_steps() {
        let mut c = pid();
        c.step(0.0, 0.0);
        let o = c.step(0.5, 0.0);
        assert_eq!(o.d, 0.0);
        let o = c.step(0.5, 0.1);
        assert!(o.d < 0.0, "derivative opposes measurement rise");
    }

    #[test]
    fn invalid_parameters_and_inputs() {
        let mut p = *pid().params();
        p.output_max = -2.0;
        assert_eq!(Pid::new(p).unwrap_err().field(), "output_max");
        let mut p = *pid().params();
        p.sample_period_s = 0.0;
        assert_eq!(Pid::new(p).unwrap_err().field(), "sample_period_s");
        let mut c = pid();
        assert!(c.step(f64::NAN, 0.0).output.is_finite());
    }
}
