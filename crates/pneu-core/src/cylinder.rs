//! The cylinder of \[Abry16\]: volumes (2), pressure dynamics (1), force (3), motion (4),
//! pneumatic stiffness (14) and the strict-feedback model (15), for the paper's symmetric
//! (through-rod) cylinder and for a single-rod cylinder with unequal areas and dead volumes.
//!
//! `y` is the piston position (0 at mid-stroke, m), `v = dy/dt` (m/s), `pP`, `pN` the absolute
//! chamber pressures (Pa). Mass flows are positive into the chamber (kg/s).
//!
//! # The single-rod cylinder, derived as the paper derives (7)-(15)
//! Chamber P has area `SP` and mid-stroke volume `V0P`, chamber N area `SN` and `V0N`; the
//! rod's section `SP - SN` sees the atmosphere `patm`. Then
//!
//! - volumes `VP = V0P + SP*y`, `VN = V0N - SN*y` (2);
//! - pressures `dpP/dt = k*r*T/VP*(qmP - SP*pP*v/(r*T))`, `dpN/dt = k*r*T/VN*(qmN +
//!   SN*pN*v/(r*T))` (1);
//! - force `F = SP*pP - SN*pN - patm*(SP - SN)` (3), and `M*dv/dt = F - b*v - Fdry - Fext` (4);
//! - stiffness `Kpneu = -dF/dy` at fixed air masses `= k*(SP²*pP/VP + SN²*pN/VN)` (14).
//!
//! Differentiating `F` along (1) gives `dF/dt = -Kpneu*v + k*r*T*(SP*qmP/VP - SN*qmN/VN)`. With
//! the active and total flows of [`crate::transform`] (`Sr = (SP+SN)/2`, `V0r = (V0P+V0N)/2`):
//!
//! - **exact:** `dF/dt = -Kpneu*v + B1*qmA`, `B1 = Sr*k*r*T/V0r`. The force channel depends on
//!   the active flow alone; the total flow leaves `F` unchanged. So the position loop (16)-(29),
//!   with `Kcl`, `Bcl` and the stability condition (43) (`Kcl > M`, `Bcl >= 2*sqrt(M*(Kcl -
//!   M))`), holds unchanged: the areas enter the mechanics only through `F`, and the force loop
//!   only through `B1`.
//! - **exact:** differentiating (14) along (1),
//!   `dKpneu/dt = D + GA*qmA + GT*qmT`, with
//!   `D = -k*(k+1)*v*(SP³*pP/VP² - SN³*pN/VN²)`,
//!   `GA = k²*r*T*Sr/(2*V0r)*(SP/VP - SN/VN)`,
//!   `GT = k²*r*T*Sr/(2*V0r)*(SP/VP + SN/VN) > 0`. The stiffness is driven by the total flow
//!   (`GT` never vanishes), so the model keeps its strict-feedback (triangular) form, and the
//!   law (31) solves `dz4/dt = dKd/dt - C4*z4` for `qmT` as before.
//! - **not exact any more:** the symmetric cylinder's `GA = -B2*y/(VN*VP)` vanishes at
//!   mid-stroke; with `SP != SN` or `V0P != V0N` it does not, so the active flow moves the
//!   stiffness everywhere. The law compensates it (it is known), but a limited `qmT` leaves a
//!   stiffness error wherever the force loop works, not only off-centre. And the drift `D`
//!   needs both pressures: `F` and `Kpneu` no longer give it through the paper's constants
//!   `A1`, `A2`; [`Cylinder::pressures`] recovers the pressures from them.
//!
//! With `SP = SN` and `V0P = V0N` every formula below is the paper's, evaluated in the paper's
//! order: the published reproduction does not move by a bit.

use crate::Real;
use crate::error::{ParamError, between, bounds, finite, greater, non_negative, plausible, positive};
use crate::friction::friction_force;
use crate::transform::{AtFlows, AtTransform, ChamberFlows};

