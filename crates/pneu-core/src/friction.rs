//! Friction of the control model, eq. (4)-(5) of \[Abry16\].

use crate::Real;

/// Dry friction `Fdry(v) = Fs * sat(v / vL)` in N, eq. (5) of \[Abry16\] with erratum A1 (the
/// second branch carries `sign(v)`, so the function is odd in `v`).
///
/// `fs_n` is the dry-friction level `Fs` (N), `vl_m_s` the velocity limit `vL` (m/s, > 0)
/// below which the friction grows linearly with `v`.
///
/// ```
/// use pneu_core::friction::dry_friction;
/// assert_eq!(dry_friction(0.5e-3_f64, 40.0, 1e-3), 20.0);
/// assert_eq!(dry_friction(-1.0_f64, 40.0, 1e-3), -40.0);
/// ```
#[inline]
pub fn dry_friction<T: Real>(v_m_s: T, fs_n: T, vl_m_s: T) -> T {
    fs_n * (v_m_s / vl_m_s).clamp_to(-T::ONE, T::ONE)
}

/// Total friction force `b*v + Fdry(v)` in N, the friction terms of eq. (4) of \[Abry16\].
///
/// ```
/// use pneu_core::friction::friction_force;
/// assert_eq!(friction_force(0.1_f64, 100.0, 40.0, 1e-3), 50.0);
/// ```
#[inline]
pub fn friction_force<T: Real>(v_m_s: T, b_n_s_per_m: T, fs_n: T, vl_m_s: T) -> T {
    b_n_s_per_m * v_m_s + dry_friction(v_m_s, fs_n, vl_m_s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dry_friction_is_odd_and_saturates() {
        for &v in &[1e-5_f64, 5e-4, 1e-3, 0.01, 1.0] {
            assert_eq!(dry_friction(v, 40.0, 1e-3), -dry_friction(-v, 40.0, 1e-3));
            assert!(dry_friction(v, 40.0, 1e-3) <= 40.0);
        }
        assert_eq!(dry_friction(0.0_f64, 40.0, 1e-3), 0.0);
        assert_eq!(dry_friction(2e-3_f64, 40.0, 1e-3), 40.0);
    }
}
