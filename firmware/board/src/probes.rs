//! The size probes' workloads: one controller at one precision, stepped ten times on
//! `black_box` inputs, its outputs passed to `black_box`, so that its code stays in the image
//! and no other precision's arithmetic enters it. `firmware/run` subtracts the
//! `size_baseline` image from each probe's.

// each probe binary uses one of these
#![allow(dead_code)]

use pneu_core::Real;
use pneu_core::control::{
    Backstepping, BacksteppingParams, Measurement, PidSpring, PidSpringParams, PredictiveController, PredictiveParams,
    Reference, ServoController, SpringCommand,
};
use pneu_core::flow::FlowTable;

fn sink<T>(x: T) {
    core::hint::black_box(x);
}

fn input<T: Real>(_k: usize) -> Measurement<T> {
    // an opaque value of T: the constant is folded, the optimiser cannot see through the box
    let x = core::hint::black_box(T::from_f64(1e-4));
    Measurement {
        position_m: x,
        velocity_m_s: x,
        pressure_p_pa: T::from_f64(4e5) + x,
        pressure_n_pa: T::from_f64(4e5) - x,
    }
}

/// The [Abry16] servo controller with its table (the table is `data`: np, nu, floats).
pub fn servo<T: Real>(np: usize, nu: usize, data: &'static [T]) -> bool {
    let (Ok(table), Ok(law)) =
        (FlowTable::new(np, nu, data, T::from_f64(5.0)), Backstepping::new(BacksteppingParams::<T>::default()))
    else {
        return false;
    };
    let mut c = ServoController::new(law, table);
    for k in 0..10 {
        let r = Reference { stiffness_n_per_m: T::from_f64(3e5) + input::<T>(k).position_m, ..Reference::default() };
        let o = c.step(&input(k), &r);
        sink(o.voltage_p_v + o.voltage_n_v);
    }
    true
}

/// The [Zheng16] predictive controller.
pub fn predictive<T: Real>() -> bool {
    let Ok(mut c) = PredictiveController::new(PredictiveParams::<T>::default()) else { return false };
    let cmd = SpringCommand { stiffness_n_per_m: T::from_f64(15e3), equilibrium_m: T::from_f64(5e-3) };
    for k in 0..10 {
        let o = c.update(&input(k), &cmd);
        sink((o.a.predicted_pressure_pa + o.b.predicted_pressure_pa, o.a.valve.code()));
    }
    true
}

/// The [Zheng16] PID spring.
pub fn pid_spring<T: Real>() -> bool {
    let Ok(mut c) = PidSpring::new(PidSpringParams::<T>::default()) else { return false };
    let cmd = SpringCommand { stiffness_n_per_m: T::from_f64(15e3), equilibrium_m: T::from_f64(5e-3) };
    for k in 0..10 {
        let o = c.step(&input(k), &cmd);
        sink(o.voltage_v);
    }
    true
}

/// The rest of a size-probe image, around `$run` (a `bool` expression: the probe ran): the
/// board data, a panic handler and the entry, which exits with the probe's success.
macro_rules! probe_image {
    ($run:expr) => {
        #[allow(dead_code, unused_imports)] // only a table is used here
        mod data {
            include!(concat!(env!("OUT_DIR"), "/data.rs"));
        }

        #[panic_handler]
        fn panic(_: &core::panic::PanicInfo) -> ! {
            cortex_m_semihosting::debug::exit(cortex_m_semihosting::debug::EXIT_FAILURE);
            loop {}
        }

        #[cortex_m_rt::entry]
        fn main() -> ! {
            use cortex_m_semihosting::debug;
            let ok = $run;
            debug::exit(if ok { debug::EXIT_SUCCESS } else { debug::EXIT_FAILURE });
            loop {}
        }
    };
}
