//! The design map of a bench: over a grid of `(Kcl, Bcl)`, what the closed loop holds, by two
//! methods that check each other, with the static limits and the measured stiffness error.
//!
//! Per grid point, `Bcl` given as a multiple of the (43) minimum:
//! - **linear**: the spectral radius of the linearised sampled-data loop ([`super::linear`]),
//!   for both readings of dry friction that bracket its describing-function gain;
//! - **simulation**: a probe run on the full nonlinear bench (noise, friction, spool overlap,
//!   flow limits): the loop holds still, an external-force step of `probe_force_n` arrives at
//!   [`PROBE_STEP_S`], and the run continues to `probe_s`. Its [`crate::verdict`] says
//!   settled, settling, limit cycle or diverged; the measured stiffness
//!   `Kclm = ΔF/|Δy|` ((52)-(53), base window before the step, loaded window the last second)
//!   gives `ΔKcl = (Kcl - Kclm)/Kcl` (53);
//! - **static**: the largest external-force step (L5) of [`super::limits`].
//!
//! Per `Bcl` multiple, the boundary is the first unstable `Kcl` above the lowest stable one:
//! for the linear method found by bisection on `ρ = 1` to 0.5 % in `Kcl`, for the simulation by [`SIM_BISECTIONS`]
//! bisections between the first grid point above the lowest settled one that oscillates or
//! diverges and the point before it. (At the low end of the
//! grid a soft loop may hunt by a few noise floors against stick-slip friction; the map shows
//! those points, but they are not the stability boundary.)

use serde::Serialize;

use super::limits::{StaticLimits, static_limits};
use super::linear::{DryFriction, LinearOptions, Linearisation, linearise};
use super::probe::{PROBE_STEP_S, Probe};
use crate::bench::Bench;
use crate::error::SimError;
use crate::verdict::{Verdict, noise_floor_m};

/// The largest scaled fixed-point residual of a linearisation the map reads: above it the
/// Newton search found no rest point, the Jacobian is taken where the loop is not at rest,
/// and its `ρ` says nothing (the map shows NaN and counts the point). Measured: rest points
/// found are at 1e-12 to 1.2e-2 (the \[Abry16\] bench, where the search starts from the bench's
/// own tuning), failed searches at 0.13 to 80 (small new benches without dry friction).
pub const REST_TOLERANCE: f64 = 5e-2;

/// Bisections of the simulated boundary between two grid points: 5 narrow a 26 % grid step
/// to under 1 %.
pub const SIM_BISECTIONS: usize = 5;

/// Most `Kcl` values and most `Bcl` factors of one map (each point is a probe run): a larger
/// grid is refused before any work.
pub const MAX_GRID: usize = 1000;

/// The grid and probe of a design map.
#[derive(Debug, Clone, PartialEq)]
pub struct MapOptions {
    /// `Kcl` values (N/m), increasing.
    pub kcl_n_per_m: Vec<f64>,
    /// `Bcl` as multiples of the (43) minimum (>= 1).
    pub bcl_factors: Vec<f64>,
    /// The probe's external-force step (N).
    pub probe_force_n: f64,
    /// The probe's duration (s), at least 2.5 s after the step.
    pub probe_s: f64,
    /// Threads for the probe runs (`None`: all cores).
    pub threads: Option<usize>,
}

impl Default for MapOptions {
    /// 25 `Kcl` from 3e4 to 8e6 N/m (log-spaced), `Bcl` at 1, 1.5, 2 and 3 times the minimum,
    /// a 200 N probe over 3.5 s.
    fn default() -> Self {
        let n = 25;
        MapOptions {
            kcl_n_per_m: (0..n).map(|i| 3e4 * (8e6_f64 / 3e4).powf(i as f64 / (n - 1) as f64)).collect(),
            bcl_factors: vec![1.0, 1.5, 2.0, 3.0],
            probe_force_n: 200.0,
            probe_s: 3.5,
            threads: None,
        }
    }
}

