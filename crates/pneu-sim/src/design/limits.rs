//! The static limits of a bench: what its cylinder, supply and valves allow whatever the
//! controller does (\[Abry16\] Sec. VIII's first two limits).
//!
//! With the pneumatic force `F = pP*AP - pN*AN - Patm*(AP - AN)` and both chamber pressures in
//! `[Patm, Ps]`:
//! - (L1) **force capacity**: `(Ps - Patm)*AP` toward +y, `(Ps - Patm)*AN` toward -y, at
//!   every position (the areas do not change with it);
//! - (L2) **reachable Kpneu** at each position: \[Abry16\] (14) generalised to unequal areas,
//!   `Kpneu = k*(AP²*pP/VP(y) + AN²*pN/VN(y))`, from both chambers at `Patm` to both at `Ps`;
//! - (L3) **minimum Bcl** for each Kcl, (43): `Bcl >= 2*sqrt(M*(Kcl - M))`;
//! - (L4) **force rate**: at rest, (2)-(3) give `dpX/dt = k*r*T*qX/VX`, so the fastest force
//!   change toward +y fills P and exhausts N at the valves' largest flows,
//!   `dF/dt = k*r*T*(AP*qfill_P/VP + AN*qexh_N/VN)`, and toward -y the reverse. The largest
//!   flow is the smaller of the valve's (full travel, at the rest pressures) and the
//!   controller's own flow limit;
//! - (L5) **largest external-force step** the loop can answer without reaching that rate:
//!   the closed loop answers a step `ΔF` as `M*a + Bcl*v + Kcl*y = -ΔF` ((44) with the
//!   force tracked), which asks the cylinder for `dFp/dt = -(Kcl*v + (Bcl - b)*a)`. Its peak
//!   per newton of step, `g(Kcl, Bcl)`, is found on the step response; `ΔFmax = rate/g`.

use pneu_core::control::min_damping;
use serde::Serialize;

use crate::bench::Bench;
use crate::error::SimError;
use crate::integrate::{System, rk4_step};

/// (L2) at one position.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StiffnessRange {
    /// Position (m).
    pub position_m: f64,
    /// Kpneu (N/m) with both chambers at the atmosphere.
    pub min_n_per_m: f64,
    /// Kpneu (N/m) with both chambers at the supply.
    pub max_n_per_m: f64,
}

/// The static limits of a bench.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StaticLimits {
    /// (L1) `[toward +y, toward -y]` (N, both positive).
    pub force_capacity_n: [f64; 2],
    /// (L2) at the positions asked for.
    pub kpneu: Vec<StiffnessRange>,
    /// The rest point the rates are taken at: `[pP, pN]` (Pa).
    pub rest_pressure_pa: [f64; 2],
    /// The largest flows (kg/s) at the rest point, `[(fill P, exhaust P), (fill N, exhaust
    /// N)]`, after the controller's limit.
    pub max_flow_kg_s: [(f64, f64); 2],
    /// (L4) `[toward +y, toward -y]` (N/s, both positive).
    pub max_force_rate_n_s: [f64; 2],
    /// Moving mass (kg).
    pub mass_kg: f64,
    /// Viscous friction (N·s/m).
    pub viscous_n_s_per_m: f64,
}

impl StaticLimits {
    /// (L3): the (43) minimum `Bcl` (N·s/m) for `kcl_n_per_m`.
    pub fn min_bcl_n_s_per_m(&self, kcl_n_per_m: f64) -> f64 {
        min_damping(self.mass_kg, kcl_n_per_m)
    }

    /// (L5): the largest external-force step (N) the loop tuned at `(Kcl, Bcl)` can answer
    /// without asking for more than the slower of the two (L4) rates.
    pub fn max_force_step_n(&self, kcl_n_per_m: f64, bcl_n_s_per_m: f64) -> f64 {
        let g = force_rate_per_newton(self.mass_kg, self.viscous_n_s_per_m, kcl_n_per_m, bcl_n_s_per_m);
        self.max_force_rate_n_s[0].min(self.max_force_rate_n_s[1]) / g
    }
}

