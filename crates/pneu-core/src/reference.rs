//! Reference generators: position trajectories with consistent derivatives `(yd, vd, ad, jd)`
//! and stiffness references with their rate `(Kd, dKd/dt)`, as the \[Abry16\] law (16)-(31)
//! needs them.

use crate::Real;
use crate::error::{ParamError, finite, positive};

/// A position reference sample: `yd` (m) and its first three time derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PositionSample<T> {
    /// `yd` (m).
    pub position_m: T,
    /// `vd` (m/s).
    pub velocity_m_s: T,
    /// `ad` (m/s²).
    pub acceleration_m_s2: T,
    /// `jd` (m/s³).
    pub jerk_m_s3: T,
}

/// A stiffness reference sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StiffnessSample<T> {
    /// `Kd` (N/m).
    pub stiffness_n_per_m: T,
    /// `dKd/dt` (N/(m·s)).
    pub stiffness_rate_n_per_m_s: T,
}

/// A point-to-point move along the minimum-jerk quintic `s(τ) = 10τ³ - 15τ⁴ + 6τ⁵`, with the
/// shortest duration that keeps `|vd| <= vmax`, `|ad| <= amax` and `|jd| <= jmax`.
///
/// The peaks over the move are `1.875*D/T`, `5.7735*D/T²` and `60*D/T³` for a distance `D` and
/// duration `T`. This is smooth (continuous acceleration) and bounded in jerk, though not the
/// time-optimal 7-segment profile.
///
/// ```
/// use pneu_core::reference::Move;
/// let m = Move::new(0.0_f64, 0.02, 1.0, 0.1, 1.0, 50.0).unwrap();
/// assert_eq!(m.sample(0.5).position_m, 0.0);
/// assert!((m.sample(1.0 + m.duration_s()).position_m - 0.02).abs() < 1e-15);
/// assert!(m.sample(1.0 + m.duration_s() / 2.0).velocity_m_s <= 0.1 + 1e-12);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Move<T> {
    start: T,
    distance: T,
    t0: T,
    duration: T,
}

impl<T: Real> Move<T> {
    /// A move from `start_m` to `end_m` starting at time `t0_s`, limited by `vmax_m_s`,
    /// `amax_m_s2`, `jmax_m_s3` (all > 0).
    pub fn new(start_m: T, end_m: T, t0_s: T, vmax_m_s: T, amax_m_s2: T, jmax_m_s3: T) -> Result<Self, ParamError> {
        let start = finite("start_m", start_m)?;
        let end = finite("end_m", end_m)?;
        let t0 = finite("t0_s", t0_s)?;
        let (vmax, amax, jmax) =
            (positive("vmax_m_s", vmax_m_s)?, positive("amax_m_s2", amax_m_s2)?, positive("jmax_m_s3", jmax_m_s3)?);
        let d = (end - start).abs();
        let duration = (T::from_f64(1.875) * d / vmax)
            .max((T::from_f64(5.773_502_691_896_258) * d / amax).sqrt())
            .max((T::from_f64(60.0) * d / jmax).cbrt());
        Ok(Move { start, distance: end - start, t0, duration })
    }

    /// Duration of the move (s).
    #[inline]
    pub fn duration_s(&self) -> T {
        self.duration
    }

    /// The reference at time `t_s`: `start` before `t0`, `end` after `t0 + duration`.
    pub fn sample(&self, t_s: T) -> PositionSample<T> {
        if !(t_s > self.t0) {
            return PositionSample { position_m: self.start, ..PositionSample::default() };
        }
        let tt = self.duration;
        if !(t_s < self.t0 + tt) {
            return PositionSample { position_m: self.start + self.distance, ..PositionSample::default() };
        }
        let tau = (t_s - self.t0) / tt;
        let c = |x: f64| T::from_f64(x);
        let (t2, t3) = (tau * tau, tau * tau * tau);
        let s = t3 * (c(10.0) - c(15.0) * tau + c(6.0) * t2);
        let ds = t2 * (c(30.0) - c(60.0) * tau + c(30.0) * t2);
        let dds = tau * (c(60.0) - c(180.0) * tau + c(120.0) * t2);
        let ddds = c(60.0) - c(360.0) * tau + c(360.0) * t2;
        let d = self.distance;
        PositionSample {
            position_m: self.start + d * s,
            velocity_m_s: d * ds / tt,
            acceleration_m_s2: d * dds / (tt * tt),
            jerk_m_s3: d * ddds / (tt * tt * tt),
        }
    }
}

/// A sinusoid `yd = offset + A*sin(2π f t + φ)` with its exact derivatives.
///
/// ```
/// use pneu_core::reference::Sine;
/// let s = Sine::new(0.0_f64, 0.004, 3.0, 0.0).unwrap(); // \[Abry16\] test 5 uses 3 Hz
/// let w = 2.0 * core::f64::consts::PI * 3.0;
/// assert!((s.sample(0.0).velocity_m_s - 0.004 * w).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sine<T> {
    offset: T,
    amplitude: T,
    omega: T,
    phase: T,
}

impl<T: Real> Sine<T> {
    /// `offset_m`, `amplitude_m` (>= 0), `frequency_hz` (> 0), `phase_rad`.
    pub fn new(offset_m: T, amplitude_m: T, frequency_hz: T, phase_rad: T) -> Result<Self, ParamError> {
        let amplitude = crate::error::non_negative("amplitude_m", amplitude_m)?;
        let f = positive("frequency_hz", frequency_hz)?;
        Ok(Sine {
            offset: finite("offset_m", offset_m)?,
            amplitude,
            omega: T::from_f64(2.0 * core::f64::consts::PI) * f,
            phase: finite("phase_rad", phase_rad)?,
        })
    }

