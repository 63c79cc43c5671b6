//! [`PneuError`]: the error code and message an `init` or `set_tuning` writes.

#[cfg(feature = "messages")]
use core::fmt::Write;

use pneu_core::ParamError;

/// Success.
pub const PNEU_OK: i32 = 0;
/// A parameter is invalid; the message names it and its bound (built without the `messages`
/// feature: names it only).
pub const PNEU_INVALID_PARAMETER: i32 = 1;
/// A pointer argument is null.
pub const PNEU_NULL_POINTER: i32 = 2;
/// The controller struct was not initialised by its `init` (or its `init` failed).
pub const PNEU_NOT_INITIALISED: i32 = 3;
/// The flow table does not fit the controller's storage (`PNEU_MAX_TABLE_FLOATS`).
pub const PNEU_TABLE_TOO_LARGE: i32 = 4;

/// Bytes of [`PneuError::message`], its terminating NUL included.
pub const PNEU_ERROR_MESSAGE_LEN: usize = 160;

/// An error: a code (`PNEU_OK` ...) and a NUL-terminated message, for example
/// `bcl_n_s_per_m = 1000 must be >= 7066.65 (...)`. A longer message is cut at
/// `PNEU_ERROR_MESSAGE_LEN - 1` bytes. A library built without the `messages` feature (for a
/// firmware short of flash) sets the same codes, and the message is then the invalid
/// parameter's name alone (`bcl_n_s_per_m`), or empty for the other codes.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct PneuError {
    /// `PNEU_OK` or the failure's code.
    pub code: i32,
    /// The message, NUL-terminated (empty on success).
    pub message: [u8; PNEU_ERROR_MESSAGE_LEN],
}

impl PneuError {
    /// No error.
    pub const fn ok() -> Self {
        PneuError { code: PNEU_OK, message: [0; PNEU_ERROR_MESSAGE_LEN] }
    }

    /// The message as text.
    pub fn text(&self) -> &str {
        let n = self.message.iter().position(|&b| b == 0).unwrap_or(self.message.len());
        core::str::from_utf8(&self.message[..n]).unwrap_or("")
    }
}

/// Writes into a fixed buffer, cutting at a character boundary.
#[cfg(feature = "messages")]
struct Cursor<'a> {
    buf: &'a mut [u8],
    len: usize,
}

#[cfg(feature = "messages")]
impl Write for Cursor<'_> {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        for c in s.chars() {
            let mut tmp = [0u8; 4];
            let b = c.encode_utf8(&mut tmp).as_bytes();
            if self.len + b.len() >= self.buf.len() {
                return Ok(()); // full: keep the NUL
            }
            self.buf[self.len..self.len + b.len()].copy_from_slice(b);
            self.len += b.len();
        }
        Ok(())
    }
}

/// Writes `x` with 6 significant digits (`1.5e+06`, `0.025`, `15809.4`) in `f32` arithmetic:
/// the messages stay readable without linking core's float formatting (about 15 KiB on a
/// Cortex-M).
#[cfg(feature = "messages")]
fn write_num(c: &mut Cursor<'_>, x: f64) {
    let x = x as f32;
    if x.is_nan() {
        let _ = c.write_str("NaN");
        return;
    }
    if x < 0.0 {
        let _ = c.write_str("-");
    }
    let a = if x < 0.0 { -x } else { x };
    if a.is_infinite() {
        let _ = c.write_str("inf");
        return;
    }
    if a == 0.0 {
        let _ = c.write_str("0");
        return;
    }
    // a = m * 10^(e - 5) with m in [1e5, 1e6)
    let (mut e, mut s) = (0i32, a);
    while s >= 10.0 {
        s /= 10.0;
        e += 1;
    }
    while s < 1.0 {
        s *= 10.0;
        e -= 1;
    }
    let mut m = (s * 1e5 + 0.5) as u32;
    if m >= 1_000_000 {
        m /= 10;
        e += 1;
    }
    let mut digits = [0u8; 6];
    for (i, d) in digits.iter_mut().enumerate().rev() {
        *d = b'0' + (m / 10u32.pow(5 - i as u32) % 10) as u8;
    }
    let last = digits.iter().rposition(|&d| d != b'0').unwrap_or(0);
    let sig = &digits[..=last];
    let text = |c: &mut Cursor<'_>, b: &[u8]| {
        let _ = c.write_str(core::str::from_utf8(b).unwrap_or("?"));
    };
    if (-4..6).contains(&e) {
        if e < 0 {
            let _ = c.write_str("0.");
            for _ in 0..(-e - 1) {
                let _ = c.write_str("0");
            }
            text(c, sig);
        } else {
            let int = (e + 1) as usize;
            if sig.len() <= int {
                text(c, sig);
                for _ in sig.len()..int {
                    let _ = c.write_str("0");
                }
            } else {
                text(c, &sig[..int]);
                let _ = c.write_str(".");
                text(c, &sig[int..]);
            }
        }
    } else {
        text(c, &sig[..1]);
        if sig.len() > 1 {
            let _ = c.write_str(".");
            text(c, &sig[1..]);
        }
        let _ = write!(c, "e{}{:02}", if e < 0 { '-' } else { '+' }, e.unsigned_abs());
    }
}

