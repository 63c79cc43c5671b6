//! The A-T transform of \[Abry16\], eq. (7)-(9) and its inverse (32), and its generalisation
//! to a single-rod cylinder.
//!
//! It maps the two chamber mass flows `(qmP, qmN)` to an *active* flow `qmA`, which moves only
//! the pneumatic force (eq. (11)), and a *total* flow `qmT`, which moves the stiffness without
//! the force. That decoupling is what puts the model in strict-feedback form (15).
//!
//! # Unequal areas and dead volumes
//! With areas `SP`, `SN` and mid-stroke volumes `V0P`, `V0N`, the force `F = SP*pP - SN*pN -
//! patm*(SP - SN)` moves along (1) as `dF/dt = -Kpneu*v + k*r*T*(SP*qmP/VP - SN*qmN/VN)`. Take
//! the reference area and volume `Sr = (SP + SN)/2`, `V0r = (V0P + V0N)/2` and the area ratios
//! `aP = SP/Sr`, `aN = SN/Sr`; then
//!
//! - `qmA = V0r*(aP*qmP/VP - aN*qmN/VN)`, `qmT = V0r*(aP*qmP/VP + aN*qmN/VN)`, so that
//!   `dF/dt = -Kpneu*v + B1*qmA` with `B1 = Sr*k*r*T/V0r`, exactly as (11): the force depends
//!   on the active flow alone, and a total flow (`qmA = 0`) leaves it unchanged;
//! - the inverse is `qmP = VP*(qmA + qmT)/(2*V0r*aP)`, `qmN = VN*(qmT - qmA)/(2*V0r*aN)`;
//! - its determinant is `2*V0r²*aP*aN/(VP*VN)`, positive for positive volumes.
//!
//! For `SP = SN` the ratios are exactly 1 and every formula is (7)-(9) and (32) to the bit.
//! What survives of the decoupling, and what does not, is in [`crate::cylinder`].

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

/// The A-T transform of a cylinder, symmetric or not (see the module docs): the reference
/// volume `V0r` and the area ratios `aP = SP/Sr`, `aN = SN/Sr`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AtTransform<T> {
    /// Reference volume `V0r = (V0P + V0N)/2` (m³): `V0` of (7) for a symmetric cylinder.
    pub v0_m3: T,
    /// Area ratio `aP = SP/Sr` (1 for a symmetric cylinder).
    pub alpha_p: T,
    /// Area ratio `aN = SN/Sr` (1 for a symmetric cylinder).
    pub alpha_n: T,
}

impl<T: Real> AtTransform<T> {
    /// The transform (7)-(8) of a symmetric cylinder with half volume `V0` (m³).
    #[inline]
    pub fn symmetric(v0_m3: T) -> Self {
        AtTransform { v0_m3, alpha_p: T::ONE, alpha_n: T::ONE }
    }

    /// Forward transform: `qmA = V0r*(aP*qmP/VP - aN*qmN/VN)`, `qmT = V0r*(aP*qmP/VP +
    /// aN*qmN/VN)` (kg/s), for chamber volumes `VP`, `VN` (m³); (7)-(8) when symmetric.
    #[inline]
    pub fn to_at(&self, vp_m3: T, vn_m3: T, q: ChamberFlows<T>) -> AtFlows<T> {
        let a = self.alpha_p * (q.qm_p_kg_s / vp_m3);
        let b = self.alpha_n * (q.qm_n_kg_s / vn_m3);
        AtFlows { qm_a_kg_s: self.v0_m3 * (a - b), qm_t_kg_s: self.v0_m3 * (a + b) }
    }

    /// Inverse transform: `qmP = VP*(qmA + qmT)/(2*V0r*aP)`, `qmN = VN*(qmT - qmA)/(2*V0r*aN)`
    /// (kg/s); (32) when symmetric.
    #[inline]
    pub fn from_at(&self, vp_m3: T, vn_m3: T, q: AtFlows<T>) -> ChamberFlows<T> {
        let inv = T::ONE / (T::TWO * self.v0_m3);
        ChamberFlows {
            qm_p_kg_s: vp_m3 * (q.qm_a_kg_s + q.qm_t_kg_s) * (inv / self.alpha_p),
            qm_n_kg_s: vn_m3 * (q.qm_t_kg_s - q.qm_a_kg_s) * (inv / self.alpha_n),
        }
    }

