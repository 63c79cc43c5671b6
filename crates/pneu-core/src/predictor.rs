//! Chamber pressure prediction over a horizon, \[Zheng16\] eq. (20), (27)-(32).
//!
//! Isothermal chamber (20): `dP/dt = R*T*mdot/V - P*Vdot/V`, with `V` and `Vdot` held constant
//! over the horizon, and the valve held in one position:
//! - charging, choked (`P/Ps <= Cr`), (27)-(28): `mdot = Av*Cf*Ps*C*` is constant, so
//!   `P(t) = P0*exp(-a*t) + b*t*phi(a*t)` with `a = Vdot/V`, `b = R*T*mdot/V` and
//!   `phi(z) = (1 - exp(-z))/z` (its `Vdot -> 0` limit, erratum Z5, is `phi(0) = 1`);
//! - exhausting, choked (`Patm/P <= Cr`), (30)-(31): `mdot = -Av*Cf*C* * P`, so
//!   `P(t) = P0*exp(-(R*T*Av*Cf*C* + Vdot)*t/V)`;
//! - unchoked charging (24) and exhausting (26): no closed form; integrated by RK4 with
//!   [`PredictorParams::substeps`] steps;
//! - closed: `P(t) = P0*exp(-a*t)`.
//!
//! A horizon that crosses the choked/unchoked boundary is predicted piecewise (erratum Z6):
//! closed form up to the crossing time, then numerical integration.

use crate::Real;
use crate::error::{ParamError, bounds, greater, plausible, positive};
use crate::flow::{FluxTable, Nozzle, NozzleParams};

/// The position of a chamber's three-position valve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields))]
pub enum ValvePosition {
    /// Centre position: the chamber is closed.
    #[default]
    Closed,
    /// Chamber connected to the supply.
    Supply,
    /// Chamber connected to the exhaust (atmosphere).
    Exhaust,
}

impl ValvePosition {
    /// A signed code for logs: `1` supply, `0` closed, `-1` exhaust.
    pub const fn code(self) -> i8 {
        match self {
            ValvePosition::Closed => 0,
            ValvePosition::Supply => 1,
            ValvePosition::Exhaust => -1,
        }
    }

    /// The position of a log code (the inverse of [`ValvePosition::code`]); `None` for any
    /// other number.
    pub fn from_code(code: f64) -> Option<Self> {
        if code == 0.0 {
            Some(ValvePosition::Closed)
        } else if code == 1.0 {
            Some(ValvePosition::Supply)
        } else if code == -1.0 {
            Some(ValvePosition::Exhaust)
        } else {
            None
        }
    }
}

/// The most RK4 steps one prediction may take (8 are enough for 1e-4 relative accuracy; see
/// the accuracy test).
pub const MAX_SUBSTEPS: u32 = 1000;

/// Parameters of the pressure predictor (SI, pressures absolute).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields))]
pub struct PredictorParams<T> {
    /// Nozzle law of the valve (\[Zheng16\] Table 1 defaults; its temperature is the gas
    /// temperature of the isothermal chamber).
    pub nozzle: NozzleParams<T>,
    /// Valve opening area `Av` (m²). Default 2.5e-6. *Assumption:* not given in \[Zheng16\];
    /// an SMC VQ1300K-class valve has a sonic conductance near 0.5 dm³/(s·bar), about 2 mm²
    /// of effective area `Cf*Av`.
    pub valve_area_m2: T,
    /// Supply pressure `Ps` (Pa absolute). Default 653e3 (\[Zheng16\] Table 1, erratum Z3).
    pub supply_pressure_pa: T,
    /// Exhaust pressure (Pa absolute). Default 101 325.
    pub exhaust_pressure_pa: T,
    /// RK4 steps over an unchoked stretch of the horizon. Default 8 (see the accuracy test).
    pub substeps: u32,
    /// Evaluate the subsonic flow through [`FluxTable`] (the paper's look-up table) instead
    /// of the exact `powf` form. Default `true`: as accurate (5e-6 of the choked flux) and
    /// measured about 4× faster per prediction on x86-64 (`cargo bench -p pneu-benches`).
    pub use_flux_table: bool,
}

impl<T: Real> Default for PredictorParams<T> {
    fn default() -> Self {
        PredictorParams {
            nozzle: NozzleParams::default(),
            valve_area_m2: T::from_f64(2.5e-6),
            supply_pressure_pa: T::from_f64(653e3),
            exhaust_pressure_pa: T::from_f64(101_325.0),
            substeps: 8,
            use_flux_table: true,
        }
    }
}

