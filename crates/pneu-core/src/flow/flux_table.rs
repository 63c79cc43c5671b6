//! A precomputed table of the nozzle flow function, the fast path \[Zheng16\] suggests for the
//! real-time predictor ("a look-up table can be established for the m_2 function").
//!
//! The subsonic flow function `g(r) = sqrt(r^(2/c) - r^((c+1)/c))` has an infinite slope at
//! `r = 1`, which a table in `r` resolves badly. With `s = sqrt(1 - r)`, `g = s*h(s)` where
//! `h` is smooth (`h(0) = sqrt((c-1)/c)`), so `h` is tabulated on a uniform grid in `s` and
//! interpolated linearly: one `sqrt` and one lerp instead of two `powf`.

use crate::Real;
use crate::flow::nozzle::Nozzle;

/// Number of table points over `s ∈ [0, sqrt(1 - Cr)]`.
pub const FLUX_TABLE_POINTS: usize = 33;

/// The nozzle flux [`Nozzle::flux`] evaluated through a table of the flow function.
///
/// ```
/// use pneu_core::flow::{FluxTable, Nozzle, NozzleParams};
/// let n = Nozzle::new(NozzleParams::<f64>::default()).unwrap();
/// let t = FluxTable::new(n);
/// let (exact, fast) = (n.flux(6e5, 4.5e5), t.flux(6e5, 4.5e5));
/// assert!((fast - exact).abs() < 1e-5 * exact);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FluxTable<T> {
    nozzle: Nozzle<T>,
    h: [T; FLUX_TABLE_POINTS],
    inv_ds: T,
}

impl<T: Real> FluxTable<T> {
    /// Tabulates the flow function of `nozzle` (33 `powf` pairs, once).
    pub fn new(nozzle: Nozzle<T>) -> Self {
        let c = nozzle.params().heat_capacity_ratio;
        let smax = (T::ONE - nozzle.params().critical_ratio).sqrt();
        let n1 = T::from_f64((FLUX_TABLE_POINTS - 1) as f64);
        let ds = smax / n1;
        let mut h = [T::ZERO; FLUX_TABLE_POINTS];
        h[0] = ((c - T::ONE) / c).sqrt();
        for (i, hi) in h.iter_mut().enumerate().skip(1) {
            let s = ds * T::from_f64(i as f64);
            *hi = nozzle.flow_function(T::ONE - s * s) / s;
        }
        FluxTable { nozzle, h, inv_ds: T::ONE / ds }
    }

    /// The nozzle this table approximates.
    #[inline]
    pub fn nozzle(&self) -> &Nozzle<T> {
        &self.nozzle
    }

    /// Mass flux (kg/(s·m²)) from `pu_pa` to `pd_pa`, as [`Nozzle::flux`] (choked branch exact,
    /// subsonic branch from the table).
    #[inline]
    pub fn flux(&self, pu_pa: T, pd_pa: T) -> T {
        if !(pu_pa > T::ZERO) {
            return T::ZERO;
        }
        let p = self.nozzle.params();
        let ratio = (pd_pa / pu_pa).clamp_to(T::ZERO, T::ONE);
        let cf_pu = p.discharge_coefficient * pu_pa;
        if ratio <= p.critical_ratio {
            return cf_pu * self.nozzle.choked_coefficient();
        }
        let s = (T::ONE - ratio).sqrt();
        // quadratic interpolation about the nearest node j (error ~ h'''·ds³)
        let x = s * self.inv_ds;
        let j = (x + T::HALF).floor_index().clamp(1, FLUX_TABLE_POINTS - 2);
        let u = x - T::from_f64(j as f64);
        let (a, b, c) = (self.h[j - 1], self.h[j], self.h[j + 1]);
        let hs = b + T::HALF * u * (c - a) + T::HALF * u * u * (c - T::TWO * b + a);
        cf_pu * self.nozzle.subsonic_coefficient() * s * hs
    }

    /// Signed mass flow (kg/s) through `area_m2` from `p1_pa` to `p2_pa`, as
    /// [`Nozzle::mass_flow`].
    #[inline]
    pub fn mass_flow(&self, area_m2: T, p1_pa: T, p2_pa: T) -> T {
        if p1_pa >= p2_pa { area_m2 * self.flux(p1_pa, p2_pa) } else { -(area_m2 * self.flux(p2_pa, p1_pa)) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flow::NozzleParams;

    #[test]
    fn table_matches_exact_flux_everywhere() {
        let n = Nozzle::new(NozzleParams::<f64>::default()).unwrap();
        let t = FluxTable::new(n);
        let mut worst: f64 = 0.0;
        for k in 0..=10_000 {
            let r = k as f64 / 10_000.0;
            let (e, f) = (n.flux(6.53e5, 6.53e5 * r), t.flux(6.53e5, 6.53e5 * r));
            worst = worst.max((e - f).abs() / n.flux(6.53e5, 0.0));
        }
        // quadratic interpolation of the smooth h(s) on 32 intervals: below 2e-5 of the choked
        // flux (measured 5e-6), far below the 0.2 % predictor tolerance
        assert!(worst < 2e-5, "worst {worst}");
        assert!(worst > 0.0);
        assert_eq!(t.flux(3e5, 3e5), 0.0);
        assert_eq!(t.mass_flow(1e-6, 2e5, 3e5), -t.mass_flow(1e-6, 3e5, 2e5));
    }
}
