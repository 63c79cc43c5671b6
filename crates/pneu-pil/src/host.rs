//! The host side: the target under QEMU ([`Target`]), the two controllers the bench runs
//! ([`Remote`]: the target's; [`Local`]: the same `f32` controller on the host), and the
//! comparison of their traces ([`first_difference`]).

use std::cell::RefCell;
use std::io::{Read, Write};
use std::os::unix::net::{UnixListener, UnixStream};
use std::path::{Path, PathBuf};
use std::process::{Child, Command as Process, Stdio};
use std::rc::Rc;
use std::time::{Duration, Instant};

use pneu_core::ParamError;
use pneu_core::control::{CommandKind, Control, Controller, Measurement, References, Tuning};
use pneu_sim::record::Trace;

use crate::frame::{Decoder, FrameError, HEADER, MAX_FRAME, seal};
use crate::message::{FromTarget, ToTarget, unwire_command, unwire_sample, wire_command, wire_sample};

/// A failure of the link: what happened, at which frame.
#[derive(Debug)]
pub enum LinkError {
    /// QEMU could not be started or did not connect.
    Start(String),
    /// No (complete) answer within the timeout.
    Timeout {
        /// The frame waiting for its answer.
        seq: u16,
        /// The timeout.
        after: Duration,
    },
    /// An answer failed its CRC or length check.
    Corrupt {
        /// The frame waiting for its answer.
        seq: u16,
        /// What was wrong.
        error: FrameError,
    },
    /// An answer came for another frame: one was lost.
    OutOfSequence {
        /// Expected.
        expected: u16,
        /// Received.
        got: u16,
    },
    /// An answer that is not the one asked for, or does not decode.
    Unexpected(String),
    /// The socket failed.
    Io(std::io::Error),
}

impl std::fmt::Display for LinkError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LinkError::Start(s) => write!(f, "PIL: could not start the target: {s}"),
            LinkError::Timeout { seq, after } => write!(f, "PIL: no answer to frame {seq} within {after:?}"),
            LinkError::Corrupt { seq, error } => write!(f, "PIL: the answer to frame {seq} is corrupt: {error:?}"),
            LinkError::OutOfSequence { expected, got } => {
                write!(f, "PIL: frame {got} answered while {expected} was waiting: a frame was lost")
            }
            LinkError::Unexpected(s) => write!(f, "PIL: unexpected answer: {s}"),
            LinkError::Io(e) => write!(f, "PIL: link: {e}"),
        }
    }
}

impl std::error::Error for LinkError {}

/// The host's end of the link.
enum Wire {
    /// A Unix socket (a test's fake target, or a board's UART).
    Socket(UnixStream),
    /// The two named pipes QEMU's semihosting reads and writes: frames to the target, and a
    /// reader thread's chunks of the target's answers (a pipe read has no timeout of its own).
    Pipes { tx: std::fs::File, rx: std::sync::mpsc::Receiver<std::io::Result<Vec<u8>>> },
}

/// The target: QEMU running the firmware's `pil` image, linked by two named pipes that the
/// firmware reads and writes through semihosting, a frame per call.
pub struct Target {
    child: Option<Child>,
    wire: Wire,
    decoder: Decoder,
    seq: u16,
    timeout: Duration,
    socket: PathBuf,
    /// The private folder the socket is in (removed with it when the target is dropped).
    dir: Option<tempfile::TempDir>,
    /// Instructions of every step, as the target counted them.
    pub instructions: Vec<u32>,
}

