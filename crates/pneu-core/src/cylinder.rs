//! The symmetric (through-rod) cylinder of \[Abry16\]: volumes (2), pressure dynamics (1), force
//! (3), motion (4), pneumatic stiffness (14) and the strict-feedback model (15).
//!
//! `y` is the piston position (0 at mid-stroke, m), `v = dy/dt` (m/s), `pP`, `pN` the absolute
//! chamber pressures (Pa). Mass flows are positive into the chamber (kg/s).

use crate::Real;
use crate::error::{ParamError, between, bounds, finite, greater, non_negative, plausible, positive};
use crate::friction::friction_force;
use crate::transform::{AtFlows, ChamberFlows};

/// Parameters of the symmetric cylinder and its air supply (all SI, pressures absolute).
///
/// The defaults are the \[Abry16\] bench (Sec. II, Table I). Values that the paper does not give
/// are marked *assumption* with their reason.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields))]
pub struct CylinderParams<T> {
    /// Piston effective area `S` (m²). Default 7.238e-3: 100 mm piston, 28 mm rod (Table I).
    pub area_m2: T,
    /// Half volume `V0` including the dead volume (m³), eq. (2); must exceed `S*ymax`.
    /// Default 2.0095e-4 = `S*ymax` + 2.0e-5. *Assumption:* the paper does not give the dead
    /// volume; 20 cm³ per chamber (ports of a cylinder whose servovalves are mounted directly
    /// on it, Sec. II). With `k` = 1.2 the mid-stroke stiffness then spans about 0.6e5 N/m
    /// (1 bar) to 4.4e5 N/m (7 bar), covering test 4's 1.5e5-3.5e5 N/m (erratum A9).
    pub half_volume_m3: T,
    /// Half stroke `ymax` (m). Default 0.025 (50 mm stroke, Table I).
    pub half_stroke_m: T,
    /// Moving mass `M` (kg). Default 125 (Sec. IX).
    pub mass_kg: T,
    /// Viscous friction coefficient `b` (N·s/m), eq. (4). Default 150. *Assumption:* not given
    /// in the paper; a typical value for a 100 mm bore cylinder with its load guide.
    pub viscous_n_s_per_m: T,
    /// Dry friction level `Fs` (N), eq. (5). Default 50. *Assumption:* not given; about 1 % of
    /// the 4343 N maximum force, typical of lip-seal cylinders of this size.
    pub dry_friction_n: T,
    /// Velocity limit `vL` (m/s) of the dry-friction ramp, eq. (5). Default 5e-3.
    /// *Assumption:* not given; large enough that velocity-estimate noise does not make `Fdry`
    /// chatter.
    pub friction_velocity_m_s: T,
    /// Polytropic index `k` (1 = isothermal, 1.4 = adiabatic), eq. (1). Default 1.2.
    /// *Assumption:* "chosen experimentally" in the paper; 1.2 is the usual identified value.
    pub polytropic_index: T,
    /// Specific gas constant of air `r` (J/(kg·K)). Default 287.
    pub gas_constant_j_kg_k: T,
    /// Supply temperature `T` (K). Default 293.
    pub temperature_k: T,
    /// Supply pressure (Pa absolute). Default 7e5 (7 bar absolute, Sec. II).
    pub supply_pressure_pa: T,
    /// Exhaust (atmospheric) pressure (Pa absolute). Default 1e5.
    pub exhaust_pressure_pa: T,
}

impl<T: Real> Default for CylinderParams<T> {
    fn default() -> Self {
        let s = 7.238e-3;
        let ymax = 0.025;
        CylinderParams {
            area_m2: T::from_f64(s),
            half_volume_m3: T::from_f64(s * ymax + 2.0e-5),
            half_stroke_m: T::from_f64(ymax),
            mass_kg: T::from_f64(125.0),
            viscous_n_s_per_m: T::from_f64(150.0),
            dry_friction_n: T::from_f64(50.0),
            friction_velocity_m_s: T::from_f64(5e-3),
            polytropic_index: T::from_f64(1.2),
            gas_constant_j_kg_k: T::from_f64(287.0),
            temperature_k: T::from_f64(293.0),
            supply_pressure_pa: T::from_f64(7e5),
            exhaust_pressure_pa: T::from_f64(1e5),
        }
    }
}

