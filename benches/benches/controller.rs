//! Per-sample cost of the \[Abry16\] controller, with and without the flow-table inverse.
#![allow(missing_docs, clippy::expect_used)] // a bench may stop on invalid defaults

use criterion::{Criterion, criterion_group, criterion_main};
use pneu_core::Real;
use pneu_core::control::{Backstepping, BacksteppingParams, FlowLimits, Measurement, Reference, ServoController};
use pneu_core::flow::default_table;
use std::hint::black_box;

fn inputs<T: Real>(k: usize) -> (Measurement<T>, Reference<T>) {
    let x = k as f64 * 1e-3;
    let f = T::from_f64;
    (
        Measurement {
            position_m: f(0.001 * x.sin()),
            velocity_m_s: f(0.02 * x.cos()),
            pressure_p_pa: f(4.2e5),
            pressure_n_pa: f(3.9e5),
        },
        Reference { stiffness_n_per_m: f(3e5), ..Reference::default() },
    )
}

fn bench_step<T: Real>(c: &mut Criterion, name: &str) {
    let law = Backstepping::new(BacksteppingParams::<T>::default()).expect("defaults are valid");
    let mut servo = ServoController::new(law, default_table::<T>());
    let mut law = law;
    let mut k = 0usize;
    c.bench_function(&format!("backstepping_step_{name}"), |b| {
        b.iter(|| {
            k = k.wrapping_add(1);
            let (m, r) = inputs::<T>(k & 1023);
            black_box(law.step(black_box(&m), black_box(&r)))
        })
    });
    c.bench_function(&format!("servo_step_with_table_{name}"), |b| {
        b.iter(|| {
            k = k.wrapping_add(1);
            let (m, r) = inputs::<T>(k & 1023);
            black_box(servo.step(black_box(&m), black_box(&r)))
        })
    });
    // the same steps on precomputed inputs: the benches above also time the sin/cos that make
    // their inputs (about a fifth of the law's figure)
    let pre: Vec<_> = (0..1024).map(inputs::<T>).collect();
    c.bench_function(&format!("backstepping_step_precomputed_inputs_{name}"), |b| {
        b.iter(|| {
            k = k.wrapping_add(1);
            let (m, r) = &pre[k & 1023];
            black_box(law.step(black_box(m), black_box(r)))
        })
    });
    c.bench_function(&format!("servo_step_with_table_precomputed_inputs_{name}"), |b| {
        b.iter(|| {
            k = k.wrapping_add(1);
            let (m, r) = &pre[k & 1023];
            black_box(servo.step(black_box(m), black_box(r)))
        })
    });
    // the servo step as it was before each pressure was bracketed once: four brackets of the
    // same two pressures (two for the limits, two in the inverses), for the same-run ratio
    let table = default_table::<T>();
    c.bench_function(&format!("servo_step_bracketing_each_call_precomputed_inputs_{name}"), |b| {
        b.iter(|| {
            k = k.wrapping_add(1);
            let (m, r) = &pre[k & 1023];
            let (m, r) = (black_box(m), black_box(r));
            let lim =
                FlowLimits { p_kg_s: table.flow_range(m.pressure_p_pa), n_kg_s: table.flow_range(m.pressure_n_pa) };
            let law = law.step_with_limits(m, r, &lim);
            let cp = table.voltage(m.pressure_p_pa, law.flows.qm_p_kg_s);
            let cn = table.voltage(m.pressure_n_pa, law.flows.qm_n_kg_s);
            black_box((law, cp, cn))
        })
    });
}

/// The law on a single-rod cylinder (the general stiffness channel of `pneu_core::cylinder`)
/// beside the symmetric law on the same inputs, for the same-run ratio.
fn bench_single_rod(c: &mut Criterion) {
    let p = BacksteppingParams { cylinder: pneu_core::CylinderParams::single_rod_example(), ..Default::default() };
    let mut single = Backstepping::new(p).expect("valid single-rod cylinder");
    let mut symmetric = Backstepping::new(BacksteppingParams::<f64>::default()).expect("defaults are valid");
    let pre: Vec<_> = (0..1024).map(inputs::<f64>).collect();
    let mut k = 0usize;
    for (name, law) in [("symmetric", &mut symmetric), ("single_rod", &mut single)] {
        c.bench_function(&format!("backstepping_step_{name}_precomputed_inputs_f64"), |b| {
            b.iter(|| {
                k = k.wrapping_add(1);
                let (m, r) = &pre[k & 1023];
                black_box(law.step(black_box(m), black_box(r)))
            })
        });
    }
}

fn benches(c: &mut Criterion) {
    bench_step::<f64>(c, "f64");
    bench_step::<f32>(c, "f32");
    bench_single_rod(c);
    let t = default_table::<f64>();
    c.bench_function("table_inverse_f64", |b| b.iter(|| black_box(t.voltage(black_box(4.3e5), black_box(0.004)))));
}

criterion_group!(group, benches);
criterion_main!(group);
