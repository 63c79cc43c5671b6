//! Fault injection on the realistic \[Abry16\] bench (issue 8): every fault gives defined
//! behaviour, the plant never produces NaN, nothing panics, and control recovers once the
//! fault clears; each test states how fast.
#![allow(clippy::unwrap_used)]

mod common;

use common::{bench, col, scenario as shipped};
use pneu_core::control::{Command, CommandKind, Control, Controller, Measurement, References};
use pneu_sim::bench::controller::ControllerVisitor;
use pneu_sim::record::Trace;
use pneu_sim::scenario::fault::{Leak, MotorForce, SensorNan, SupplyPressure, ValveStuck};
use pneu_sim::scenario::{Chamber, FaultEvent, FaultKind, ForceStep, Scenario, SensorSignal};

const NON_FINITE: f64 = 1.0;
const POSITION: f64 = 4.0;

/// Hold y = 0 at Kcl = 5e5 N/m for 6 s under a load of 300 N that grows to 800 N at 2.1 s,
/// with one fault from 2 s: the load changes while the fault is on.
fn scenario(kind: FaultKind, end_s: f64) -> Scenario {
    let mut sc = shipped("abry16_test2");
    sc.duration_s = 6.0;
    sc.force = vec![
        ForceStep { time_s: 0.0, force_n: 0.0, ramp_s: 0.0 },
        ForceStep { time_s: 0.5, force_n: 300.0, ramp_s: 0.0 },
        ForceStep { time_s: 2.1, force_n: 800.0, ramp_s: 0.0 },
    ];
    sc.windows.clear();
    sc.faults = vec![FaultEvent { start_s: 2.0, end_s, kind }];
    sc
}

fn run(sc: &Scenario) -> Trace {
    // a force beyond the cylinder's capacity is part of these tests
    let opt = pneu_sim::RunOptions { allow_infeasible: true, ..Default::default() };
    let tr = common::run_with(&bench("abry16_realistic"), sc, &opt);
    for name in ["position_m", "pressure_p_pa", "pressure_n_pa", "temperature_p_k", "chamber_mass_p_kg"] {
        assert!(col(&tr, name).iter().all(|v| v.is_finite()), "{name} went non-finite");
    }
    tr
}

fn idx(tr: &Trace, t: f64) -> usize {
    tr.time_s.partition_point(|&x| x < t)
}

/// Seconds after `t_clear` until |y - y_final| stays below `tol_m` for the rest of the run,
/// `y_final` the mean of the last 0.5 s (the new static deflection).
fn recovery_s(tr: &Trace, t_clear: f64, tol_m: f64) -> f64 {
    let y = col(tr, "position_m");
    let tail = &y[idx(tr, 5.5)..];
    let before = tail.iter().sum::<f64>() / tail.len() as f64;
    let i0 = idx(tr, t_clear);
    let last_bad = (i0..y.len()).rev().find(|&i| (y[i] - before).abs() > tol_m).map_or(i0, |i| i + 1);
    tr.time_s[last_bad.min(y.len() - 1)] - t_clear
}

fn faulted(tr: &Trace, t0: f64, t1: f64, bit: f64) -> bool {
    col(tr, "fault_bits")[idx(tr, t0)..idx(tr, t1)].iter().all(|&b| (b as u32) & (bit as u32) != 0)
}

/// Back in closed-loop control after `t_clear`: the flags stay clear from 0.1 s on, the valves
/// are driven again (not held at their 5 V centre), and the piston ends at the loop's static
/// deflection `-800 N / Kcl` within 0.1 mm. A controller that stayed in its safe mode (valves
/// centred, chambers closed) would end near -2.3 mm instead: the closed chambers give way by
/// about 500 N / Kpneu to the load step during the fault.
fn assert_back_in_control(tr: &Trace, t_clear: f64) {
    let a = idx(tr, t_clear + 0.1);
    assert!(col(tr, "fault_bits")[a..].iter().all(|&b| b == 0.0), "the flags clear after the fault");
    assert!(col(tr, "voltage_p_v")[a..].iter().any(|&u| (u - 5.0).abs() > 1e-3), "the valves are driven again");
    let y = col(tr, "position_m");
    let tail = &y[idx(tr, 5.5)..];
    let end = tail.iter().sum::<f64>() / tail.len() as f64;
    assert!((end + 800.0 / 5e5).abs() < 0.1e-3, "ends at {end} m, not the loop's -1.6 mm");
}