impl Target {
    /// Starts `qemu-system-arm` (Cortex-M4F, mps2-an386) on the image `elf`, linked by two
    /// named pipes in a private folder (QEMU's working folder, where the firmware opens them by
    /// semihosting); every answer is awaited up to `timeout`. About 20 times faster than the
    /// UART ([`Target::start_uart`]), which passes a byte per QEMU main-loop turn.
    pub fn start(elf: &Path, timeout: Duration) -> Result<Target, LinkError> {
        let (dir, _) = private_socket(elf)?;
        let (to_target, from_target) = (dir.path().join("pil.to_target"), dir.path().join("pil.from_target"));
        for fifo in [&to_target, &from_target] {
            let made = Process::new("mkfifo")
                .arg("-m")
                .arg("600")
                .arg(fifo)
                .status()
                .map_err(|e| LinkError::Start(format!("mkfifo: {e}")))?;
            if !made.success() {
                return Err(LinkError::Start(format!("mkfifo {} failed", fifo.display())));
            }
        }
        // read and write: on Linux opening a named pipe so never blocks, so neither side waits
        // for the other to open it (the target's answers arrive whenever QEMU writes them)
        let both = |p: &Path| {
            std::fs::OpenOptions::new()
                .read(true)
                .write(true)
                .open(p)
                .map_err(|e| LinkError::Start(format!("{}: {e}", p.display())))
        };
        let (tx, mut answers) = (both(&to_target)?, both(&from_target)?);
        // QEMU runs in the private folder: the image's path must not be relative
        let elf = elf.canonicalize().map_err(|e| LinkError::Start(format!("{}: {e}", elf.display())))?;
        let child = Process::new("qemu-system-arm")
            .args(["-cpu", "cortex-m4", "-machine", "mps2-an386", "-display", "none", "-monitor", "none"])
            .args(["-semihosting-config", "enable=on,target=native", "-icount", "shift=0,sleep=off"])
            .arg("-kernel")
            .arg(elf)
            .current_dir(dir.path())
            .stdout(Stdio::inherit())
            .stderr(Stdio::inherit())
            .spawn()
            .map_err(|e| LinkError::Start(format!("qemu-system-arm: {e}")))?;
        let (send, rx) = std::sync::mpsc::channel();
        // the reader ends with the process (it holds a write end too, so it never sees EOF)
        std::thread::spawn(move || {
            let mut buf = vec![0u8; MAX_FRAME];
            loop {
                let r = answers.read(&mut buf).map(|k| buf[..k].to_vec());
                let failed = r.is_err();
                if send.send(r).is_err() || failed {
                    return;
                }
            }
        });
        let mut t = Target::with(Wire::Pipes { tx, rx }, timeout);
        t.child = Some(child);
        t.dir = Some(dir);
        Ok(t)
    }

    /// [`Target::start`] over QEMU's UART0 on a Unix socket (the firmware's fallback when
    /// the pipes are absent): waits up to `timeout` for QEMU to connect.
    pub fn start_uart(elf: &Path, timeout: Duration) -> Result<Target, LinkError> {
        let (dir, socket) = private_socket(elf)?;
        let listener =
            UnixListener::bind(&socket).map_err(|e| LinkError::Start(format!("{}: {e}", socket.display())))?;
        let child = Process::new("qemu-system-arm")
            .args(["-cpu", "cortex-m4", "-machine", "mps2-an386", "-display", "none", "-monitor", "none"])
            .args(["-semihosting-config", "enable=on,target=native", "-icount", "shift=0,sleep=off"])
            .args(["-chardev", &format!("socket,id=pil,path={}", socket.display()), "-serial", "chardev:pil"])
            .arg("-kernel")
            .arg(elf)
            .stdout(Stdio::inherit())
            .stderr(Stdio::inherit())
            .spawn()
            .map_err(|e| LinkError::Start(format!("qemu-system-arm: {e}")))?;
        listener.set_nonblocking(true).map_err(LinkError::Io)?;
        let t0 = Instant::now();
        let stream = loop {
            match listener.accept() {
                Ok((s, _)) => break s,
                Err(e) if e.kind() == std::io::ErrorKind::WouldBlock && t0.elapsed() < timeout => {
                    std::thread::sleep(Duration::from_millis(10));
                }
                Err(e) => {
                    let mut child = child;
                    let _ = child.kill();
                    return Err(LinkError::Start(format!("QEMU did not connect within {timeout:?}: {e}")));
                }
            }
        };
        stream.set_nonblocking(false).map_err(LinkError::Io)?;
        let mut t = Target::over(stream, timeout)?;
        t.child = Some(child);
        t.socket = socket;
        t.dir = Some(dir);
        Ok(t)
    }

