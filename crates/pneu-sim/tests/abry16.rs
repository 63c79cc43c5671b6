//! \[Abry16\] acceptance on the simulated benches (issue 4).
#![allow(clippy::unwrap_used)]

mod common;

use common::{backstepping, bench, measure, run, scenario, test6_kcls, test6_point};
use pneu_sim::metrics::mass_bookkeeping_error;
use pneu_sim::sweep::sweep;

#[test]
fn sanity_ideal_bench_gives_exact_stiffness() {
    // erratum A10: plant = controller model, ideal flows, exact sensors -> Kclm = Kcl
    for m in measure(&bench("abry16_ideal"), &scenario("abry16_test1")) {
        assert!(m.dkcl_pct.abs() < 0.1, "Kcl {} dKcl {} %", m.kcl_n_per_m, m.dkcl_pct);
    }
}

#[test]
fn test1_and_test2_keep_the_paper_precision_on_the_realistic_bench() {
    let b = bench("abry16_realistic");
    for sc in [scenario("abry16_test1"), scenario("abry16_test2")] {
        let ms = measure(&b, &sc);
        assert_eq!(ms.len(), if sc.name.ends_with('1') { 4 } else { 3 });
        for m in ms {
            // the paper's claim: |dKcl| <= 10 %
            assert!(m.dkcl_pct.abs() <= 10.0, "{} Kcl {} F {}: {} %", sc.name, m.kcl_n_per_m, m.fext_n, m.dkcl_pct);
            assert!(m.settling_time_s < 1.0, "{} settles: {} s", sc.name, m.settling_time_s);
        }
    }
}

#[test]
fn test2_force_error_transient_is_bounded() {
    // [Abry16] reports |z3| < 20 % of Fext. With the paper's law this bench peaks at 43-48 %,
    // and no gains do better: C3 >= 300 limit-cycles on the 100 Hz valves at 500 Hz. Even a
    // controller that knew Fext exactly could not reach 20 % robustly here: with the ~3.2 ms
    // actuator lag (spool 2*zeta/wn = 2.2 ms + half a sample) the ideal closed-loop force
    // lags by 16 % of Fext (benches/python/z3_bound.py), and sensor noise adds about 5 %.
    // This bound pins today's behaviour so a regression shows.
    for m in measure(&bench("abry16_realistic"), &scenario("abry16_test2")) {
        assert!(m.z3_peak_pct_of_fext < 60.0, "F {}: z3 peak {} %", m.fext_n, m.z3_peak_pct_of_fext);
    }
}

#[test]
fn force_observer_halves_the_test2_transient_without_changing_kcl() {
    // The observer removes the integrator's slow wind-up from the force loop: measured 22-29 %
    // over noise seeds 1-4 against 43-48 %. Assert at least a 35 % cut on each step, a 32 %
    // ceiling (the worst seed plus 3 points of noise) and the unchanged closed-loop stiffness.
    for seed in 1..=3 {
        let mut plain = bench("abry16_realistic");
        plain.sensors.seed = seed;
        let mut obs = bench("abry16_realistic_with_observer");
        obs.sensors.seed = seed;
        let a = measure(&plain, &scenario("abry16_test2"));
        let b = measure(&obs, &scenario("abry16_test2"));
        for (x, y) in a.iter().zip(&b) {
            assert!(
                y.z3_peak_pct_of_fext < 0.65 * x.z3_peak_pct_of_fext && y.z3_peak_pct_of_fext < 32.0,
                "seed {seed} F {}: {} % with the observer, {} % without",
                x.fext_n,
                y.z3_peak_pct_of_fext,
                x.z3_peak_pct_of_fext
            );
            assert!(y.dkcl_pct.abs() < 1.0, "seed {seed} F {}: dKcl {} %", y.fext_n, y.dkcl_pct);
        }
    }
    // on the controller's own model the observer keeps Kclm = Kcl (erratum A10)
    let mut ideal = bench("abry16_ideal");
    backstepping(&mut ideal).force_observer_rad_s = Some(300.0);
    for m in measure(&ideal, &scenario("abry16_test1")) {
        assert!(m.dkcl_pct.abs() < 0.1, "ideal Kcl {}: {} %", m.kcl_n_per_m, m.dkcl_pct);
    }
}

#[test]
fn force_observer_bench_settles_over_test6_with_bench_and_exact_sensors() {
    let kcls = test6_kcls(41);
    let mut exact = bench("abry16_realistic_with_observer");
    exact.sensors = pneu_sim::plant::sensors::SensorParams::exact();
    for b in [bench("abry16_realistic_with_observer"), exact] {
        let ms = sweep(&kcls, None, |&k| test6_point(&b, k));
        for m in &ms {
            assert!(m.dkcl_pct.abs() <= 10.0, "Kcl {}: {} %", m.kcl_n_per_m, m.dkcl_pct);
            assert!(m.settling_time_s < 1.0, "Kcl {} settles in {} s", m.kcl_n_per_m, m.settling_time_s);
        }
    }
}

#[test]
fn test4_valve_work_falls_as_kpneu_nears_kcl() {
    let ms = measure(&bench("abry16_realistic"), &scenario("abry16_test4"));
    let q: Vec<f64> = ms.iter().map(|m| m.qma_peak_g_per_s).collect();
    assert!(q[0] > q[1] && q[1] > q[2], "peak |qmA| {q:?} (Table V: 2.94, 1.97, 1.51 g/s)");
    for m in &ms {
        assert!(m.dkcl_pct.abs() <= 10.0);
    }
}

#[test]
fn test5_tracking_error_is_fext_over_kcl() {
    let m = measure(&bench("abry16_realistic"), &scenario("abry16_test5")).remove(0);
    // 1000 N / 5e5 N/m = 2 mm, +-10 % (issue 4)
    assert!((m.deflection_m - 2e-3).abs() <= 0.2e-3, "deflection {} mm", 1e3 * m.deflection_m);
}

#[test]
fn test6_whole_range_within_ten_percent_and_settled() {
    let b = bench("abry16_realistic");
    let kcls = test6_kcls(41);
    let ms = sweep(&kcls, None, |&k| test6_point(&b, k));
    for m in &ms {
        assert!(m.dkcl_pct.abs() <= 10.0, "Kcl {}: {} %", m.kcl_n_per_m, m.dkcl_pct);
        // no limit cycle: the response settles well inside the 2 s loaded window
        assert!(m.settling_time_s < 1.0, "Kcl {} settles in {} s", m.kcl_n_per_m, m.settling_time_s);
    }
    // identical results on one thread
    let serial = sweep(&kcls[..6], Some(1), |&k| test6_point(&b, k));
    assert_eq!(&ms[..6], &serial[..]);
}

#[test]
fn air_bookkeeping_closes_to_1e9() {
    let tr = run(&bench("abry16_realistic"), &scenario("abry16_test2"));
    let e = mass_bookkeeping_error(&tr).unwrap();
    assert!(e < 1e-9, "bookkeeping {e}");
}

#[test]
fn plant_step_converged_for_table_iii() {
    // halving the plant step changes the Table III results by less than 0.1 %
    let sc = scenario("abry16_test1");
    let a = measure(&bench("abry16_realistic"), &sc);
    let b = measure(&pneu_sim::bench::Bench { plant_step_s: 5e-4, ..bench("abry16_realistic") }, &sc);
    for (x, y) in a.iter().zip(&b) {
        let rel = (x.kclm_n_per_m - y.kclm_n_per_m).abs() / y.kclm_n_per_m;
        assert!(rel < 1e-3, "Kcl {}: {rel}", x.kcl_n_per_m);
    }
}