fn safe_command(tr: &Trace, t0: f64, t1: f64) -> bool {
    let (a, b) = (idx(tr, t0), idx(tr, t1));
    col(tr, "voltage_p_v")[a..b].iter().chain(&col(tr, "voltage_n_v")[a..b]).all(|&u| u == 5.0)
        && col(tr, "qm_p_kg_s")[a..b].iter().all(|&q| q == 0.0)
}

fn position_dropout() -> Scenario {
    scenario(FaultKind::SensorNan(SensorNan { signal: SensorSignal::Position }), 2.5)
}

fn pressure_dropout() -> Scenario {
    scenario(FaultKind::SensorNan(SensorNan { signal: SensorSignal::PressureN }), 2.5)
}

fn overforce() -> Scenario {
    scenario(FaultKind::MotorForce(MotorForce { force_n: 5000.0 }), 2.5)
}

#[test]
fn position_sensor_dropout() {
    check_position_dropout(&run(&position_dropout()));
}

fn check_position_dropout(tr: &Trace) {
    assert!(faulted(tr, 2.0, 2.5, NON_FINITE) && safe_command(tr, 2.0, 2.5));
    assert_eq!(col(tr, "fault_bits")[idx(tr, 2.6)], 0.0, "the flag clears with the fault");
    // valves centred for 0.5 s while the load grows by 500 N: the closed chambers give way
    // by about 500 N / Kpneu, and the loop settles on its new deflection after the fault
    // the runs are deterministic (seeded noise); the README quotes 0.07 s, measured
    // 0.072 s, and twice that fails a regression that doubles it
    let r = recovery_s(tr, 2.5, 0.1e-3);
    eprintln!("recovery {r:.3} s");
    assert!(r < 0.15, "recovered in {r} s");
    assert_back_in_control(tr, 2.5);
}

#[test]
fn pressure_sensor_dropout() {
    check_pressure_dropout(&run(&pressure_dropout()));
}

fn check_pressure_dropout(tr: &Trace) {
    assert!(faulted(tr, 2.0, 2.5, NON_FINITE) && safe_command(tr, 2.0, 2.5));
    assert_eq!(col(tr, "fault_bits")[idx(tr, 2.6)], 0.0, "the flag clears with the fault");
    // README 0.07 s, measured 0.072 s: a 2x margin as above
    let r = recovery_s(tr, 2.5, 0.1e-3);
    eprintln!("recovery {r:.3} s");
    assert!(r < 0.15, "recovered in {r} s");
    assert_back_in_control(tr, 2.5);
}

#[test]
fn valve_stuck_open_is_fought_by_the_other_valve_then_recovers() {
    // chamber P's valve stuck at full supply for 0.5 s: no sensor sees it, so no flag; the
    // law keeps balancing the force with chamber N's valve, the piston moves by well under
    // a millimetre, and the tracking returns once the valve is freed
    let tr = run(&scenario(FaultKind::ValveStuck(ValveStuck { chamber: Chamber::P, voltage_v: 10.0 }), 2.5));
    let y = col(&tr, "position_m");
    let worst = y[idx(&tr, 2.0)..idx(&tr, 2.5)].iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    assert!(worst > 1e-6 && worst < 3e-3, "deviation while stuck {worst} m");
    assert!(col(&tr, "fault_bits").iter().all(|&b| b == 0.0), "no sensor sees a stuck valve: no flag");
    let pn = col(&tr, "pressure_n_pa");
    assert!(pn[idx(&tr, 2.4)] > pn[idx(&tr, 1.9)] + 1e5, "chamber N pressurised to counter");
    // README 0.09 s, measured 0.096 s: a 2x margin
    let r = recovery_s(&tr, 2.5, 0.1e-3);
    eprintln!("recovery {r:.3} s");
    assert!(r < 0.2, "recovered in {r} s");
    assert_back_in_control(&tr, 2.5);
}

