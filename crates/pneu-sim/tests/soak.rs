//! Soak: \[Abry16\] test-5 motion (3 Hz, 5 mm sine under 1000 N) on the realistic bench for a
//! long time, with no drift: air bookkeeping within 1e-9, no NaN, bounded tracking error.
//! Both the 10-minute and the one-hour runs are part of the suite (the hour takes about 3 s
//! in release).
#![allow(clippy::unwrap_used)]

mod common;

use common::{bench, col, scenario};
use pneu_sim::metrics::mass_bookkeeping_error;

fn soak(duration_s: f64) {
    let mut sc = scenario("abry16_test5");
    sc.duration_s = duration_s;
    sc.windows.clear();
    // a row every 47 samples (10.6 Hz) watches for drift without aliasing the 3 Hz motion:
    // every 500th sample (1 Hz) saw the sine at one phase only
    let every = 47;
    let tr = common::run_with(
        &bench("abry16_realistic"),
        &sc,
        &pneu_sim::RunOptions { record_every: every, ..Default::default() },
    );
    assert_eq!(tr.len(), (duration_s * 500.0) as usize / every + 1);
    let e = mass_bookkeeping_error(&tr).unwrap();
    assert!(e < 1e-9, "bookkeeping {e}");
    for name in ["position_m", "pressure_p_pa", "pressure_n_pa", "temperature_p_k", "z3i_n_s"] {
        assert!(col(&tr, name).iter().all(|v| v.is_finite()), "{name}");
    }
    let (y, yd) = (col(&tr, "position_m"), col(&tr, "ref_position_m"));
    // 1000 N / 5e5 N/m = 2 mm static, plus the dynamic error of a 3 Hz sine
    let worst = y.iter().zip(yd).skip(5).fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(worst < 3e-3, "tracking error {worst} m");
    // no drift: the last minute's error looks like the second minute's
    let at = |t: f64| tr.time_s.partition_point(|&x| x < t);
    let err = |a: f64, b: f64| (at(a)..at(b)).map(|i| (y[i] - yd[i]).abs()).fold(0.0, f64::max);
    assert!((err(duration_s - 60.0, duration_s) - err(60.0, 120.0)).abs() < 0.3e-3);
    // the integrator does not wind away
    let (z3i, n) = (col(&tr, "z3i_n_s"), y.len());
    assert!((z3i[n - 1] - z3i[at(120.0)]).abs() < 50.0, "z3i {} -> {}", z3i[at(120.0)], z3i[n - 1]);
}

/// The air in each chamber, from its state `m = p*V(y)/(r*T)`, against its start plus the
/// valve flows the run reports, integrated here by the trapezoid rule over every sample (the
/// plant's own `valve_mass` integral is the same RK4 sum as the chamber mass, so it cannot
/// check it). The plant integrates by RK4 inside each 2 ms sample; the reported flow is the
/// one at each sample's start. They agree to the trapezoid's error, which here has a sign: the
/// orifice area opens with a kink at the spool's overlap edge, a convex corner the rule
/// over-counts at every crossing. Measured 0.03 % (P) and 0.23 % (N, which crosses its edges
/// more often under the 1000 N load) of the air that passed over 20 s; 0.5 % is asserted. A
/// missing leak, a sign error or a temperature mismatch in the mass balance is percents.
#[test]
fn chamber_air_matches_the_reported_valve_flows() {
    let mut sc = scenario("abry16_test5");
    sc.duration_s = 20.0;
    sc.windows.clear();
    let b = bench("abry16_realistic");
    let tr = common::run_with(&b, &sc, &pneu_sim::RunOptions::default());
    let g = b.cylinder.geometry().unwrap();
    let r = b.gas.gas_constant_j_kg_k;
    let (y, t) = (col(&tr, "position_m"), &tr.time_s);
    for (chamber_p, p, temp, q) in [
        (true, "pressure_p_pa", "temperature_p_k", "valve_flow_p_kg_s"),
        (false, "pressure_n_pa", "temperature_n_k", "valve_flow_n_kg_s"),
    ] {
        let (p, temp, q) = (col(&tr, p), col(&tr, temp), col(&tr, q));
        let mass = |i: usize| {
            let (vp, vn) = g.volumes(y[i]);
            p[i] * if chamber_p { vp } else { vn } / (r * temp[i])
        };
        let (mut integral, mut throughput, mut worst) = (0.0_f64, 0.0_f64, 0.0_f64);
        for i in 1..t.len() {
            let h = t[i] - t[i - 1];
            integral += 0.5 * h * (q[i] + q[i - 1]);
            throughput += 0.5 * h * (q[i].abs() + q[i - 1].abs());
            worst = worst.max((mass(i) - mass(0) - integral).abs());
        }
        eprintln!("air mismatch {:.2e} of {:.3e} kg passed", worst / throughput, throughput);
        assert!(throughput > 1e-3, "the valves moved air: {throughput} kg");
        assert!(worst < 5e-3 * throughput, "chamber air off the valve-flow integral by {worst} kg of {throughput}");
    }
}

#[test]
fn soak_ten_minutes() {
    soak(600.0);
}

/// One hour of simulated time runs in about 3 s in release, so CI runs it (it was ignored).
#[test]
fn soak_one_hour() {
    soak(3600.0);
}