/// The probe force (N) of a map on `bench` when none is given: [`MapOptions::default`]'s
/// 200 N, at most a quarter of the smaller force capacity, so that a small cylinder is probed
/// inside its force range (the commissioning's probe, [`super::commission`]).
pub fn probe_force_for(bench: &Bench) -> Result<f64, SimError> {
    let g = bench.cylinder.geometry()?;
    let (up, down) = g.force_capacity_n(bench.supply.pressure_pa, bench.supply.atmosphere_pa);
    Ok((0.25 * up.min(down)).min(MapOptions::default().probe_force_n))
}

/// The softest `Kcl` (N/m) worth probing with `force_n` (N): its deflection `F/Kcl` is a
/// quarter of the half stroke. A softer loop is pushed into its end stop, which says nothing
/// of stability.
pub fn softest_kcl(bench: &Bench, force_n: f64) -> Result<f64, SimError> {
    Ok(4.0 * force_n.abs() / bench.cylinder.geometry()?.half_stroke_m)
}

/// How far below its lowest boundary a map's grid must reach (a factor in `Kcl`, 6 dB in
/// gain), so that a tuning with that margin lies on the map: the commissioning keeps its
/// tuning this far inside the boundary ([`super::commission::GAIN_MARGIN`] is this constant).
pub const GRID_REACH: f64 = 2.0;

/// The design map of `bench` with every option it is not given chosen for the bench:
/// `kcl_n_per_m` [`MapOptions::default`]'s grid, `bcl_factors` its factors, `probe_force_n`
/// [`probe_force_for`], `probe_s` 3.5 s.
///
/// The default grid grows downward by itself when the bench's boundary lies near or below
/// its floor: when the lowest boundary of the first `Bcl` row (simulated, or linear above the
/// grid's first point) is less than [`GRID_REACH`] times the grid's first `Kcl`, or no probe of that row settles or
/// creeps, the grid is extended below at its own log spacing, down to [`softest_kcl`] (25
/// points at a time, twice at most), and the map is computed again. A 1 kg cylinder's
/// boundary lies near 5e4 N/m, under the 3e4 N/m floor that suits the 125 kg \[Abry16\] bench
/// times two. A grid the caller gives is used as given. `progress` counts each computation
/// from 0 again.
pub fn design_map_for_bench(
    bench: &Bench,
    kcl_n_per_m: Option<Vec<f64>>,
    bcl_factors: Option<Vec<f64>>,
    probe_force_n: Option<f64>,
    probe_s: Option<f64>,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<DesignMap, SimError> {
    let d = MapOptions::default();
    let grows = kcl_n_per_m.is_none();
    let mut opt = MapOptions {
        kcl_n_per_m: kcl_n_per_m.unwrap_or(d.kcl_n_per_m),
        bcl_factors: bcl_factors.unwrap_or(d.bcl_factors),
        probe_force_n: match probe_force_n {
            Some(f) => f,
            None => probe_force_for(bench)?,
        },
        probe_s: probe_s.unwrap_or(d.probe_s),
        threads: None,
    };
    let mut map = design_map_with_progress(bench, &opt, progress)?;
    if !grows {
        return Ok(map);
    }
    let floor = softest_kcl(bench, opt.probe_force_n)?;
    for _ in 0..2 {
        let k0 = opt.kcl_n_per_m[0];
        let (Some(b), Some(&k1)) = (map.boundaries.first(), opt.kcl_n_per_m.get(1)) else { break };
        let row: Vec<&MapPoint> = map.points.iter().filter(|p| p.bcl_factor == b.bcl_factor).collect();
        let holds = row.iter().any(|p| matches!(p.verdict, Verdict::Settled | Verdict::Settling));
        // a linear reading at the grid's first point found no stable rest point there, and
        // is not used (as in the commissioning)
        let linear = [b.linear_without_dry_friction_kcl, b.linear_small_signal_kcl].map(|k| k.filter(|&k| k > k0));
        let lowest = linear.into_iter().chain([b.simulated_kcl]).flatten().reduce(f64::min);
        let near_floor = lowest.is_some_and(|k| k < GRID_REACH * k0) || !holds;
        if !near_floor || k0 <= floor * (k1 / k0) {
            break;
        }
        let below: Vec<f64> = (1..=25).map(|i| k0 * (k0 / k1).powi(i)).take_while(|&k| k >= floor).collect();
        if below.is_empty() {
            break;
        }
        opt.kcl_n_per_m = below.into_iter().rev().chain(opt.kcl_n_per_m.iter().copied()).collect();
        map = design_map_with_progress(bench, &opt, progress)?;
    }
    Ok(map)
}

/// One `(Kcl, Bcl)` of the map.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MapPoint {
    /// `Kcl` (N/m).
    pub kcl_n_per_m: f64,
    /// `Bcl` (N·s/m).
    pub bcl_n_s_per_m: f64,
    /// `Bcl` over the (43) minimum.
    pub bcl_factor: f64,
    /// `ρ` of the linearised loop without dry friction; NaN where no rest point was found
    /// ([`REST_TOLERANCE`]).
    pub rho_without_dry_friction: f64,
    /// `ρ` with dry friction at its small-signal slope; NaN likewise.
    pub rho_small_signal: f64,
    /// Frequency (Hz) of the least damped mode (without dry friction).
    pub dominant_mode_hz: f64,
    /// The probe run's verdict.
    pub verdict: Verdict,
    /// Oscillation amplitude of the position at the end of the probe (m).
    pub position_amplitude_m: f64,
    /// Fraction of the probe's final samples at a flow limit.
    pub flow_limit_fraction: f64,
    /// Measured `ΔKcl` (%) from the probe; NaN if it did not settle.
    pub dkcl_pct: f64,
    /// (L5): the largest external-force step (N) within the valves' force rate.
    pub max_force_step_n: f64,
}

