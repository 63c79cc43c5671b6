//! `pneu tune BENCH`: for a specification (a `Kcl` range, the force steps the loop must
//! take, the overshoot allowed), the `Bcl` to use at each `Kcl`, verified on the bench, and
//! where nothing meets the specification, the limit that binds, how far off it is, and what
//! would move it, with numbers.
//!
//! Per `Kcl` of the range, `Bcl` is searched over [`BCL_FACTORS`] times the (43) minimum,
//! smallest first; a `Bcl` meets the specification when the verification run of
//! [`super::commission`] (a 12 s run with the force step, measured in a window) settles,
//! measures `|ΔKcl|` within 5 % (53) and overshoots by at most the allowed. Where none does,
//! the limits are checked in the order a designer would change them:
//! 1. **force capacity**: the step exceeds what the supply can push on the piston area;
//! 2. **valve flow** (L5): the step exceeds what the valves' largest flows let the tuned loop
//!    answer at rest ([`super::limits`]); the valve's orifice areas that would;
//! 3. **dynamics**: the same verification on a changed bench, each change alone: the
//!    sample rate doubled, the spool overlap (dead band) removed, the dry friction divided by
//!    three, the spool bandwidth doubled, and on a bench with tubes the valves moved to the
//!    cylinder (no tube). The changes that make it pass are named; when none does, the ones
//!    tried are listed. When the valves at the cylinder pass, the longest tube that still does
//!    is bisected (to 2 cm or 5 %) and named first.

use serde::Serialize;

use super::commission::{DKCL_PCT, verify};
use super::limits::static_limits;
use crate::bench::{Bench, ControllerSpec};
use crate::error::SimError;
use crate::plant::valves::ValveSpec;
use crate::verdict::Verdict;

/// The `Bcl` multiples of the (43) minimum searched, smallest first.
pub const BCL_FACTORS: [f64; 5] = [1.0, 1.25, 1.5, 2.0, 3.0];

/// What the user asks of the loop.
#[derive(Debug, Clone, PartialEq)]
pub struct TuneSpec {
    /// The `Kcl` values (N/m), increasing.
    pub kcl_n_per_m: Vec<f64>,
    /// The external-force step the loop must take (N).
    pub force_n: f64,
    /// The overshoot allowed (%).
    pub overshoot_pct: f64,
}

/// One `Kcl` of the recommendation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TuneRow {
    /// `Kcl` (N/m).
    pub kcl_n_per_m: f64,
    /// The recommended `Bcl` (N·s/m), `None` if no searched `Bcl` meets the specification.
    pub bcl_n_s_per_m: Option<f64>,
    /// It as a multiple of the (43) minimum.
    pub bcl_factor: Option<f64>,
    /// The verification's verdict, `ΔKcl` (%) and overshoot (%) at the recommended `Bcl`, or
    /// at the `Bcl` that came closest.
    pub verdict: Verdict,
    /// `ΔKcl` (%).
    pub dkcl_pct: f64,
    /// Overshoot (%).
    pub overshoot_pct: f64,
    /// The limit that binds where nothing meets the specification, in words with numbers:
    /// how far off, and what would move it. Empty when met.
    pub binding: String,
}

fn meets(r: &(Verdict, f64, f64), spec: &TuneSpec) -> bool {
    r.0 == Verdict::Settled && r.1.abs() <= DKCL_PCT && r.2 <= spec.overshoot_pct
}

/// How far `r` is from the specification, in words.
fn shortfall(r: &(Verdict, f64, f64), spec: &TuneSpec) -> String {
    if r.0 != Verdict::Settled {
        return format!("the loop does not settle ({})", r.0.name());
    }
    let mut v = Vec::new();
    if r.1.abs() > DKCL_PCT {
        v.push(format!("|dKcl| = {:.1} % against {DKCL_PCT} %", r.1.abs()));
    }
    if r.2 > spec.overshoot_pct {
        v.push(format!("overshoot {:.0} % against {:.0} %", r.2, spec.overshoot_pct));
    }
    v.join(", ")
}