/// A validated pressure predictor.
///
/// ```
/// use pneu_core::predictor::{Predictor, PredictorParams, ValvePosition};
/// let p = Predictor::new(PredictorParams::<f64>::default()).unwrap();
/// let v = 572e-6 * 0.0362; // chamber a of \[Zheng16\] at mid-stroke
/// let p1 = p.predict(1.01325e5, v, 0.0, ValvePosition::Supply, 0.005);
/// assert!(p1 > 1.5e5 && p1 < 2.0e5); // about 0.6 bar in 5 ms, choked
/// assert_eq!(p.predict(3e5, v, 0.0, ValvePosition::Closed, 0.005), 3e5);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Predictor<T> {
    p: PredictorParams<T>,
    nozzle: Nozzle<T>,
    table: FluxTable<T>,
    rt: T,
    /// `Av*Cf*C*` (m·s): choked mass flow per unit upstream pressure.
    choked_per_pa: T,
}

impl<T: Real> Predictor<T> {
    /// Validates: the nozzle, `Av > 0`, exhaust > 0, supply above exhaust,
    /// `1 <= substeps <= MAX_SUBSTEPS` (a bounded step time).
    pub fn new(p: PredictorParams<T>) -> Result<Self, ParamError> {
        let nozzle = Nozzle::new(p.nozzle)?;
        let av = plausible("valve_area_m2", p.valve_area_m2, bounds::AREA_MAX)?;
        let pe = positive("exhaust_pressure_pa", p.exhaust_pressure_pa)?;
        greater("supply_pressure_pa", p.supply_pressure_pa, pe, "supply above exhaust")?;
        plausible("supply_pressure_pa", p.supply_pressure_pa, bounds::PRESSURE_MAX)?;
        if p.substeps == 0 {
            return Err(ParamError::TooSmall { field: "substeps", value: 0.0, bound: 1.0, inclusive: true, rule: "" });
        }
        if p.substeps > MAX_SUBSTEPS {
            // issue 19 R3: 4294967295 substeps held one predict call for more than 20 s
            return Err(ParamError::TooLarge {
                field: "substeps",
                value: f64::from(p.substeps),
                bound: f64::from(MAX_SUBSTEPS),
                inclusive: true,
                rule: "a bounded prediction time per control period",
            });
        }
        let rt = p.nozzle.gas_constant_j_kg_k * p.nozzle.temperature_k;
        // flux(Pu, 0) is the choked flux Cf*Pu*C*: evaluate at Pu = 1 Pa
        let choked_per_pa = av * nozzle.flux(T::ONE, T::ZERO);
        Ok(Predictor { p, nozzle, table: FluxTable::new(nozzle), rt, choked_per_pa })
    }

    /// The validated parameters.
    #[inline]
    pub fn params(&self) -> &PredictorParams<T> {
        &self.p
    }

    /// Mass flow into the chamber (kg/s) at chamber pressure `p_pa` with the valve at `pos`,
    /// \[Zheng16\] (21)-(26).
    #[inline]
    pub fn mass_flow(&self, p_pa: T, pos: ValvePosition) -> T {
        let av = self.p.valve_area_m2;
        let (ps, pe) = (self.p.supply_pressure_pa, self.p.exhaust_pressure_pa);
        let t = self.p.use_flux_table;
        match pos {
            ValvePosition::Closed => T::ZERO,
            ValvePosition::Supply if t => self.table.mass_flow(av, ps, p_pa),
            ValvePosition::Supply => self.nozzle.mass_flow(av, ps, p_pa),
            ValvePosition::Exhaust if t => -self.table.mass_flow(av, p_pa, pe),
            ValvePosition::Exhaust => -self.nozzle.mass_flow(av, p_pa, pe),
        }
    }

    /// Isothermal pressure rate (20), `R*T*mdot/V - P*Vdot/V` (Pa/s).
    #[inline]
    pub fn pressure_rate(&self, p_pa: T, v_m3: T, vdot_m3_s: T, pos: ValvePosition) -> T {
        (self.rt * self.mass_flow(p_pa, pos) - p_pa * vdot_m3_s) / v_m3
    }

