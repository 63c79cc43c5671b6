//! Instructions per controller step on any board, from SysTick under QEMU's `-icount shift=0`
//! (every instruction takes exactly 1 ns of virtual time). SysTick counts the board's core
//! clock, whose rate differs per board model; the ratio of instructions to ticks is measured
//! once on a counted loop of 4 000 `nop`s, then every timed step is converted with it.

use cortex_m::peripheral::SYST;
use cortex_m::peripheral::syst::SystClkSource;

/// A running SysTick and the instructions per tick measured on this board.
pub struct Timer {
    _syst: SYST,
    /// Instructions per tick × 1000 (the microbit's 16 MHz clock gives 62.5).
    milli_instructions_per_tick: u64,
}

const RELOAD: u32 = 0x00FF_FFFF;
/// Instructions of the calibration loop (and the two SysTick reads around it, a few more).
const CALIBRATION_INSTRUCTIONS: u32 = 4161;

#[inline(always)]
fn now() -> u32 {
    SYST::get_current()
}

#[inline(always)]
fn ticks(t0: u32, t1: u32) -> u32 {
    // SysTick counts down and wraps at 2^24
    t0.wrapping_sub(t1) & RELOAD
}

impl Timer {
    /// Starts SysTick on the core clock and calibrates it; `None` without the peripherals or
    /// when SysTick does not advance (a board model without it).
    #[inline(never)]
    pub fn start(mut syst: SYST) -> Option<Timer> {
        syst.set_clock_source(SystClkSource::Core);
        syst.set_reload(RELOAD);
        syst.clear_current();
        syst.enable_counter();
        let t0 = now();
        // SAFETY: a counted loop of nops in r0 only (declared clobbered); no memory touched.
        // 1 + 80 * (50 + 2) = 4161 instructions (short branches, valid on ARMv6-M too)
        unsafe {
            core::arch::asm!(
                "movs r0, #80",
                "2:",
                ".rept 50",
                "nop",
                ".endr",
                "subs r0, #1",
                "bne 2b",
                out("r0") _,
                options(nomem, nostack),
            )
        };
        let t = ticks(t0, now());
        if t == 0 {
            return None;
        }
        // 1 GHz virtual against a core clock of tens of MHz: tens of instructions per tick
        let milli = (u64::from(CALIBRATION_INSTRUCTIONS) * 1000 + u64::from(t) / 2) / u64::from(t);
        Some(Timer { _syst: syst, milli_instructions_per_tick: milli.max(1) })
    }

    /// Instructions per SysTick tick on this board, × 1000.
    pub fn milli_instructions_per_tick(&self) -> u64 {
        self.milli_instructions_per_tick
    }

    /// Runs `f` and returns its result and the instructions it took.
    #[inline(always)]
    pub fn measure<R>(&self, f: impl FnOnce() -> R) -> (R, u64) {
        let t0 = now();
        let r = f();
        let t = ticks(t0, now());
        (r, (u64::from(t) * self.milli_instructions_per_tick + 500) / 1000)
    }
}

/// Mean and maximum of per-step instruction counts.
#[derive(Default, Clone, Copy)]
pub struct Stats {
    total: u64,
    max: u64,
    n: u64,
}

impl Stats {
    /// Adds one step.
    pub fn add(&mut self, instructions: u64) {
        self.total += instructions;
        self.max = self.max.max(instructions);
        self.n += 1;
    }
    /// Mean instructions per step.
    pub fn mean(&self) -> u64 {
        if self.n == 0 { 0 } else { self.total / self.n }
    }
    /// Largest step.
    pub fn max(&self) -> u64 {
        self.max
    }
}
