//! Size probe: the servo controller in f64 (see `probes.rs`).
#![no_std]
#![no_main]

use cortex_m_rt::entry;
use cortex_m_semihosting::debug;

#[allow(dead_code, unused_imports)] // only a table is used here
mod data {
    include!(concat!(env!("OUT_DIR"), "/data.rs"));
}
#[path = "../probes.rs"]
mod probes;

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    debug::exit(debug::EXIT_FAILURE);
    loop {}
}

#[entry]
fn main() -> ! {
    let ok = probes::servo::<f64>(data::NP, data::NU, &data::TABLE_F64[..]);
    debug::exit(if ok { debug::EXIT_SUCCESS } else { debug::EXIT_FAILURE });
    loop {}
}
