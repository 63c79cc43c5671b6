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
    /// Friction force (N) opposing velocity `v_m_s`.
    #[inline]
    pub fn force(&self, v_m_s: f64) -> f64 {
        let vs = v_m_s / self.stribeck_velocity_m_s;
        let level = self.coulomb_n + (self.static_n - self.coulomb_n) * (-vs * vs).exp();
        self.viscous_n_s_per_m * v_m_s + level * (v_m_s / self.smoothing_velocity_m_s).tanh()
    }
}

/// The plant's friction law, as a bench file describes it (`kind = "stribeck"` or `"model"`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Friction {
    /// Viscous plus Stribeck, regularised by `tanh` (the realistic seals).
    Stribeck(FrictionParams),
    /// The control model (5) of \[Abry16\]: `b*v + Fs*sat(v/vL)`.
    Model {
        /// Viscous coefficient `b` (N·s/m).
        viscous_n_s_per_m: f64,
        /// Dry friction level `Fs` (N).
        dry_friction_n: f64,
        /// Velocity `vL` (m/s) of the linear ramp through zero.
        friction_velocity_m_s: f64,
    },
}

impl Friction {
    /// Friction force (N) opposing velocity `v_m_s`.
    #[inline]
    pub fn force(&self, v_m_s: f64) -> f64 {
        match *self {
            Friction::Stribeck(p) => p.force(v_m_s),
            Friction::Model { viscous_n_s_per_m, dry_friction_n, friction_velocity_m_s } => {
                pneu_core::friction::friction_force(v_m_s, viscous_n_s_per_m, dry_friction_n, friction_velocity_m_s)
            }
        }
    }

    /// The viscous coefficient `b` (N·s/m).
    pub fn viscous_n_s_per_m(&self) -> f64 {
        match *self {
            Friction::Stribeck(p) => p.viscous_n_s_per_m,
            Friction::Model { viscous_n_s_per_m, .. } => viscous_n_s_per_m,
        }
    }

    /// The `(dry level, velocity)` a controller's model (5) takes from this law: Coulomb
    /// friction and the Stribeck velocity, or the model's own.
    pub fn model_dry(&self) -> (f64, f64) {
        match *self {
            Friction::Stribeck(p) => (p.coulomb_n, p.stribeck_velocity_m_s),
            Friction::Model { dry_friction_n, friction_velocity_m_s, .. } => (dry_friction_n, friction_velocity_m_s),
        }
    }

    /// The slope `dF/dv` (N·s/m) through zero velocity, where the law is stiffest.
    pub fn slope_at_zero_n_s_per_m(&self) -> f64 {
        match *self {
            Friction::Stribeck(p) => p.viscous_n_s_per_m + p.coulomb_n.max(p.static_n) / p.smoothing_velocity_m_s,
            Friction::Model { viscous_n_s_per_m, dry_friction_n, friction_velocity_m_s } => {
                viscous_n_s_per_m + dry_friction_n / friction_velocity_m_s
            }
        }
    }

    /// Validates: coefficients finite and `>= 0`, velocities `> 0`.
    pub fn check(&self) -> Result<(), pneu_core::ParamError> {
        use pneu_core::check::{non_negative, positive};
        match *self {
            Friction::Stribeck(p) => {
                non_negative("viscous_n_s_per_m", p.viscous_n_s_per_m)?;
                non_negative("coulomb_n", p.coulomb_n)?;
                non_negative("static_n", p.static_n)?;
                positive("stribeck_velocity_m_s", p.stribeck_velocity_m_s)?;
                positive("smoothing_velocity_m_s", p.smoothing_velocity_m_s)?;
            }
            Friction::Model { viscous_n_s_per_m, dry_friction_n, friction_velocity_m_s } => {
                non_negative("viscous_n_s_per_m", viscous_n_s_per_m)?;
                non_negative("dry_friction_n", dry_friction_n)?;
                positive("friction_velocity_m_s", friction_velocity_m_s)?;
            }
        }
        Ok(())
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