/// The constants of the strict-feedback model (15) of \[Abry16\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrictFeedbackConstants<T> {
    /// `A1 = 2*S²*(k+1)` (m⁴).
    pub a1: T,
    /// `A2 = S²*k*(k+1)` (m⁴).
    pub a2: T,
    /// `B1 = S*T*k*r/V0` (N/kg).
    pub b1: T,
    /// `B2 = S³*k²*T*r/V0` (N·m²/kg).
    pub b2: T,
    /// `B3 = S²*k²*T*r` (N·m³/kg).
    pub b3: T,
}

/// A validated symmetric cylinder: the control-synthesis model of \[Abry16\] Sec. III.
///
/// ```
/// use pneu_core::{Cylinder, CylinderParams};
/// let c = Cylinder::new(CylinderParams::<f64>::default()).unwrap();
/// // Fpneu = S*(pP - pN), eq. (3): 7238 mm² × 6 bar = 4343 N, the Table I maximum force
/// assert!((c.force(7e5, 1e5) - 4342.8).abs() < 1e-9);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cylinder<T> {
    p: CylinderParams<T>,
    k: StrictFeedbackConstants<T>,
}

impl<T: Real> Cylinder<T> {
    /// Validates `p`: every field finite and positive (`b`, `Fs` may be 0), `V0 > S*ymax`,
    /// `k >= 1`, supply above exhaust.
    pub fn new(p: CylinderParams<T>) -> Result<Self, ParamError> {
        let s = plausible("area_m2", p.area_m2, bounds::AREA_MAX)?;
        let ymax = positive("half_stroke_m", p.half_stroke_m)?;
        greater("half_volume_m3", p.half_volume_m3, s * ymax, "V0 > S*ymax, eq. (2) of [Abry16]")?;
        between("mass_kg", p.mass_kg, bounds::MASS.0, bounds::MASS.1)?;
        non_negative("viscous_n_s_per_m", p.viscous_n_s_per_m)?;
        non_negative("dry_friction_n", p.dry_friction_n)?;
        positive("friction_velocity_m_s", p.friction_velocity_m_s)?;
        finite("polytropic_index", p.polytropic_index)?;
        if p.polytropic_index < T::ONE {
            return Err(ParamError::TooSmall {
                field: "polytropic_index",
                value: p.polytropic_index.to_f64(),
                bound: 1.0,
                inclusive: true,
                rule: "1 = isothermal",
            });
        }
        between("gas_constant_j_kg_k", p.gas_constant_j_kg_k, bounds::GAS_CONSTANT.0, bounds::GAS_CONSTANT.1)?;
        between("temperature_k", p.temperature_k, bounds::TEMPERATURE.0, bounds::TEMPERATURE.1)?;
        let pe = positive("exhaust_pressure_pa", p.exhaust_pressure_pa)?;
        greater("supply_pressure_pa", p.supply_pressure_pa, pe, "supply above exhaust")?;
        plausible("supply_pressure_pa", p.supply_pressure_pa, bounds::PRESSURE_MAX)?;
        let kk = p.polytropic_index;
        let rt = p.gas_constant_j_kg_k * p.temperature_k;
        let s2 = s * s;
        let k = StrictFeedbackConstants {
            a1: T::TWO * s2 * (kk + T::ONE),
            a2: s2 * kk * (kk + T::ONE),
            b1: s * rt * kk / p.half_volume_m3,
            b2: s2 * s * kk * kk * rt / p.half_volume_m3,
            b3: s2 * kk * kk * rt,
        };
        Ok(Cylinder { p, k })
    }

    /// The validated parameters.
    #[inline]
    pub fn params(&self) -> &CylinderParams<T> {
        &self.p
    }

    /// The constants `A1, A2, B1, B2, B3` of eq. (15).
    #[inline]
    pub fn constants(&self) -> &StrictFeedbackConstants<T> {
        &self.k
    }

