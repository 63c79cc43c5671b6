//! `step` never allocates: counted with a global allocator over many samples, including
//! faulty and saturating ones.
#![allow(unsafe_code)] // a GlobalAlloc impl is unsafe by definition

use std::alloc::{GlobalAlloc, Layout, System};

use pneu_core::control::{Backstepping, BacksteppingParams, Measurement, Reference, ServoController};
use pneu_core::flow::default_table;

struct Counting;

thread_local! {
    /// Allocations made by this thread: the tests run in parallel threads, and the test
    /// harness allocates on its own threads, so each test counts only its own.
    static MINE: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// This thread's allocation count.
fn allocs() -> usize {
    MINE.with(std::cell::Cell::get)
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        // `try_with`: a thread being torn down has no counter left, and is no test's
        let _ = MINE.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn step_does_not_allocate() {
    let law = Backstepping::new(BacksteppingParams::<f64>::default()).unwrap();
    let mut servo = ServoController::new(law, default_table::<f64>());
    let mut plain = law;
    let inputs: Vec<(Measurement<f64>, Reference<f64>)> = (0..5000)
        .map(|k| {
            let x = k as f64 * 0.01;
            let y = if k % 97 == 0 { f64::NAN } else { 0.02 * x.sin() };
            (
                Measurement {
                    position_m: y,
                    velocity_m_s: 0.1 * x.cos(),
                    pressure_p_pa: 3e5 + 2e5 * x.sin(),
                    pressure_n_pa: 4e5,
                },
                Reference { stiffness_n_per_m: 3e5, ..Reference::default() },
            )
        })
        .collect();
    let mut single = pneu_core::control::SingleValveController::new(law, default_table::<f64>()).unwrap();
    let before = allocs();
    let mut acc = 0.0;
    for (m, r) in &inputs {
        acc += servo.step(m, r).voltage_p_v;
        acc += single.step(m, r).voltage_v;
        acc += plain.step(m, r).flows.qm_n_kg_s;
        plain.set_tuning_min_damping(5e5 + acc.abs() % 1e5).unwrap();
    }
    let after = allocs();
    assert!(acc.is_finite());
    assert_eq!(after - before, 0, "step allocated {} times", after - before);
}

#[test]
fn energy_balance_predictive_update_does_not_allocate_and_stays_finite() {
    use pneu_core::control::{PredictiveController, PredictiveParams, SpringCommand};
    use pneu_core::thermal::ChamberThermal;
    let p = PredictiveParams::<f64> {
        thermal: ChamberThermal::EnergyBalance { heat_transfer_w_k: 0.1 },
        ..PredictiveParams::default()
    };
    let mut c = PredictiveController::new(p).unwrap();
    // a fill from atmosphere, with a bad sample now and then and a command change every 300
    let inputs: Vec<(Measurement<f64>, SpringCommand<f64>)> = (0..3000)
        .map(|k| {
            let pa = if k % 211 == 0 { f64::NAN } else { 1.013e5 + 40.0 * (k % 300) as f64 * 1e2 };
            let m = Measurement { position_m: 0.002, velocity_m_s: 0.01, pressure_p_pa: pa, pressure_n_pa: 1.2e5 };
            (m, SpringCommand { stiffness_n_per_m: 12e3 + 1e3 * (k / 300) as f64, equilibrium_m: 5e-3 })
        })
        .collect();
    let before = allocs();
    let mut acc = 0.0;
    for (m, cmd) in &inputs {
        let o = c.update(m, cmd);
        acc += o.a.predicted_pressure_pa + o.b.target_mass_kg;
    }
    let after = allocs();
    assert_eq!(after - before, 0, "update allocated {} times", after - before);
    assert!(acc.is_finite());
    let est = c.mass_estimates().unwrap();
    assert!(est.mass_a_kg.is_finite() && est.mass_a_kg > 0.0 && est.mass_b_kg > 0.0);
}
