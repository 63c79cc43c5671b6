//! [`ForceObserver`]: a first-order disturbance observer of the external force on the piston.
//!
//! Not in \[Abry16\]; an optional extension of its law (see
//! [`BacksteppingParams::force_observer_rad_s`](crate::control::BacksteppingParams)).
//! The motion equation (4) is `M*dv/dt = Fpneu - b*v - Fdry(v) - Fext`, so with the measured
//! `Fpneu` (3), the model friction (5) and the measured velocity, `Fext` is what is left of
//! the force balance. Over a period `Ts` the mean acceleration is `(v[k] - v[k-1])/Ts`, so
//! the residual
//!
//! `r[k] = u[k-1] - M*(v[k] - v[k-1])/Ts`, with `u = Fpneu - b*v - Fdry(v)`,
//!
//! equals `Fext` exactly for a constant force balance, and the observer low-passes it at a
//! bandwidth `L` (rad/s): `F̂[k] = a*F̂[k-1] + (1 - a)*r[k]`, `a = exp(-L*Ts)`, the sampled
//! form of `dF̂/dt = L*(Fext - F̂)`.

use crate::Real;
use crate::error::{ParamError, positive};

/// Estimates the external force `Fext` (N, positive toward -y as in (4)) from the measured
/// velocity and the pneumatic force. Fixed size, no allocation.
///
/// ```
/// use pneu_core::control::ForceObserver;
/// let mut o = ForceObserver::<f64>::new(250.0, 0.002, 125.0).unwrap();
/// // piston held still while 400 N of pneumatic force balance an external 400 N
/// let mut f = 0.0_f64;
/// for _ in 0..200 {
///     f = o.step(0.0, 400.0);
/// }
/// assert!((f - 400.0).abs() < 1e-6);
/// assert_eq!(o.estimate(), f);
/// assert!(ForceObserver::<f64>::new(0.0, 0.002, 125.0).is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceObserver<T> {
    l: T,
    a: T,
    m_over_ts: T,
    f: T,
    prev: Option<(T, T)>,
}

impl<T: Real> ForceObserver<T> {
    /// Validates the bandwidth `L > 0` (rad/s), the sample period `Ts > 0` (s) and the mass
    /// `M > 0` (kg), all finite.
    pub fn new(bandwidth_rad_s: T, sample_period_s: T, mass_kg: T) -> Result<Self, ParamError> {
        let l = positive("force_observer_rad_s", bandwidth_rad_s)?;
        let ts = positive("sample_period_s", sample_period_s)?;
        let m = positive("mass_kg", mass_kg)?;
        Ok(ForceObserver { l, a: (-l * ts).exp(), m_over_ts: m / ts, f: T::ZERO, prev: None })
    }

    /// The bandwidth `L` (rad/s).
    #[inline]
    pub fn bandwidth_rad_s(&self) -> T {
        self.l
    }

    /// One sample: from this sample's velocity `v` (m/s) and force balance without `Fext`,
    /// `u = Fpneu - b*v - Fdry(v)` (N), updates and returns the estimate `F̂[k]` (N). The first
    /// sample only stores its inputs (the estimate stays 0). A non-finite input leaves the
    /// state unchanged and returns the previous estimate.
    #[inline]
    pub fn step(&mut self, velocity_m_s: T, force_balance_n: T) -> T {
        if !(velocity_m_s.is_finite() && force_balance_n.is_finite()) {
            return self.f;
        }
        if let Some((v0, u0)) = self.prev {
            let r = u0 - self.m_over_ts * (velocity_m_s - v0);
            self.f = self.a * self.f + (T::ONE - self.a) * r;
        }
        self.prev = Some((velocity_m_s, force_balance_n));
        self.f
    }

    /// The current estimate `F̂` (N).
    #[inline]
    pub fn estimate(&self) -> T {
        self.f
    }

    /// The state `[F̂ (N), previous v (m/s), previous u (N)]`; the previous sample reads as 0
    /// before the first.
    #[inline]
    pub fn state(&self) -> [T; 3] {
        let (v0, u0) = self.prev.unwrap_or((T::ZERO, T::ZERO));
        [self.f, v0, u0]
    }

    /// Restores a [`ForceObserver::state`] (the previous sample counts as taken).
    #[inline]
    pub fn set_state(&mut self, s: [T; 3]) {
        self.f = s[0];
        self.prev = Some((s[1], s[2]));
    }

    /// Forgets the estimate and the stored sample (`F̂ = 0`).
    pub fn reset(&mut self) {
        self.f = T::ZERO;
        self.prev = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 500 N step on a free mass: the estimate follows `500*(1 - a^k)` exactly.
    #[test]
    fn tracks_a_step_with_first_order_lag() {
        // M*dv/dt = -Fext with Fext = 500 N from t = 0, no pneumatic force, no friction:
        // v(t) = -500 t / M; the residual is exactly 500 N from the second sample on
        let (l, ts, m) = (200.0_f64, 0.002, 125.0);
        let mut o = ForceObserver::new(l, ts, m).unwrap();
        let a = (-l * ts).exp();
        for k in 0..200 {
            let v = -500.0 * k as f64 * ts / m;
            let f = o.step(v, 0.0);
            let want = 500.0 * (1.0 - a.powi(k));
            assert!((f - want).abs() <= 1e-9, "k {k}: {f} vs {want}");
        }
        assert!((o.estimate() - 500.0).abs() < 1e-9);
    }

    #[test]
    fn rejects_bad_parameters_and_survives_nan() {
        assert_eq!(ForceObserver::new(f64::NAN, 0.002, 125.0).unwrap_err().field(), "force_observer_rad_s");
        assert_eq!(ForceObserver::new(100.0, 0.0, 125.0).unwrap_err().field(), "sample_period_s");
        assert_eq!(ForceObserver::new(100.0, 0.002, -1.0).unwrap_err().field(), "mass_kg");
        let mut o = ForceObserver::new(100.0, 0.002, 125.0).unwrap();
        for _ in 0..300 {
            o.step(0.0, 100.0);
        }
        let before = o;
        assert_eq!(o.step(f64::NAN, 0.0), before.estimate());
        assert_eq!(o, before);
        assert!((o.estimate() - 100.0).abs() < 1e-6);
        o.reset();
        assert_eq!(o.estimate(), 0.0);
    }
}