    /// The pressure (Pa) after `horizon_s` from `p0_pa` in a chamber of volume `v_m3` changing
    /// at `vdot_m3_s` (both held constant), with the valve at `pos`. Never panics; a
    /// non-finite or non-positive input returns `p0_pa` unchanged.
    pub fn predict(&self, p0_pa: T, v_m3: T, vdot_m3_s: T, pos: ValvePosition, horizon_s: T) -> T {
        if !(p0_pa > T::ZERO && v_m3 > T::ZERO && horizon_s > T::ZERO && vdot_m3_s.is_finite() && p0_pa.is_finite()) {
            return p0_pa;
        }
        let a = vdot_m3_s / v_m3;
        let cr = self.p.nozzle.critical_ratio;
        let (ps, pe) = (self.p.supply_pressure_pa, self.p.exhaust_pressure_pa);
        match pos {
            ValvePosition::Closed => p0_pa * (-a * horizon_s).exp(),
            ValvePosition::Supply => {
                let p_star = cr * ps; // choked while P <= Cr*Ps
                let b = self.rt * self.choked_per_pa * ps / v_m3;
                let mut t = T::ZERO;
                let mut p = p0_pa;
                if p <= p_star {
                    let reach = crossing_time_affine(p0_pa, a, b, p_star);
                    if reach >= horizon_s {
                        return p0_pa * (-a * horizon_s).exp() + b * horizon_s * phi(a * horizon_s);
                    }
                    t = reach;
                    p = p_star;
                }
                self.integrate(p, v_m3, vdot_m3_s, pos, horizon_s - t)
            }
            ValvePosition::Exhaust => {
                let p_star = pe / cr; // choked while P >= Patm/Cr
                let rate = (self.rt * self.choked_per_pa + vdot_m3_s) / v_m3;
                let mut t = T::ZERO;
                let mut p = p0_pa;
                if p >= p_star {
                    // P(t) = P0*exp(-rate*t) reaches p_star at ln(P0/p_star)/rate
                    let reach = if rate > T::ZERO { (p0_pa / p_star).ln() / rate } else { T::MAX };
                    if reach >= horizon_s {
                        return p0_pa * (-rate * horizon_s).exp();
                    }
                    t = reach;
                    p = p_star;
                }
                self.integrate(p, v_m3, vdot_m3_s, pos, horizon_s - t)
            }
        }
    }

    /// RK4 over `h` in `substeps` steps (the unchoked regimes (24), (26)). The pressure stays
    /// between the exhaust and the supply pressure, which the flow only approaches.
    fn integrate(&self, p0: T, v: T, vdot: T, pos: ValvePosition, h: T) -> T {
        let n = self.p.substeps;
        let dt = h / T::from_f64(n as f64);
        let f = |p: T| self.pressure_rate(p, v, vdot, pos);
        let mut p = p0;
        for _ in 0..n {
            let k1 = f(p);
            let k2 = f(p + T::HALF * dt * k1);
            let k3 = f(p + T::HALF * dt * k2);
            let k4 = f(p + dt * k3);
            p += dt / T::from_f64(6.0) * (k1 + T::TWO * (k2 + k3) + k4);
            p = match pos {
                ValvePosition::Supply if vdot >= T::ZERO => p.min(self.p.supply_pressure_pa),
                ValvePosition::Exhaust if vdot <= T::ZERO => p.max(self.p.exhaust_pressure_pa),
                _ => p,
            };
        }
        p
    }
}

/// `phi(z) = (1 - exp(-z))/z = -expm1(-z)/z`, with `phi(0) = 1`: the `Vdot -> 0` limit of
/// (27) (erratum Z5), accurate for every `z` thanks to `expm1`.
#[inline]
fn phi<T: Real>(z: T) -> T {
    if z == T::ZERO { T::ONE } else { -(-z).exp_m1() / z }
}

/// Time at which `P(t) = P0*exp(-a*t) + b*t*phi(a*t)` (b > 0, increasing while `P < b/a`)
/// reaches `target >= P0`; `T::MAX` if never.
#[inline]
fn crossing_time_affine<T: Real>(p0: T, a: T, b: T, target: T) -> T {
    if a.abs() * (target - p0) < T::from_f64(1e-6) * b {
        // near-linear: P ≈ P0 + (b - a*P0)*t
        let slope = b - a * p0;
        return if slope > T::ZERO { (target - p0) / slope } else { T::MAX };
    }
    // P(t) = Pinf + (P0 - Pinf)*exp(-a*t), Pinf = b/a: exp(-a*t) = 1 + (target - P0)/(P0 - Pinf)
    let pinf = b / a;
    let u = (target - p0) / (p0 - pinf);
    let t = if u > -T::ONE { -u.ln_1p() / a } else { T::MAX };
    if t >= T::ZERO && t.is_finite() { t } else { T::MAX }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phi_is_continuous_through_zero() {
        for &z in &[-1e-9_f64, 1e-9, 1e-4, -0.5, 2.0] {
            let series = 1.0 - z / 2.0 + z * z / 6.0 - z * z * z / 24.0;
            assert!((phi(z) - series).abs() < 1e-2 * z.abs().powi(4) + 1e-15, "z={z}");
        }
        assert_eq!(phi(0.0_f64), 1.0);
        assert!((phi(1e-6_f32) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn bad_parameters_rejected() {
        let mut p = PredictorParams::<f64>::default();
        p.substeps = 0;
        assert_eq!(Predictor::new(p).unwrap_err().field(), "substeps");
        p.substeps = u32::MAX;
        assert_eq!(Predictor::new(p).unwrap_err().field(), "substeps");
        p.substeps = MAX_SUBSTEPS;
        assert!(Predictor::new(p).is_ok());
        let mut p = PredictorParams::<f64>::default();
        p.valve_area_m2 = 0.0;
        assert_eq!(Predictor::new(p).unwrap_err().field(), "valve_area_m2");
    }
}
