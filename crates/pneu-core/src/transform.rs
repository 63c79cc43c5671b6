//! The A-T transform of \[Abry16\], eq. (7)-(9) and its inverse (32).
//!
//! It maps the two chamber mass flows `(qmP, qmN)` to an *active* flow `qmA`, which moves only
//! the pneumatic force (eq. (11)), and a *total* flow `qmT`, which moves the stiffness without
//! the force. That decoupling is what puts the model in strict-feedback form (15).

use crate::Real;

/// Chamber mass flows in kg/s, positive into the chamber.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ChamberFlows<T> {
    /// `qmP`, into chamber P (kg/s).
    pub qm_p_kg_s: T,
    /// `qmN`, into chamber N (kg/s).
    pub qm_n_kg_s: T,
}

/// Transformed flows in kg/s: the active flow `qmA` and the total flow `qmT` of eq. (7)-(8).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AtFlows<T> {
    /// `qmA = V0*(qmP/VP - qmN/VN)` (kg/s), eq. (7).
    pub qm_a_kg_s: T,
    /// `qmT = V0*(qmP/VP + qmN/VN)` (kg/s), eq. (8).
    pub qm_t_kg_s: T,
}

/// Forward A-T transform, eq. (7)-(8) of \[Abry16\]:
/// `qmA = V0*(qmP/VP - qmN/VN)`, `qmT = V0*(qmP/VP + qmN/VN)`.
///
/// `v0_m3` is the half volume `V0`, `vp_m3`/`vn_m3` the chamber volumes (all m³, > 0).
///
/// ```
/// use pneu_core::transform::{to_at, from_at, ChamberFlows};
/// let q = ChamberFlows { qm_p_kg_s: 0.01_f64, qm_n_kg_s: -0.004 };
/// let back = from_at(2e-4, 2.5e-4, 1.5e-4, to_at(2e-4, 2.5e-4, 1.5e-4, q));
/// assert!((back.qm_p_kg_s - q.qm_p_kg_s).abs() < 1e-15);
/// ```
#[inline]
pub fn to_at<T: Real>(v0_m3: T, vp_m3: T, vn_m3: T, q: ChamberFlows<T>) -> AtFlows<T> {
    let a = q.qm_p_kg_s / vp_m3;
    let b = q.qm_n_kg_s / vn_m3;
    AtFlows { qm_a_kg_s: v0_m3 * (a - b), qm_t_kg_s: v0_m3 * (a + b) }
}

/// Inverse A-T transform, eq. (32) of \[Abry16\]:
/// `qmP = VP*(qmA + qmT)/(2*V0)`, `qmN = VN*(qmT - qmA)/(2*V0)`.
#[inline]
pub fn from_at<T: Real>(v0_m3: T, vp_m3: T, vn_m3: T, q: AtFlows<T>) -> ChamberFlows<T> {
    let inv = T::ONE / (T::TWO * v0_m3);
    ChamberFlows {
        qm_p_kg_s: vp_m3 * (q.qm_a_kg_s + q.qm_t_kg_s) * inv,
        qm_n_kg_s: vn_m3 * (q.qm_t_kg_s - q.qm_a_kg_s) * inv,
    }
}

/// Determinant of the A-T transform, `2*V0²/(VP*VN)` (> 0 for positive volumes), eq. (9) of
/// \[Abry16\] with erratum A2 (the printed `2*V0/(VP*VN)` misses a factor `V0`).
#[inline]
pub fn determinant<T: Real>(v0_m3: T, vp_m3: T, vn_m3: T) -> T {
    T::TWO * v0_m3 * v0_m3 / (vp_m3 * vn_m3)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 512, rng_seed: proptest::test_runner::RngSeed::Fixed(7), failure_persistence: None, ..ProptestConfig::default() })]
        #[test]
        fn round_trip_at_random_states(y in -0.0249_f64..0.0249, qp in -0.03_f64..0.03, qn in -0.03_f64..0.03) {
            let (s, v0) = (7.238e-3, 2.01e-4);
            let (vp, vn) = (v0 + s * y, v0 - s * y);
            let q = ChamberFlows { qm_p_kg_s: qp, qm_n_kg_s: qn };
            let back = from_at(v0, vp, vn, to_at(v0, vp, vn, q));
            prop_assert!((back.qm_p_kg_s - qp).abs() <= 1e-15);
            prop_assert!((back.qm_n_kg_s - qn).abs() <= 1e-15);
            // the determinant of the linear map [[V0/VP, -V0/VN], [V0/VP, V0/VN]] is eq. (9)
            let det = (v0 / vp) * (v0 / vn) + (v0 / vn) * (v0 / vp);
            prop_assert!((det - determinant(v0, vp, vn)).abs() <= 1e-12 * det);
        }
    }
}
