//! Size probe: the controller (law + A-T inverse + flow-table inverse) stepped on volatile
//! inputs. `firmware/run` subtracts the `size_baseline` image to get the controller's flash.
#![no_std]
#![no_main]

use cortex_m_rt::entry;
use cortex_m_semihosting::debug;
use pneu_core::control::{Backstepping, BacksteppingParams, Measurement, Reference, ServoController};
use pneu_core::flow::FlowTable;

#[allow(dead_code)] // only the table is used here
mod data {
    include!(concat!(env!("OUT_DIR"), "/data.rs"));
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    debug::exit(debug::EXIT_FAILURE);
    loop {}
}

static mut SINK: f32 = 0.0;

#[entry]
fn main() -> ! {
    let (Ok(table), Ok(law)) = (
        FlowTable::new(data::NP, data::NU, &data::TABLE[..], 5.0),
        Backstepping::new(BacksteppingParams::<f32>::default()),
    ) else {
        debug::exit(debug::EXIT_FAILURE);
        loop {}
    };
    let mut c = ServoController::new(law, table);
    for k in 0..10 {
        let x = core::hint::black_box(k as f32 * 1e-4);
        let m = Measurement { position_m: x, velocity_m_s: x, pressure_p_pa: 4e5 + x, pressure_n_pa: 4e5 - x };
        let r = Reference { stiffness_n_per_m: 3e5 + x, ..Reference::default() };
        let o = c.step(&m, &r);
        // SAFETY: single-threaded bare-metal write to a sink the optimiser must keep
        unsafe { core::ptr::write_volatile(&raw mut SINK, o.voltage_p_v + o.voltage_n_v) };
    }
    debug::exit(debug::EXIT_SUCCESS);
    loop {}
}