/// Parameters of the cylinder and its air supply (all SI, pressures absolute): symmetric unless
/// `area_n_m2` or `half_volume_n_m3` says otherwise.
///
/// The defaults are the \[Abry16\] bench (Sec. II, Table I). Values that the paper does not give
/// are marked *assumption* with their reason.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields))]
pub struct CylinderParams<T> {
    /// Piston effective area `S` (m²), on the P side `SP` for a single-rod cylinder. Default
    /// 7.238e-3: 100 mm piston, 28 mm rod (Table I).
    pub area_m2: T,
    /// Half volume `V0` including the dead volume (m³), eq. (2): the mid-stroke volume of
    /// chamber P, `V0P`, for a single-rod cylinder; must exceed `S*ymax`.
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
    /// Area on the N side `SN` (m²) of a single-rod cylinder, `<= area_m2` (the rod is in
    /// chamber N; for the rod in P, swap the chamber names). Default `None`: `SN = S`.
    pub area_n_m2: Option<T>,
    /// Mid-stroke volume of chamber N `V0N` (m³), including its dead volume; must exceed
    /// `SN*ymax`. Default `None`: `V0N = V0`.
    pub half_volume_n_m3: Option<T>,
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
            area_n_m2: None,
            half_volume_n_m3: None,
        }
    }
}

impl<T: Real> CylinderParams<T> {
    /// A single-rod example: the \[Abry16\] bench (the defaults) with its 28 mm rod on one side
    /// only, so `SP` is the 100 mm bore's 7854 mm² and `SN` the paper's 7238 mm², and dead
    /// volumes of 20 cm³ (P) and 30 cm³ (N). The single-rod cylinder of the tests, the
    /// benchmarks and the firmware workload.
    pub fn single_rod_example() -> Self {
        let f = T::from_f64;
        let (sp, sn, ymax) = (f(core::f64::consts::FRAC_PI_4) * f(0.1) * f(0.1), f(7.238e-3), f(0.025));
        CylinderParams {
            area_m2: sp,
            half_volume_m3: sp * ymax + f(2e-5),
            area_n_m2: Some(sn),
            half_volume_n_m3: Some(sn * ymax + f(3e-5)),
            ..CylinderParams::default()
        }
    }
}

/// The constants of the strict-feedback model (15) of \[Abry16\], with `S = Sr` and `V0 = V0r`
/// (see [`crate::transform`]). `B1` holds for any cylinder; `A1`, `A2`, `B2`, `B3` are the
/// symmetric cylinder's (a single-rod cylinder's stiffness channel is
/// [`Cylinder::stiffness_channel`]).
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

/// The stiffness channel `dKpneu/dt = drift + gain_active*qmA + gain_total*qmT` of a cylinder
/// at one state (module docs): the general form of the second line of (15).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StiffnessChannel<T> {
    /// `D = -k*(k+1)*v*(SP³*pP/VP² - SN³*pN/VN²)` (N/(m·s)).
    pub drift: T,
    /// `GA = k²*r*T*Sr/(2*V0r)*(SP/VP - SN/VN)` (N/(m·kg)).
    pub gain_active: T,
    /// `GT = k²*r*T*Sr/(2*V0r)*(SP/VP + SN/VN)` (N/(m·kg)), > 0.
    pub gain_total: T,
}

/// A validated cylinder: the control-synthesis model of \[Abry16\] Sec. III, symmetric or
/// single-rod (module docs).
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
    /// `SN` (m²) and `V0N` (m³), resolved.
    sn: T,
    v0n: T,
    /// `SN/SP` and `(SN/SP)²`: exactly 1 on a symmetric cylinder.
    ratio: T,
    ratio2: T,
    symmetric: bool,
    at: AtTransform<T>,
}