#[test]
fn supply_drop_from_7_to_4_bar_degrades_gracefully() {
    // the controller cannot measure the supply: it keeps control with less force margin
    let tr = run(&scenario(FaultKind::SupplyPressure(SupplyPressure { pressure_pa: 4e5 }), 4.0));
    let y = col(&tr, "position_m");
    // static deflection under 800 N at Kcl = 5e5 N/m is 1.6 mm; at 4 bar it stays within 0.5 mm of it
    let worst = y[idx(&tr, 2.5)..idx(&tr, 4.0)].iter().fold(0.0_f64, |m, v| m.max((v + 800.0 / 5e5).abs()));
    assert!(worst < 0.5e-3, "held within {worst} m at 4 bar");
    let pmax = |a: f64, b: f64| {
        let (pp, pn) = (col(&tr, "pressure_p_pa"), col(&tr, "pressure_n_pa"));
        (idx(&tr, a)..idx(&tr, b)).map(|i| pp[i].max(pn[i])).fold(0.0_f64, f64::max)
    };
    // the drop is real: before it a chamber reaches 5.0 bar under the 300 N load; during it
    // none passes the 4 bar supply (measured 3.99997 bar)
    assert!(pmax(0.5, 2.0) > 4.5e5 && pmax(2.2, 4.0) <= 4e5, "{} {}", pmax(0.5, 2.0), pmax(2.2, 4.0));
    assert!(col(&tr, "fault_bits").iter().all(|&b| b == 0.0), "a supply drop is not measured: no flag");
    assert!(recovery_s(&tr, 4.0, 0.1e-3) < 0.5);
    assert_back_in_control(&tr, 4.0);
}

#[test]
fn external_force_above_the_pneumatic_maximum() {
    // 5000 N command (the motor saturates at 4500 N > 4343 N): the piston is pushed to the
    // -y stop; at the stop the controller flags the position and goes safe
    check_overforce(&run(&overforce()));
}

fn check_overforce(tr: &Trace) {
    let y = col(tr, "position_m");
    assert!(y[idx(tr, 2.0)..idx(tr, 2.6)].iter().any(|&v| v <= -0.025), "pushed to the stop");
    let bits = col(tr, "fault_bits");
    let at_stop: Vec<usize> =
        (idx(tr, 2.0)..idx(tr, 2.6)).filter(|&i| (bits[i] as u32) & (POSITION as u32) != 0).collect();
    assert!(!at_stop.is_empty(), "the position flag sets at the stop");
    // every flagged sample commands the safe output: both valves centred
    let (up, un) = (col(tr, "voltage_p_v"), col(tr, "voltage_n_v"));
    assert!(at_stop.iter().all(|&i| up[i] == 5.0 && un[i] == 5.0), "safe command at the stop");
    // README 0.16 s, measured 0.170 s: a 2x margin
    let r = recovery_s(tr, 2.5, 0.1e-3);
    eprintln!("recovery {r:.3} s");
    assert!(r < 0.35, "recovered in {r} s");
    assert_back_in_control(tr, 2.5);
}

#[test]
fn leaking_chamber_is_compensated() {
    // a 1 mm² leak from P to atmosphere (choked, about 0.95 g/s at 4 bar): the integral term holds
    let tr = run(&scenario(FaultKind::Leak(Leak { area_m2: 1e-6 }), 5.0));
    let y = col(&tr, "position_m");
    let (a, b) = (idx(&tr, 3.0), idx(&tr, 5.0));
    let worst = y[a..b].iter().fold(0.0_f64, |m, v| m.max((v + 800.0 / 5e5).abs()));
    assert!(worst < 0.05e-3, "steady error with the leak {worst} m");
    assert_eq!(col(&tr, "fault_bits")[a..b].iter().sum::<f64>(), 0.0);
    let rate = |t0: f64, t1: f64| {
        let m = col(&tr, "supply_air_kg");
        (m[idx(&tr, t1)] - m[idx(&tr, t0)]) / (t1 - t0)
    };
    // the leak is real: the valves make it up with supply air, 1.03 g/s against 0.06 g/s
    // before (the ~1 g/s a 1 mm² orifice passes at this chamber pressure)
    assert!(rate(3.0, 5.0) > 0.8e-3 && rate(1.0, 2.0) < 0.1e-3, "{} {}", rate(1.0, 2.0), rate(3.0, 5.0));
    // Recovery: the leak closes at 5 s and the integral term unwinds what it held without the
    // piston leaving the static deflection by more than 0.02 mm (measured 11 um), so the
    // recovery time at that tolerance is zero; then the loop is back in control.
    let after = y[idx(&tr, 5.0)..].iter().fold(0.0_f64, |m, v| m.max((v + 800.0 / 5e5).abs()));
    assert!(after < 0.02e-3, "the piston moved {after} m when the leak closed");
    assert_eq!(recovery_s(&tr, 5.0, 0.02e-3), 0.0);
    assert_back_in_control(&tr, 5.0);
}

