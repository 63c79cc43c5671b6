//! Scaling of the simulator (printed for BENCHMARKS.md): [Abry16] test 1 on the realistic
//! bench against simulated duration and plant step (with the Table III results' change
//! against a 2.5e-5 s reference), and the Fig. 16 sweep against threads.
//! Usage: `cargo run --release -p pneu-sim --example timing`.
#![allow(missing_docs, clippy::unwrap_used)]

use std::time::Instant;

use pneu_sim::bench::Abry16Bench;
use pneu_sim::metrics::abry16_stiffness;
use pneu_sim::scenario::abry16;
use pneu_sim::{run_abry16, sweep::sweep};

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
    let b = Abry16Bench::realistic();
    println!("duration scaling (realistic bench, test 1 schedule):");
    for d in [5.0, 10.0, 25.0] {
        let mut sc = abry16::test1();
        sc.duration_s = d;
        let t = best_of(3, || {
            run_abry16(&b, &sc).unwrap();
        });
        println!(
            "  {d:5.1} s simulated: {t:.4} s wall, {:.0}x real time, {:.2} ms per simulated s",
            d / t,
            1e3 * t / d
        );
    }
    println!("plant-step scaling (test 1, 25 s):");
    let sc = abry16::test1();
    let reference: Vec<f64> =
        abry16_stiffness(&run_abry16(&Abry16Bench { plant_step_s: 2.5e-5, ..b }, &sc).unwrap(), &sc)
            .iter()
            .map(|m| m.kclm_n_per_m)
            .collect();
    for h in [1e-4, 2.5e-4, 5e-4, 1e-3] {
        let bh = Abry16Bench { plant_step_s: h, ..b };
        let t = best_of(3, || {
            run_abry16(&bh, &sc).unwrap();
        });
        let ms = abry16_stiffness(&run_abry16(&bh, &sc).unwrap(), &sc);
        let worst = ms.iter().zip(&reference).map(|(m, r)| ((m.kclm_n_per_m - r) / r).abs()).fold(0.0, f64::max);
        println!("  h = {h:.1e} s: {t:.4} s wall, {:.0}x real time, Kclm within {:.1e} of h = 2.5e-5", 25.0 / t, worst);
    }
    println!("sweep scaling (Fig. 16, 41 runs):");
    let kcls = abry16::test6_kcls(41);
    let t1 = best_of(3, || {
        sweep(&kcls, Some(1), |&k| run_abry16(&b, &abry16::test6_point(k)).unwrap().len());
    });
    for n in [1usize, 2] {
        let t = best_of(3, || {
            sweep(&kcls, Some(n), |&k| run_abry16(&b, &abry16::test6_point(k)).unwrap().len());
        });
        println!("  {n} thread(s): {t:.4} s wall, speed-up {:.2}x", t1 / t);
    }
}