/// Writes a pneu-core parameter error, naming the parameter and its bound, with
/// [`write_num`] for the numbers.
#[cfg(feature = "messages")]
fn write_param_error(c: &mut Cursor<'_>, e: &ParamError) {
    let rule = |c: &mut Cursor<'_>, r: &str| {
        if !r.is_empty() {
            let _ = write!(c, " ({r})");
        }
    };
    match *e {
        ParamError::TooSmall { field, value, bound, inclusive, rule: r }
        | ParamError::TooLarge { field, value, bound, inclusive, rule: r } => {
            let small = matches!(e, ParamError::TooSmall { .. });
            let op = match (small, inclusive) {
                (true, true) => ">=",
                (true, false) => ">",
                (false, true) => "<=",
                (false, false) => "<",
            };
            let _ = write!(c, "{field} = ");
            write_num(c, value);
            let _ = write!(c, " must be {op} ");
            write_num(c, bound);
            rule(c, r);
        }
        // the others in core's wording, spelled out here: core's Display would link its float
        // formatting
        ParamError::NotFinite { field } => {
            let _ = write!(c, "{field} must be finite (got NaN or inf)");
        }
        ParamError::NotSorted { field, index } => {
            let _ = write!(c, "{field} must be strictly increasing (fails at index {index})");
        }
        ParamError::NotMonotonic { field, row, index } => {
            let _ = write!(c, "{field} must be non-decreasing in voltage (row {row} decreases at column {index})");
        }
        ParamError::Shape { field, expected, found } => {
            let _ = write!(c, "{field} has length {found}, expected {expected}");
        }
        ParamError::Infeasible { field, reason } => {
            let _ = write!(c, "{field} is infeasible: {reason}");
        }
        // a variant added to pneu-core later: its parameter at least
        _ => {
            let _ = write!(c, "{} is invalid", e.field());
        }
    }
}

/// Sets `*err` (when not null) to `PNEU_INVALID_PARAMETER` with pneu-core's error, prefixed
/// by `what` when it is not empty; returns the code.
#[cfg(feature = "messages")]
pub(crate) fn report_param(err: *mut PneuError, what: &str, e: &ParamError) -> i32 {
    // SAFETY: the caller passes null or a valid, writable PneuError.
    if let Some(out) = unsafe { err.as_mut() } {
        out.code = PNEU_INVALID_PARAMETER;
        out.message = [0; PNEU_ERROR_MESSAGE_LEN];
        let mut c = Cursor { buf: &mut out.message, len: 0 };
        if !what.is_empty() {
            let _ = write!(c, "{what}: ");
        }
        write_param_error(&mut c, e);
    }
    PNEU_INVALID_PARAMETER
}

/// Without the `messages` feature: sets `*err` (when not null) to `PNEU_INVALID_PARAMETER`
/// with the invalid parameter's name only (`bcl_n_s_per_m`), and returns the code. No number
/// is formatted and no sentence is linked.
#[cfg(not(feature = "messages"))]
pub(crate) fn report_param(err: *mut PneuError, _what: &str, e: &ParamError) -> i32 {
    // SAFETY: the caller passes null or a valid, writable PneuError.
    if let Some(out) = unsafe { err.as_mut() } {
        out.code = PNEU_INVALID_PARAMETER;
        out.message = [0; PNEU_ERROR_MESSAGE_LEN];
        let name = e.field().as_bytes();
        let n = name.len().min(PNEU_ERROR_MESSAGE_LEN - 1);
        out.message[..n].copy_from_slice(&name[..n]);
    }
    PNEU_INVALID_PARAMETER
}

