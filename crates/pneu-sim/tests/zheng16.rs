//! [Zheng16] acceptance on the simulated benches (issue 4).
#![allow(clippy::unwrap_used)]

use pneu_sim::bench::Zheng16Bench;
use pneu_sim::metrics::{mass_bookkeeping_error, zheng16_metrics};
use pneu_sim::run_zheng16;
use pneu_sim::scenario::zheng16;

#[test]
fn exp1_one_valve_cycle_per_chamber_and_bounded_force_error() {
    let sc = zheng16::exp1();
    let tr = run_zheng16(&Zheng16Bench::predictive(), &sc).unwrap();
    let m = zheng16_metrics(&tr, &sc);
    assert_eq!(m.valve_cycles, [1, 1]);
    // measured 40 N RMS against a ±150 N spring force: the adiabatic fill leaves 14-21 %
    // less air than aimed for once it cools (erratum Z9); 60 N pins that.
    assert!(m.force_rms_error_n < 60.0, "RMS force error {} N", m.force_rms_error_n);
    assert!(mass_bookkeeping_error(&tr) < 1e-9);
    // on the paper's isothermal model the masses are within 1 %, and what is left of the force
    // error is the gas spring's own nonlinearity over ±10 mm (Z9): bound 20 N RMS
    let iso = zheng16_metrics(&run_zheng16(&Zheng16Bench::predictive().isothermal(), &sc).unwrap(), &sc);
    assert!(iso.target_mass_error[0].iter().all(|e| *e < 0.01), "{:?}", iso.target_mass_error);
    assert!(iso.force_rms_error_n < 20.0, "isothermal RMS {} N", iso.force_rms_error_n);
}

#[test]
fn exp2_delay_aware_reaches_targets_where_the_paper_horizon_falls_short() {
    let sc = zheng16::exp2();
    // on the realistic (convective) bench: these charges are small, so the fill heating
    // costs little (measured worst 4.0 % delay-aware, 19 % with the paper's horizon)
    let aware = zheng16_metrics(&run_zheng16(&Zheng16Bench::predictive(), &sc).unwrap(), &sc);
    let paper = zheng16_metrics(&run_zheng16(&Zheng16Bench::predictive_paper(), &sc).unwrap(), &sc);
    let worst =
        |m: &pneu_sim::metrics::SpringMetrics| m.target_mass_error.iter().flatten().fold(0.0_f64, |a, &b| a.max(b));
    assert_eq!(aware.target_mass_error.len(), 2);
    assert!(worst(&aware) < 0.05, "delay-aware worst mass error {}", worst(&aware));
    assert!(worst(&paper) > 0.10, "paper horizon worst mass error {}", worst(&paper));
}

#[test]
fn pid_baseline_matches_force_with_much_more_valve_work() {
    let sc = zheng16::pid();
    let pid = zheng16_metrics(&run_zheng16(&Zheng16Bench::pid(), &sc).unwrap(), &sc);
    let pred = zheng16_metrics(
        &run_zheng16(&Zheng16Bench::predictive().isothermal(), &zheng16::exp1()).unwrap(),
        &zheng16::exp1(),
    );
    // comparable force error (both under 15 % of the 150 N force amplitude)...
    assert!(
        pid.force_rms_error_n < 22.0 && pred.force_rms_error_n < 22.0,
        "{} {}",
        pid.force_rms_error_n,
        pred.force_rms_error_n
    );
    // ...but the valve works continuously instead of one cycle per chamber
    assert!(pid.valve_duty > 10.0 * pred.valve_duty, "duty pid {} vs predictive {}", pid.valve_duty, pred.valve_duty);
    assert!(pid.supply_air_g > 1.5 * pred.supply_air_g, "air pid {} g vs {} g", pid.supply_air_g, pred.supply_air_g);
}
