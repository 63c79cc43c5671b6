//! The \[Zheng16\] spring's reach: which stiffness `K` and equilibrium `xe` a cylinder on a
//! supply can realise with closed chambers, and the smallest stiffness change one valve pulse
//! makes.
//!
//! - (R1) At an equilibrium `xe` the closed-chamber force (1) vanishes:
//!   `pa*Aa - pb*Ab - Patm*(Aa - Ab) = 0`, so `pb` follows `pa` (affinely, increasing). With
//!   both pressures in `[Patm, Ps]` (a chamber cannot be filled above the supply nor drained
//!   below the atmosphere), `pa` runs over an interval, and the stiffness (11),
//!   `K = ma*R*T/la² + mb*R*T/lb²` with `m = p*A*l/(R*T)`, i.e. `K = pa*Aa/la + pb*Ab/lb`,
//!   increases with it: `K` runs from `Kmin(xe)` to `Kmax(xe)`. The masses are those of the
//!   inverse (16)-(19) at that `(K, xe)`.
//! - (R2) A pulse of command length `Tc` on a valve that opens and closes through the same
//!   first-order lag after its dead time passes `∫a dt = A*Tc`, so it moves
//!   `Δm = q(p)*Tc` (q the valve's full-open flow at the chamber pressure). The shortest
//!   reliable pulse is the switching delay plus the opening time, and it changes the
//!   stiffness (11) by `ΔK = R*T*Δm/l²`.

use pneu_core::spring::Spring;
use serde::Serialize;

use crate::bench::Bench;
use crate::error::SimError;
use crate::plant::valves::ValveSpec;

/// (R1) at one equilibrium.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SpringReach {
    /// Equilibrium `xe` (m).
    pub equilibrium_m: f64,
    /// Smallest stiffness (N/m).
    pub min_n_per_m: f64,
    /// Largest stiffness (N/m).
    pub max_n_per_m: f64,
    /// The masses `(ma, mb)` (kg) at the largest stiffness.
    pub max_masses_kg: (f64, f64),
}

/// (R2) for one chamber.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PulseStep {
    /// Mass into the chamber by one shortest fill pulse (kg).
    pub fill_kg: f64,
    /// Mass out by one shortest exhaust pulse (kg).
    pub exhaust_kg: f64,
    /// The stiffness change (N/m) of one fill pulse.
    pub fill_dk_n_per_m: f64,
    /// The stiffness change (N/m) of one exhaust pulse (negative).
    pub exhaust_dk_n_per_m: f64,
}

/// The spring region of a bench.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpringRegion {
    /// The bench's name.
    pub bench: String,
    /// (R1) over the stroke.
    pub reach: Vec<SpringReach>,
    /// The shortest reliable pulse (s): switching delay plus opening time; `None` for valves
    /// other than on/off.
    pub min_pulse_s: Option<f64>,
    /// The pressures (Pa) (R2) is taken at: mid-stroke, mid-range.
    pub at_pressure_pa: [f64; 2],
    /// (R2) for chambers a and b; `None` without on/off valves.
    pub pulse: Option<[PulseStep; 2]>,
}

/// The spring region of `bench`'s cylinder on its supply at `n` equilibria across the stroke
/// (within 90 % of the half stroke), and its valves' pulse step.
pub fn spring_region(bench: &Bench, n: usize) -> Result<SpringRegion, SimError> {
    let g = bench.cylinder.geometry()?;
    let spring = Spring::new(bench.spring_model(&g)).map_err(crate::error::within("cylinder"))?;
    let p = *spring.params();
    let (ps, patm) = (p.supply_pressure_pa, p.atmospheric_pressure_pa);
    // pb(pa) for a zero force, from the force (1) itself (affine in pb)
    let pb_of = |pa: f64| {
        let f0 = spring.force(pa, 0.0);
        let slope = spring.force(pa, 1.0) - f0;
        -f0 / slope
    };
    // and pa(pb) likewise
    let pa_of = |pb: f64| {
        let f0 = spring.force(0.0, pb);
        let slope = spring.force(1.0, pb) - f0;
        -f0 / slope
    };
    let lo = patm.max(pa_of(patm));
    let hi = ps.min(pa_of(ps));
    if !(lo <= hi) {
        return Err(SimError::Mismatch(format!(
            "no closed-chamber equilibrium with both pressures in [{patm}, {ps}] Pa on this cylinder"
        )));
    }
    let half = 0.9 * 0.5 * p.stroke_m;
    let n = n.max(2);
    let mut reach = Vec::with_capacity(n);
    for i in 0..n {
        let xe = -half + 2.0 * half * i as f64 / (n - 1) as f64;
        let k = |pa: f64| {
            let m = spring.masses(pa, pb_of(pa), xe);
            (spring.stiffness(m, xe), m)
        };
        let (kmin, _) = k(lo);
        let (kmax, m) = k(hi);
        reach.push(SpringReach {
            equilibrium_m: xe,
            min_n_per_m: kmin,
            max_n_per_m: kmax,
            max_masses_kg: (m.mass_a_kg, m.mass_b_kg),
        });
    }
    let pa0 = 0.5 * (lo + hi);
    let at = [pa0, pb_of(pa0)];
    let (min_pulse_s, pulse) = match bench.valves {
        ValveSpec::OnOff(v) => {
            let tc = v.delay_s + v.opening_time_s;
            let valves = bench.valves.build(&bench.supply()).map_err(crate::error::within("valves"))?;
            let q = valves.max_flows(at, bench.supply.temperature_k);
            let (la, lb) = spring.lengths(0.0);
            let rt = spring.rt();
            let step = |(fill, exhaust): (f64, f64), l: f64| PulseStep {
                fill_kg: fill * tc,
                exhaust_kg: exhaust * tc,
                fill_dk_n_per_m: rt * fill * tc / (l * l),
                exhaust_dk_n_per_m: -rt * exhaust * tc / (l * l),
            };
            (Some(tc), Some([step(q[0], la), step(q[1], lb)]))
        }
        _ => (None, None),
    };
    Ok(SpringRegion { bench: bench.name.clone(), reach, min_pulse_s, at_pressure_pa: at, pulse })
}