/// Sets `*err` (when not null) to `code` with `message`, and returns `code`. Without the
/// `messages` feature the message stays empty: the code says what failed.
#[cfg(not(feature = "messages"))]
pub(crate) fn report(err: *mut PneuError, code: i32, _message: core::fmt::Arguments<'_>) -> i32 {
    // SAFETY: the caller passes null or a valid, writable PneuError.
    if let Some(e) = unsafe { err.as_mut() } {
        *e = PneuError::ok();
        e.code = code;
    }
    code
}

/// Sets `*err` (when not null) to `code` with `message`, and returns `code`.
#[cfg(feature = "messages")]
pub(crate) fn report(err: *mut PneuError, code: i32, message: core::fmt::Arguments<'_>) -> i32 {
    // SAFETY: the caller passes null or a valid, writable PneuError.
    if let Some(e) = unsafe { err.as_mut() } {
        e.code = code;
        e.message = [0; PNEU_ERROR_MESSAGE_LEN];
        let mut c = Cursor { buf: &mut e.message, len: 0 };
        let _ = c.write_fmt(message);
    }
    code
}

/// Clears `*err` (when not null) and returns `PNEU_OK`.
pub(crate) fn ok(err: *mut PneuError) -> i32 {
    // SAFETY: as in `report`.
    if let Some(e) = unsafe { err.as_mut() } {
        *e = PneuError::ok();
    }
    PNEU_OK
}

#[cfg(test)]
#[cfg(feature = "messages")]
mod tests {
    use super::*;

    fn num(x: f64) -> String {
        let mut buf = [0u8; 40];
        let mut c = Cursor { buf: &mut buf, len: 0 };
        write_num(&mut c, x);
        let n = c.len;
        String::from_utf8(buf[..n].to_vec()).unwrap()
    }

    #[test]
    fn numbers_read_as_six_significant_digits() {
        for (x, want) in [
            (15809.412, "15809.4"),
            (0.025, "0.025"),
            (1e6, "1e+06"),
            (1.5e6, "1.5e+06"),
            (125.0, "125"),
            (100000.0, "100000"),
            (-3.5, "-3.5"),
            (7.238e-3, "0.007238"),
            (2.5e-6, "2.5e-06"),
            (0.0, "0"),
            (f64::NAN, "NaN"),
            (f64::NEG_INFINITY, "-inf"),
            (999999.7, "1e+06"),
        ] {
            assert_eq!(num(x), want, "{x}");
        }
    }

    #[test]
    fn parameter_errors_name_the_parameter_and_bound() {
        let mut e = PneuError::ok();
        let p = ParamError::TooSmall {
            field: "bcl_n_s_per_m",
            value: 1000.0,
            bound: 15809.412,
            inclusive: true,
            rule: "eq. (43)",
        };
        assert_eq!(report_param(&mut e, "", &p), PNEU_INVALID_PARAMETER);
        assert_eq!(e.text(), "bcl_n_s_per_m = 1000 must be >= 15809.4 (eq. (43))");
        let s = ParamError::NotSorted { field: "pressures_pa", index: 3 };
        report_param(&mut e, "flow table", &s);
        assert_eq!(e.text(), "flow table: pressures_pa must be strictly increasing (fails at index 3)");
    }

    #[test]
    fn long_messages_are_cut_and_stay_terminated() {
        let mut e = PneuError::ok();
        let long = "é".repeat(200);
        assert_eq!(report(&mut e, PNEU_INVALID_PARAMETER, format_args!("{long}")), PNEU_INVALID_PARAMETER);
        assert_eq!(e.code, PNEU_INVALID_PARAMETER);
        assert!(e.text().len() < PNEU_ERROR_MESSAGE_LEN && e.text().chars().all(|c| c == 'é'));
        assert_eq!(*e.message.last().unwrap(), 0);
        assert_eq!(report(core::ptr::null_mut(), 3, format_args!("x")), 3);
    }
}
