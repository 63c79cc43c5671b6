//! Excitation design: a scenario that makes a log informative for the chosen parameter
//! groups, in the bench's own scenario format, so that it runs on the simulated bench and,
//! through the user's own runner, on the hardware (`pneu identify plan`).
//!
//! The parts, each only where a chosen group needs it:
//! - **valve steps at several pressures** (`valve`, `leakage`, `nozzle`, `switching`,
//!   `dead_volumes`, `thermal`, `tube`): the controller first holds the piston at a low, a middle and
//!   a high mean pressure (the `Kpneu` reference of a stiffness-tracking controller), then an
//!   open-loop window sends a short opposed pulse (P filling and N exhausting, then the
//!   reverse) and centres the valves; the closed chambers then ring on their air spring;
//! - **slow and fast moves** (`friction`): minimum-jerk moves whose peak speeds run from
//!   about the Stribeck velocity to a hundred times it, both ways;
//! - **closed-valve compression** (`thermal`, `dead_volumes`, motor benches): the valves
//!   are centred in open loop and the load force steps up and down, compressing one chamber
//!   and expanding the other.
//!
//! On an imposed-motion bench (on/off valves moved by hand), the motion holds for the valve
//! pulses and then reciprocates with the valves closed.

use crate::bench::Bench;
use crate::error::SimError;
use crate::scenario::{ForceStep, Move, OpenLoop, PositionProfile, Scenario};

/// The command of a pulse that fills P and exhausts N at a fraction `u` of full opening
/// (negative: the reverse), and the centred command, for the bench's valves.
fn pulse_and_centre(bench: &Bench, u: f64) -> Result<(Vec<f64>, Vec<f64>), SimError> {
    bench
        .valves
        .unit()
        .pulse(u)
        .ok_or_else(|| SimError::Mismatch(format!("{} valves need no identification plan", bench.valves.name())))
}