    /// A target at the other end of `stream` (a test's fake, or a board on a socket), each
    /// answer awaited up to `timeout`.
    pub fn over(stream: UnixStream, timeout: Duration) -> Result<Target, LinkError> {
        stream.set_read_timeout(Some(timeout)).map_err(LinkError::Io)?;
        Ok(Target::with(Wire::Socket(stream), timeout))
    }

    fn with(wire: Wire, timeout: Duration) -> Target {
        Target {
            child: None,
            wire,
            decoder: Decoder::default(),
            seq: 0,
            timeout,
            socket: PathBuf::new(),
            dir: None,
            instructions: Vec::new(),
        }
    }

    /// The next chunk of the target's bytes (up to `timeout` for it).
    fn receive(&mut self, seq: u16) -> Result<Vec<u8>, LinkError> {
        let timeout = self.timeout;
        let chunk = match &mut self.wire {
            Wire::Socket(stream) => {
                let mut byte = [0u8; 256];
                match stream.read(&mut byte) {
                    Ok(k) => Ok(byte[..k].to_vec()),
                    Err(e) if matches!(e.kind(), std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut) => {
                        return Err(LinkError::Timeout { seq, after: timeout });
                    }
                    Err(e) => Err(e),
                }
            }
            Wire::Pipes { rx, .. } => match rx.recv_timeout(timeout) {
                Ok(r) => r,
                Err(_) => return Err(LinkError::Timeout { seq, after: timeout }),
            },
        };
        match chunk {
            Ok(c) if c.is_empty() => Err(LinkError::Unexpected("the target closed the link".into())),
            Ok(c) => Ok(c),
            Err(e) => Err(LinkError::Io(e)),
        }
    }

    /// Sends `msg` and returns the target's answer.
    pub fn ask(&mut self, msg: &ToTarget<'_>) -> Result<FromTarget, LinkError> {
        self.seq = self.seq.wrapping_add(1);
        let seq = self.seq;
        let mut buf = [0u8; MAX_FRAME];
        let n = postcard::to_slice(msg, &mut buf[HEADER..MAX_FRAME - 2])
            .map_err(|e| LinkError::Unexpected(format!("cannot encode {msg:?}: {e}")))?
            .len();
        let frame = seal(&mut buf, seq, n).map_err(|error| LinkError::Corrupt { seq, error })?;
        match &mut self.wire {
            Wire::Socket(s) => s.write_all(frame),
            Wire::Pipes { tx, .. } => tx.write_all(frame),
        }
        .map_err(LinkError::Io)?;
        if matches!(msg, ToTarget::End) {
            return Ok(FromTarget::Ready { status: 0 });
        }
        let deadline = Instant::now() + self.timeout;
        loop {
            let byte = self.receive(seq)?;
            let got = byte.len();
            // the target answers one frame at a time: the answer ends the chunk
            for (i, &b) in byte.iter().enumerate() {
                if let Some(r) = self.decoder.push(b) {
                    if i + 1 != got {
                        return Err(LinkError::Unexpected(format!(
                            "{} bytes after the answer to frame {seq}",
                            got - i - 1
                        )));
                    }
                    let s = r.map_err(|error| LinkError::Corrupt { seq, error })?;
                    if s != seq {
                        return Err(LinkError::OutOfSequence { expected: seq, got: s });
                    }
                    return postcard::from_bytes(self.decoder.payload())
                        .map_err(|e| LinkError::Unexpected(format!("answer to frame {seq}: {e}")));
                }
            }
            if Instant::now() > deadline {
                return Err(LinkError::Timeout { seq, after: self.timeout });
            }
        }
    }

