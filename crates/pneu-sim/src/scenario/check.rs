//! Checks a scenario against a bench before a run. A scenario that does not fit the bench
//! (a force on an imposed-motion bench, a tuning schedule for a controller without one) is
//! always refused. One that asks for more than the actuator can do is refused as
//! [`SimError::Infeasible`], naming the quantity, the value, the side of the limit, the limit
//! and what would make it feasible, unless the caller allows it (saturation studies). The
//! user's own inputs are checked first, then what derives from them:
//! 1. a position reference, an imposed motion or a spring equilibrium at or beyond the stroke
//!    ends (fix: the stroke it needs);
//! 2. an external force beyond the cylinder's force capacity at the bench's supply (fix: the
//!    supply or the effective area that would carry it);
//! 3. a `Kpneu` reference outside the range (14) reachable with chamber pressures in
//!    `[Patm, Psupply]` at the reference position, the bench's default when the scenario sets
//!    none (fix: the band a constant reference must lie in over the whole motion, or, when the
//!    positions visited leave no such band, a reference that follows the position).

use crate::bench::controller::ReferenceKind;
use crate::bench::{Bench, Geometry};
use crate::error::{Bound, SimError, sig4};
use crate::plant::load::LoadKind;
use crate::scenario::Scenario;

/// Time step (s) at which profiles are sampled for the checks (coarser for runs over 1000 s).
const CHECK_STEP_S: f64 = 1e-3;

fn mismatch(m: String) -> SimError {
    SimError::Mismatch(m)
}

/// Each fault of `sc` has a window `0 <= start_s < end_s` (`end_s` may be infinite), and
/// values and a part of this bench to act on as its kind checks them (a stuck valve needs
/// servovalves).
fn check_faults(sc: &Scenario, bench: &Bench) -> Result<(), SimError> {
    for (i, f) in sc.faults.iter().enumerate() {
        let at = |m: String| mismatch(format!("scenario faults[{i}]: {m}"));
        if !(f.start_s >= 0.0 && f.start_s.is_finite() && f.end_s > f.start_s) {
            return Err(at(format!("start_s = {} must be >= 0 and end_s = {} > start_s", f.start_s, f.end_s)));
        }
        f.kind.action().check(bench).map_err(at)?;
    }
    Ok(())
}