/// The recommendation for `spec` on `bench` (a `(Kcl, Bcl)`-tuned controller).
pub fn tune(bench: &Bench, spec: &TuneSpec) -> Result<Vec<TuneRow>, SimError> {
    if !bench.controller.capabilities(&bench.valves).tuning {
        return Err(SimError::Mismatch("pneu tune needs a controller tuned by (Kcl, Bcl)".into()));
    }
    let ok = spec.force_n.is_finite()
        && spec.force_n != 0.0
        && spec.overshoot_pct >= 0.0
        && !spec.kcl_n_per_m.is_empty()
        && spec.kcl_n_per_m.iter().all(|k| k.is_finite() && *k > bench.cylinder.moving_mass_kg);
    if !ok {
        return Err(SimError::Mismatch(
            "pneu tune needs Kcl values above the moving mass (N/m), a finite non-zero force (N) and an overshoot \
             >= 0 %"
                .into(),
        ));
    }
    let limits = static_limits(bench, &[0.0])?;
    let [up, down] = limits.force_capacity_n;
    let cap = if spec.force_n > 0.0 { up } else { down };
    let f = spec.force_n.abs();
    let variants = variants(bench);
    crate::sweep::sweep(&spec.kcl_n_per_m, None, |&k| {
        let min = limits.min_bcl_n_s_per_m(k);
        let mut best: Option<(f64, (Verdict, f64, f64))> = None;
        for &fac in &BCL_FACTORS {
            let r = verify(bench, spec.force_n, k, fac * min)?;
            if meets(&r, spec) {
                return Ok(TuneRow {
                    kcl_n_per_m: k,
                    bcl_n_s_per_m: Some(fac * min),
                    bcl_factor: Some(fac),
                    verdict: r.0,
                    dkcl_pct: r.1,
                    overshoot_pct: r.2,
                    binding: String::new(),
                });
            }
            let score = |x: &(Verdict, f64, f64)| (x.0 != Verdict::Settled, x.2);
            if best.as_ref().is_none_or(|(_, b)| score(&r).partial_cmp(&score(b)) == Some(std::cmp::Ordering::Less)) {
                best = Some((fac, r));
            }
        }
        let (fac, r) = best.unwrap_or((1.0, (Verdict::Diverged, f64::NAN, f64::NAN)));
        let step = limits.max_force_step_n(k, fac * min);
        let binding = if f > cap {
            format!(
                "force capacity: the {f:.0} N step is {:.0} % above the {cap:.0} N the supply pushes on the piston; a \
                 supply of {} Pa absolute or an area {:.0} % larger would carry it",
                100.0 * (f / cap - 1.0),
                crate::error::sig4(
                    bench.supply.atmosphere_pa + f / cap * (bench.supply.pressure_pa - bench.supply.atmosphere_pa)
                ),
                100.0 * (f / cap - 1.0)
            )
        } else if f > step {
            let scale = f / step;
            // the larger valve, tried: the controller's flow table follows the plant's valve
            let mut bigger = bench.clone();
            let mut check = String::new();
            let mut field = String::new();
            if let ValveSpec::Servovalves(s) = &mut bigger.valves {
                let (name, v) = s.scale_flow(scale);
                let now = bench_rating(&bench.valves);
                field = format!(" ({name} >= {v:.3e}, now {now:.3e})");
                let rv = verify(&bigger, spec.force_n, k, fac * min)?;
                check = if meets(&rv, spec) {
                    "; verified on the bench with them".into()
                } else {
                    format!("; with them alone the run still misses ({})", shortfall(&rv, spec))
                };
            }
            format!(
                "valve flow: the {f:.0} N step needs {:.0} % more force rate than the valves give this loop at rest \
                 ({step:.0} N); a valve class of {:.0} % larger orifices{} would answer it{check}",
                100.0 * (scale - 1.0),
                100.0 * (scale - 1.0),
                field
            )
        } else {
            let mut fixes = Vec::new();
            for (what, b) in &variants {
                let rv = verify(b, spec.force_n, k, fac * min)?;
                if meets(&rv, spec) {
                    fixes.push(what.clone());
                }
            }
            if let Some(t) = bench.tubes.filter(|t| t.present() && fixes.iter().any(|f| f.starts_with(AT_CYLINDER))) {
                // the valves at the cylinder pass and the bench's tube does not: bisect between
                let (mut lo, mut hi) = (0.0, t.length_m);
                while hi - lo > 0.02f64.max(0.05 * lo) {
                    let mid = 0.5 * (lo + hi);
                    let rv = verify(&with_tube_length(bench, mid), spec.force_n, k, fac * min)?;
                    if meets(&rv, spec) { lo = mid } else { hi = mid }
                }
                if lo > 0.0 {
                    fixes.insert(0, format!("tubes of at most {lo:.2} m"));
                }
            }
            format!(
                "dynamics: at Bcl = {fac} x the minimum, {}; {}",
                shortfall(&r, spec),
                if fixes.is_empty() {
                    let tried: Vec<&str> = variants.iter().map(|(what, _)| what.as_str()).collect();
                    format!("none of {} alone meets it: lower Kcl", tried.join(", "))
                } else {
                    format!("it is met with {}", fixes.join(", or "))
                }
            )
        };
        Ok(TuneRow {
            kcl_n_per_m: k,
            bcl_n_s_per_m: None,
            bcl_factor: None,
            verdict: r.0,
            dkcl_pct: r.1,
            overshoot_pct: r.2,
            binding,
        })
    })
    .into_iter()
    .collect()
}

