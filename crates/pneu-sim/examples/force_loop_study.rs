//! The force-loop study behind issue 4's test-2 `|z3|` finding: runs \[Abry16\] tests 1-6 on the
//! realistic bench with the controller settings taken from the environment and prints, per
//! test, the `|z3|` peaks (% of Fext), dKcl (%), peak |qmA| (g/s), the deflection, the longest
//! settling time and `osc`, the largest standard deviation of qmA over a loaded window (a limit
//! cycle shows as several g/s), then the test-6 sweep summary.
//!
//! Variables: `C3`, `KI`, `BUDGET` (0 = none), `OBS` (force observer rad/s, 0 = none), `EXACT`
//! (exact sensors), `SEED` (noise seed), `ONLY2` (test 2 only).
//! Usage: `OBS=300 cargo run --release -p pneu-sim --example force_loop_study`.
#![allow(missing_docs, clippy::unwrap_used)]
use pneu_sim::bench::{Bench, ControllerSpec};
use pneu_sim::metrics::stiffness;
use pneu_sim::plant::sensors::SensorParams;
use pneu_sim::reproduce::KclSweep;
use pneu_sim::scenario::Scenario;
use pneu_sim::sweep::sweep;
use pneu_sim::{RunOptions, catalogue};

fn osc(tr: &pneu_sim::record::Trace, sc: &Scenario) -> f64 {
    let qma = tr.col("qm_a_kg_s").unwrap();
    let t = &tr.time_s;
    let mut o = 0.0f64;
    for w in &sc.windows {
        let v: Vec<f64> =
            t.iter().zip(qma).filter(|(tt, _)| **tt >= w.loaded_s.0 && **tt < w.loaded_s.1).map(|(_, q)| *q).collect();
        let mu = v.iter().sum::<f64>() / v.len() as f64;
        o = o.max((v.iter().map(|q| (q - mu) * (q - mu)).sum::<f64>() / v.len() as f64).sqrt());
    }
    o * 1e3
}

fn env(k: &str) -> Option<f64> {
    std::env::var(k).ok().and_then(|s| s.parse().ok())
}

fn main() {
    let mut b: Bench = catalogue::bench("abry16_realistic").unwrap();
    let ControllerSpec::Backstepping(c) = &mut b.controller else { unreachable!("a backstepping bench") };
    if let Some(x) = env("C3") {
        c.c3_per_s = x;
    }
    if let Some(x) = env("KI") {
        c.ki_per_s2 = x;
    }
    if let Some(x) = env("BUDGET") {
        c.force_gain_budget_per_s = if x > 0.0 { Some(x) } else { None };
    }
    if let Some(x) = env("OBS") {
        c.force_observer_rad_s = if x > 0.0 { Some(x) } else { None };
    }
    if std::env::var("EXACT").is_ok() {
        b.sensors = SensorParams::exact();
    }
    if let Some(x) = env("SEED") {
        b.sensors.seed = x as u64;
    }
    let only2 = std::env::var("ONLY2").is_ok();
    for n in ["abry16_test2", "abry16_test1", "abry16_test4", "abry16_test5", "abry16_test3"] {
        let sc = catalogue::scenario(n).unwrap();
        let tr = pneu_sim::run(&b, &sc, &RunOptions::default()).unwrap().trace;
        let m = stiffness(&tr, &sc).unwrap();
        let z: Vec<String> = m.iter().map(|m| format!("{:5.1}", m.z3_peak_pct_of_fext)).collect();
        let d: Vec<String> = m.iter().map(|m| format!("{:6.2}", m.dkcl_pct)).collect();
        let q: Vec<String> = m.iter().map(|m| format!("{:5.2}", m.qma_peak_g_per_s)).collect();
        let st: f64 = m.iter().map(|m| m.settling_time_s).fold(0.0, f64::max);
        println!(
            "{:14} z3% [{}] dK% [{}] qmApk [{}] defl {:.3} mm settle {:.3} osc {:.2} g/s",
            sc.name,
            z.join(" "),
            d.join(" "),
            q.join(" "),
            m[0].deflection_m * 1e3,
            st,
            osc(&tr, &sc)
        );
        if sc.name == "abry16_test2" {
            // z3 noise at rest, before the first step
            let v: Vec<f64> = tr
                .time_s
                .iter()
                .zip(tr.col("z3_n").unwrap())
                .filter(|(t, _)| **t > 0.5 && **t < 1.0)
                .map(|(_, z)| *z)
                .collect();
            let mu = v.iter().sum::<f64>() / v.len() as f64;
            let sd = (v.iter().map(|z| (z - mu) * (z - mu)).sum::<f64>() / v.len() as f64).sqrt();
            println!("{:14} z3 noise std at rest {sd:.1} N", "");
        }
        if only2 {
            return;
        }
    }
    let kcls = KclSweep { from: 3e4, to: 3e6, n: 41 }.values();
    let sc = catalogue::scenario("abry16_test6").unwrap();
    let res = sweep(&kcls, None, |&k| {
        let opt = RunOptions { tuning: Some((k, None)), ..RunOptions::default() };
        let tr = pneu_sim::run(&b, &sc, &opt).unwrap().trace;
        (stiffness(&tr, &sc).unwrap().remove(0), osc(&tr, &sc))
    });
    let dmax = res.iter().map(|r| r.0.dkcl_pct.abs()).fold(0.0, f64::max);
    let smax = res.iter().map(|r| r.0.settling_time_s).fold(0.0, f64::max);
    let omax = res.iter().map(|r| r.1).fold(0.0, f64::max);
    let worst: Vec<String> = res
        .iter()
        .filter(|r| r.1 > 1.0 || r.0.settling_time_s > 0.5)
        .map(|r| format!("{:.2e}:{:.1}/{:.2}", r.0.kcl_n_per_m, r.1, r.0.settling_time_s))
        .collect();
    let z3max = res.iter().map(|r| r.0.z3_peak_pct_of_fext).fold(0.0, f64::max);
    println!(
        "test6 max|dK| {dmax:.2} % settle {smax:.3} s osc {omax:.2} g/s z3max {z3max:.1} % bad {}",
        worst.join(" ")
    );
}