/// Checks `sc` against `bench`. Returns notes on scenario parts the bench's controller does
/// not use.
pub fn check(sc: &Scenario, bench: &Bench, g: &Geometry, allow_infeasible: bool) -> Result<Vec<String>, SimError> {
    let mut notes = Vec::new();
    if !(sc.duration_s > 0.0 && sc.duration_s.is_finite()) {
        return Err(mismatch(format!("scenario duration_s = {} must be > 0", sc.duration_s)));
    }
    sc.position.check().map_err(|e| mismatch(format!("scenario [position]: {e}")))?;
    if let Some(m) = &sc.motion {
        m.check().map_err(|e| mismatch(format!("scenario [motion]: {e}")))?;
    }
    let all_finite = sc.tuning.iter().all(|s| s.time_s.is_finite() && s.kcl_n_per_m.is_finite())
        && sc.force.iter().all(|s| s.time_s.is_finite() && s.force_n.is_finite() && s.ramp_s >= 0.0)
        && sc.stiffness.iter().all(|s| s.0.is_finite() && s.1.is_finite())
        && sc
            .spring
            .iter()
            .all(|s| s.time_s.is_finite() && s.stiffness_n_per_m.is_finite() && s.equilibrium_m.is_finite());
    if !all_finite {
        return Err(mismatch(
            "scenario: every time, force, stiffness and tuning value must be finite (ramps >= 0)".into(),
        ));
    }
    let kind = bench.valves.kind();
    let width = kind.column_names().len();
    for (i, w) in sc.open_loop.iter().enumerate() {
        let at = |m: String| mismatch(format!("scenario open_loop[{i}]: {m}"));
        if !(w.start_s >= 0.0 && w.start_s.is_finite() && w.duration_s > 0.0 && w.duration_s.is_finite()) {
            return Err(at(format!("start_s = {} must be >= 0 and duration_s = {} > 0", w.start_s, w.duration_s)));
        }
        // (1 ns of rounding allowed: a window may start where the last one ends)
        if i > 0 && !(w.start_s >= sc.open_loop[i - 1].start_s + sc.open_loop[i - 1].duration_s - 1e-9) {
            return Err(at(format!("starts before open_loop[{}] ends", i - 1)));
        }
        if w.command.len() != width {
            return Err(at(format!(
                "command has {} values; the bench's {} valves take {width} ({})",
                w.command.len(),
                bench.valves.name(),
                kind.column_names().join(", ")
            )));
        }
        let v = [w.command[0], w.command.get(1).copied().unwrap_or(0.0)];
        if kind.from_values(v).is_none() {
            return Err(at(format!(
                "command {:?} is not a {} command (finite values; on/off codes -1, 0 or 1)",
                w.command,
                kind.name()
            )));
        }
    }
    check_faults(sc, bench)?;
    let motor = matches!(bench.load, LoadKind::Motor { .. });
    match (motor, &sc.motion) {
        (true, Some(_)) => {
            return Err(mismatch(
                "the scenario imposes a motion, but the bench's load is a motor (load.kind = \"imposed\" takes it)"
                    .into(),
            ));
        }
        (false, None) => {
            return Err(mismatch("the bench's load is an imposed motion: the scenario needs a [motion]".into()));
        }
        (false, Some(_)) if !sc.force.is_empty() => {
            return Err(mismatch(
                "the scenario has a force schedule, but the bench's piston follows an imposed motion".into(),
            ));
        }
        _ => {}
    }
    let caps = bench.controller.capabilities(&bench.valves);
    let spring_ctl = caps.reference == ReferenceKind::Spring;
    if !sc.tuning.is_empty() && !caps.tuning {
        return Err(mismatch(format!(
            "the scenario has a (Kcl, Bcl) schedule; controller {} has no such tuning",
            bench.controller.name()
        )));
    }
    if !sc.spring.is_empty() && !spring_ctl {
        return Err(mismatch(format!(
            "the scenario has spring commands; controller {} is a position controller",
            bench.controller.name()
        )));
    }
    if spring_ctl && sc.spring.is_empty() {
        notes.push("no spring commands: the valves stay shut".into());
    }
    if !sc.stiffness.is_empty() && !caps.tracks_stiffness {
        // one command for both chambers: one valve drives them in opposition
        let on =
            if bench.valves.kind() == pneu_core::control::CommandKind::Proportional { " on one 5/3 valve" } else { "" };
        notes.push(format!(
            "controller {}{on} does not track the Kpneu reference; it is recorded only",
            bench.controller.name()
        ));
    }
    if allow_infeasible {
        return Ok(notes);
    }
    // the user's own inputs first (where the piston goes, then the load), then the
    // references derived from them
    let times = CheckTimes::new(sc.duration_s);
    check_positions(sc, g, &times)?;
    check_forces(sc, bench, g)?;
    check_stiffness(sc, bench, g, &times)?;
    Ok(notes)
}

/// The times at which profiles are checked: every [`CHECK_STEP_S`], at most 1e6 of them
/// whatever the duration (a day-long run is checked every 0.09 s).
struct CheckTimes {
    step: f64,
    n: usize,
    end: f64,
}

impl CheckTimes {
    fn new(duration_s: f64) -> Self {
        let step = CHECK_STEP_S.max(duration_s / 1e6);
        CheckTimes { step, n: (duration_s / step).ceil().min(1e6) as usize, end: duration_s }
    }
    fn iter(&self) -> impl Iterator<Item = f64> + '_ {
        (0..=self.n).map(|i| (i as f64 * self.step).min(self.end))
    }
}

fn beyond_stroke(quantity: &'static str, y: f64, h: f64, t: f64) -> SimError {
    let (bound, limit) = if y > 0.0 { (Bound::Maximum, h) } else { (Bound::Minimum, -h) };
    SimError::Infeasible {
        quantity,
        unit: "m",
        value: y,
        bound,
        limit,
        time_s: t,
        reason: "the stroke ends are at ±stroke/2".into(),
        fix: format!(
            "Keep |y| below {} m, or use a cylinder with a stroke longer than {} m",
            sig4(h),
            sig4(2.0 * y.abs())
        ),
    }
}

/// The position reference (or the imposed motion) and the spring equilibria stay inside the
/// stroke.
fn check_positions(sc: &Scenario, g: &Geometry, times: &CheckTimes) -> Result<(), SimError> {
    let h = g.half_stroke_m;
    let (what, p) = match &sc.motion {
        Some(m) => ("imposed motion", m),
        None => ("position reference", &sc.position),
    };
    if let Some((t, y)) = times.iter().map(|t| (t, p.at(t).0)).find(|(_, y)| !(y.abs() < h)) {
        return Err(beyond_stroke(what, y, h, t));
    }
    match sc.spring.iter().find(|c| !(c.equilibrium_m.abs() < h)) {
        Some(c) => Err(beyond_stroke("spring equilibrium", c.equilibrium_m, h, c.time_s)),
        None => Ok(()),
    }
}