impl<T: Real> Cylinder<T> {
    /// Validates `p`: every field finite and positive (`b`, `Fs` may be 0), `V0 > S*ymax`,
    /// `k >= 1`, supply above exhaust, and for a single-rod cylinder `0 < SN <= S`,
    /// `V0N > SN*ymax`.
    pub fn new(p: CylinderParams<T>) -> Result<Self, ParamError> {
        let s = plausible("area_m2", p.area_m2, bounds::AREA_MAX)?;
        let ymax = positive("half_stroke_m", p.half_stroke_m)?;
        greater("half_volume_m3", p.half_volume_m3, s * ymax, "V0 > S*ymax, eq. (2) of [Abry16]")?;
        let sn = match p.area_n_m2 {
            None => s,
            Some(a) => {
                let a = positive("area_n_m2", a)?;
                if a > s {
                    return Err(ParamError::TooLarge {
                        field: "area_n_m2",
                        value: a.to_f64(),
                        bound: s.to_f64(),
                        inclusive: true,
                        rule: "SN <= SP: the rod is in chamber N",
                    });
                }
                a
            }
        };
        let v0n = match p.half_volume_n_m3 {
            None => p.half_volume_m3,
            Some(v) => greater("half_volume_n_m3", v, sn * ymax, "V0N > SN*ymax")?,
        };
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
        // the reference area and volume of the transform: S and V0, to the bit, when symmetric
        let sr = (s + sn) / T::TWO;
        let v0r = (p.half_volume_m3 + v0n) / T::TWO;
        let s2 = sr * sr;
        let k = StrictFeedbackConstants {
            a1: T::TWO * s2 * (kk + T::ONE),
            a2: s2 * kk * (kk + T::ONE),
            b1: sr * rt * kk / v0r,
            b2: s2 * sr * kk * kk * rt / v0r,
            b3: s2 * kk * kk * rt,
        };
        let ratio = sn / s;
        Ok(Cylinder {
            p,
            k,
            sn,
            v0n,
            ratio,
            ratio2: ratio * ratio,
            symmetric: sn == s && v0n == p.half_volume_m3,
            at: AtTransform { v0_m3: v0r, alpha_p: s / sr, alpha_n: sn / sr },
        })
    }

    /// `true` for equal areas and mid-stroke volumes: the paper's cylinder, on which every
    /// formula is the paper's to the bit.
    #[inline]
    pub fn is_symmetric(&self) -> bool {
        self.symmetric
    }

    /// The areas `(SP, SN)` (m²).
    #[inline]
    pub fn areas(&self) -> (T, T) {
        (self.p.area_m2, self.sn)
    }

    /// The mid-stroke chamber volumes `(V0P, V0N)` (m³).
    #[inline]
    pub fn mid_volumes(&self) -> (T, T) {
        (self.p.half_volume_m3, self.v0n)
    }

