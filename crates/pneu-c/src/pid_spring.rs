//! The \[Zheng16\] PID force-loop spring on one proportional valve (Sec. 4) from C, `f32`, in
//! a caller-owned [`PneuPidSpring`].

use pneu_core::control::{PidSpring, PidSpringParams};

use crate::PneuMeasurement;
use crate::error::{PNEU_NULL_POINTER, PNEU_OK, PneuError};
use crate::params::PneuPidSpringParams;
use crate::{spring, storage};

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

const KIND: u8 = b'i';
type Slot = storage::Slot<spring::WithSpring<PidSpring<f32>>>;
const _: () = assert!(core::mem::size_of::<Slot>() <= PNEU_PID_SPRING_WORDS * 8);

fn slot(ctl: *mut PneuPidSpring) -> *mut u64 {
    if ctl.is_null() {
        core::ptr::null_mut()
    } else {
        // SAFETY: non-null: the caller's struct
        unsafe { (*ctl).opaque.as_mut_ptr() }
    }
}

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
    // SAFETY: null or valid (the C contract)
    let built = unsafe { params.as_ref() }.map(|p| PidSpring::new(PidSpringParams::from(p)));
    // SAFETY: the struct's own storage
    unsafe { spring::init(slot(ctl), PNEU_PID_SPRING_WORDS, KIND, built, err) }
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
    // SAFETY: the struct's own storage
    unsafe { spring::set_tuning::<PidSpring<f32>>(slot(ctl), KIND, stiffness_n_per_m, equilibrium_m, err) }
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
    // SAFETY: the struct's own storage
    let s = match unsafe { spring::get::<PidSpring<f32>>(slot(ctl), KIND) } {
        Ok(s) => s,
        Err(code) => return code,
    };
    // SAFETY: null or valid (the C contract)
    let (Some(m), Some(out)) = (unsafe { m.as_ref() }, unsafe { out.as_mut() }) else {
        return PNEU_NULL_POINTER;
    };
    let o = s.c.step(&m.into(), &s.command);
    *out = PneuPidSpringOutput {
        command: o.command,
        voltage_v: o.voltage_v,
        desired_force_n: o.desired_force_n,
        force_n: o.force_n,
        fault: u32::from(o.fault.bits()),
    };
    PNEU_OK
}

/// Clears the PID's integrator and filter, and the spring.
///
/// # Safety
/// `ctl` is null or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn pneu_pid_spring_reset(ctl: *mut PneuPidSpring) -> i32 {
    // SAFETY: the struct's own storage
    unsafe { spring::reset::<PidSpring<f32>>(slot(ctl), KIND, |c| c.reset()) }
}
