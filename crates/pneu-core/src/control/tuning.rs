//! Closed-loop stiffness and damping tuning of \[Abry16\] Sec. VII, eq. (36)-(50).
//!
//! The backstepping gains `C1`, `C2` set a closed-loop stiffness `Kcl = M*(C1*C2 + 1)` (36) and
//! damping `Bcl = M*(C1 + C2)` (39). Erratum A5: the "1" carries units of 1/s², so everything is
//! in SI (N/m, N·s/m, kg) and the law changes if you change units.

use crate::Real;
use crate::error::{ParamError, between, bounds, greater, plausible, positive};

/// A validated closed-loop tuning: `(Kcl, Bcl)` and the gains `(C1, C2)` that realise it.
///
/// ```
/// use pneu_core::control::Tuning;
/// let t = Tuning::new(125.0_f64, 5e5, 2e4).unwrap();
/// // Kcl = M*(C1*C2 + 1) and Bcl = M*(C1 + C2), eq. (36), (39)
/// assert!((125.0 * (t.c1() * t.c2() + 1.0) - 5e5).abs() < 1e-6);
/// assert!((125.0 * (t.c1() + t.c2()) - 2e4).abs() < 1e-9);
/// assert!(Tuning::new(125.0_f64, 5e5, 1e4).is_err()); // below the (43) minimum 15 810 N·s/m
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tuning<T> {
    mass_kg: T,
    kcl: T,
    bcl: T,
    c1: T,
    c2: T,
}

/// Linear regulation response to an external force, eq. (49)-(50) of \[Abry16\]:
/// `z1/Fext = -1/(M*s² + Bcl*s + Kcl)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosedLoopResponse<T> {
    /// Static gain `G = -1/Kcl` (m/N).
    pub static_gain_m_per_n: T,
    /// Natural frequency `wn = sqrt(Kcl/M)` (rad/s).
    pub natural_frequency_rad_s: T,
    /// Damping ratio `xi = Bcl/(2*sqrt(Kcl*M))` (dimensionless).
    pub damping_ratio: T,
}

/// The smallest damping `2*sqrt(M*(Kcl - M))` in N·s/m that keeps `C1`, `C2` real, eq. (43) of
/// \[Abry16\]. Requires `Kcl > M` (SI). Note erratum A6: this gives a damping ratio just below 1.
///
/// ```
/// use pneu_core::control::min_damping;
/// assert!((min_damping(125.0_f64, 1e5) - 7066.6).abs() < 0.1); // erratum A6: test 3's 6.8e3 is below it
/// ```
#[inline]
pub fn min_damping<T: Real>(mass_kg: T, kcl_n_per_m: T) -> T {
    T::TWO * (mass_kg * (kcl_n_per_m - mass_kg)).max(T::ZERO).sqrt()
}

const KCL_RULE: &str = "Kcl > M in SI units, eq. (43) of [Abry16]";
const BCL_RULE: &str = "Bcl >= 2*sqrt(M*(Kcl - M)), eq. (43) of [Abry16]";

impl<T: Real> Tuning<T> {
    /// Validates `(Kcl, Bcl)` against (43) and computes `C1 >= C2 > 0` by eq. (42):
    /// `C1,2 = (Bcl ± sqrt(Bcl² - 4*M*(Kcl - M)))/(2*M)`.
    ///
    /// `mass_kg` is the controller's moving mass `M`, `kcl_n_per_m` the closed-loop stiffness,
    /// `bcl_n_s_per_m` the closed-loop damping. A `Bcl` within a few ulps of the minimum is
    /// accepted as the minimum (a double root).
    pub fn new(mass_kg: T, kcl_n_per_m: T, bcl_n_s_per_m: T) -> Result<Self, ParamError> {
        let m = between("mass_kg", mass_kg, bounds::MASS.0, bounds::MASS.1)?;
        let kcl = greater("kcl_n_per_m", kcl_n_per_m, m, KCL_RULE)?;
        plausible("kcl_n_per_m", kcl, bounds::TUNING_MAX)?;
        let bcl = plausible("bcl_n_s_per_m", bcl_n_s_per_m, bounds::TUNING_MAX)?;
        let four_m_k = T::from_f64(4.0) * m * (kcl - m);
        let disc = bcl * bcl - four_m_k;
        // tolerance: the rounding of bcl² and 4M(Kcl-M), a few ulps of bcl²
        let tol = T::from_f64(16.0) * T::EPSILON * bcl * bcl;
        if disc < -tol {
            return Err(ParamError::TooSmall {
                field: "bcl_n_s_per_m",
                value: bcl.to_f64(),
                bound: min_damping(m, kcl).to_f64(),
                inclusive: true,
                rule: BCL_RULE,
            });
        }
        let root = disc.max(T::ZERO).sqrt();
        let c1 = (bcl + root) / (T::TWO * m);
        // C2 = (Kcl - M)/(M*C1), erratum A3: the accurate form of the smaller root
        let c2 = (kcl - m) / (m * c1);
        Ok(Tuning { mass_kg: m, kcl, bcl, c1, c2 })
    }

