//! Checks a scenario against a bench before a run. A scenario that does not fit the bench
//! (a force on an imposed-motion bench, a tuning schedule for a controller without one) is
//! always refused. One that asks for more than the actuator can do is refused as
//! [`SimError::Infeasible`], naming the quantity, the value and the limit, unless the caller
//! allows it (saturation studies):
//! - an external force beyond the cylinder's force capacity at the bench's supply;
//! - a `Kpneu` reference outside the range (14) reachable with chamber pressures in
//!   `[Patm, Psupply]` at the reference position;
//! - a position reference or an imposed motion at or beyond the stroke ends.

use crate::bench::controller::ReferenceKind;
use crate::bench::{Bench, Geometry};
use crate::error::SimError;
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
    let (ps, patm) = (bench.supply.pressure_pa, bench.supply.atmosphere_pa);
    let (up, down) = g.force_capacity_n(ps, patm);
    for s in &sc.force {
        let (cap, dir) =
            if s.force_n > 0.0 { (up, "P side, (Ps - Patm)*AP") } else { (down, "N side, (Ps - Patm)*AN") };
        if s.force_n.abs() > cap {
            return Err(SimError::Infeasible {
                quantity: "external force",
                value: s.force_n,
                limit: cap,
                time_s: s.time_s,
                reason: format!("the cylinder's force capacity at {ps} Pa supply, {dir}"),
            });
        }
    }
    let h = g.half_stroke_m;
    let k = bench.polytropic_index();
    let kd0 = bench.natural_stiffness(g);
    // at most 1e6 checks, whatever the duration (a day-long run is checked every 0.09 s)
    let step = CHECK_STEP_S.max(sc.duration_s / 1e6);
    let n = (sc.duration_s / step).ceil().min(1e6) as usize;
    for i in 0..=n {
        let t = (i as f64 * step).min(sc.duration_s);
        let profiles = [Some(("position reference", &sc.position)), sc.motion.as_ref().map(|m| ("imposed motion", m))];
        for (what, p) in profiles.into_iter().flatten() {
            if what == "position reference" && sc.motion.is_some() {
                continue;
            }
            let y = p.at(t).0;
            if !(y.abs() < h) {
                return Err(SimError::Infeasible {
                    quantity: what,
                    value: y,
                    limit: h,
                    time_s: t,
                    reason: "the stroke ends are at ±stroke/2".into(),
                });
            }
        }
        if bench.controller.tracks_stiffness(&bench.valves) {
            let y = sc.position.at(t).0;
            let kd = sc.stiffness_at(t, kd0).0;
            let (lo, hi) = g.kpneu_range_n_per_m(y, ps, patm, k);
            if kd < lo || kd > hi {
                return Err(SimError::Infeasible {
                    quantity: "Kpneu reference",
                    value: kd,
                    limit: if kd < lo { lo } else { hi },
                    time_s: t,
                    reason: format!("(14) with both chambers between {patm} and {ps} Pa at y = {y} m, k = {k}"),
                });
            }
        }
    }
    for c in &sc.spring {
        if !(c.equilibrium_m.abs() < h) {
            return Err(SimError::Infeasible {
                quantity: "spring equilibrium",
                value: c.equilibrium_m,
                limit: h,
                time_s: c.time_s,
                reason: "the stroke ends are at ±stroke/2".into(),
            });
        }
    }
    Ok(notes)
}
