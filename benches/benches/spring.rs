//! Per-call cost of the \[Zheng16\] pieces: nozzle flow, pressure predictor (choked closed form
//! and unchoked RK4), spring inverse, and one predictive-controller update.
#![allow(missing_docs, clippy::expect_used)] // a bench may stop on invalid defaults

use criterion::{Criterion, criterion_group, criterion_main};
use pneu_core::control::{Measurement, PredictiveController, PredictiveParams, SpringCommand};
use pneu_core::flow::{Nozzle, NozzleParams};
use pneu_core::predictor::{Predictor, PredictorParams, ValvePosition};
use pneu_core::spring::{Spring, SpringParams, StiffnessAt};
use pneu_core::thermal::ChamberThermal;
use std::hint::black_box;

fn benches(c: &mut Criterion) {
    let n = Nozzle::new(NozzleParams::<f64>::default()).expect("valid");
    c.bench_function("nozzle_mass_flow_subsonic_f64", |b| {
        b.iter(|| black_box(n.mass_flow(black_box(2.5e-6), black_box(6e5), black_box(4e5))))
    });
    let p = Predictor::new(PredictorParams::<f64>::default()).expect("valid");
    let v = 2.07e-5;
    c.bench_function("predict_choked_closed_form_f64", |b| {
        b.iter(|| black_box(p.predict(black_box(1.2e5), v, 1e-6, ValvePosition::Supply, black_box(0.005))))
    });
    c.bench_function("predict_unchoked_rk4_f64", |b| {
        b.iter(|| black_box(p.predict(black_box(4e5), v, 1e-6, ValvePosition::Supply, black_box(0.005))))
    });
    let exact =
        Predictor::new(PredictorParams::<f64> { use_flux_table: false, ..PredictorParams::default() }).expect("valid");
    c.bench_function("predict_unchoked_rk4_exact_powf_f64", |b| {
        b.iter(|| black_box(exact.predict(black_box(4e5), v, 1e-6, ValvePosition::Supply, black_box(0.005))))
    });
    let p32 = Predictor::new(PredictorParams::<f32>::default()).expect("valid");
    c.bench_function("predict_unchoked_rk4_f32", |b| {
        b.iter(|| black_box(p32.predict(black_box(4e5), 2.07e-5, 1e-6, ValvePosition::Supply, black_box(0.005))))
    });
    let s = Spring::new(SpringParams::<f64>::default()).expect("valid");
    c.bench_function("spring_inverse_f64", |b| {
        b.iter(|| black_box(s.masses_for(black_box(15e3), black_box(5e-3), 0.0, StiffnessAt::Equilibrium)))
    });
    let mut ctl = PredictiveController::new(PredictiveParams::<f64>::default()).expect("valid");
    let m = Measurement { position_m: 0.0, velocity_m_s: 0.01, pressure_p_pa: 2e5, pressure_n_pa: 2e5 };
    let mut k = 0u32;
    c.bench_function("predictive_update_open_valves_f64", |b| {
        b.iter(|| {
            // alternate two commands so that both valves stay open and predict every call
            k = k.wrapping_add(1);
            let cmd = SpringCommand { stiffness_n_per_m: if k & 1 == 0 { 15e3 } else { 15.5e3 }, equilibrium_m: 5e-3 };
            black_box(ctl.update(black_box(&m), &cmd))
        })
    });
    // the same sample with the energy-balance thermal model (mass estimate and (p, m)
    // prediction), beside the isothermal one above
    let warm = PredictiveParams::<f64> {
        thermal: ChamberThermal::EnergyBalance { heat_transfer_w_k: 0.1 },
        ..PredictiveParams::default()
    };
    let mut ctl = PredictiveController::new(warm).expect("valid");
    c.bench_function("predictive_update_open_valves_energy_balance_f64", |b| {
        b.iter(|| {
            k = k.wrapping_add(1);
            let cmd = SpringCommand { stiffness_n_per_m: if k & 1 == 0 { 15e3 } else { 15.5e3 }, equilibrium_m: 5e-3 };
            black_box(ctl.update(black_box(&m), &cmd))
        })
    });
}

criterion_group!(group, benches);
criterion_main!(group);
