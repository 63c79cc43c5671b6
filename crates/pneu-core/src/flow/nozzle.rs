//! Converging-nozzle mass flow, eq. (21)-(26) of \[Zheng16\] (the ISO 6358-type orifice law).
//!
//! Both valve models of the project (the proportional servovalve and the on/off valve) and the
//! leakage paths of the simulator use this one function.

use crate::Real;
use crate::error::{ParamError, between, bounds, greater, less, plausible, positive};

/// Parameters of the nozzle flow law (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields))]
pub struct NozzleParams<T> {
    /// Discharge coefficient `Cf` (dimensionless, (0, 1]). Default 0.8 (\[Zheng16\] Table 1).
    pub discharge_coefficient: T,
    /// Critical pressure ratio `Cr` (dimensionless, (0, 1)). Default 0.5 (\[Zheng16\] Table 1;
    /// the theoretical value `(2/(c+1))^(c/(c-1))` is 0.528, erratum Z4).
    pub critical_ratio: T,
    /// Ratio of specific heats `c` (dimensionless, > 1). Default 1.4.
    pub heat_capacity_ratio: T,
    /// Specific gas constant `R` (J/(kg·K)). Default 287 (erratum Z2: specific, not universal).
    pub gas_constant_j_kg_k: T,
    /// Upstream temperature `T` (K). Default 293.
    pub temperature_k: T,
}

impl<T: Real> Default for NozzleParams<T> {
    fn default() -> Self {
        NozzleParams {
            discharge_coefficient: T::from_f64(0.8),
            critical_ratio: T::from_f64(0.5),
            heat_capacity_ratio: T::from_f64(1.4),
            gas_constant_j_kg_k: T::from_f64(287.0),
            temperature_k: T::from_f64(293.0),
        }
    }
}

impl<T: Real> NozzleParams<T> {
    /// The theoretical critical ratio `(2/(c+1))^(c/(c-1))` (0.528 for `c` = 1.4), with which
    /// the flow is continuous at the choked boundary.
    pub fn theoretical_critical_ratio(&self) -> T {
        let c = self.heat_capacity_ratio;
        (T::TWO / (c + T::ONE)).powf(c / (c - T::ONE))
    }
}

/// A validated nozzle flow law with its constants precomputed.
///
/// ```
/// use pneu_core::flow::{Nozzle, NozzleParams};
/// let n = Nozzle::new(NozzleParams::<f64>::default()).unwrap();
/// // choked charging from 7 bar into 1 bar through 15 mm²: about 20 g/s
/// let q = n.mass_flow(15e-6, 7e5, 1e5);
/// assert!((q - 0.0198).abs() < 1e-4);
/// assert_eq!(n.mass_flow(15e-6, 1e5, 7e5), -q); // odd in the pressure difference
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Nozzle<T> {
    p: NozzleParams<T>,
    choked: T,
    subsonic: T,
    e1: T,
    e2: T,
}

impl<T: Real> Nozzle<T> {
    /// Validates `Cf ∈ (0, 1]`, `Cr ∈ (0, 1)`, `c > 1`, `R > 0`, `T > 0`.
    pub fn new(p: NozzleParams<T>) -> Result<Self, ParamError> {
        let cf = positive("discharge_coefficient", p.discharge_coefficient)?;
        if cf > T::ONE {
            return Err(ParamError::TooLarge {
                field: "discharge_coefficient",
                value: cf.to_f64(),
                bound: 1.0,
                inclusive: true,
                rule: "",
            });
        }
        positive("critical_ratio", p.critical_ratio)?;
        less("critical_ratio", p.critical_ratio, T::ONE, "")?;
        let c = greater("heat_capacity_ratio", p.heat_capacity_ratio, T::ONE, "")?;
        plausible("heat_capacity_ratio", c, bounds::HEAT_CAPACITY_RATIO_MAX)?;
        let (r, t) = (bounds::GAS_CONSTANT, bounds::TEMPERATURE);
        let rt = between("gas_constant_j_kg_k", p.gas_constant_j_kg_k, r.0, r.1)?
            * between("temperature_k", p.temperature_k, t.0, t.1)?;
        let choked = (c / rt * (T::TWO / (c + T::ONE)).powf((c + T::ONE) / (c - T::ONE))).sqrt();
        let subsonic = (T::TWO * c / (rt * (c - T::ONE))).sqrt();
        Ok(Nozzle { p, choked, subsonic, e1: T::TWO / c, e2: (c + T::ONE) / c })
    }

    /// The validated parameters.
    #[inline]
    pub fn params(&self) -> &NozzleParams<T> {
        &self.p
    }

    /// Mass flux `Psi(Pu, Pd)` in kg/(s·m²) from upstream `pu_pa` to downstream `pd_pa`
    /// (`pu >= pd > 0`, absolute), eq. (21)-(22) of \[Zheng16\]:
    /// - choked, `Pd/Pu <= Cr`: `Psi = Cf*Pu*sqrt(c/(R*T)*(2/(c+1))^((c+1)/(c-1)))`;
    /// - subsonic: `Psi = Cf*Pu*sqrt(2c/(R*T*(c-1)))*sqrt((Pd/Pu)^(2/c) - (Pd/Pu)^((c+1)/c))`.
    #[inline]
    pub fn flux(&self, pu_pa: T, pd_pa: T) -> T {
        if !(pu_pa > T::ZERO) {
            return T::ZERO;
        }
        let ratio = (pd_pa / pu_pa).clamp_to(T::ZERO, T::ONE);
        let cf_pu = self.p.discharge_coefficient * pu_pa;
        if ratio <= self.p.critical_ratio {
            cf_pu * self.choked
        } else {
            cf_pu * self.subsonic * self.flow_function(ratio)
        }
    }