/// The stability boundary at one `Bcl` multiple: the first unstable `Kcl` (N/m) by each
/// method, `None` if the whole grid holds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Boundary {
    /// `Bcl` over the (43) minimum.
    pub bcl_factor: f64,
    /// Linear, without dry friction (the lower end of the bracket).
    pub linear_without_dry_friction_kcl: Option<f64>,
    /// Linear, dry friction at its small-signal slope (the upper end).
    pub linear_small_signal_kcl: Option<f64>,
    /// The nonlinear probe runs.
    pub simulated_kcl: Option<f64>,
    /// Grid points of this row whose linearisation found no rest point, without dry
    /// friction and with it: a linear column reads none when every point is such.
    pub linear_without_rest_point: [usize; 2],
}

/// A tuning the paper tested on this bench.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TestedPoint {
    /// Where (scenario name).
    pub label: String,
    /// `Kcl` (N/m).
    pub kcl_n_per_m: f64,
    /// `Bcl` (N·s/m).
    pub bcl_n_s_per_m: f64,
}

/// A bench's design map.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DesignMap {
    /// The bench's name.
    pub bench: String,
    /// Its static limits (L2 at mid-stroke and ±40 % of the half stroke).
    pub limits: StaticLimits,
    /// The probe's force step (N).
    pub probe_force_n: f64,
    /// The position amplitude (m) under which a probe counts as settled.
    pub noise_floor_m: f64,
    /// The grid, `Bcl` multiple by `Bcl` multiple, `Kcl` increasing.
    pub points: Vec<MapPoint>,
    /// The boundary per `Bcl` multiple.
    pub boundaries: Vec<Boundary>,
    /// The paper's tested tunings (shipped \[Abry16\] benches only).
    pub tested: Vec<TestedPoint>,
}

/// Computes the design map of `bench` (a controller tuned by `(Kcl, Bcl)`).
pub fn design_map(bench: &Bench, opt: &MapOptions) -> Result<DesignMap, SimError> {
    design_map_with_progress(bench, opt, &|_, _| {})
}

