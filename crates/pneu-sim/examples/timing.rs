//! Scaling of the simulator (printed for BENCHMARKS.md): \[Abry16\] test 1 on the realistic
//! bench against simulated duration and plant step (with the Table III results' change
//! against a 2.5e-5 s reference), and the Fig. 16 sweep against threads.
//! Usage: `cargo run --release -p pneu-sim --example timing`.
#![allow(missing_docs, clippy::unwrap_used)]

use std::time::Instant;

use pneu_sim::bench::Bench;
use pneu_sim::bench::stability::PlantStep;
use pneu_sim::metrics::stiffness;
use pneu_sim::reproduce::KclSweep;
use pneu_sim::scenario::Scenario;
use pneu_sim::{RunOptions, catalogue, sweep::sweep};

fn run(b: &Bench, sc: &Scenario) -> pneu_sim::record::Trace {
    pneu_sim::run(b, sc, &RunOptions::default()).unwrap().trace
}

fn point(b: &Bench, k: f64) -> usize {
    let sc = catalogue::scenario("abry16_test6").unwrap();
    pneu_sim::run(b, &sc, &RunOptions { tuning: Some((k, None)), ..RunOptions::default() }).unwrap().trace.len()
}

fn best_of(n: usize, f: impl Fn()) -> f64 {
    (0..n)
        .map(|_| {
            let t0 = Instant::now();
            f();
            t0.elapsed().as_secs_f64()
        })
        .fold(f64::MAX, f64::min)
}

fn main() {
    let b = catalogue::bench("abry16_realistic").unwrap();
    println!("duration scaling (realistic bench, test 1 schedule):");
    for d in [5.0, 10.0, 25.0] {
        let mut sc = catalogue::scenario("abry16_test1").unwrap();
        sc.duration_s = d;
        let t = best_of(3, || {
            run(&b, &sc);
        });
        println!(
            "  {d:5.1} s simulated: {t:.4} s wall, {:.0}x real time, {:.2} ms per simulated s",
            d / t,
            1e3 * t / d
        );
    }
    println!("plant-step scaling (test 1, 25 s):");
    let sc = catalogue::scenario("abry16_test1").unwrap();
    let reference: Vec<f64> =
        stiffness(&run(&Bench { plant_step_s: PlantStep::Seconds(2.5e-5), ..b.clone() }, &sc), &sc)
            .unwrap()
            .iter()
            .map(|m| m.kclm_n_per_m)
            .collect();
    for h in [1e-4, 2.5e-4, 5e-4, 1e-3] {
        let bh = Bench { plant_step_s: PlantStep::Seconds(h), ..b.clone() };
        let t = best_of(3, || {
            run(&bh, &sc);
        });
        let ms = stiffness(&run(&bh, &sc), &sc).unwrap();
        let worst = ms.iter().zip(&reference).map(|(m, r)| ((m.kclm_n_per_m - r) / r).abs()).fold(0.0, f64::max);
        println!("  h = {h:.1e} s: {t:.4} s wall, {:.0}x real time, Kclm within {:.1e} of h = 2.5e-5", 25.0 / t, worst);
    }
    println!("sweep scaling (Fig. 16, 41 runs):");
    let kcls = KclSweep { from: 3e4, to: 3e6, n: 41 }.values();
    let t1 = best_of(3, || {
        sweep(&kcls, Some(1), |&k| point(&b, k));
    });
    for n in [1usize, 2] {
        let t = best_of(3, || {
            sweep(&kcls, Some(n), |&k| point(&b, k));
        });
        println!("  {n} thread(s): {t:.4} s wall, speed-up {:.2}x", t1 / t);
    }
}