/// A mutant of the bench's controller that, once it has flagged a fault, stays in its safe
/// mode for good (valves centred). Every fault test in which the controller sees its fault
/// must catch it. (In the stuck-valve, supply-drop and leak tests no flag is raised, so the
/// mutant behaves exactly as the controller does; those tests assert that no flag is raised.)
#[derive(Clone)]
struct StuckSafe<C> {
    inner: C,
    tripped: bool,
}

impl<C: Controller<f64>> Controller<f64> for StuckSafe<C> {
    const COMMAND: CommandKind = C::COMMAND;
    const TERM_NAMES: &'static [&'static str] = C::TERM_NAMES;
    fn sample_period_s(&self) -> f64 {
        self.inner.sample_period_s()
    }
    fn step(&mut self, m: &Measurement<f64>, r: &References<f64>, terms: &mut [f64]) -> Control<f64> {
        let out = self.inner.step(m, r, terms);
        self.tripped |= out.fault.is_fault();
        if self.tripped {
            Control { command: Command::Servo { voltage_p_v: 5.0, voltage_n_v: 5.0 }, ..out }
        } else {
            out
        }
    }
    fn reset(&mut self) {
        self.inner.reset();
    }
    fn tuning(&self) -> Option<(f64, f64)> {
        self.inner.tuning()
    }
    fn set_tuning(&mut self, k: f64, b: Option<f64>) -> Result<(), pneu_core::ParamError> {
        self.inner.set_tuning(k, b)
    }
}

/// A fault scenario and the checks of its test.
type FaultCheck = (fn() -> Scenario, fn(&Trace));

struct WithMutant<'a>(&'a Scenario);

impl ControllerVisitor for WithMutant<'_> {
    type Output = Trace;
    fn visit<C: Controller<f64> + Clone>(self, c: C) -> Trace {
        let b = bench("abry16_realistic");
        let opt = pneu_sim::RunOptions { allow_infeasible: true, ..Default::default() };
        pneu_sim::run_controller(&b, self.0, &opt, StuckSafe { inner: c, tripped: false }).unwrap().trace
    }
}

#[test]
fn every_flagged_fault_test_catches_a_controller_stuck_in_safe_mode() {
    let checks: [FaultCheck; 3] = [
        (position_dropout, check_position_dropout),
        (pressure_dropout, check_pressure_dropout),
        (overforce, check_overforce),
    ];
    for (sc, check) in checks {
        let sc = sc();
        check(&run(&sc)); // the real controller passes
        let mutant = bench("abry16_realistic").instantiate().unwrap().controller.accept(WithMutant(&sc));
        let caught = std::panic::catch_unwind(|| check(&mutant)).is_err();
        assert!(caught, "the test of {:?} does not catch the mutant", sc.faults[0].kind);
    }
}

/// A fault that cannot act on the bench, or whose window or value is invalid, is refused
/// before the run with the fault's index and the bound, instead of being ignored.
#[test]
fn faults_that_do_not_fit_the_bench_are_refused_by_index() {
    let err = |b: &str, sc: &Scenario| {
        pneu_sim::run(&bench(b), sc, &pneu_sim::RunOptions::default()).unwrap_err().to_string()
    };
    let stuck = FaultKind::ValveStuck(ValveStuck { chamber: Chamber::P, voltage_v: 7.0 });
    // the same stuck-valve fault on the on/off bench: nothing to stick
    let mut sc = shipped("zheng16_exp1");
    sc.faults = vec![FaultEvent { start_s: 1.0, end_s: 2.0, kind: stuck }];
    let e = err("zheng16_onoff", &sc);
    assert!(e.contains("faults[0]: valve_stuck acts on a servovalve; the bench's valves are on_off"), "{e}");
    let mut sc = scenario(stuck, 3.0);
    sc.faults[0].end_s = 1.0;
    let e = err("abry16_realistic", &sc);
    assert!(e.contains("faults[0]: start_s = 2 must be >= 0 and end_s = 1 > start_s"), "{e}");
    let sc = scenario(FaultKind::SupplyPressure(SupplyPressure { pressure_pa: 5e4 }), 3.0);
    let e = err("abry16_realistic", &sc);
    assert!(e.contains("pressure_pa = 50000 must be finite and above the atmosphere"), "{e}");
    let sc = scenario(FaultKind::Leak(Leak { area_m2: f64::NAN }), 3.0);
    assert!(err("abry16_realistic", &sc).contains("area_m2 = NaN must be finite and >= 0"));
}