    /// Ends the run: the target exits; returns QEMU's exit status.
    pub fn finish(mut self) -> Result<std::process::ExitStatus, LinkError> {
        self.ask(&ToTarget::End)?;
        let t0 = Instant::now();
        let timeout = self.timeout;
        let seq = self.seq;
        let Some(child) = self.child.as_mut() else {
            return Err(LinkError::Start("no QEMU process to wait for".into()));
        };
        loop {
            if let Some(s) = child.try_wait().map_err(LinkError::Io)? {
                return Ok(s);
            }
            if t0.elapsed() > timeout {
                let _ = child.kill();
                return Err(LinkError::Timeout { seq, after: timeout });
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    }
}

impl Drop for Target {
    fn drop(&mut self) {
        if let Some(c) = self.child.as_mut() {
            let _ = c.kill();
            let _ = c.wait();
            let _ = std::fs::remove_file(&self.socket);
        }
        // the private folder goes with its socket
        drop(self.dir.take());
    }
}

/// A folder of the link's own (mode 0700, a random name under the temporary folder) and the
/// socket's path in it, so that nothing else can stand at that path or connect to it; the
/// folder is removed when the `TempDir` is dropped.
fn private_socket(elf: &Path) -> Result<(tempfile::TempDir, PathBuf), LinkError> {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::Builder::new()
        .prefix("pneu-pil-")
        .permissions(std::fs::Permissions::from_mode(0o700))
        .tempdir()
        .map_err(|e| LinkError::Start(format!("a private folder for the socket: {e}")))?;
    let socket = dir.path().join(format!("{}.sock", elf_tag(elf)));
    Ok((dir, socket))
}

fn elf_tag(elf: &Path) -> String {
    elf.file_name().map_or_else(|| "pil".into(), |f| f.to_string_lossy().into_owned())
}

/// The `(Kcl, Bcl)` both controllers report, computed on the host in `f32` from what the
/// scenario asked, so that the trace's tuning columns are the same for both runs.
#[derive(Debug, Clone, Copy)]
struct Shadow {
    mass_kg: f32,
    tuning: Option<(f64, f64)>,
}

impl Shadow {
    /// The tuning of a controller of moving mass `mass_kg` set to `(kcl, bcl)`.
    fn new(mass_kg: f32, kcl: f64, bcl: Option<f64>) -> Result<Shadow, ParamError> {
        let mut s = Shadow { mass_kg, tuning: None };
        s.set(kcl, bcl)?;
        Ok(s)
    }

    fn set(&mut self, kcl: f64, bcl: Option<f64>) -> Result<(), ParamError> {
        let k = kcl as f32;
        let b = bcl.map_or_else(|| pneu_core::control::min_damping(self.mass_kg, k), |b| b as f32);
        let t = Tuning::new(self.mass_kg, k, b)?;
        self.tuning = Some((f64::from(t.kcl_n_per_m()), f64::from(t.bcl_n_s_per_m())));
        Ok(())
    }
}

/// The `(Kcl, Bcl)` a controller reports, for the trace's tuning columns: `Some((M, Kcl,
/// Bcl or None for the minimum))` for the \[Abry16\] law, `None` for the others.
pub type InitialTuning = Option<(f32, f64, Option<f64>)>;

/// Checks and records a retuning in the host's shadow of the target's tuning; a controller
/// without one refuses it.
fn retune(shadow: &mut Option<Shadow>, kcl: f64, bcl: Option<f64>) -> Result<(), ParamError> {
    match shadow {
        Some(s) => s.set(kcl, bcl),
        None => {
            Err(ParamError::Infeasible { field: "kcl_n_per_m", reason: "this controller has no (Kcl, Bcl) tuning" })
        }
    }
}

fn shadow(t: InitialTuning) -> Result<Option<Shadow>, ParamError> {
    t.map(|(m, k, b)| Shadow::new(m, k, b)).transpose()
}

/// What kind of controller a [`Remote`] stands for.
pub trait Kind: Clone {
    /// Its command.
    const COMMAND: CommandKind;
}

/// The \[Abry16\] servo controller.
#[derive(Debug, Clone)]
pub struct Servo;
impl Kind for Servo {
    const COMMAND: CommandKind = CommandKind::Servo;
}

/// The \[Zheng16\] predictive on/off valve controller.
#[derive(Debug, Clone)]
pub struct OnOff;
impl Kind for OnOff {
    const COMMAND: CommandKind = CommandKind::OnOff;
}

/// The target's controller, as the bench's loop sees it.
#[derive(Clone)]
pub struct Remote<K: Kind> {
    target: Rc<RefCell<Target>>,
    /// The first link failure; every later step returns the safe command.
    pub error: Rc<RefCell<Option<LinkError>>>,
    ts: f64,
    shadow: Option<Shadow>,
    _kind: K,
}

impl<K: Kind> Remote<K> {
    /// The target's controller, with sample period `ts` (s) and its initial tuning.
    pub fn new(target: Rc<RefCell<Target>>, kind: K, ts: f64, tuning: InitialTuning) -> Result<Self, ParamError> {
        Ok(Remote { target, error: Rc::new(RefCell::new(None)), ts, shadow: shadow(tuning)?, _kind: kind })
    }
}

/// The same `f32` controller on the host, as the bench's loop sees it.
#[derive(Clone)]
pub struct Local<C> {
    inner: C,
    shadow: Option<Shadow>,
    ts: f64,
}

impl<C> Local<C> {
    /// Wraps `inner`, whose initial tuning is `tuning`; `ts` is the bench's sample period (s)
    /// in `f64` (the `f32` one is not a whole number of plant steps).
    pub fn new(inner: C, ts: f64, tuning: InitialTuning) -> Result<Self, ParamError> {
        Ok(Local { inner, shadow: shadow(tuning)?, ts })
    }
}

fn idle(kind: CommandKind) -> Control<f64> {
    // what a link failure leaves: the valves' neutral (servo 5 V, on/off closed)
    let values = match kind {
        CommandKind::Servo => [5.0, 5.0],
        _ => [0.0, 0.0],
    };
    unwire_command(kind, values, pneu_core::control::Fault::NON_FINITE_OUTPUT.bits()).unwrap_or(Control {
        command: pneu_core::control::Command::Flows { qm_p_kg_s: 0.0, qm_n_kg_s: 0.0 },
        fault: pneu_core::control::Fault::NON_FINITE_OUTPUT,
    })
}

impl<K: Kind> Controller<f64> for Remote<K> {
    const COMMAND: CommandKind = K::COMMAND;
    const TERM_NAMES: &'static [&'static str] = &[];

    fn sample_period_s(&self) -> f64 {
        self.ts
    }

    fn step(&mut self, m: &Measurement<f64>, r: &References<f64>, _terms: &mut [f64]) -> Control<f64> {
        if self.error.borrow().is_some() {
            return idle(K::COMMAND);
        }
        let (measurement, reference, spring) = wire_sample(m, r);
        let answer = self.target.borrow_mut().ask(&ToTarget::Step { measurement, reference, spring });
        match answer {
            Ok(FromTarget::Command { values, fault, instructions }) => {
                self.target.borrow_mut().instructions.push(instructions);
                match unwire_command(K::COMMAND, values, fault) {
                    Some(c) => c,
                    None => {
                        *self.error.borrow_mut() =
                            Some(LinkError::Unexpected(format!("undecodable command {values:?}")));
                        idle(K::COMMAND)
                    }
                }
            }
            Ok(other) => {
                *self.error.borrow_mut() = Some(LinkError::Unexpected(format!("{other:?} to a step")));
                idle(K::COMMAND)
            }
            Err(e) => {
                *self.error.borrow_mut() = Some(e);
                idle(K::COMMAND)
            }
        }
    }

    fn reset(&mut self) {
        if let Err(e) = self.target.borrow_mut().ask(&ToTarget::Reset) {
            self.error.borrow_mut().get_or_insert(e);
        }
    }

    fn tuning(&self) -> Option<(f64, f64)> {
        self.shadow.and_then(|s| s.tuning)
    }

    fn set_tuning(&mut self, kcl: f64, bcl: Option<f64>) -> Result<(), ParamError> {
        retune(&mut self.shadow, kcl, bcl)?;
        let msg = ToTarget::Tune { kcl_n_per_m: kcl as f32, bcl_n_s_per_m: bcl.map(|b| b as f32) };
        match self.target.borrow_mut().ask(&msg) {
            Ok(FromTarget::Ready { status: 0 }) => Ok(()),
            Ok(a) => Err(ParamError::Infeasible {
                field: "kcl_n_per_m",
                reason: if matches!(a, FromTarget::Ready { .. }) {
                    "refused by the target"
                } else {
                    "unexpected answer"
                },
            }),
            Err(e) => {
                self.error.borrow_mut().get_or_insert(e);
                Err(ParamError::Infeasible { field: "kcl_n_per_m", reason: "the link to the target failed" })
            }
        }
    }
}

impl<C: Controller<f32> + Clone> Controller<f64> for Local<C> {
    const COMMAND: CommandKind = C::COMMAND;
    const TERM_NAMES: &'static [&'static str] = &[];

