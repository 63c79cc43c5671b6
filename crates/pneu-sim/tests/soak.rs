//! Soak: [Abry16] test-5 motion (3 Hz, 5 mm sine under 1000 N) on the realistic bench for a
//! long time, with no drift: air bookkeeping within 1e-9, no NaN, bounded tracking error.
//! The 10-minute run is part of the suite; the hour is opt-in: `cargo test --release -p
//! pneu-sim --test soak -- --ignored`.
#![allow(clippy::unwrap_used)]

mod common;

use common::{bench, col, scenario};
use pneu_sim::metrics::mass_bookkeeping_error;

fn soak(duration_s: f64) {
    let mut sc = scenario("abry16_test5");
    sc.duration_s = duration_s;
    sc.windows.clear();
    // one row per second of the 500 Hz loop is enough to watch for drift
    let tr = common::run_with(
        &bench("abry16_realistic"),
        &sc,
        &pneu_sim::RunOptions { record_every: 500, ..Default::default() },
    );
    assert_eq!(tr.len(), duration_s as usize);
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
    let err = |r: std::ops::Range<usize>| r.clone().map(|i| (y[i] - yd[i]).abs()).fold(0.0, f64::max);
    let n = y.len();
    assert!((err(n - 60..n) - err(60..120)).abs() < 0.3e-3);
    // the integrator does not wind away
    let z3i = col(&tr, "z3i_n_s");
    assert!((z3i[n - 1] - z3i[120]).abs() < 50.0, "z3i {} -> {}", z3i[120], z3i[n - 1]);
}

#[test]
fn soak_ten_minutes() {
    soak(600.0);
}

#[test]
#[ignore = "one hour of simulated time: run with --ignored"]
fn soak_one_hour() {
    soak(3600.0);
}
