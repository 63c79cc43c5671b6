//! The pressure predictor against a fine RK4 integration of (20)-(22), in all four regimes,
//! across the choked/unchoked boundary, with the piston still, extending and retracting.
#![allow(clippy::unwrap_used)]

use pneu_core::predictor::{Predictor, PredictorParams, ValvePosition};

fn reference(p: &Predictor<f64>, p0: f64, v: f64, vdot: f64, pos: ValvePosition, h: f64) -> f64 {
    // 20 000 RK4 steps: error ~ (h/n)^4 · P'''' far below 1e-6 of the pressure change
    let n = 20_000;
    let dt = h / n as f64;
    let mut x = p0;
    for _ in 0..n {
        let f = |q: f64| p.pressure_rate(q, v, vdot, pos);
        let k1 = f(x);
        let k2 = f(x + 0.5 * dt * k1);
        let k3 = f(x + 0.5 * dt * k2);
        let k4 = f(x + dt * k3);
        x += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    x
}

#[test]
fn predictor_matches_fine_integration_in_every_regime() {
    let exact = Predictor::new(PredictorParams::<f64> { use_flux_table: false, ..PredictorParams::default() }).unwrap();
    for use_flux_table in [false, true] {
        let pred = Predictor::new(PredictorParams::<f64> { use_flux_table, ..PredictorParams::default() }).unwrap();
        check_regimes(&exact, &pred);
    }
}

/// `pred` against a fine RK4 of the exact nozzle law (`exact`).
fn check_regimes(exact: &Predictor<f64>, pred: &Predictor<f64>) {
    let v = 572e-6 * 0.0362; // chamber a at mid-stroke, 20.7 cm³
    let vdots = [0.0, 572e-6 * 0.1, -572e-6 * 0.1]; // still, ±0.1 m/s
    // (start pressure, valve, horizon): regimes and boundary crossings, at 653 kPa supply
    let cases = [
        (1.01325e5, ValvePosition::Supply, 0.004), // charging, choked throughout (23)
        (1.01325e5, ValvePosition::Supply, 0.030), // choked -> unchoked mid-horizon (Z6)
        (4.0e5, ValvePosition::Supply, 0.010),     // charging, unchoked (24)
        (6.0e5, ValvePosition::Exhaust, 0.003),    // exhausting, choked throughout (25)
        (6.0e5, ValvePosition::Exhaust, 0.030),    // choked -> unchoked mid-horizon (Z6)
        (1.6e5, ValvePosition::Exhaust, 0.010),    // exhausting, unchoked (26)
        (3.0e5, ValvePosition::Closed, 0.010),     // closed chamber, volume change only
    ];
    let mut worst: f64 = 0.0;
    for &(p0, pos, h) in &cases {
        for &vdot in &vdots {
            let want = reference(exact, p0, v, vdot, pos, h);
            let got = pred.predict(p0, v, vdot, pos, h);
            // 0.2 % of the pressure change (+1 Pa): well below the 5 % mass target of the
            // switching controller and the ~0.5 % accuracy of the chamber pressure sensors.
            let tol = 2e-3 * (want - p0).abs() + 1.0;
            worst = worst.max((got - want).abs() / ((want - p0).abs() + 1.0));
            assert!((got - want).abs() <= tol, "{pos:?} p0={p0} h={h} vdot={vdot}: {got} vs {want}");
        }
    }
    assert!(worst > 0.0, "the two methods differ somewhere: the comparison is not vacuous");
}

#[test]
fn charging_and_exhausting_cross_the_boundary_at_the_right_pressure() {
    let pred = Predictor::new(PredictorParams::<f64>::default()).unwrap();
    let v = 2e-5;
    let p = pred.predict(1.01325e5, v, 0.0, ValvePosition::Supply, 0.05);
    assert!(p > 0.5 * 653e3, "the charge leaves the choked regime ({p})");
    assert!(p < 653e3, "and never passes the supply");
    // choked exhaust has a 50 ms time constant here: 6 bar reaches Patm/Cr after 55 ms
    let p = pred.predict(6e5, v, 0.0, ValvePosition::Exhaust, 0.1);
    assert!((101_325.0..101_325.0 / 0.5).contains(&p), "{p}");
}

#[test]
fn bad_inputs_return_the_start_pressure() {
    let pred = Predictor::new(PredictorParams::<f64>::default()).unwrap();
    assert_eq!(pred.predict(3e5, f64::NAN, 0.0, ValvePosition::Supply, 0.01), 3e5);
    assert_eq!(pred.predict(3e5, 2e-5, 0.0, ValvePosition::Supply, -1.0), 3e5);
    assert!(pred.predict(f64::NAN, 2e-5, 0.0, ValvePosition::Supply, 0.01).is_nan());
}

#[test]
fn f32_and_f64_predictions_agree() {
    let p64 = Predictor::new(PredictorParams::<f64>::default()).unwrap();
    let p32 = Predictor::new(PredictorParams::<f32>::default()).unwrap();
    for &(p0, pos) in &[
        (1.2e5, ValvePosition::Supply),
        (4e5, ValvePosition::Supply),
        (5e5, ValvePosition::Exhaust),
        (1.5e5, ValvePosition::Exhaust),
    ] {
        let a = p64.predict(p0, 2e-5, 1e-6, pos, 0.01);
        let b = p32.predict(p0 as f32, 2e-5, 1e-6, pos, 0.01) as f64;
        // f32 carries 7 digits; 16 operations of rounding stay below 1e-5 relative
        assert!((a - b).abs() <= 1e-5 * a, "{pos:?} {a} {b}");
    }
}