/// The value of the flow rating a larger servovalve would scale (NaN for other valves).
fn bench_rating(v: &ValveSpec) -> f64 {
    match v {
        ValveSpec::Servovalves(s) => {
            let mut same = *s;
            same.scale_flow(1.0).1
        }
        _ => f64::NAN,
    }
}

/// The changed benches of the dynamics diagnosis, each with its description.
fn variants(bench: &Bench) -> Vec<(String, Bench)> {
    let mut out = Vec::new();
    if let ControllerSpec::Backstepping(s) = &bench.controller {
        let mut b = bench.clone();
        if let ControllerSpec::Backstepping(t) = &mut b.controller {
            t.sample_period_s = 0.5 * s.sample_period_s;
        }
        out.push((
            format!("a sample rate of {:.0} Hz (now {:.0})", 2.0 / s.sample_period_s, 1.0 / s.sample_period_s),
            b,
        ));
    }
    if let ValveSpec::Servovalves(s) = &bench.valves {
        if s.overlap > 0.0 {
            let mut b = bench.clone();
            if let ValveSpec::Servovalves(t) = &mut b.valves {
                t.overlap = 0.0;
            }
            out.push((format!("no spool overlap (dead band; now {:.0} %)", 100.0 * s.overlap), b));
        }
        let mut b = bench.clone();
        if let ValveSpec::Servovalves(t) = &mut b.valves {
            t.natural_frequency_hz = 2.0 * s.natural_frequency_hz;
        }
        out.push((
            format!("a spool bandwidth of {:.0} Hz (now {:.0})", 2.0 * s.natural_frequency_hz, s.natural_frequency_hz),
            b,
        ));
    }
    let mut b = bench.clone();
    b.friction = b.friction.with_dry_divided_by(3.0);
    out.push(("a third of the dry friction".to_string(), b));
    if let Some(t) = bench.tubes.filter(|t| t.present()) {
        out.push((format!("{AT_CYLINDER} (no tube; now {} m)", t.length_m), with_tube_length(bench, 0.0)));
    }
    out
}

/// How the no-tube change is named.
const AT_CYLINDER: &str = "the valves at the cylinder";

/// `bench` with its tubes `length_m` long (0: none), the plant step following their modes.
fn with_tube_length(bench: &Bench, length_m: f64) -> Bench {
    let mut b = bench.clone();
    b.tubes = b.tubes.map(|t| crate::plant::tube::TubeSpec { length_m, ..t });
    b.plant_step_s = crate::bench::stability::PlantStep::Auto;
    b
}
