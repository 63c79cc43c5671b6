//! `step` never allocates: counted with a global allocator over many samples, including
//! faulty and saturating ones.
#![allow(unsafe_code)] // a GlobalAlloc impl is unsafe by definition

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use pneu_core::control::{Backstepping, BacksteppingParams, Measurement, Reference, ServoController};
use pneu_core::flow::default_table;

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::SeqCst);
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
    let before = ALLOCS.load(Ordering::SeqCst);
    let mut acc = 0.0;
    for (m, r) in &inputs {
        acc += servo.step(m, r).voltage_p_v;
        acc += plain.step(m, r).flows.qm_n_kg_s;
        plain.set_tuning_min_damping(5e5 + acc.abs() % 1e5).unwrap();
    }
    let after = ALLOCS.load(Ordering::SeqCst);
    assert!(acc.is_finite());
    assert_eq!(after - before, 0, "step allocated {} times", after - before);
}