/// Every external force is within the cylinder's force capacity at the bench's supply.
fn check_forces(sc: &Scenario, bench: &Bench, g: &Geometry) -> Result<(), SimError> {
    let (ps, patm) = (bench.supply.pressure_pa, bench.supply.atmosphere_pa);
    let (up, down) = g.force_capacity_n(ps, patm);
    for s in &sc.force {
        let (cap, area, side) = if s.force_n > 0.0 {
            (up, g.area_p_m2, "P side, (Ps - Patm)*AP")
        } else {
            (down, g.area_n_m2, "N side, (Ps - Patm)*AN")
        };
        if s.force_n.abs() > cap {
            let f = s.force_n.abs();
            return Err(SimError::Infeasible {
                quantity: "external force",
                unit: "N",
                value: s.force_n,
                bound: if s.force_n > 0.0 { Bound::Maximum } else { Bound::Minimum },
                limit: cap.copysign(s.force_n),
                time_s: s.time_s,
                reason: format!("the cylinder's force capacity at {} Pa supply, {side}", sig4(ps)),
                fix: format!(
                    "Carrying it takes a supply above {} Pa absolute, or an effective area above {} m² on that side \
                     (now {})",
                    sig4(patm + f / area),
                    sig4(f / (ps - patm)),
                    sig4(area)
                ),
            });
        }
    }
    Ok(())
}

/// A tracked `Kpneu` reference is reachable by (14) at every position the scenario visits.
fn check_stiffness(sc: &Scenario, bench: &Bench, g: &Geometry, times: &CheckTimes) -> Result<(), SimError> {
    if !bench.controller.tracks_stiffness(&bench.valves) {
        return Ok(());
    }
    let (ps, patm) = (bench.supply.pressure_pa, bench.supply.atmosphere_pa);
    let k = bench.polytropic_index();
    let kd0 = bench.natural_stiffness(g);
    // the band every visited position allows: a constant reference inside it is reachable
    let (mut lo_all, mut hi_all) = (0.0_f64, f64::INFINITY);
    let mut first_bad = None;
    for t in times.iter() {
        let y = sc.position.at(t).0;
        let kd = sc.stiffness_at(t, |y, v| bench.default_stiffness_at(g, y, v)).0;
        let (lo, hi) = g.kpneu_range_n_per_m(y, ps, patm, k);
        (lo_all, hi_all) = (lo_all.max(lo), hi_all.min(hi));
        if first_bad.is_none() && !(kd >= lo && kd <= hi) {
            first_bad = Some((t, y, kd, lo, hi));
        }
    }
    let Some((t, y, kd, lo, hi)) = first_bad else { return Ok(()) };
    let whose = if sc.stiffness.is_empty() {
        format!(
            "The scenario sets no Kpneu reference, so the bench's default ({} N/m, (14) at mid-stroke with both \
             chambers at the mean pressure) applies; `default_kpneu = \"follows_position\"` in the bench makes \
             it follow the reference position, reachable over the whole stroke. ",
            sig4(kd0)
        )
    } else {
        String::new()
    };
    let fix = if lo_all <= hi_all {
        format!(
            "{whose}A [stiffness] reference between {} and {} N/m is reachable over the whole motion",
            sig4(lo_all),
            sig4(hi_all)
        )
    } else {
        format!(
            "{whose}No constant reference is reachable over the whole motion (it needs at least {} N/m at one \
             position and at most {} N/m at another): give a [stiffness] reference that follows the position, \
             inside [{}, {}] N/m at y = {} m",
            sig4(lo_all),
            sig4(hi_all),
            sig4(lo),
            sig4(hi),
            sig4(y)
        )
    };
    Err(SimError::Infeasible {
        quantity: "Kpneu reference",
        unit: "N/m",
        value: kd,
        bound: if kd < lo { Bound::Minimum } else { Bound::Maximum },
        limit: if kd < lo { lo } else { hi },
        time_s: t,
        reason: format!(
            "(14) with both chambers between {} and {} Pa at y = {} m, k = {k}",
            sig4(patm),
            sig4(ps),
            sig4(y)
        ),
        fix,
    })
}