/// The excitation scenario for `groups` on `bench` (groups as in
/// [`subsets`](super::subsets)).
pub fn plan(bench: &Bench, groups: &[&str]) -> Result<Scenario, SimError> {
    super::subsets::subsets(bench, groups)?;
    let g = bench.cylinder.geometry()?;
    let h = g.half_stroke_m;
    let wants = |names: &[&str]| groups.iter().any(|x| names.contains(x));
    let imposed = bench.load.motor().is_none();
    // on/off commands open fully: their pulses are full openings, of two widths
    let on_off = bench.valves.kind() == pneu_core::control::CommandKind::OnOff;
    let pulses = wants(&["valve", "leakage", "nozzle", "switching", "dead_volumes", "thermal", "tube"]);
    let moves = wants(&["friction"]) && !imposed;
    let compression = wants(&["thermal", "dead_volumes"]) && !imposed;
    let mut sc = Scenario {
        name: format!("identify_{}", groups.join("_")),
        description: {
            let mut parts = Vec::new();
            if pulses {
                parts.push("open-loop valve pulses at three mean pressures");
            }
            if moves {
                parts.push("minimum-jerk moves from slow to fast");
            }
            if compression {
                parts.push("closed-valve compression under force steps");
            }
            if imposed {
                parts.push("a reciprocating hand motion with the valves closed");
            }
            format!(
                "Excitation for identifying {} on {} (written by pneu identify plan): {}.",
                groups.join(", "),
                if bench.name.is_empty() { "the bench" } else { &bench.name },
                parts.join("; ")
            )
        },
        duration_s: 0.0,
        position: PositionProfile::default(),
        tuning: vec![],
        stiffness: vec![],
        force: vec![],
        spring: vec![],
        motion: None,
        open_loop: vec![],
        faults: vec![],
        windows: vec![],
        force_window_s: None,
    };
    let mut t = 1.0;
    if pulses {
        // three mean pressures through the stiffness reference (a controller that does not
        // track it holds its own mean pressure: the pulses then repeat at that one)
        let k = bench.polytropic_index();
        let (lo, hi) = g.kpneu_range_n_per_m(0.0, bench.supply.pressure_pa, bench.supply.atmosphere_pa, k);
        let tracks = bench.controller.tracks_stiffness(&bench.valves);
        // on/off pulses are the valve's whole opening and two lengths; servovalve pulses a
        // fifth and a half of its travel
        // the closed chambers ring for `ring` (a piston on its air spring; an on/off bench's
        // imposed motion holds still, and its chambers only cool), then the controller
        // settles for `settle`
        let (ring, settle) = if imposed { (0.25, 0.1) } else { (0.4, 0.8) };
        let shapes: &[(f64, f64)] = if on_off { &[(1.0, 0.02), (1.0, 0.04)] } else { &[(0.2, 0.03), (0.5, 0.02)] };
        for frac in [0.25, 0.5, 0.75] {
            if tracks {
                sc.stiffness.push((t - 0.5, lo + frac * (hi - lo)));
            }
            for (dir, &(amp, width)) in [1.0, -1.0].iter().flat_map(|d| shapes.iter().map(move |s| (*d, s))) {
                let (pulse, centre) = pulse_and_centre(bench, dir * amp)?;
                sc.open_loop.push(OpenLoop { start_s: t, duration_s: width, command: pulse });
                sc.open_loop.push(OpenLoop { start_s: t + width, duration_s: ring, command: centre });
                t += width + ring + settle;
            }
            t += 0.5;
        }
    }
    if moves {
        // peak speeds from 2 mm/s to 0.2 m/s, closely spaced through the Stribeck region (a few
        // mm/s on lip seals) and on to well above it, there and back at each, each move
        // long enough for its speed to hold a while
        let a = 0.6 * h;
        let mut mv = vec![Move { start_s: t, duration_s: 0.5, to_m: -a }];
        let mut cur = -a;
        t += 0.8;
        for v in [0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.3] {
            let dist = (v * 1.0_f64).clamp(0.1 * h, 2.0 * a);
            let target = if cur + dist <= a + 1e-12 { cur + dist } else { cur - dist };
            let dur = 1.875 * dist / v;
            for to in [target, cur, target, cur] {
                mv.push(Move { start_s: t, duration_s: dur, to_m: to });
                t += dur + 0.3;
            }
            cur = mv.last().map_or(cur, |m| m.to_m);
        }
        mv.push(Move { start_s: t, duration_s: 0.8, to_m: 0.0 });
        t += 1.3;
        sc.position = PositionProfile::MinJerk { start_m: 0.0, moves: mv };
    }
    if compression {
        let (up, _) = g.force_capacity_n(bench.supply.pressure_pa, bench.supply.atmosphere_pa);
        let f = 0.15 * up;
        let (_, centre) = pulse_and_centre(bench, 0.0)?;
        sc.open_loop.push(OpenLoop { start_s: t, duration_s: 2.5, command: centre });
        for (dt, force) in [(0.3, f), (0.9, -f), (1.5, 0.0)] {
            sc.force.push(ForceStep { time_s: t + dt, force_n: force, ramp_s: 0.02 });
        }
        t += 3.5;
    }
    if imposed {
        // the hand: still through the pulses, then reciprocating with the valves closed
        let (_, centre) = pulse_and_centre(bench, 0.0)?;
        sc.open_loop.push(OpenLoop { start_s: t, duration_s: 3.0, command: centre });
        sc.motion =
            Some(PositionProfile::Reciprocate { centre_m: 0.0, amplitude_m: 0.5 * h, frequency_hz: 1.0, start_s: t });
        t += 3.0;
    }
    sc.duration_s = t + 0.5;
    Ok(rounded(sc))
}

/// Every time of the plan to the microsecond, positions to the micrometre, stiffnesses to
/// 1 N/m (the file reads `7.63`, not `7.630000000000001`).
fn rounded(mut sc: Scenario) -> Scenario {
    let r = |x: &mut f64| *x = (*x * 1e6).round() / 1e6;
    r(&mut sc.duration_s);
    sc.stiffness.iter_mut().for_each(|p| {
        r(&mut p.0);
        // stiffness to 1 N/m, positions to 1 µm: the file reads as a person would write it
        p.1 = p.1.round();
    });
    sc.force.iter_mut().for_each(|f| r(&mut f.time_s));
    for w in &mut sc.open_loop {
        r(&mut w.start_s);
        r(&mut w.duration_s);
    }
    if let PositionProfile::MinJerk { moves, .. } = &mut sc.position {
        for m in moves {
            r(&mut m.start_s);
            r(&mut m.duration_s);
            r(&mut m.to_m);
        }
    }
    if let Some(PositionProfile::Reciprocate { start_s, .. }) = &mut sc.motion {
        r(start_s);
    }
    sc
}