/// The static limits of `bench`'s cylinder, supply and valves (its controller only for its
/// flow limit), with (L2) at `positions_m` and (L4) at the rest point (mid-stroke, the
/// bench's initial pressures).
pub fn static_limits(bench: &Bench, positions_m: &[f64]) -> Result<StaticLimits, SimError> {
    // the cylinder, supply and valves alone: any controller (or none yet) may go with them
    let g = &bench.cylinder.geometry()?;
    let s = bench.supply();
    pneu_core::check::greater("pressure_pa", s.pressure_pa, s.atmosphere_pa, "")
        .map_err(crate::error::within("supply"))?;
    let k = bench.polytropic_index();
    let (ps, pa) = (s.pressure_pa, s.atmosphere_pa);
    let mut kpneu = Vec::with_capacity(positions_m.len());
    for &y in positions_m {
        if !(y.abs() < g.half_stroke_m) {
            return Err(SimError::Mismatch(format!(
                "position {y} m is outside the stroke (half stroke {} m)",
                g.half_stroke_m
            )));
        }
        let (lo, _) = g.kpneu_range_n_per_m(y, pa, pa, k);
        let (_, hi) = g.kpneu_range_n_per_m(y, ps, ps, k);
        kpneu.push(StiffnessRange { position_m: y, min_n_per_m: lo, max_n_per_m: hi });
    }
    let rest = bench.initial_pressures();
    let valves = bench.valves.build(&s).map_err(crate::error::within("valves"))?;
    let cap = bench.controller.unit().max_flow_kg_s();
    let lim = |q: f64| q.min(cap);
    let [(fp, ep), (fn_, en)] = valves.max_flows(rest, s.temperature_k);
    let max_flow = [(lim(fp), lim(ep)), (lim(fn_), lim(en))];
    let (vp, vn) = g.volumes(0.0);
    let krt = k * s.gas_constant_j_kg_k * s.temperature_k;
    let up = krt * (g.area_p_m2 * max_flow[0].0 / vp + g.area_n_m2 * max_flow[1].1 / vn);
    let down = krt * (g.area_p_m2 * max_flow[0].1 / vp + g.area_n_m2 * max_flow[1].0 / vn);
    let (cu, cd) = g.force_capacity_n(ps, pa);
    Ok(StaticLimits {
        force_capacity_n: [cu, cd],
        kpneu,
        rest_pressure_pa: rest,
        max_flow_kg_s: max_flow,
        max_force_rate_n_s: [up, down],
        mass_kg: bench.cylinder.moving_mass_kg,
        viscous_n_s_per_m: bench.friction.viscous_n_s_per_m(),
    })
}

/// (L5)'s `g`: the peak of `|dFp/dt|` (1/s) per newton of an external-force step, on the
/// closed loop `M*a + Bcl*v + Kcl*y = -1`, `dFp/dt = -(Kcl*v + (Bcl - b)*a)`. The response
/// is integrated by RK4 at `1e-3/ωn` over `30/ωn` (`ωn = sqrt(Kcl/M)`), which resolves the
/// peak to better than 1e-6 (the rate is smooth and its peak is at `t = 0+` or one extremum).
pub fn force_rate_per_newton(mass_kg: f64, viscous_n_s_per_m: f64, kcl_n_per_m: f64, bcl_n_s_per_m: f64) -> f64 {
    let l = ClosedLoop { m: mass_kg, k: kcl_n_per_m, c: bcl_n_s_per_m };
    let h = 1e-3 / (kcl_n_per_m / mass_kg).sqrt();
    let rate = |x: &[f64; 2]| (l.k * x[1] + (l.c - viscous_n_s_per_m) * l.acceleration(x)).abs();
    let mut x = [0.0_f64; 2];
    let mut peak = rate(&x);
    for i in 0..30_000 {
        rk4_step(&l, f64::from(i) * h, &mut x, h);
        peak = peak.max(rate(&x));
    }
    peak
}

/// The closed loop's answer to a unit external-force step, `M*a + Bcl*v + Kcl*y = -1`, as a
/// system `[y, v]` for the simulator's RK4.
struct ClosedLoop {
    m: f64,
    k: f64,
    c: f64,
}

impl ClosedLoop {
    fn acceleration(&self, x: &[f64; 2]) -> f64 {
        (-1.0 - self.c * x[1] - self.k * x[0]) / self.m
    }
}

impl System<2> for ClosedLoop {
    fn derivatives(&self, _t_s: f64, x: &[f64; 2], dx: &mut [f64; 2]) {
        *dx = [x[1], self.acceleration(x)];
    }
}