    fn sample_period_s(&self) -> f64 {
        self.ts
    }

    fn step(&mut self, m: &Measurement<f64>, r: &References<f64>, _terms: &mut [f64]) -> Control<f64> {
        // exactly the target's path: through the wire form and back
        let (measurement, reference, spring) = wire_sample(m, r);
        let (m32, r32) = unwire_sample(measurement, reference, spring);
        let out = self.inner.step(&m32, &r32, &mut []);
        let (values, fault) = wire_command(&out);
        unwire_command(C::COMMAND, values, fault).unwrap_or_else(|| idle(C::COMMAND))
    }

    fn reset(&mut self) {
        self.inner.reset();
    }

    fn tuning(&self) -> Option<(f64, f64)> {
        self.shadow.and_then(|s| s.tuning)
    }

    fn set_tuning(&mut self, kcl: f64, bcl: Option<f64>) -> Result<(), ParamError> {
        retune(&mut self.shadow, kcl, bcl)?;
        self.inner.set_tuning(kcl as f32, bcl.map(|b| b as f32))
    }
}

/// The first sample and signal where two traces differ (by bits), or `None` when they are
/// identical.
pub fn first_difference(a: &Trace, b: &Trace) -> Option<(usize, f64, String)> {
    if a.len() != b.len() {
        return Some((a.len().min(b.len()), f64::NAN, format!("length {} vs {}", a.len(), b.len())));
    }
    for i in 0..a.len() {
        if a.time_s[i].to_bits() != b.time_s[i].to_bits() {
            return Some((i, a.time_s[i], "time_s".into()));
        }
        for (s, (ca, cb)) in a.signals().iter().zip(a.columns().iter().zip(b.columns())) {
            if ca[i].to_bits() != cb[i].to_bits() {
                return Some((i, a.time_s[i], s.name.to_string()));
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::{HEADER, seal};

    fn answer(seq: u16, msg: &FromTarget, corrupt: bool) -> Vec<u8> {
        let mut buf = [0u8; 64];
        let n = postcard::to_slice(msg, &mut buf[HEADER..62]).unwrap().len();
        let mut f = seal(&mut buf, seq, n).unwrap().to_vec();
        if corrupt {
            f[HEADER] ^= 0x40;
        }
        f
    }

    fn step() -> ToTarget<'static> {
        ToTarget::Step { measurement: [0.0; 4], reference: [0.0; 6], spring: None }
    }

    #[test]
    fn a_silent_target_is_a_timeout_not_a_hang() {
        let (a, _b) = UnixStream::pair().unwrap();
        let mut t = Target::over(a, Duration::from_millis(200)).unwrap();
        let t0 = Instant::now();
        let e = t.ask(&step()).unwrap_err();
        assert!(matches!(e, LinkError::Timeout { seq: 1, .. }), "{e}");
        assert!(t0.elapsed() < Duration::from_secs(2));
        assert!(e.to_string().contains("no answer to frame 1"));
    }

    #[test]
    fn a_lost_or_corrupt_frame_is_reported() {
        let ok = FromTarget::Command { values: [5.0, 5.0], fault: 0, instructions: 10 };
        // the answer to an earlier frame: one was lost
        let (a, mut b) = UnixStream::pair().unwrap();
        let mut t = Target::over(a, Duration::from_secs(2)).unwrap();
        b.write_all(&answer(7, &ok, false)).unwrap();
        let e = t.ask(&step()).unwrap_err();
        assert!(matches!(e, LinkError::OutOfSequence { expected: 1, got: 7 }), "{e}");
        // a flipped bit
        let (a, mut b) = UnixStream::pair().unwrap();
        let mut t = Target::over(a, Duration::from_secs(2)).unwrap();
        b.write_all(&answer(1, &ok, true)).unwrap();
        let e = t.ask(&step()).unwrap_err();
        assert!(matches!(e, LinkError::Corrupt { seq: 1, .. }), "{e}");
        // and a good answer goes through
        let (a, mut b) = UnixStream::pair().unwrap();
        let mut t = Target::over(a, Duration::from_secs(2)).unwrap();
        b.write_all(&answer(1, &ok, false)).unwrap();
        assert_eq!(t.ask(&step()).unwrap(), ok);
    }
}

#[cfg(test)]
mod compare {
    use super::first_difference;

    #[test]
    fn the_first_differing_sample_and_signal_are_named() {
        let t = vec![0.0, 0.002, 0.004];
        let a = pneu_sim::run::signals::trace_from_columns(
            t.clone(),
            vec![("position_m".into(), vec![0.0, 1.0, 2.0]), ("z3_n".into(), vec![5.0; 3])],
        )
        .unwrap();
        let same = a.clone();
        assert_eq!(first_difference(&a, &same), None);
        // one ulp at sample 1 of the second signal
        let b = pneu_sim::run::signals::trace_from_columns(
            t,
            vec![
                ("position_m".into(), vec![0.0, 1.0, 2.0]),
                ("z3_n".into(), vec![5.0, f64::from_bits(5f64.to_bits() + 1), 5.0]),
            ],
        )
        .unwrap();
        assert_eq!(first_difference(&a, &b), Some((1, 0.002, "z3_n".to_string())));
    }

    #[test]
    fn the_socket_is_in_a_private_folder_removed_after_the_run() {
        use std::os::unix::fs::PermissionsExt;
        let (dir, socket) = super::private_socket(std::path::Path::new("pil.elf")).unwrap();
        let folder = dir.path().to_path_buf();
        let mode = std::fs::metadata(&folder).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o700, "only this user may reach the socket");
        assert_eq!(socket.parent(), Some(folder.as_path()));
        // a second run gets another folder: no path is shared or predictable
        let (other, _) = super::private_socket(std::path::Path::new("pil.elf")).unwrap();
        assert_ne!(other.path(), folder);
        std::os::unix::net::UnixListener::bind(&socket).unwrap();
        drop(dir);
        assert!(!folder.exists(), "the folder and its socket are removed");
    }
}
