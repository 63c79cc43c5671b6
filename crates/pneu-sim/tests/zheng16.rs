//! \[Zheng16\] acceptance on the simulated benches (issue 4).
#![allow(clippy::unwrap_used)]

mod common;

use common::{bench, run, scenario};
use pneu_sim::metrics::{mass_bookkeeping_error, spring as zheng16_metrics};

#[test]
fn exp1_one_valve_cycle_per_chamber_and_bounded_force_error() {
    let sc = scenario("zheng16_exp1");
    let tr = run(&bench("zheng16_onoff"), &sc);
    let m = zheng16_metrics(&tr, &sc).unwrap();
    assert_eq!(m.valve_cycles, [1, 1]);
    // measured 40 N RMS against a ±150 N spring force: the adiabatic fill leaves 14-21 %
    // less air than aimed for once it cools (erratum Z9); 60 N pins that.
    assert!(m.force_rms_error_n < 60.0, "RMS force error {} N", m.force_rms_error_n);
    assert!(mass_bookkeeping_error(&tr).unwrap() < 1e-9);
    // on the paper's isothermal model the masses are within 1 %, and what is left of the force
    // error is the gas spring's own nonlinearity over ±10 mm (Z9): bound 20 N RMS
    let iso = zheng16_metrics(&run(&bench("zheng16_onoff_isothermal"), &sc), &sc).unwrap();
    assert!(iso.target_mass_error_pct[0].iter().all(|e| *e < 1.0), "{:?}", iso.target_mass_error_pct);
    assert!(iso.force_rms_error_n < 20.0, "isothermal RMS {} N", iso.force_rms_error_n);
}

#[test]
fn exp2_delay_aware_reaches_targets_where_the_paper_horizon_falls_short() {
    let sc = scenario("zheng16_exp2");
    // on the realistic (convective) bench: these charges are small, so the fill heating
    // costs little (measured worst 4.0 % delay-aware, 19 % with the paper's horizon)
    let aware = zheng16_metrics(&run(&bench("zheng16_onoff"), &sc), &sc).unwrap();
    let paper = zheng16_metrics(&run(&bench("zheng16_onoff_paper"), &sc), &sc).unwrap();
    let worst =
        |m: &pneu_sim::metrics::SpringMetrics| m.target_mass_error_pct.iter().flatten().fold(0.0_f64, |a, &b| a.max(b));
    assert_eq!(aware.target_mass_error_pct.len(), 2);
    assert!(worst(&aware) < 5.0, "delay-aware worst mass error {}", worst(&aware));
    assert!(worst(&paper) > 10.0, "paper horizon worst mass error {}", worst(&paper));
}

#[test]
fn pid_baseline_matches_force_with_much_more_valve_work() {
    let sc = scenario("zheng16_pid");
    let pid = zheng16_metrics(&run(&bench("zheng16_proportional"), &sc), &sc).unwrap();
    let pred =
        zheng16_metrics(&run(&bench("zheng16_onoff_isothermal"), &scenario("zheng16_exp1")), &scenario("zheng16_exp1"))
            .unwrap();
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

#[test]
fn energy_balance_predictor_holds_both_experiments_within_3_percent_of_the_target_masses() {
    // issue 15 acceptance: on the convective bench the isothermal predictor leaves 15-22 % too
    // little air after exp. 1's fill; closing on the mass the energy balance predicts brings
    // every chamber of exp. 1 and exp. 2 within 3 % (measured 0.6 % and 1.3 % worst), with
    // the paper's one valve cycle per chamber per command
    let b = bench("zheng16_onoff_thermal");
    for (name, commands) in [("zheng16_exp1", 1), ("zheng16_exp2", 2)] {
        let sc = scenario(name);
        let tr = run(&b, &sc);
        let m = zheng16_metrics(&tr, &sc).unwrap();
        assert_eq!(m.target_mass_error_pct.len(), commands, "{name}");
        for e in m.target_mass_error_pct.iter().flatten() {
            assert!(*e < 3.0, "{name}: mass errors {:?}", m.target_mass_error_pct);
        }
        assert_eq!(m.valve_cycles, [commands as u32; 2], "{name}");
        assert!(mass_bookkeeping_error(&tr).unwrap() < 1e-9);
    }
}
