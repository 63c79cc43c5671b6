//! Plant friction: viscous plus a Stribeck curve, static friction above Coulomb friction,
//! made continuous at zero velocity by `tanh(v/v_eps)`.
//!
//! `F = b*v + (Fc + (Fs - Fc)*exp(-(v/vs)²))*tanh(v/v_eps)`. The controller keeps its own,
//! simpler model (5); this one is what the real seals do.

use serde::{Deserialize, Serialize};

/// Friction parameters (SI).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionParams {
    /// Viscous coefficient `b` (N·s/m).
    pub viscous_n_s_per_m: f64,
    /// Coulomb (sliding) friction `Fc` (N).
    pub coulomb_n: f64,
    /// Static (breakaway) friction `Fs >= Fc` (N).
    pub static_n: f64,
    /// Stribeck velocity `vs` (m/s).
    pub stribeck_velocity_m_s: f64,
    /// Regularisation velocity `v_eps` (m/s) of the sign function.
    pub smoothing_velocity_m_s: f64,
}

impl FrictionParams {
    /// No friction at all.
    pub fn none() -> Self {
        FrictionParams {
            viscous_n_s_per_m: 0.0,
            coulomb_n: 0.0,
            static_n: 0.0,
            stribeck_velocity_m_s: 1.0,
            smoothing_velocity_m_s: 1.0,
        }
    }

    /// Friction force (N) opposing velocity `v_m_s`.
    #[inline]
    pub fn force(&self, v_m_s: f64) -> f64 {
        let vs = v_m_s / self.stribeck_velocity_m_s;
        let level = self.coulomb_n + (self.static_n - self.coulomb_n) * (-vs * vs).exp();
        self.viscous_n_s_per_m * v_m_s + level * (v_m_s / self.smoothing_velocity_m_s).tanh()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn static_peak_above_coulomb_then_viscous() {
        let f = FrictionParams {
            viscous_n_s_per_m: 150.0,
            coulomb_n: 40.0,
            static_n: 60.0,
            stribeck_velocity_m_s: 5e-3,
            smoothing_velocity_m_s: 1e-4,
        };
        assert!(f.force(1e-3) > 55.0);
        assert!((f.force(0.1) - (15.0 + 40.0)).abs() < 0.1);
        assert_eq!(f.force(-0.02), -f.force(0.02));
        assert_eq!(f.force(0.0), 0.0);
    }
}
