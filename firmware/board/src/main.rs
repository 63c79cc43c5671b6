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
use pneu_fw_common::{abry16_closed_loop, capi_workload, single_rod_params, zheng16_replay};

#[allow(dead_code, unused_imports)] // the probes use the other tables
mod data {
    include!(concat!(env!("OUT_DIR"), "/data.rs"));
}
mod timing;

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

/// Runs `f` with its frames in a freshly painted stack region; returns the bytes it used.
#[inline(never)]
fn stack_of(f: &mut dyn FnMut()) -> usize {
    let top = paint();
    f();
    used(top)
}

/// One controller at one precision: instructions per step (mean, max) over its workload and
/// the stack of its steps.
struct Cost {
    steps: timing::Stats,
    stack: usize,
}

fn t<T: pneu_core::Real>(x: f32) -> T {
    T::from_f64(x as f64)
}

fn meas<T: pneu_core::Real>(m: &Measurement<f32>) -> Measurement<T> {
    Measurement {
        position_m: t(m.position_m),
        velocity_m_s: t(m.velocity_m_s),
        pressure_p_pa: t(m.pressure_p_pa),
        pressure_n_pa: t(m.pressure_n_pa),
    }
}

/// The [Abry16] servo controller (law + A-T inverse + both table inverses) on the C
/// interface's measurement sequence.
#[inline(never)]
fn servo_cost<T: pneu_core::Real>(timer: &timing::Timer) -> Option<Cost> {
    let law = Backstepping::new(BacksteppingParams::<T>::default()).ok()?;
    let mut c = ServoController::new(law, pneu_core::flow::default_table::<T>());
    let r = Reference { stiffness_n_per_m: t(3e5), ..Reference::default() };
    let mut steps = timing::Stats::default();
    for k in 0..pneu_fw_common::CAPI_SAMPLES {
        let m = meas::<T>(&pneu_fw_common::capi_measurement(k, false));
        let (o, n) = timer.measure(|| c.step(&m, &r));
        core::hint::black_box(o);
        steps.add(n);
    }
    let m = meas::<T>(&pneu_fw_common::capi_measurement(3, false));
    let stack = stack_of(&mut || {
        for _ in 0..20 {
            core::hint::black_box(c.step(core::hint::black_box(&m), &r));
        }
    });
    Some(Cost { steps, stack })
}

/// The [Zheng16] predictive controller on the recorded sequence through the charge (its worst
/// steps are the predictions while the valves are open).
#[inline(never)]
fn predictive_cost<T: pneu_core::Real>(timer: &timing::Timer) -> Option<Cost> {
    use pneu_core::control::{PredictiveController, PredictiveParams, SpringCommand};
    let p =
        PredictiveParams::<T> { control_period_s: t(0.5e-3), opening_time_s: t(1e-3), ..PredictiveParams::default() };
    let mut c = PredictiveController::new(p).ok()?;
    let cmd = SpringCommand { stiffness_n_per_m: t(15e3), equilibrium_m: t(5e-3) };
    let mut steps = timing::Stats::default();
    for s in data::SEQ.chunks_exact(4).skip(data::COMMAND_AT) {
        let m =
            meas::<T>(&Measurement { position_m: s[0], velocity_m_s: s[1], pressure_p_pa: s[2], pressure_n_pa: s[3] });
        let (o, n) = timer.measure(|| c.update(&m, &cmd));
        core::hint::black_box(o);
        steps.add(n);
    }
    c.reset();
    let s = &data::SEQ[4 * data::COMMAND_AT..4 * data::COMMAND_AT + 4];
    let m = meas::<T>(&Measurement { position_m: s[0], velocity_m_s: s[1], pressure_p_pa: s[2], pressure_n_pa: s[3] });
    let stack = stack_of(&mut || {
        for _ in 0..20 {
            core::hint::black_box(c.update(core::hint::black_box(&m), &cmd));
        }
    });
    Some(Cost { steps, stack })
}

/// The [Zheng16] PID spring on the C interface's measurement sequence.
#[inline(never)]
fn pid_cost<T: pneu_core::Real>(timer: &timing::Timer) -> Option<Cost> {
    use pneu_core::control::{PidSpring, PidSpringParams, SpringCommand};
    let mut c = PidSpring::new(PidSpringParams::<T>::default()).ok()?;
    let cmd = SpringCommand { stiffness_n_per_m: t(15e3), equilibrium_m: t(5e-3) };
    let mut steps = timing::Stats::default();
    for k in 0..pneu_fw_common::CAPI_SAMPLES {
        let m = meas::<T>(&pneu_fw_common::capi_measurement(k, true));
        let (o, n) = timer.measure(|| c.step(&m, &cmd));
        core::hint::black_box(o);
        steps.add(n);
    }
    let m = meas::<T>(&pneu_fw_common::capi_measurement(3, true));
    let stack = stack_of(&mut || {
        for _ in 0..20 {
            core::hint::black_box(c.step(core::hint::black_box(&m), &cmd));
        }
    });
    Some(Cost { steps, stack })
}

