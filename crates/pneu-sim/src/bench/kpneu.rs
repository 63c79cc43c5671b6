//! The `Kpneu` reference a scenario without one tracks: the bench's `default_kpneu`.
//!
//! Both choices are \[Abry16\] (14) with both chambers at the mean of supply and atmosphere,
//! `Kpneu = k * pm * (SP²/VP(y) + SN²/VN(y))`, which lies inside the band (14) allows at
//! that position (`pm` is between the atmosphere and the supply):
//! - `mid_stroke` evaluates it at `y = 0`, a constant. On a short stroke it is reachable
//!   everywhere; on a long one the band at mid-stroke and the band near the ends need not
//!   overlap, and then no constant is.
//! - `follows_position` evaluates it at the reference position `yd(t)`, with its rate
//!   `d/dt Kpneu = k * pm * (SN³/VN² - SP³/VP²) * vd` for the law's stiffness channel. It is
//!   reachable over the whole stroke by construction; `pneu bench new` writes it when no
//!   constant is.

use serde::{Deserialize, Serialize};

use crate::bench::cylinder::Geometry;

/// Which `Kpneu` reference (N/m) a scenario without a `[stiffness]` schedule tracks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DefaultKpneu {
    /// (14) at mid-stroke, both chambers at the mean pressure: a constant.
    #[default]
    MidStroke,
    /// (14) at the reference position, both chambers at the mean pressure.
    FollowsPosition,
}

impl DefaultKpneu {
    /// Whether this is the default choice (a bench file leaves it out).
    pub fn is_mid_stroke(&self) -> bool {
        *self == DefaultKpneu::MidStroke
    }

    /// The reference `(Kpneu (N/m), its rate (N/m/s))` at reference position `yd_m` (m) and
    /// velocity `vd_m_s` (m/s), for mean chamber pressure `mean_pa` (Pa absolute) and
    /// polytropic index `k`.
    pub fn at(&self, g: &Geometry, mean_pa: f64, k: f64, yd_m: f64, vd_m_s: f64) -> (f64, f64) {
        let y = match self {
            DefaultKpneu::MidStroke => 0.0,
            DefaultKpneu::FollowsPosition => yd_m,
        };
        let (kd, _) = g.kpneu_range_n_per_m(y, mean_pa, mean_pa, k);
        let rate = match self {
            DefaultKpneu::MidStroke => 0.0,
            DefaultKpneu::FollowsPosition => {
                let (vp, vn) = g.volumes(y);
                let (sp, sn) = (g.area_p_m2, g.area_n_m2);
                k * mean_pa * (sn * sn * sn / (vn * vn) - sp * sp * sp / (vp * vp)) * vd_m_s
            }
        };
        (kd, rate)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_following_reference_is_mid_stroke_at_zero_and_its_rate_is_the_derivative() {
        let b = crate::catalogue::bench("abry16_realistic").expect("bench");
        let g = b.cylinder.geometry().expect("geometry");
        let (pm, k) = (4e5, 1.2);
        let mid = DefaultKpneu::MidStroke.at(&g, pm, k, 0.01, 0.3);
        assert_eq!(DefaultKpneu::FollowsPosition.at(&g, pm, k, 0.0, 0.3).0, mid.0);
        assert_eq!(mid.1, 0.0, "a constant has no rate");
        // the rate is dKpneu/dy * vd: a central difference agrees to 1e-6 relative
        let (y, v, h) = (0.012, 0.3, 1e-6);
        let f = |y| DefaultKpneu::FollowsPosition.at(&g, pm, k, y, v).0;
        let fd = (f(y + h) - f(y - h)) / (2.0 * h) * v;
        let rate = DefaultKpneu::FollowsPosition.at(&g, pm, k, y, v).1;
        assert!((rate - fd).abs() <= 1e-6 * fd.abs(), "{rate} against {fd}");
        assert!(rate > 0.0, "toward +y chamber N shrinks and Kpneu grows on a symmetric cylinder");
        // reachable at every position: inside (14)'s band between atmosphere and supply
        for i in 0..=20 {
            let y = g.half_stroke_m * (i as f64 / 10.0 - 1.0);
            let kd = DefaultKpneu::FollowsPosition.at(&g, pm, k, y, 0.0).0;
            let (lo, hi) = g.kpneu_range_n_per_m(y, 7e5, 1e5, k);
            assert!(kd > lo && kd < hi, "y = {y}: {kd} outside [{lo}, {hi}]");
        }
    }
}