    /// Chamber volumes `(VP, VN) = (V0 + S*y, V0 - S*y)` in m³, eq. (2).
    #[inline]
    pub fn volumes(&self, y_m: T) -> (T, T) {
        let sy = self.p.area_m2 * y_m;
        (self.p.half_volume_m3 + sy, self.p.half_volume_m3 - sy)
    }

    /// Pneumatic force `Fpneu = S*(pP - pN)` in N, eq. (3).
    #[inline]
    pub fn force(&self, p_p_pa: T, p_n_pa: T) -> T {
        self.p.area_m2 * (p_p_pa - p_n_pa)
    }

    /// Pneumatic stiffness `Kpneu = k*S²*(pP/VP + pN/VN)` in N/m, eq. (14).
    #[inline]
    pub fn stiffness(&self, y_m: T, p_p_pa: T, p_n_pa: T) -> T {
        let (vp, vn) = self.volumes(y_m);
        self.p.polytropic_index * self.p.area_m2 * self.p.area_m2 * (p_p_pa / vp + p_n_pa / vn)
    }

    /// Pressure rates `(dpP/dt, dpN/dt)` in Pa/s of the polytropic model, eq. (1):
    /// `dpP/dt = k*r*T/VP*(qmP - S*pP*v/(r*T))`, `dpN/dt = k*r*T/VN*(qmN + S*pN*v/(r*T))`.
    #[inline]
    pub fn pressure_rates(&self, y_m: T, v_m_s: T, p_p_pa: T, p_n_pa: T, q: ChamberFlows<T>) -> (T, T) {
        let (vp, vn) = self.volumes(y_m);
        let rt = self.p.gas_constant_j_kg_k * self.p.temperature_k;
        let k = self.p.polytropic_index;
        let s = self.p.area_m2;
        (k * rt / vp * (q.qm_p_kg_s - s * p_p_pa * v_m_s / rt), k * rt / vn * (q.qm_n_kg_s + s * p_n_pa * v_m_s / rt))
    }

    /// Piston acceleration `dv/dt = (Fpneu - b*v - Fdry(v) - Fext)/M` in m/s², eq. (4)-(5).
    /// A positive `Fext` pushes toward `-y` (erratum A8).
    #[inline]
    pub fn acceleration(&self, v_m_s: T, fpneu_n: T, fext_n: T) -> T {
        (fpneu_n - self.friction(v_m_s) - fext_n) / self.p.mass_kg
    }

    /// Model friction `b*v + Fdry(v)` in N, eq. (4)-(5).
    #[inline]
    pub fn friction(&self, v_m_s: T) -> T {
        friction_force(v_m_s, self.p.viscous_n_s_per_m, self.p.dry_friction_n, self.p.friction_velocity_m_s)
    }

    /// Strict-feedback rates `(dFpneu/dt, dKpneu/dt)` of eq. (15), in N/s and N/(m·s):
    /// `dFpneu/dt = -Kpneu*v + B1*qmA`,
    /// `dKpneu/dt = (A1*Kpneu*y*v - A2*Fpneu*v - B2*y*qmA + B3*qmT)/(VN*VP)`.
    #[inline]
    pub fn strict_feedback_rates(&self, y_m: T, v_m_s: T, fpneu_n: T, kpneu_n_per_m: T, q: AtFlows<T>) -> (T, T) {
        let (vp, vn) = self.volumes(y_m);
        let c = &self.k;
        let df = -kpneu_n_per_m * v_m_s + c.b1 * q.qm_a_kg_s;
        let dk = (c.a1 * kpneu_n_per_m * y_m * v_m_s - c.a2 * fpneu_n * v_m_s - c.b2 * y_m * q.qm_a_kg_s
            + c.b3 * q.qm_t_kg_s)
            / (vn * vp);
        (df, dk)
    }

