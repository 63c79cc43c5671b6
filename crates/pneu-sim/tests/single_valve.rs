//! The \[Abry16\] law on one 5/3 proportional valve (issue 15, part 1): the closed-loop
//! stiffness still holds where the two-valve law's does, while Kpneu is left to the valve.
#![allow(clippy::unwrap_used)]

mod common;

use common::{bench, run, scenario};
use pneu_sim::metrics::stiffness;
use pneu_sim::reproduce::reproduce;
use pneu_sim::verdict::Verdict;

#[test]
fn test6_sweep_holds_dkcl_within_10_percent_from_3e4_to_3e6() {
    // acceptance: |dKcl| <= 10 % over Kcl from 3e4 to 3e6 N/m on the realistic single-valve
    // bench (measured 0.14 % worst, the two-valve law 0.33 %); no sweep run limit-cycles or
    // diverges (the low-Kcl runs still creep at the end, as with two valves)
    let (report, _) = reproduce("abry16_test6").unwrap();
    let siso = report.run("single_valve").unwrap();
    assert_eq!(siso.stiffness.len(), 41);
    assert!(siso.max_abs_dkcl_pct.unwrap() < 10.0, "{:?}", siso.max_abs_dkcl_pct);
    for m in &siso.stiffness {
        assert!(
            !matches!(m.verdict, Some(Verdict::LimitCycle | Verdict::Diverged)),
            "Kcl {:?}: {:?}",
            m.kcl_n_per_m,
            m.verdict
        );
    }
    let two = report.run("").unwrap();
    assert_eq!(two.stiffness.len(), siso.stiffness.len());
}

#[test]
fn tests_1_and_2_track_kcl_like_two_valves_and_leave_kpneu_to_the_valve() {
    let one = bench("abry16_single_valve");
    let two = bench("abry16_realistic");
    for name in ["abry16_test1", "abry16_test2"] {
        let sc = scenario(name);
        let (t1, t2) = (run(&one, &sc), run(&two, &sc));
        let (s1, s2) = (stiffness(&t1, &sc).unwrap(), stiffness(&t2, &sc).unwrap());
        for (a, b) in s1.iter().zip(&s2) {
            // the force loop is the same law: dKcl within 0.5 point of the two-valve law's
            // (measured within 0.1)
            assert!((a.dkcl_pct - b.dkcl_pct).abs() < 0.5, "{name}: {} vs {}", a.dkcl_pct, b.dkcl_pct);
        }
        // Kpneu is not tracked: with two valves it stays within 1 % of the 3e5 N/m reference
        // at the end; on one valve it drifts with the air the valve leaves (measured 3.8e5)
        let (k1, k2) = (t1.col("kpneu_n_per_m").unwrap(), t2.col("kpneu_n_per_m").unwrap());
        let kd = t2.col("ref_stiffness_n_per_m").unwrap();
        let end = kd.len() - 1;
        assert!((k2[end] - kd[end]).abs() < 0.01 * kd[end], "{name}: two valves Kpneu {}", k2[end]);
        assert!((k1[end] - kd[end]).abs() > 0.05 * kd[end], "{name}: one valve Kpneu {}", k1[end]);
    }
}