/// [`design_map`], calling `progress(done, total)` from the worker threads as the probe runs
/// finish (`total` counts the grid and the most bisections the boundaries can take; the last
/// call is `(total, total)`). The calls are serialised, so `done` rises by one from call to
/// call whatever the thread count.
pub fn design_map_with_progress(
    bench: &Bench,
    opt: &MapOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<DesignMap, SimError> {
    if opt.kcl_n_per_m.is_empty() || opt.bcl_factors.iter().any(|f| !(*f >= 1.0 && f.is_finite())) {
        return Err(SimError::Mismatch("a design map needs Kcl values and Bcl factors >= 1".into()));
    }
    for (what, n) in [("Kcl values", opt.kcl_n_per_m.len()), ("Bcl factors", opt.bcl_factors.len())] {
        if n > MAX_GRID {
            return Err(SimError::Mismatch(format!("a design map of {n} {what}; at most {MAX_GRID}")));
        }
    }
    let probe_ok = opt.probe_s >= PROBE_STEP_S + 2.5 && opt.probe_force_n.is_finite() && opt.probe_force_n != 0.0;
    if !probe_ok {
        return Err(SimError::Mismatch(format!(
            "the probe needs probe_s >= {} s and a finite, non-zero force",
            PROBE_STEP_S + 2.5
        )));
    }
    let half = bench.cylinder.geometry()?.half_stroke_m;
    let limits = static_limits(bench, &[-0.4 * half, 0.0, 0.4 * half])?;
    let grid: Vec<(f64, f64, f64)> = opt
        .bcl_factors
        .iter()
        .flat_map(|&f| opt.kcl_n_per_m.iter().map(move |&k| (k, f)))
        .map(|(k, f)| (k, f * limits.min_bcl_n_s_per_m(k), f))
        .collect();
    let tunings: Vec<(f64, Option<f64>)> = grid.iter().map(|&(k, b, _)| (k, Some(b))).collect();
    let lin = |df: DryFriction, t: &[(f64, Option<f64>)]| {
        linearise(bench, t, &LinearOptions { dry_friction: df, ..LinearOptions::default() })
    };
    let removed = lin(DryFriction::Removed, &tunings)?;
    let small = lin(DryFriction::SmallSignal, &tunings)?;
    let probe = Probe::new(opt.probe_force_n, opt.probe_s)?;
    let total = grid.len() + opt.bcl_factors.len() * SIM_BISECTIONS;
    // the count and its report under one lock: two workers finishing together would otherwise
    // report 2 before 1
    let done = std::sync::Mutex::new(0usize);
    let tick = || {
        let mut n = done.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        *n += 1;
        progress(*n, total);
    };
    let sims = crate::sweep::sweep(&grid, opt.threads, |&(k, b, _)| {
        let r = probe.run(bench, k, b);
        tick();
        r
    });
    let mut points = Vec::with_capacity(grid.len());
    for (i, (&(k, b, f), s)) in grid.iter().zip(sims).enumerate() {
        let s = s?;
        points.push(MapPoint {
            kcl_n_per_m: k,
            bcl_n_s_per_m: b,
            bcl_factor: f,
            rho_without_dry_friction: at_rest(&removed[i]),
            rho_small_signal: at_rest(&small[i]),
            dominant_mode_hz: dominant_oscillation_hz(&removed[i]),
            verdict: s.verdict,
            position_amplitude_m: s.amplitude_m,
            flow_limit_fraction: s.flow_limit_fraction,
            dkcl_pct: s.dkcl_pct,
            max_force_step_n: limits.max_force_step_n(k, b),
        });
    }
    let mut boundaries = Vec::with_capacity(opt.bcl_factors.len());
    for &f in &opt.bcl_factors {
        let row: Vec<&MapPoint> = points.iter().filter(|p| p.bcl_factor == f).collect();
        let linear = |df: DryFriction, rho: fn(&MapPoint) -> f64| -> Result<Option<f64>, SimError> {
            // the first unstable point above the first stable one: a soft loop at the low end
            // of the grid can have a slow unstable mode (the integrator against the
            // friction's slope) that is not the boundary the map is after
            let Some(first_stable) = row.iter().position(|p| rho(p) < 1.0) else {
                let any_unstable = row.iter().any(|p| rho(p) >= 1.0);
                return Ok(any_unstable.then_some(row[0].kcl_n_per_m));
            };
            let Some(i) = row[first_stable..].iter().position(|p| rho(p) >= 1.0).map(|i| first_stable + i) else {
                return Ok(None);
            };
            let (mut lo, mut hi) = (row[i - 1].kcl_n_per_m, row[i].kcl_n_per_m);
            while hi / lo > 1.005 {
                let mid = (lo * hi).sqrt();
                let b = f * limits.min_bcl_n_s_per_m(mid);
                let l = lin(df, &[(mid, Some(b))])?;
                // a midpoint without a rest point ends the bisection where it stands
                if !at_rest(&l[0]).is_finite() {
                    break;
                }
                if l[0].stable() { lo = mid } else { hi = mid }
            }
            Ok(Some((lo * hi).sqrt()))
        };
        // the upper end: the first point above the first settled one that oscillates or
        // diverges, refined by bisection between it and the point before (a slow creep,
        // "settling", is not instability)
        let unstable = |v: Verdict| matches!(v, Verdict::LimitCycle | Verdict::Diverged);
        // (without a settled point, the first settling one: a small cylinder's loop may creep
        // against stick-slip friction over the whole probe and still be stable)
        let first = row
            .iter()
            .position(|p| p.verdict == Verdict::Settled)
            .or_else(|| row.iter().position(|p| p.verdict == Verdict::Settling));
        let simulated = match first.and_then(|a| row[a..].iter().position(|p| unstable(p.verdict)).map(|i| a + i)) {
            None => None,
            Some(i) => {
                let (mut lo, mut hi) = (row[i - 1].kcl_n_per_m, row[i].kcl_n_per_m);
                for _ in 0..SIM_BISECTIONS {
                    let mid = (lo * hi).sqrt();
                    let p = probe.run(bench, mid, f * limits.min_bcl_n_s_per_m(mid))?;
                    tick();
                    if unstable(p.verdict) { hi = mid } else { lo = mid }
                }
                Some((lo * hi).sqrt())
            }
        };
        boundaries.push(Boundary {
            bcl_factor: f,
            linear_without_dry_friction_kcl: linear(DryFriction::Removed, |p| p.rho_without_dry_friction)?,
            linear_small_signal_kcl: linear(DryFriction::SmallSignal, |p| p.rho_small_signal)?,
            simulated_kcl: simulated,
            linear_without_rest_point: [
                row.iter().filter(|p| p.rho_without_dry_friction.is_nan()).count(),
                row.iter().filter(|p| p.rho_small_signal.is_nan()).count(),
            ],
        });
    }
    progress(total, total);
    Ok(DesignMap {
        bench: bench.name.clone(),
        limits,
        probe_force_n: opt.probe_force_n,
        noise_floor_m: noise_floor_m(bench),
        points,
        boundaries,
        tested: tested_points(bench)?,
    })
}

/// `ρ` of `l`, NaN if its rest point was not found ([`REST_TOLERANCE`]).
fn at_rest(l: &Linearisation) -> f64 {
    if l.fixed_point_residual <= REST_TOLERANCE { l.spectral_radius } else { f64::NAN }
}

/// The frequency (Hz) of the largest oscillatory mode; 0 if every mode is real.
fn dominant_oscillation_hz(l: &Linearisation) -> f64 {
    l.modes.iter().find(|m| m.im.abs() > 0.0).map_or(0.0, |m| m.frequency_hz)
}

/// The tunings of the shipped \[Abry16\] scenarios, for a bench whose name starts `abry16`.
fn tested_points(bench: &Bench) -> Result<Vec<TestedPoint>, SimError> {
    if !bench.name.starts_with("abry16") {
        return Ok(Vec::new());
    }
    let mass = bench.cylinder.moving_mass_kg;
    let mut out = Vec::new();
    for &(name, _) in crate::catalogue::SCENARIOS {
        if !name.starts_with("abry16") {
            continue;
        }
        let sc = crate::catalogue::scenario(name)?;
        for t in &sc.tuning {
            let b = t.bcl_n_s_per_m.unwrap_or_else(|| pneu_core::control::min_damping(mass, t.kcl_n_per_m));
            let p = TestedPoint { label: name.to_string(), kcl_n_per_m: t.kcl_n_per_m, bcl_n_s_per_m: b };
            if !out.contains(&p) {
                out.push(p);
            }
        }
    }
    Ok(out)
}