/// Writes `what`'s digest beside the host's and says whether they match.
fn matches(out: &mut impl core::fmt::Write, what: core::fmt::Arguments<'_>, got: u64, host: u64) -> bool {
    let ok = got == host;
    let _ = writeln!(out, "{what}: digest {got:016x}, host {host:016x}: {}", if ok { "MATCH" } else { "MISMATCH" });
    ok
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

    // 2. every controller at both precisions: instructions per step and stack
    let timer = cortex_m::Peripherals::take().and_then(|p| timing::Timer::start(p.SYST));
    if let Some(timer) = &timer {
        let m = timer.milli_instructions_per_tick();
        let _ = writeln!(out, "SysTick: {}.{:03} instructions per tick on this board", m / 1000, m % 1000);
        let costs: [(&str, &str, Option<Cost>); 6] = [
            ("servo", "f32", servo_cost::<f32>(timer)),
            ("servo", "f64", servo_cost::<f64>(timer)),
            ("predictive", "f32", predictive_cost::<f32>(timer)),
            ("predictive", "f64", predictive_cost::<f64>(timer)),
            ("pid_spring", "f32", pid_cost::<f32>(timer)),
            ("pid_spring", "f64", pid_cost::<f64>(timer)),
        ];
        for (name, prec, c) in costs {
            match c {
                Some(c) => {
                    let _ = writeln!(
                        out,
                        "controller {name} {prec}: instructions per step mean {} max {}, stack {} bytes",
                        c.steps.mean(),
                        c.steps.max(),
                        c.stack
                    );
                }
                None => {
                    let _ = writeln!(out, "FAIL: controller {name} {prec} could not be built");
                }
            }
        }
    } else {
        let _ = writeln!(out, "SysTick does not run on this board model: no instruction counts");
    }

    // 3. the [Abry16] closed loop, each step timed
    let table1 = table.clone();
    let mut steps = timing::Stats::default();
    let d1 = abry16_closed_loop(BacksteppingParams::default(), table, |s, m, r| match &timer {
        Some(tm) => {
            let (o, n) = tm.measure(|| s.step(m, r));
            steps.add(n);
            o
        }
        None => s.step(m, r),
    });
    let n = pneu_fw_common::ABRY16_SAMPLES as u64;
    if timer.is_some() {
        let _ =
            writeln!(out, "instructions per step: mean {} max {} (closed loop, {n} steps)", steps.mean(), steps.max());
    }
    let ok1 = matches(&mut out, format_args!("abry16 closed loop ({n} samples)"), d1.0, data::EXPECTED_ABRY16);

    // 3b. the same loop with the law on one 5/3 valve, each step timed
    let table2 = table1.clone();
    let mut steps1 = timing::Stats::default();
    let d1b = pneu_fw_common::abry16_single_valve_loop(table1, |s, m, r| match &timer {
        Some(tm) => {
            let (o, n) = tm.measure(|| s.step(m, r));
            steps1.add(n);
            o
        }
        None => s.step(m, r),
    });
    if timer.is_some() {
        let _ = writeln!(
            out,
            "instructions per step, one 5/3 valve: mean {} max {} (closed loop, {n} steps)",
            steps1.mean(),
            steps1.max()
        );
    }
    let ok1b =
        matches(&mut out, format_args!("abry16 single-valve loop ({n} samples)"), d1b.0, data::EXPECTED_SINGLE_VALVE);

    // 3c. the same loop on a single-rod cylinder (the generalised A-T transform)
    let d1c = abry16_closed_loop(single_rod_params(), table2, |s, m, r| s.step(m, r));
    let ok1c =
        matches(&mut out, format_args!("abry16 single-rod loop ({n} samples)"), d1c.0, data::EXPECTED_SINGLE_ROD);

    // 4. the [Zheng16] predictive controller on the recorded sequence
    let d2 = zheng16_replay(&data::SEQ, data::COMMAND_AT);
    let seq = data::SEQ.len() / 4;
    let ok2 = matches(&mut out, format_args!("zheng16 replay ({seq} samples)"), d2.0, data::EXPECTED_ZHENG16);
    // 5. the workload the C example repeats through the C interface (crates/pneu-c)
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
    debug::exit(if ok1 && ok1b && ok1c && ok2 && ok3 { debug::EXIT_SUCCESS } else { debug::EXIT_FAILURE });
    loop {}
}
