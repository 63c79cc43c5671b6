//! The simulator: one plant derivative, one RK4 step of the realistic plant, [Abry16] test 1
//! (25 s simulated) on the realistic and the ideal bench, and the Fig. 16 sweep serial and
//! parallel.
#![allow(missing_docs, clippy::expect_used)] // a bench may stop on invalid defaults

use criterion::{Criterion, criterion_group, criterion_main};
use pneu_sim::bench::Abry16Bench;
use pneu_sim::bench::abry16::realistic_plant;
use pneu_sim::integrate::rk4_step;
use pneu_sim::plant::{Actuation, Driven, Plant, STATE_LEN};
use pneu_sim::run_abry16;
use pneu_sim::scenario::abry16;
use pneu_sim::sweep::sweep;
use std::hint::black_box;

fn benches(c: &mut Criterion) {
    let plant = Plant::new(realistic_plant()).expect("valid");
    let mut x = plant.rest_state(0.002, 4.3e5, 3.8e5, 300.0);
    x[1] = 0.05;
    let act = Actuation::Servo { voltage_p_v: 6.1, voltage_n_v: 4.2 };
    let mut dx = [0.0; STATE_LEN];
    c.bench_function("plant_derivative_realistic", |b| {
        b.iter(|| plant.derivatives(0.0, black_box(&x), black_box(&act), 300.0, &mut dx))
    });
    let sys = Driven { plant: &plant, actuation: act, motor_command_n: 300.0 };
    c.bench_function("plant_rk4_step_realistic", |b| {
        b.iter(|| {
            let mut y = x;
            rk4_step(&sys, 0.0, black_box(&mut y), 5e-4);
            y
        })
    });
    let mut g = c.benchmark_group("scenario");
    g.sample_size(10);
    let sc = abry16::test1();
    g.bench_function("abry16_test1_25s_realistic", |b| {
        b.iter(|| run_abry16(&Abry16Bench::realistic(), black_box(&sc)).expect("runs"))
    });
    g.bench_function("abry16_test1_25s_ideal", |b| {
        b.iter(|| run_abry16(&Abry16Bench::ideal(), black_box(&sc)).expect("runs"))
    });
    let kcls = abry16::test6_kcls(41);
    let bench = Abry16Bench::realistic();
    for (name, threads) in [("fig16_sweep_41_serial", Some(1)), ("fig16_sweep_41_parallel", None)] {
        g.bench_function(name, |b| {
            b.iter(|| {
                sweep(&kcls, threads, |&k| run_abry16(&bench, &abry16::test6_point(k)).map(|t| t.len()).unwrap_or(0))
            })
        });
    }
    g.finish();
}

criterion_group!(group, benches);
criterion_main!(group);
