//! pneu-core on an emulated Cortex-M board (QEMU, semihosting): runs the \[Abry16\] controller
//! with the flow-table inverse in closed loop with an on-target plant, and the \[Zheng16\]
//! predictive controller on a sequence recorded by pneu-sim; prints the digests, compares them
//! with the host's, reports stack use per step and (Cortex-M4F) instructions per step, and
//! exits non-zero on any mismatch or panic.
#![no_std]
#![no_main]

use core::fmt::Write as _;

use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hio};
use pneu_core::control::{Backstepping, BacksteppingParams, Measurement, Reference, ServoController};
use pneu_core::flow::FlowTable;
use pneu_fw_common::{abry16_closed_loop, capi_workload, zheng16_replay};

mod data {
    include!(concat!(env!("OUT_DIR"), "/data.rs"));
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    if let Ok(mut out) = hio::hstdout() {
        let _ = writeln!(out, "PANIC: {info}");
    }
    debug::exit(debug::EXIT_FAILURE);
    loop {}
}

const PAINT: u32 = 0xDEAD_BEEF;
const PAINT_BYTES: usize = 4096;

/// Paints `PAINT_BYTES` below the current stack pointer (leaving 128 bytes for this frame).
#[inline(never)]
fn paint() -> usize {
    let sp = cortex_m::register::msp::read() as usize - 128;
    let lo = sp - PAINT_BYTES;
    for a in (lo..sp).step_by(4) {
        // SAFETY: inside the stack region of RAM, below the live frames.
        unsafe { core::ptr::write_volatile(a as *mut u32, PAINT) };
    }
    sp
}

/// Bytes of the painted region that were overwritten since `paint` returned `top`.
#[inline(never)]
fn used(top: usize) -> usize {
    let lo = top - PAINT_BYTES;
    let mut a = lo;
    // SAFETY: the same region `paint` wrote.
    while a < top && unsafe { core::ptr::read_volatile(a as *const u32) } == PAINT {
        a += 4;
    }
    top - a
}

/// One controller sample behind a call boundary, so its frame lies in the painted region.
#[inline(never)]
fn step_once(
    s: &mut ServoController<f32, &'static [f32]>,
    m: &Measurement<f32>,
    r: &Reference<f32>,
) -> pneu_core::control::ServoOutput<f32> {
    s.step(m, r)
}

#[entry]
fn main() -> ! {
    let mut out = match hio::hstdout() {
        Ok(o) => o,
        Err(_) => {
            debug::exit(debug::EXIT_FAILURE);
            loop {}
        }
    };
    let board = if cfg!(feature = "board-mps2-an386") {
        "mps2-an386 (Cortex-M4F, f32 hardware FPU)"
    } else if cfg!(feature = "board-lm3s6965") {
        "lm3s6965evb (Cortex-M3, soft f32)"
    } else {
        "microbit (Cortex-M0, soft f32)"
    };
    let _ = writeln!(out, "pneu firmware on {board}");
    let Ok(table) = FlowTable::new(data::NP, data::NU, &data::TABLE[..], 5.0) else {
        let _ = writeln!(out, "FAIL: the embedded flow table is invalid");
        debug::exit(debug::EXIT_FAILURE);
        loop {}
    };

    // 1. stack use of one controller step (law + A-T inverse + two table inverses)
    let Ok(law) = Backstepping::new(BacksteppingParams::<f32>::default()) else {
        debug::exit(debug::EXIT_FAILURE);
        loop {}
    };
    let mut probe = ServoController::new(law, table.clone());
    let top = paint();
    let mut acc = 0.0_f32;
    for k in 0..200 {
        let m =
            Measurement { position_m: 1e-5 * k as f32, velocity_m_s: 0.01, pressure_p_pa: 4.2e5, pressure_n_pa: 3.9e5 };
        let r = Reference { stiffness_n_per_m: 3e5, ..Reference::default() };
        acc += step_once(core::hint::black_box(&mut probe), &m, &r).voltage_p_v;
    }
    let stack = used(top);
    let _ = writeln!(out, "stack per step: {stack} bytes (painted region {PAINT_BYTES}; {acc:.3})");

    // 2. the [Abry16] closed loop, timing each step with SysTick (QEMU -icount: exact)
    #[allow(unused_mut)] // only counted on the Cortex-M4F board
    let mut ticks_total: u64 = 0;
    #[allow(unused_mut)]
    let mut ticks_max: u32 = 0;
    #[cfg(feature = "board-mps2-an386")]
    let mut syst = {
        let mut cp = cortex_m::Peripherals::take().map(|p| p.SYST);
        if let Some(s) = cp.as_mut() {
            s.set_clock_source(cortex_m::peripheral::syst::SystClkSource::Core);
            s.set_reload(0x00FF_FFFF);
            s.clear_current();
            s.enable_counter();
        }
        cp
    };
    let d1 = abry16_closed_loop(table, |s, m, r| {
        #[cfg(feature = "board-mps2-an386")]
        {
            let t0 = cortex_m::peripheral::SYST::get_current();
            let o = s.step(m, r);
            let t1 = cortex_m::peripheral::SYST::get_current();
            let dt = t0.wrapping_sub(t1) & 0x00FF_FFFF;
            ticks_total += dt as u64;
            ticks_max = ticks_max.max(dt);
            let _ = &mut syst;
            o
        }
        #[cfg(not(feature = "board-mps2-an386"))]
        {
            s.step(m, r)
        }
    });
    let n = pneu_fw_common::ABRY16_SAMPLES as u64;
    if ticks_total > 0 {
        // mps2-an386 runs SysTick on its 25 MHz CPU clock; with -icount shift=0 one
        // instruction takes 1 ns, so one tick is 40 instructions
        let _ = writeln!(
            out,
            "instructions per step: mean {} max {} ({} SysTick ticks x 40 over {n} steps)",
            ticks_total * 40 / n,
            ticks_max as u64 * 40,
            ticks_total
        );
    }
    let ok1 = d1.0 == data::EXPECTED_ABRY16;
    let _ = writeln!(
        out,
        "abry16 closed loop ({n} samples): digest {:016x}, host {:016x}: {}",
        d1.0,
        data::EXPECTED_ABRY16,
        if ok1 { "MATCH" } else { "MISMATCH" }
    );

    // 3. the [Zheng16] predictive controller on the recorded sequence
    let d2 = zheng16_replay(&data::SEQ, data::COMMAND_AT);
    let ok2 = d2.0 == data::EXPECTED_ZHENG16;
    let _ = writeln!(
        out,
        "zheng16 replay ({} samples): digest {:016x}, host {:016x}: {}",
        data::SEQ.len() / 4,
        d2.0,
        data::EXPECTED_ZHENG16,
        if ok2 { "MATCH" } else { "MISMATCH" }
    );
    // 4. the workload the C example repeats through the C interface (crates/pneu-c)
    let d3 = capi_workload();
    let mut ok3 = true;
    for (name, (got, want)) in ["servo", "predictive", "pid spring"].iter().zip(d3.iter().zip(data::EXPECTED_CAPI)) {
        let m = got.0 == want;
        ok3 &= m;
        let _ = writeln!(
            out,
            "C-interface workload, {name} (Rust): digest {:016x}, host {want:016x}: {}",
            got.0,
            if m { "MATCH" } else { "MISMATCH" }
        );
    }
    debug::exit(if ok1 && ok2 && ok3 { debug::EXIT_SUCCESS } else { debug::EXIT_FAILURE });
    loop {}
}