    /// Largest pneumatic force `S*(psupply - pexhaust)` in N (4343 N on the \[Abry16\] bench).
    #[inline]
    pub fn max_force(&self) -> T {
        self.p.area_m2 * (self.p.supply_pressure_pa - self.p.exhaust_pressure_pa)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::transform::to_at;
    use proptest::prelude::*;

    fn cyl() -> Cylinder<f64> {
        Cylinder::new(CylinderParams::default()).unwrap()
    }

    #[test]
    fn rejects_bad_parameters_by_name() {
        let mut p = CylinderParams::<f64>::default();
        p.half_volume_m3 = p.area_m2 * p.half_stroke_m;
        assert_eq!(Cylinder::new(p).unwrap_err().field(), "half_volume_m3");
        let mut p = CylinderParams::<f64>::default();
        p.mass_kg = f64::NAN;
        assert_eq!(Cylinder::new(p).unwrap_err(), ParamError::NotFinite { field: "mass_kg" });
        let mut p = CylinderParams::<f64>::default();
        p.supply_pressure_pa = 0.9e5;
        assert_eq!(Cylinder::new(p).unwrap_err().field(), "supply_pressure_pa");
        let mut p = CylinderParams::<f64>::default();
        p.polytropic_index = 0.9;
        assert_eq!(Cylinder::new(p).unwrap_err().field(), "polytropic_index");
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, rng_seed: proptest::test_runner::RngSeed::Fixed(11), failure_persistence: None, ..ProptestConfig::default() })]

        /// (11), (13) follow from (1)-(2) and the A-T transform; (15) is the derivative of
        /// (3) and (14) along (1). Checked at random states; central differences with h = 1e-6 s
        /// have truncation error ~h²·d³/dt³, far below the 1e-6 relative tolerance.
        #[test]
        fn reduced_models_match_finite_differences(
            y in -0.024_f64..0.024, v in -0.5_f64..0.5,
            pp in 1.2e5_f64..7e5, pn in 1.2e5_f64..7e5,
            qp in -0.02_f64..0.02, qn in -0.02_f64..0.02,
        ) {
            let c = cyl();
            let prm = *c.params();
            let q = ChamberFlows { qm_p_kg_s: qp, qm_n_kg_s: qn };
            let (vp, vn) = c.volumes(y);
            let at = to_at(prm.half_volume_m3, vp, vn, q);
            let (dpp, dpn) = c.pressure_rates(y, v, pp, pn, q);
            let (k, s, rt, v0) = (prm.polytropic_index, prm.area_m2, prm.gas_constant_j_kg_k * prm.temperature_k, prm.half_volume_m3);
            // (11)
            let d11 = -k * s * v * (pp / vp + pn / vn) + rt * k * at.qm_a_kg_s / v0;
            prop_assert!((d11 - (dpp - dpn)).abs() <= 1e-9 * (dpp.abs() + dpn.abs() + 1.0));
            // (13)
            let d13 = k * s * v / 2.0 * (pn / vn - pp / vp) + rt * k * at.qm_t_kg_s / (2.0 * v0);
            prop_assert!((d13 - (dpp + dpn) / 2.0).abs() <= 1e-9 * (dpp.abs() + dpn.abs() + 1.0));
            // (15) against central differences of (3) and (14) along the flow of (1)
            let h = 1e-6;
            let f = |sgn: f64| {
                let (yy, a, b) = (y + sgn * h * v, pp + sgn * h * dpp, pn + sgn * h * dpn);
                (c.force(a, b), c.stiffness(yy, a, b))
            };
            let ((f1, k1), (f0, k0)) = (f(1.0), f(-1.0));
            let (df, dk) = c.strict_feedback_rates(y, v, c.force(pp, pn), c.stiffness(y, pp, pn), at);
            prop_assert!(((f1 - f0) / (2.0 * h) - df).abs() <= 1e-6 * df.abs() + 1e-3);
            prop_assert!(((k1 - k0) / (2.0 * h) - dk).abs() <= 1e-6 * dk.abs() + 1.0);
        }
    }

    #[test]
    fn stiffness_at_mid_stroke_matches_hand_value() {
        let c = cyl();
        // k*S²*(2p/V0) at 4 bar: 1.2 * 7.238e-3² * 8e5 / 2.0095e-4
        let expect = 1.2 * 7.238e-3_f64.powi(2) * 8e5 / 2.0095e-4;
        assert!((c.stiffness(0.0, 4e5, 4e5) - expect).abs() < 1e-6 * expect);
        assert!((c.max_force() - 4342.8).abs() < 1e-9);
    }
}