    /// The reference at time `t_s`.
    pub fn sample(&self, t_s: T) -> PositionSample<T> {
        let th = self.omega * t_s + self.phase;
        let (s, c) = (th.sin(), th.cos());
        let (a, w) = (self.amplitude, self.omega);
        PositionSample {
            position_m: self.offset + a * s,
            velocity_m_s: a * w * c,
            acceleration_m_s2: -a * w * w * s,
            jerk_m_s3: -a * w * w * w * c,
        }
    }
}

/// A stiffness ramp from `k0` to `k1` over `[t0, t0 + duration]`; a step when `duration = 0`
/// (then `dKd/dt` is reported as 0: the impulse is not representable).
///
/// ```
/// use pneu_core::reference::StiffnessRamp;
/// let r = StiffnessRamp::new(1.5e5_f64, 3.5e5, 1.0, 2.0).unwrap();
/// let s = r.sample(2.0);
/// assert_eq!((s.stiffness_n_per_m, s.stiffness_rate_n_per_m_s), (2.5e5, 1e5));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StiffnessRamp<T> {
    k0: T,
    k1: T,
    t0: T,
    duration: T,
}

impl<T: Real> StiffnessRamp<T> {
    /// `k0_n_per_m`, `k1_n_per_m` (> 0), `t0_s`, `duration_s` (>= 0).
    pub fn new(k0_n_per_m: T, k1_n_per_m: T, t0_s: T, duration_s: T) -> Result<Self, ParamError> {
        Ok(StiffnessRamp {
            k0: positive("k0_n_per_m", k0_n_per_m)?,
            k1: positive("k1_n_per_m", k1_n_per_m)?,
            t0: finite("t0_s", t0_s)?,
            duration: crate::error::non_negative("duration_s", duration_s)?,
        })
    }

    /// A constant stiffness.
    pub fn constant(k_n_per_m: T) -> Result<Self, ParamError> {
        Self::new(k_n_per_m, k_n_per_m, T::ZERO, T::ZERO)
    }

    /// The reference at time `t_s`.
    pub fn sample(&self, t_s: T) -> StiffnessSample<T> {
        if t_s < self.t0 {
            StiffnessSample { stiffness_n_per_m: self.k0, stiffness_rate_n_per_m_s: T::ZERO }
        } else if t_s >= self.t0 + self.duration {
            StiffnessSample { stiffness_n_per_m: self.k1, stiffness_rate_n_per_m_s: T::ZERO }
        } else {
            let rate = (self.k1 - self.k0) / self.duration;
            StiffnessSample { stiffness_n_per_m: self.k0 + rate * (t_s - self.t0), stiffness_rate_n_per_m_s: rate }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The derivatives are those of the position: central differences agree to O(h²).
    fn check_consistent(f: impl Fn(f64) -> PositionSample<f64>, t0: f64, t1: f64, scale: [f64; 3]) {
        let h = 1e-5;
        for k in 1..200 {
            let t = t0 + (t1 - t0) * k as f64 / 200.0;
            let (a, b, c) = (f(t - h), f(t), f(t + h));
            assert!(((c.position_m - a.position_m) / (2.0 * h) - b.velocity_m_s).abs() < 1e-6 * scale[0]);
            assert!(((c.velocity_m_s - a.velocity_m_s) / (2.0 * h) - b.acceleration_m_s2).abs() < 1e-6 * scale[1]);
            assert!(((c.acceleration_m_s2 - a.acceleration_m_s2) / (2.0 * h) - b.jerk_m_s3).abs() < 1e-5 * scale[2]);
        }
    }

    #[test]
    fn move_is_consistent_and_within_limits() {
        let m = Move::new(-0.01_f64, 0.015, 0.2, 0.1, 1.0, 50.0).unwrap();
        let tt = m.duration_s();
        check_consistent(|t| m.sample(t), 0.2, 0.2 + tt, [0.1, 1.0, 50.0]);
        for k in 0..=1000 {
            let s = m.sample(0.2 + tt * k as f64 / 1000.0);
            assert!(s.velocity_m_s.abs() <= 0.1 * (1.0 + 1e-9));
            assert!(s.acceleration_m_s2.abs() <= 1.0 * (1.0 + 1e-9));
            assert!(s.jerk_m_s3.abs() <= 50.0 * (1.0 + 1e-9));
        }
        assert_eq!(m.sample(0.0).position_m, -0.01);
        assert!((m.sample(10.0).position_m - 0.015).abs() < 1e-17);
        assert!(Move::new(0.0_f64, 1.0, 0.0, 0.0, 1.0, 1.0).is_err());
    }

    #[test]
    fn sine_is_consistent() {
        let s = Sine::new(0.001_f64, 0.004, 3.0, 0.3).unwrap();
        let w = 2.0 * core::f64::consts::PI * 3.0;
        check_consistent(|t| s.sample(t), 0.0, 1.0, [0.004 * w, 0.004 * w * w, 0.004 * w * w * w]);
    }

    #[test]
    fn ramp_and_step() {
        let r = StiffnessRamp::new(1e5_f64, 2e5, 1.0, 0.0).unwrap();
        assert_eq!(r.sample(0.999).stiffness_n_per_m, 1e5);
        assert_eq!(r.sample(1.0).stiffness_n_per_m, 2e5);
        assert!(StiffnessRamp::new(-1.0_f64, 2e5, 1.0, 0.0).is_err());
    }
}