    /// The range `(lo, hi)` of `qmT` (kg/s) that keeps both chamber flows of the inverse inside
    /// `p_kg_s = (min, max)` and `n_kg_s` for the active flow `qm_a_kg_s`; empty (`lo > hi`)
    /// when no `qmT` does. From the inverse: `qmP` rises and `qmN` rises with `qmT`.
    #[inline]
    pub fn total_flow_range(&self, vp_m3: T, vn_m3: T, qm_a_kg_s: T, p_kg_s: (T, T), n_kg_s: (T, T)) -> (T, T) {
        let two_v0 = T::TWO * self.v0_m3;
        let (tp, tn) = (two_v0 * self.alpha_p, two_v0 * self.alpha_n);
        let qa = qm_a_kg_s;
        let lo = (tp * p_kg_s.0 / vp_m3 - qa).max(tn * n_kg_s.0 / vn_m3 + qa);
        let hi = (tp * p_kg_s.1 / vp_m3 - qa).min(tn * n_kg_s.1 / vn_m3 + qa);
        (lo, hi)
    }

    /// Determinant `2*V0r²*aP*aN/(VP*VN)` of the forward map (> 0 for positive volumes); eq. (9)
    /// with erratum A2 when symmetric.
    #[inline]
    pub fn determinant(&self, vp_m3: T, vn_m3: T) -> T {
        T::TWO * self.v0_m3 * self.v0_m3 * (self.alpha_p * self.alpha_n) / (vp_m3 * vn_m3)
    }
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
    AtTransform::symmetric(v0_m3).to_at(vp_m3, vn_m3, q)
}

/// Inverse A-T transform, eq. (32) of \[Abry16\]:
/// `qmP = VP*(qmA + qmT)/(2*V0)`, `qmN = VN*(qmT - qmA)/(2*V0)`.
#[inline]
pub fn from_at<T: Real>(v0_m3: T, vp_m3: T, vn_m3: T, q: AtFlows<T>) -> ChamberFlows<T> {
    AtTransform::symmetric(v0_m3).from_at(vp_m3, vn_m3, q)
}

/// Determinant of the A-T transform, `2*V0²/(VP*VN)` (> 0 for positive volumes), eq. (9) of
/// \[Abry16\] with erratum A2 (the printed `2*V0/(VP*VN)` misses a factor `V0`).
#[inline]
pub fn determinant<T: Real>(v0_m3: T, vp_m3: T, vn_m3: T) -> T {
    AtTransform::symmetric(v0_m3).determinant(vp_m3, vn_m3)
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

        /// The single-rod transform inverts, and its determinant is that of its matrix.
        #[test]
        fn single_rod_round_trip(y in -0.099_f64..0.099, qp in -0.03_f64..0.03, qn in -0.03_f64..0.03) {
            let (sp, sn, ymax) = (1.963e-3, 1.649e-3, 0.1);
            let (v0p, v0n) = (sp * ymax + 1e-5, sn * ymax + 2e-5);
            let sr = 0.5 * (sp + sn);
            let t = AtTransform { v0_m3: 0.5 * (v0p + v0n), alpha_p: sp / sr, alpha_n: sn / sr };
            let (vp, vn) = (v0p + sp * y, v0n - sn * y);
            let q = ChamberFlows { qm_p_kg_s: qp, qm_n_kg_s: qn };
            let back = t.from_at(vp, vn, t.to_at(vp, vn, q));
            prop_assert!((back.qm_p_kg_s - qp).abs() <= 1e-15);
            prop_assert!((back.qm_n_kg_s - qn).abs() <= 1e-15);
            let (a, b) = (t.v0_m3 * t.alpha_p / vp, t.v0_m3 * t.alpha_n / vn);
            let det = a * b + b * a;
            prop_assert!((det - t.determinant(vp, vn)).abs() <= 1e-12 * det);
            // the qmT range keeps both inverse flows inside their limits
            let (lo, hi) = t.total_flow_range(vp, vn, 0.003, (-0.02, 0.02), (-0.02, 0.02));
            for qt in [lo, hi] {
                let f = t.from_at(vp, vn, AtFlows { qm_a_kg_s: 0.003, qm_t_kg_s: qt });
                prop_assert!(f.qm_p_kg_s.abs() <= 0.02 + 1e-12 && f.qm_n_kg_s.abs() <= 0.02 + 1e-12);
            }
        }
    }
}
