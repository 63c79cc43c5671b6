//! Size baseline: the probe's scaffolding without the controller.
#![no_std]
#![no_main]

use cortex_m_rt::entry;
use cortex_m_semihosting::debug;

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    debug::exit(debug::EXIT_FAILURE);
    loop {}
}

static mut SINK: f32 = 0.0;

#[entry]
fn main() -> ! {
    for k in 0..10 {
        let x = core::hint::black_box(k as f32 * 1e-4);
        // SAFETY: single-threaded bare-metal write to a sink the optimiser must keep
        unsafe { core::ptr::write_volatile(&raw mut SINK, x + 1.0) };
    }
    debug::exit(debug::EXIT_SUCCESS);
    loop {}
}