    /// This cylinder's A-T transform ((7)-(8), (32) when symmetric; [`crate::transform`]).
    #[inline]
    pub fn transform(&self) -> &AtTransform<T> {
        &self.at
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

    /// Chamber volumes `(VP, VN) = (V0P + SP*y, V0N - SN*y)` in m³, eq. (2) (`V0 ± S*y` when
    /// symmetric).
    #[inline]
    pub fn volumes(&self, y_m: T) -> (T, T) {
        (self.p.half_volume_m3 + self.p.area_m2 * y_m, self.v0n - self.sn * y_m)
    }

    /// Pneumatic force `Fpneu = SP*pP - SN*pN - patm*(SP - SN)` in N, eq. (3): `S*(pP - pN)`
    /// when symmetric. `patm` is `exhaust_pressure_pa`.
    #[inline]
    pub fn force(&self, p_p_pa: T, p_n_pa: T) -> T {
        // written as SP*(pP - (SN/SP)*pN) - patm*(SP - SN): the paper's S*(pP - pN) to the bit
        // when SN = SP
        let s = self.p.area_m2;
        s * (p_p_pa - self.ratio * p_n_pa) - self.p.exhaust_pressure_pa * (s - self.sn)
    }

    /// Pneumatic stiffness `Kpneu = k*(SP²*pP/VP + SN²*pN/VN)` in N/m, eq. (14):
    /// `k*S²*(pP/VP + pN/VN)` when symmetric.
    #[inline]
    pub fn stiffness(&self, y_m: T, p_p_pa: T, p_n_pa: T) -> T {
        let (vp, vn) = self.volumes(y_m);
        self.p.polytropic_index * self.p.area_m2 * self.p.area_m2 * (p_p_pa / vp + self.ratio2 * (p_n_pa / vn))
    }

    /// The chamber pressures `(pP, pN)` (Pa) that give force `fpneu_n` (N) and stiffness
    /// `kpneu_n_per_m` (N/m) at `y_m`: the inverse of (3) and (14), a 2×2 linear system with
    /// determinant `SP*SN*(SP/VP + SN/VN) > 0`.
    #[inline]
    pub fn pressures(&self, y_m: T, fpneu_n: T, kpneu_n_per_m: T) -> (T, T) {
        let (vp, vn) = self.volumes(y_m);
        let (sp, sn) = (self.p.area_m2, self.sn);
        let f = fpneu_n + self.p.exhaust_pressure_pa * (sp - sn);
        let kk = kpneu_n_per_m / self.p.polytropic_index;
        let det = sp * sn * (sp / vp + sn / vn);
        ((f * sn * sn / vn + sn * kk) / det, (sp * kk - f * sp * sp / vp) / det)
    }

    /// Pressure rates `(dpP/dt, dpN/dt)` in Pa/s of the polytropic model, eq. (1):
    /// `dpP/dt = k*r*T/VP*(qmP - SP*pP*v/(r*T))`, `dpN/dt = k*r*T/VN*(qmN + SN*pN*v/(r*T))`.
    #[inline]
    pub fn pressure_rates(&self, y_m: T, v_m_s: T, p_p_pa: T, p_n_pa: T, q: ChamberFlows<T>) -> (T, T) {
        let (vp, vn) = self.volumes(y_m);
        let rt = self.p.gas_constant_j_kg_k * self.p.temperature_k;
        let k = self.p.polytropic_index;
        let (sp, sn) = (self.p.area_m2, self.sn);
        (k * rt / vp * (q.qm_p_kg_s - sp * p_p_pa * v_m_s / rt), k * rt / vn * (q.qm_n_kg_s + sn * p_n_pa * v_m_s / rt))
    }

    /// The stiffness channel `dKpneu/dt = D + GA*qmA + GT*qmT` at a state (module docs), from
    /// the pressures: valid for any cylinder, and equal to the second line of (15) when
    /// symmetric (to rounding; the law evaluates (31) in the paper's form there).
    #[inline]
    pub fn stiffness_channel(&self, y_m: T, v_m_s: T, p_p_pa: T, p_n_pa: T) -> StiffnessChannel<T> {
        let (vp, vn) = self.volumes(y_m);
        let (sp, sn) = (self.p.area_m2, self.sn);
        let k = self.p.polytropic_index;
        let (ap, an) = (sp / vp, sn / vn);
        // k²*r*T*Sr/(2*V0r) = k*B1/2
        let g = k * self.k.b1 / T::TWO;
        StiffnessChannel {
            drift: -k * (k + T::ONE) * v_m_s * (ap * ap * sp * p_p_pa - an * an * sn * p_n_pa),
            gain_active: g * (ap - an),
            gain_total: g * (ap + an),
        }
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
    ///
    /// For a single-rod cylinder the second line is [`Cylinder::stiffness_channel`] at the
    /// pressures that [`Cylinder::pressures`] recovers from `Fpneu` and `Kpneu`.
    #[inline]
    pub fn strict_feedback_rates(&self, y_m: T, v_m_s: T, fpneu_n: T, kpneu_n_per_m: T, q: AtFlows<T>) -> (T, T) {
        let (vp, vn) = self.volumes(y_m);
        let c = &self.k;
        let df = -kpneu_n_per_m * v_m_s + c.b1 * q.qm_a_kg_s;
        if !self.symmetric {
            let (pp, pn) = self.pressures(y_m, fpneu_n, kpneu_n_per_m);
            let ch = self.stiffness_channel(y_m, v_m_s, pp, pn);
            return (df, ch.drift + ch.gain_active * q.qm_a_kg_s + ch.gain_total * q.qm_t_kg_s);
        }
        let dk = (c.a1 * kpneu_n_per_m * y_m * v_m_s - c.a2 * fpneu_n * v_m_s - c.b2 * y_m * q.qm_a_kg_s
            + c.b3 * q.qm_t_kg_s)
            / (vn * vp);
        (df, dk)
    }

    /// Largest pneumatic force toward `+y`, `SP*(psupply - pexhaust)` in N (4343 N on the
    /// \[Abry16\] bench): P at supply, N at exhaust.
    #[inline]
    pub fn max_force(&self) -> T {
        self.p.area_m2 * (self.p.supply_pressure_pa - self.p.exhaust_pressure_pa)
    }

    /// Largest pneumatic force toward `-y`, `SN*(psupply - pexhaust)` in N (a magnitude): N at
    /// supply, P at exhaust. Equal to [`Cylinder::max_force`] when symmetric.
    #[inline]
    pub fn max_retracting_force(&self) -> T {
        self.sn * (self.p.supply_pressure_pa - self.p.exhaust_pressure_pa)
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

    /// A single-rod cylinder: the \[Abry16\] bench's 100 mm bore with its 28 mm rod on one
    /// side only, 20 and 30 cm³ dead volumes.
    fn single_rod() -> Cylinder<f64> {
        Cylinder::new(CylinderParams::single_rod_example()).unwrap()
    }

    #[test]
    fn single_rod_parameters_are_checked_by_name() {
        let mut p = *single_rod().params();
        p.area_n_m2 = Some(p.area_m2 * 1.01);
        assert_eq!(Cylinder::new(p).unwrap_err().field(), "area_n_m2");
        let mut p = *single_rod().params();
        p.half_volume_n_m3 = Some(7.238e-3 * 0.025);
        assert_eq!(Cylinder::new(p).unwrap_err().field(), "half_volume_n_m3");
        let mut p = *single_rod().params();
        p.area_n_m2 = Some(f64::NAN);
        assert_eq!(Cylinder::new(p).unwrap_err().field(), "area_n_m2");
        assert!(!single_rod().is_symmetric() && cyl().is_symmetric());
        // the force capacity in each direction: SP*(ps - pe) out, SN*(ps - pe) in
        let c = single_rod();
        assert!((c.force(7e5, 1e5) - c.max_force()).abs() < 1e-9);
        assert!((c.force(1e5, 7e5) + c.max_retracting_force()).abs() < 1e-9);
        assert!((c.max_retracting_force() - 7.238e-3 * 6e5).abs() < 1e-9);
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, rng_seed: proptest::test_runner::RngSeed::Fixed(13), failure_persistence: None, ..ProptestConfig::default() })]

        /// The derivation's identities on a single-rod cylinder (module docs):
        /// - `Kpneu = -dF/dy` with the air masses fixed (polytropic chambers), by central
        ///   differences (h = 1e-7 m: truncation about h² times the third derivative, 1e-6 N/m;
        ///   rounding about 1e-16·F/h, 1e-5 N/m; both far below 1e-6·Kpneu);
        /// - `dF/dt` along (1) depends on `qmA` alone, and a pure total flow leaves it at
        ///   `-Kpneu*v`;
        /// - (15) in its general form matches differences of (3) and (14) along (1);
        /// - `pressures` inverts (3) and (14).
        #[test]
        fn single_rod_identities(
            y in -0.024_f64..0.024, v in -0.5_f64..0.5,
            pp in 1.2e5_f64..7e5, pn in 1.2e5_f64..7e5,
            qp in -0.02_f64..0.02, qn in -0.02_f64..0.02, qt in -0.02_f64..0.02,
        ) {
            let c = single_rod();
            let k = c.params().polytropic_index;
            let (sp, sn) = c.areas();
            let (vp, vn) = c.volumes(y);
            let kp = c.stiffness(y, pp, pn);
            // Kpneu = -dF/dy at fixed masses: p*V^k constant in each chamber
            let h = 1e-7;
            let f_at = |yy: f64| {
                let (a, b) = c.volumes(yy);
                c.force(pp * (vp / a).powf(k), pn * (vn / b).powf(k))
            };
            let fd = -(f_at(y + h) - f_at(y - h)) / (2.0 * h);
            prop_assert!((fd - kp).abs() <= 1e-6 * kp, "FD {} vs Kpneu {}", fd, kp);
            // dF/dt = SP*dpP/dt - SN*dpN/dt along (1)
            let df = |q: ChamberFlows<f64>| {
                let (a, b) = c.pressure_rates(y, v, pp, pn, q);
                sp * a - sn * b
            };
            let tr = c.transform();
            let q = ChamberFlows { qm_p_kg_s: qp, qm_n_kg_s: qn };
            let at = tr.to_at(vp, vn, q);
            // same qmA, another qmT: the same dF/dt
            let q2 = tr.from_at(vp, vn, AtFlows { qm_a_kg_s: at.qm_a_kg_s, qm_t_kg_s: qt });
            let scale = df(q).abs() + kp * v.abs() + 1.0;
            prop_assert!((df(q) - df(q2)).abs() <= 1e-9 * scale);
            prop_assert!((df(q) - (-kp * v + c.constants().b1 * at.qm_a_kg_s)).abs() <= 1e-9 * scale);
            // a pure total flow: dF/dt = -Kpneu*v, the flow moves no force
            let q3 = tr.from_at(vp, vn, AtFlows { qm_a_kg_s: 0.0, qm_t_kg_s: qt });
            prop_assert!((df(q3) + kp * v).abs() <= 1e-9 * (kp * v.abs() + 1.0));
            // (15), general form, against central differences along (1)
            let (dpp, dpn) = c.pressure_rates(y, v, pp, pn, q);
            let ht = 1e-6;
            let g = |sgn: f64| {
                let (yy, a, b) = (y + sgn * ht * v, pp + sgn * ht * dpp, pn + sgn * ht * dpn);
                (c.force(a, b), c.stiffness(yy, a, b))
            };
            let ((f1, k1), (f0, k0)) = (g(1.0), g(-1.0));
            let (dfr, dkr) = c.strict_feedback_rates(y, v, c.force(pp, pn), kp, at);
            prop_assert!(((f1 - f0) / (2.0 * ht) - dfr).abs() <= 1e-6 * dfr.abs() + 1e-3);
            prop_assert!(((k1 - k0) / (2.0 * ht) - dkr).abs() <= 1e-6 * dkr.abs() + 1.0);
            // the pressures back from (F, Kpneu)
            let (a, b) = c.pressures(y, c.force(pp, pn), kp);
            prop_assert!((a - pp).abs() <= 1e-9 * pp && (b - pn).abs() <= 1e-9 * pn);
        }

        /// On a symmetric cylinder the general stiffness channel is the paper's (15), whose
        /// form the law keeps there (to rounding: 1e-12 relative).
        #[test]
        fn general_stiffness_channel_is_the_papers_on_a_symmetric_cylinder(
            y in -0.024_f64..0.024, v in -0.5_f64..0.5,
            pp in 1.2e5_f64..7e5, pn in 1.2e5_f64..7e5, qa in -0.02_f64..0.02, qt in -0.02_f64..0.02,
        ) {
            let c = cyl();
            let ch = c.stiffness_channel(y, v, pp, pn);
            let general = ch.drift + ch.gain_active * qa + ch.gain_total * qt;
            let q = AtFlows { qm_a_kg_s: qa, qm_t_kg_s: qt };
            let (_, paper) = c.strict_feedback_rates(y, v, c.force(pp, pn), c.stiffness(y, pp, pn), q);
            let scale = ch.drift.abs() + (ch.gain_active * qa).abs() + (ch.gain_total * qt).abs();
            prop_assert!((general - paper).abs() <= 1e-12 * scale + 1e-6, "{} vs {}", general, paper);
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
