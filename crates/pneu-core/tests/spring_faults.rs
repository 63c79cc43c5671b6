//! The \[Zheng16\] controllers flag every implausible measurement and recover (issue 19,
//! R4-R6): each input below was reproduced on main 48b785d returning a full valve command
//! with no fault bits, or latching.
#![allow(clippy::unwrap_used)]

use pneu_core::control::{
    Fault, Measurement, PidSpring, PidSpringParams, PredictiveController, PredictiveParams, SpringCommand,
};
use pneu_core::predictor::ValvePosition;

fn m(x: f64, v: f64, pa: f64, pb: f64) -> Measurement<f64> {
    Measurement { position_m: x, velocity_m_s: v, pressure_p_pa: pa, pressure_n_pa: pb }
}

const CMD: SpringCommand<f64> = SpringCommand { stiffness_n_per_m: 5e3, equilibrium_m: 0.0 };

#[test]
fn r4_pid_spring_flags_out_of_range_measurements_and_commands() {
    let ps = PidSpringParams::<f64>::default().spring.supply_pressure_pa;
    let bad = [
        (m(0.01, 0.0, 1e12, 3e5), Fault::PRESSURE_OUT_OF_RANGE),
        (m(0.01, 0.0, 2.0 * ps * (1.0 + 1e-12), 3e5), Fault::PRESSURE_OUT_OF_RANGE),
        (m(0.05, 0.0, 3e5, 3e5), Fault::POSITION_OUT_OF_RANGE),
        (m(1e300, 0.0, 3e5, 3e5), Fault::POSITION_OUT_OF_RANGE),
        (m(0.0, 1e300, 3e5, 3e5), Fault::VELOCITY_OUT_OF_RANGE),
    ];
    for (meas, flag) in bad {
        let mut c = PidSpring::new(PidSpringParams::<f64>::default()).unwrap();
        let out = c.step(&meas, &CMD);
        assert!(out.fault.contains(flag), "{meas:?}: {:?}", out.fault);
        assert_eq!((out.command, out.voltage_v), (0.0, 5.0), "{meas:?}: valve centred");
    }
    let mut c = PidSpring::new(PidSpringParams::<f64>::default()).unwrap();
    let out = c.step(&m(0.0, 0.0, 3e5, 3e5), &SpringCommand { stiffness_n_per_m: 5e3, equilibrium_m: 1.0 });
    assert!(out.fault.contains(Fault::INVALID_REFERENCE) && out.command == 0.0);
}

#[test]
fn r5_pid_spring_recovers_after_huge_finite_pressures() {
    let mut c = PidSpring::new(PidSpringParams::<f64>::default()).unwrap();
    let good = m(0.01, 0.0, 3e5, 3e5);
    let first = c.step(&good, &CMD);
    for meas in [m(0.0, 0.0, 1.7e308, 1e5), m(0.0, 0.0, 1e5, 1.7e308)] {
        assert!(c.step(&meas, &CMD).fault.is_fault());
    }
    // the next valid samples give the same command as a fresh controller would, not -1
    let mut fresh = PidSpring::new(PidSpringParams::<f64>::default()).unwrap();
    fresh.step(&good, &CMD);
    let (a, b) = (c.step(&good, &CMD), fresh.step(&good, &CMD));
    assert!(!a.fault.is_fault() && a.command.is_finite());
    assert!((a.command - b.command).abs() < 1e-9, "{} vs {} (first {})", a.command, b.command, first.command);
}

#[test]
fn r5_pid_does_not_latch_a_non_finite_derivative() {
    use pneu_core::control::{Pid, PidParams};
    let p = PidParams::<f64> {
        kp: 0.0,
        ki: 0.0,
        kd: 1e-3,
        derivative_filter_s: 2e-3,
        output_min: -1.0,
        output_max: 1.0,
        sample_period_s: 1e-3,
    };
    let mut pid = Pid::new(p).unwrap();
    pid.step(0.0, 0.0);
    // a finite jump whose rate overflows: (1.7e308 - (-1.7e308))/1e-3 = inf, then 0*inf
    pid.step(0.0, -1.7e308);
    pid.step(0.0, 1.7e308);
    let mut last = pid.step(0.0, 0.0);
    for _ in 0..100 {
        last = pid.step(0.0, 0.0);
    }
    assert!(last.d.is_finite() && last.output.abs() < 1e-12, "{last:?}");
}

#[test]
fn r6_predictive_flags_velocity_and_the_stroke_end_and_closes_both_valves() {
    for p in [
        PredictiveParams::<f64>::default(),
        PredictiveParams::<f64> {
            thermal: pneu_core::thermal::ChamberThermal::EnergyBalance { heat_transfer_w_k: 0.1 },
            ..PredictiveParams::default()
        },
    ] {
        r6_on(p);
    }
    // a negative hA is refused by name
    let bad = PredictiveParams::<f64> {
        thermal: pneu_core::thermal::ChamberThermal::EnergyBalance { heat_transfer_w_k: -0.1 },
        ..PredictiveParams::default()
    };
    assert_eq!(PredictiveController::new(bad).unwrap_err().field(), "heat_transfer_w_k");
}

fn r6_on(p: PredictiveParams<f64>) {
    let half = p.spring.stroke_m / 2.0;
    for (meas, flag) in [
        (m(0.0, 1e300, 1.5e5, 1.5e5), Fault::VELOCITY_OUT_OF_RANGE),
        (m(0.0, 6.0, 1.5e5, 1.5e5), Fault::VELOCITY_OUT_OF_RANGE),
        (m(half, 0.0, 1.5e5, 1.5e5), Fault::POSITION_OUT_OF_RANGE),
    ] {
        let mut c = PredictiveController::new(p).unwrap();
        let out = c.update(&meas, &SpringCommand { stiffness_n_per_m: 15e3, equilibrium_m: 5e-3 });
        assert!(out.fault.contains(flag), "{meas:?}: {:?}", out.fault);
        assert_eq!((out.a.valve, out.b.valve), (ValvePosition::Closed, ValvePosition::Closed));
    }
}
