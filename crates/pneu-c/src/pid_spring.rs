//! The \[Zheng16\] PID force-loop spring on one proportional valve (Sec. 4) from C, `f32`, in
//! a caller-owned [`PneuPidSpring`].

use pneu_core::control::{PidSpring, PidSpringParams, SpringCommand};

use crate::PneuMeasurement;
use crate::error::{PNEU_NOT_INITIALISED, PNEU_NULL_POINTER, PNEU_OK, PneuError, ok, report, report_param};
use crate::params::PneuPidSpringParams;
use crate::storage;

/// 8-byte words of a [`PneuPidSpring`].
pub const PNEU_PID_SPRING_WORDS: usize = 32;

/// The storage of one PID spring (`sizeof(PneuPidSpring)` = 8 × `PNEU_PID_SPRING_WORDS`
/// bytes). Opaque: set up by `pneu_pid_spring_init`.
#[repr(C)]
pub struct PneuPidSpring {
    /// Opaque.
    pub opaque: [u64; PNEU_PID_SPRING_WORDS],
}

/// One sample's command.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PneuPidSpringOutput {
    /// The normalised valve command, -1 (a to exhaust) .. 1 (a to supply).
    pub command: f32,
    /// The valve voltage (V).
    pub voltage_v: f32,
    /// The desired force `-K*(x - xe)` (N), (33).
    pub desired_force_n: f32,
    /// The measured force (N), (1).
    pub force_n: f32,
    /// Fault flags (`PNEU_FAULT_*`); on a fault the valve is centred.
    pub fault: u32,
}

struct Pid {
    c: PidSpring<f32>,
    command: SpringCommand<f32>,
}

const KIND: u8 = b'i';
const _: () = assert!(core::mem::size_of::<storage::Slot<Pid>>() <= PNEU_PID_SPRING_WORDS * 8);

/// Sets up `*ctl` from `*params`; the spring is unset (zero stiffness) until
/// `pneu_pid_spring_set_tuning`. Returns `PNEU_OK` or an error code with the message in
/// `*err` (may be null).
///
/// # Safety
/// Each pointer is null or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn pneu_pid_spring_init(
    ctl: *mut PneuPidSpring,
    params: *const PneuPidSpringParams,
    err: *mut PneuError,
) -> i32 {
    if ctl.is_null() || params.is_null() {
        return report(err, PNEU_NULL_POINTER, format_args!("ctl and params must not be null"));
    }
    // SAFETY: checked non-null; valid by the C contract
    let (storage_ptr, p) = unsafe { ((*ctl).opaque.as_mut_ptr(), &*params) };
    // SAFETY: the struct's own storage
    unsafe { storage::clear(storage_ptr) };
    match PidSpring::new(PidSpringParams::from(p)) {
        Ok(c) => {
            let command = SpringCommand { stiffness_n_per_m: 0.0, equilibrium_m: 0.0 };
            // SAFETY: sized and aligned for the slot (checked above)
            unsafe { storage::put(storage_ptr, PNEU_PID_SPRING_WORDS, KIND, Pid { c, command }) };
            ok(err)
        }
        Err(e) => report_param(err, "", &e),
    }
}

/// Sets the artificial spring: stiffness `K` (N/m, finite, >= 0) and equilibrium `xe` (m).
///
/// # Safety
/// `ctl` and `err` are null or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn pneu_pid_spring_set_tuning(
    ctl: *mut PneuPidSpring,
    stiffness_n_per_m: f32,
    equilibrium_m: f32,
    err: *mut PneuError,
) -> i32 {
    if ctl.is_null() {
        return report(err, PNEU_NULL_POINTER, format_args!("ctl must not be null"));
    }
    // SAFETY: checked non-null; the struct's own storage
    let Some(s) = (unsafe { storage::get::<Pid>((*ctl).opaque.as_mut_ptr(), KIND) }) else {
        return report(err, PNEU_NOT_INITIALISED, format_args!("ctl was not initialised by pneu_pid_spring_init"));
    };
    if let Err(e) = crate::params::check_spring(stiffness_n_per_m, equilibrium_m) {
        return report_param(err, "", &e);
    }
    s.command = SpringCommand { stiffness_n_per_m, equilibrium_m };
    ok(err)
}

/// One sample. Returns `PNEU_OK`, `PNEU_NULL_POINTER` or `PNEU_NOT_INITIALISED`. Does not
/// allocate.
///
/// # Safety
/// Each pointer is null or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn pneu_pid_spring_step(
    ctl: *mut PneuPidSpring,
    m: *const PneuMeasurement,
    out: *mut PneuPidSpringOutput,
) -> i32 {
    if ctl.is_null() || m.is_null() || out.is_null() {
        return PNEU_NULL_POINTER;
    }
    // SAFETY: checked non-null; the struct's own storage
    let Some(s) = (unsafe { storage::get::<Pid>((*ctl).opaque.as_mut_ptr(), KIND) }) else {
        return PNEU_NOT_INITIALISED;
    };
    // SAFETY: checked non-null
    let o = s.c.step(&unsafe { &*m }.into(), &s.command);
    // SAFETY: checked non-null
    unsafe {
        *out = PneuPidSpringOutput {
            command: o.command,
            voltage_v: o.voltage_v,
            desired_force_n: o.desired_force_n,
            force_n: o.force_n,
            fault: u32::from(o.fault.bits()),
        }
    };
    PNEU_OK
}

/// Clears the PID's integrator and filter, and the spring.
///
/// # Safety
/// `ctl` is null or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn pneu_pid_spring_reset(ctl: *mut PneuPidSpring) -> i32 {
    if ctl.is_null() {
        return PNEU_NULL_POINTER;
    }
    // SAFETY: checked non-null; the struct's own storage
    match unsafe { storage::get::<Pid>((*ctl).opaque.as_mut_ptr(), KIND) } {
        Some(s) => {
            s.c.reset();
            s.command = SpringCommand { stiffness_n_per_m: 0.0, equilibrium_m: 0.0 };
            PNEU_OK
        }
        None => PNEU_NOT_INITIALISED,
    }
}