    /// Signed mass flow `± A*Psi` in kg/s through `area_m2` between `p1_pa` and `p2_pa`
    /// (absolute): positive from 1 to 2 when `p1 > p2`, negative the other way, zero when equal.
    /// The four regimes (23)-(26) of \[Zheng16\] are the two signs times choked/subsonic.
    #[inline]
    pub fn mass_flow(&self, area_m2: T, p1_pa: T, p2_pa: T) -> T {
        if p1_pa >= p2_pa { area_m2 * self.flux(p1_pa, p2_pa) } else { -(area_m2 * self.flux(p2_pa, p1_pa)) }
    }

    /// `sqrt(c/(R*T)*(2/(c+1))^((c+1)/(c-1)))` (s/m), the choked flux per `Cf*Pu`.
    #[inline]
    pub(crate) fn choked_coefficient(&self) -> T {
        self.choked
    }
    /// `sqrt(2c/(R*T*(c-1)))` (s/m), the subsonic flux per `Cf*Pu*g(r)`.
    #[inline]
    pub(crate) fn subsonic_coefficient(&self) -> T {
        self.subsonic
    }
    /// The subsonic flow function `g(r) = sqrt(r^(2/c) - r^((c+1)/c))`, `r = Pd/Pu`.
    #[inline]
    pub(crate) fn flow_function(&self, r: T) -> T {
        (r.powf(self.e1) - r.powf(self.e2)).max(T::ZERO).sqrt()
    }

    /// `true` when the flow between `p1_pa` and `p2_pa` is choked (`min/max <= Cr`).
    #[inline]
    pub fn is_choked(&self, p1_pa: T, p2_pa: T) -> bool {
        let (hi, lo) = if p1_pa >= p2_pa { (p1_pa, p2_pa) } else { (p2_pa, p1_pa) };
        hi > T::ZERO && lo / hi <= self.p.critical_ratio
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn nozzle() -> Nozzle<f64> {
        Nozzle::new(NozzleParams::default()).unwrap()
    }

    #[test]
    fn choked_flux_matches_hand_value() {
        // sqrt(1.4/(287*293) * (2/2.4)^6) = 2.3612e-3 s/m; Cf*Pu = 0.8 * 7e5
        let expect = 0.8 * 7e5 * (1.4 / (287.0 * 293.0) * (2.0_f64 / 2.4).powi(6)).sqrt();
        assert!((nozzle().flux(7e5, 1e5) - expect).abs() < 1e-9 * expect);
    }

    #[test]
    fn zero_at_equal_pressures_and_bad_params_rejected() {
        assert_eq!(nozzle().mass_flow(1e-5, 3e5, 3e5), 0.0);
        let mut p = NozzleParams::<f64>::default();
        p.critical_ratio = 1.0;
        assert_eq!(Nozzle::new(p).unwrap_err().field(), "critical_ratio");
        let mut p = NozzleParams::<f64>::default();
        p.discharge_coefficient = 1.2;
        assert_eq!(Nozzle::new(p).unwrap_err().field(), "discharge_coefficient");
    }

    #[test]
    fn continuous_at_choked_boundary_with_theoretical_ratio() {
        let mut p = NozzleParams::<f64>::default();
        p.critical_ratio = p.theoretical_critical_ratio();
        let n = Nozzle::new(p).unwrap();
        let pu = 6e5;
        let (a, b) =
            (n.flux(pu, pu * p.critical_ratio * (1.0 - 1e-9)), n.flux(pu, pu * p.critical_ratio * (1.0 + 1e-9)));
        assert!((a - b).abs() < 1e-7 * a);
        // erratum Z4: with Cr = 0.5 the subsonic branch at 0.5 is ~0.2 % below the choked value
        let m = nozzle();
        let jump = (m.flux(pu, 0.5 * pu) - m.flux(pu, 0.5 * pu * (1.0 + 1e-12))) / m.flux(pu, 0.5 * pu);
        assert!(jump > 0.0 && jump < 0.005, "jump {jump}");
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 512, rng_seed: proptest::test_runner::RngSeed::Fixed(5), failure_persistence: None, ..ProptestConfig::default() })]
        #[test]
        fn flow_is_odd_and_monotonic(p1 in 1e4_f64..1e6, p2 in 1e4_f64..1e6, dp in 1.0_f64..1e4) {
            let n = nozzle();
            prop_assert_eq!(n.mass_flow(1e-5, p1, p2), -n.mass_flow(1e-5, p2, p1));
            // more upstream pressure never decreases the flow
            prop_assert!(n.flux(p1.max(p2) + dp, p1.min(p2)) >= n.flux(p1.max(p2), p1.min(p2)));
            // with the theoretical Cr, more downstream pressure never increases it (with
            // Cr = 0.5 it rises by up to 0.2 % between 0.5 and 0.528, erratum Z4)
            let mut p = NozzleParams::<f64>::default();
            p.critical_ratio = p.theoretical_critical_ratio();
            let t = Nozzle::new(p).unwrap();
            let (hi, lo) = (p1.max(p2), p1.min(p2));
            prop_assert!(t.flux(hi, lo) >= t.flux(hi, (lo + dp).min(hi)) * (1.0 - 1e-12));
        }
    }
}
