//! Processor-in-the-loop target (Cortex-M4F, mps2-an386 under QEMU): receives frames from
//! the host, runs the controller it is told to build (the [Abry16] servo controller
//! or the [Zheng16] predictive controller, f32), and answers every sample with the command and
//! the instructions the step took. The host (`pneu-pil`) runs the realistic bench.
//!
//! The link: two named pipes in QEMU's working folder, `pil.to_target` and `pil.from_target`,
//! read and written through semihosting, a whole frame per call (the vCPU traps into QEMU,
//! which reads or writes the host file at once). When they are absent the target falls back to
//! UART0, one byte per register access (about 450 samples a second under QEMU).
#![no_std]
#![no_main]

use cortex_m_rt::entry;
use cortex_m_semihosting::debug;
use pneu_core::control::{Backstepping, Controller, PredictiveController, ServoController};
use pneu_core::flow::FlowTable;
use pneu_pil::frame::{Decoder, HEADER, seal};
use pneu_pil::message::{FromTarget, ToTarget, unwire_sample, wire_command};

#[allow(dead_code)] // the target times its steps; the statistics are the host's
#[path = "../timing.rs"]
mod timing;

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    debug::exit(debug::EXIT_FAILURE);
    loop {}
}

/// CMSDK APB UART0 of the MPS2 boards: data, state (bit 0 TX full, bit 1 RX full), control
/// (bit 0 TX enable, bit 1 RX enable), baud divider.
const UART0: usize = 0x4000_4000;

fn reg(offset: usize) -> *mut u32 {
    (UART0 + offset) as *mut u32
}

fn uart_init() {
    // SAFETY: the UART's registers on this board
    unsafe {
        core::ptr::write_volatile(reg(0x10), 16);
        core::ptr::write_volatile(reg(0x08), 0b11);
    }
}

fn getc() -> u8 {
    // SAFETY: as above; RX full means a byte waits in DATA
    unsafe {
        while core::ptr::read_volatile(reg(0x04)) & 0b10 == 0 {}
        core::ptr::read_volatile(reg(0x00)) as u8
    }
}

fn putc(b: u8) {
    // SAFETY: as above; TX not full means DATA takes a byte
    unsafe {
        while core::ptr::read_volatile(reg(0x04)) & 0b01 != 0 {}
        core::ptr::write_volatile(reg(0x00), u32::from(b));
    }
}

/// The link to the host: the semihosting pipes' handles, or UART0.
#[derive(Clone, Copy)]
enum Link {
    Pipes { rx: usize, tx: usize },
    Uart,
}

/// Opens a host file by semihosting (`mode` a SYS_OPEN mode); `None` if it cannot.
fn open(path: &[u8], mode: usize) -> Option<usize> {
    // the path is NUL-terminated; its length leaves the NUL out
    // SAFETY: SYS_OPEN reads `path` only
    let h = unsafe { cortex_m_semihosting::syscall!(OPEN, path.as_ptr(), mode, path.len() - 1) };
    (h as isize >= 0).then_some(h)
}

impl Link {
    fn open() -> Link {
        use cortex_m_semihosting::nr::open::{R_BINARY, W_TRUNC_BINARY};
        match open(b"pil.to_target\0", R_BINARY) {
            Some(rx) => match open(b"pil.from_target\0", W_TRUNC_BINARY) {
                Some(tx) => Link::Pipes { rx, tx },
                None => Link::Uart,
            },
            None => {
                uart_init();
                Link::Uart
            }
        }
    }

    /// Fills `buf` from the host (blocks until it is full).
    fn read(self, buf: &mut [u8]) {
        match self {
            Link::Pipes { rx, .. } => {
                let mut at = 0;
                while at < buf.len() {
                    let want = buf.len() - at;
                    // SAFETY: SYS_READ writes at most `want` bytes at `buf[at..]`; it returns
                    // how many it did not read (a pipe gives what it holds)
                    let left = unsafe { cortex_m_semihosting::syscall!(READ, rx, buf[at..].as_mut_ptr(), want) };
                    if left > want {
                        debug::exit(debug::EXIT_FAILURE); // the pipe failed
                    }
                    at += want - left;
                }
            }
            Link::Uart => {
                for b in buf {
                    *b = getc();
                }
            }
        }
    }

    /// Sends `bytes` to the host.
    fn write(self, bytes: &[u8]) {
        match self {
            Link::Pipes { tx, .. } => {
                // SAFETY: SYS_WRITE reads `bytes` only
                let _ = unsafe { cortex_m_semihosting::syscall!(WRITE, tx, bytes.as_ptr(), bytes.len()) };
            }
            Link::Uart => {
                for &b in bytes {
                    putc(b);
                }
            }
        }
    }
}

/// A flow table's floats in fixed storage.
#[derive(Clone)]
struct Buf {
    data: [f32; 512],
    len: usize,
}

impl AsRef<[f32]> for Buf {
    fn as_ref(&self) -> &[f32] {
        &self.data[..self.len]
    }
}

enum Ctl {
    None,
    Servo(ServoController<f32, Buf>),
    Predictive(PredictiveController<f32>),
}