    /// `(Kcl, minimal Bcl)`: the damping of (43), the paper's "Bcl minimal" setting.
    pub fn with_min_damping(mass_kg: T, kcl_n_per_m: T) -> Result<Self, ParamError> {
        let m = positive("mass_kg", mass_kg)?;
        let kcl = greater("kcl_n_per_m", kcl_n_per_m, m, KCL_RULE)?;
        Self::new(m, kcl, min_damping(m, kcl))
    }

    /// Builds the tuning from the gains `(C1, C2)` (1/s, both > 0), eq. (36), (39).
    pub fn from_gains(mass_kg: T, c1_per_s: T, c2_per_s: T) -> Result<Self, ParamError> {
        let m = positive("mass_kg", mass_kg)?;
        let c1 = positive("c1_per_s", c1_per_s)?;
        let c2 = positive("c2_per_s", c2_per_s)?;
        let (c1, c2) = if c1 >= c2 { (c1, c2) } else { (c2, c1) };
        Ok(Tuning { mass_kg: m, kcl: m * (c1 * c2 + T::ONE), bcl: m * (c1 + c2), c1, c2 })
    }

    /// Moving mass `M` (kg) the tuning was computed for.
    #[inline]
    pub fn mass_kg(&self) -> T {
        self.mass_kg
    }
    /// Closed-loop stiffness `Kcl` (N/m).
    #[inline]
    pub fn kcl_n_per_m(&self) -> T {
        self.kcl
    }
    /// Closed-loop damping `Bcl` (N·s/m).
    #[inline]
    pub fn bcl_n_s_per_m(&self) -> T {
        self.bcl
    }
    /// Gain `C1` (1/s), the larger root of (42).
    #[inline]
    pub fn c1(&self) -> T {
        self.c1
    }
    /// Gain `C2` (1/s), the smaller root of (42).
    #[inline]
    pub fn c2(&self) -> T {
        self.c2
    }

    /// The regulation response (49)-(50): static gain, natural frequency, damping ratio.
    pub fn response(&self) -> ClosedLoopResponse<T> {
        ClosedLoopResponse {
            static_gain_m_per_n: -T::ONE / self.kcl,
            natural_frequency_rad_s: (self.kcl / self.mass_kg).sqrt(),
            damping_ratio: self.bcl / (T::TWO * (self.kcl * self.mass_kg).sqrt()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn invalid_tunings_are_rejected_by_name() {
        let e = Tuning::new(125.0_f64, 100.0, 1e4).unwrap_err();
        assert_eq!(e.field(), "kcl_n_per_m");
        let e = Tuning::new(125.0_f64, 1e5, 6.8e3).unwrap_err(); // test 3's Bcl, erratum A6
        assert_eq!(e.field(), "bcl_n_s_per_m");
        match e {
            ParamError::TooSmall { bound, .. } => assert!((bound - 2.0 * (125.0_f64 * 99_875.0).sqrt()).abs() < 1e-9),
            _ => panic!("wrong variant {e:?}"),
        }
        assert!(Tuning::new(125.0_f64, f64::NAN, 1e4).is_err());
        assert!(Tuning::new(0.0_f64, 1e5, 1e4).is_err());
        assert!(Tuning::new(125.0_f64, 1e5, -1.0).is_err());
        assert!(Tuning::from_gains(125.0_f64, 0.0, 1.0).is_err());
    }

    #[test]
    fn minimal_damping_is_a_double_root() {
        for &kcl in &[3e4_f64, 1e5, 5e5, 1.5e6, 3e6] {
            let t = Tuning::with_min_damping(125.0, kcl).unwrap();
            assert!((t.c1() - t.c2()).abs() <= 1e-6 * t.c1());
            // erratum A6: xi = sqrt(1 - M/Kcl), just below one
            let xi = t.response().damping_ratio;
            assert!((xi - (1.0 - 125.0 / kcl).sqrt()).abs() < 1e-9);
        }
        assert!(Tuning::with_min_damping(125.0_f32, 5e5).is_ok());
    }

    #[test]
    fn response_matches_eq_50() {
        let t = Tuning::new(125.0_f64, 5e5, 2e4).unwrap();
        let r = t.response();
        assert_eq!(r.static_gain_m_per_n, -1.0 / 5e5);
        assert!((r.natural_frequency_rad_s - 63.245_553).abs() < 1e-5);
        assert!((r.damping_ratio - 2e4 / (2.0 * (5e5_f64 * 125.0).sqrt())).abs() < 1e-12);
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 512, rng_seed: proptest::test_runner::RngSeed::Fixed(3), failure_persistence: None, ..ProptestConfig::default() })]
        #[test]
        fn round_trip_kcl_bcl_gains(m in 1.0_f64..500.0, kcl_over_m in 2.0_f64..1e5, extra in 1.0_f64..5.0) {
            let kcl = m * kcl_over_m;
            let bcl = min_damping(m, kcl) * extra;
            let t = Tuning::new(m, kcl, bcl).unwrap();
            let back = Tuning::from_gains(m, t.c1(), t.c2()).unwrap();
            prop_assert!((back.kcl_n_per_m() - kcl).abs() <= 1e-9 * kcl);
            prop_assert!((back.bcl_n_s_per_m() - bcl).abs() <= 1e-9 * bcl);
            prop_assert!(t.c1() >= t.c2() && t.c2() > 0.0);
        }
    }
}