fn answer(link: Link, seq: u16, msg: &FromTarget) {
    let mut buf = [0u8; 64];
    let Ok(n) = postcard::to_slice(msg, &mut buf[HEADER..62]).map(|s| s.len()) else { return };
    if let Ok(f) = seal(&mut buf, seq, n) {
        link.write(f);
    }
}

fn build_servo(
    params: pneu_core::control::BacksteppingParams<f32>,
    np: u16,
    nu: u16,
    neutral: f32,
    table: &[u8],
) -> Option<Ctl> {
    let mut buf = Buf { data: [0.0; 512], len: table.len() / 4 };
    if buf.len > buf.data.len() {
        return None;
    }
    for (d, c) in buf.data.iter_mut().zip(table.chunks_exact(4)) {
        *d = f32::from_le_bytes([c[0], c[1], c[2], c[3]]);
    }
    let t = FlowTable::new(usize::from(np), usize::from(nu), buf, neutral).ok()?;
    let law = Backstepping::new(params).ok()?;
    Some(Ctl::Servo(ServoController::new(law, t)))
}

#[entry]
fn main() -> ! {
    let link = Link::open();
    let timer = cortex_m::Peripherals::take().and_then(|p| timing::Timer::start(p.SYST));
    // static: the decoder's buffer is larger than a comfortable stack frame
    static mut DECODER: Option<Decoder> = None;
    // SAFETY: single-threaded; the only reference to DECODER
    let dec = unsafe { (*(&raw mut DECODER)).get_or_insert_with(Decoder::default) };
    let mut ctl = Ctl::None;
    loop {
        let seq = 'frame: loop {
            // a frame's header, then its payload and CRC in reads of up to 64 bytes (one for a
            // sample's frame); the length is the header's last two bytes, little-endian, and
            // the decoder checks the frame again
            let mut chunk = [0u8; 64];
            link.read(&mut chunk[..1]);
            if chunk[0] != pneu_pil::frame::MAGIC {
                continue; // between frames: skip
            }
            link.read(&mut chunk[1..HEADER]);
            let len = usize::from(u16::from_le_bytes([chunk[HEADER - 2], chunk[HEADER - 1]]));
            let mut left = len.min(pneu_pil::frame::MAX_PAYLOAD) + 2;
            let mut got = HEADER;
            loop {
                for &b in &chunk[..got] {
                    if let Some(r) = dec.push(b) {
                        match r {
                            Ok(s) => break 'frame s,
                            // a corrupt frame: say so under an impossible sequence number
                            Err(_) => answer(link, 0xFFFF, &FromTarget::Ready { status: 3 }),
                        }
                    }
                }
                if left == 0 {
                    break;
                }
                got = left.min(chunk.len());
                link.read(&mut chunk[..got]);
                left -= got;
            }
        };
        let Ok(msg) = postcard::from_bytes::<ToTarget<'_>>(dec.payload()) else {
            answer(link, seq, &FromTarget::Ready { status: 3 });
            continue;
        };
        let status = |ok: bool| FromTarget::Ready { status: if ok { 0 } else { 1 } };
        match msg {
            ToTarget::InitServo { params, np, nu, neutral_v, table } => {
                let built = build_servo(params, np, nu, neutral_v, table);
                let ok = built.is_some();
                ctl = built.unwrap_or(Ctl::None);
                answer(link, seq, &status(ok));
            }
            ToTarget::InitPredictive { params } => {
                let built = PredictiveController::new(params).ok();
                let ok = built.is_some();
                ctl = built.map_or(Ctl::None, Ctl::Predictive);
                answer(link, seq, &status(ok));
            }
            ToTarget::Tune { kcl_n_per_m, bcl_n_s_per_m } => {
                let ok = match &mut ctl {
                    Ctl::Servo(c) => Controller::<f32>::set_tuning(c, kcl_n_per_m, bcl_n_s_per_m).is_ok(),
                    _ => false,
                };
                answer(link, seq, &status(ok));
            }
            ToTarget::Step { measurement, reference, spring } => {
                let (m, r) = unwire_sample(measurement, reference, spring);
                let mut step = || match &mut ctl {
                    Ctl::Servo(c) => Some(Controller::<f32>::step(c, &m, &r, &mut [])),
                    Ctl::Predictive(c) => Some(Controller::<f32>::step(c, &m, &r, &mut [])),
                    Ctl::None => None,
                };
                let (out, n) = match &timer {
                    Some(t) => t.measure(step),
                    None => (step(), 0),
                };
                match out {
                    Some(c) => {
                        let (values, fault) = wire_command(&c);
                        answer(link, seq, &FromTarget::Command { values, fault, instructions: n as u32 });
                    }
                    None => answer(link, seq, &FromTarget::Ready { status: 2 }),
                }
            }
            ToTarget::Reset => {
                match &mut ctl {
                    Ctl::Servo(c) => Controller::<f32>::reset(c),
                    Ctl::Predictive(c) => Controller::<f32>::reset(c),
                    Ctl::None => {}
                }
                answer(link, seq, &FromTarget::Ready { status: 0 });
            }
            ToTarget::End => {
                debug::exit(debug::EXIT_SUCCESS);
            }
        }
    }
}
