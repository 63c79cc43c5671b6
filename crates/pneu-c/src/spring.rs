//! What the two \[Zheng16\] spring controllers share in C: a controller and the spring command
//! `(K, xe)` it is set to, kept in caller-owned storage, with the same `init`, `set_tuning`
//! and `reset` plumbing. The controllers' own files say what differs (parameters, step).

use pneu_core::ParamError;
use pneu_core::control::SpringCommand;

use crate::error::{PNEU_NOT_INITIALISED, PNEU_NULL_POINTER, PNEU_OK, PneuError, ok, report, report_param};
use crate::storage;

/// A spring controller and the command it is set to (none: zero stiffness, valves shut).
pub(crate) struct WithSpring<C> {
    pub(crate) c: C,
    pub(crate) command: SpringCommand<f32>,
}

const NONE: SpringCommand<f32> = SpringCommand { stiffness_n_per_m: 0.0, equilibrium_m: 0.0 };

/// A spring command `(K, xe)` as `set_tuning` takes it: `K` finite and `>= 0` (N/m), `xe`
/// finite (m).
fn check(stiffness_n_per_m: f32, equilibrium_m: f32) -> Result<(), ParamError> {
    if !stiffness_n_per_m.is_finite() {
        return Err(ParamError::NotFinite { field: "stiffness_n_per_m" });
    }
    if stiffness_n_per_m < 0.0 {
        return Err(ParamError::TooSmall {
            field: "stiffness_n_per_m",
            value: f64::from(stiffness_n_per_m),
            bound: 0.0,
            inclusive: true,
            rule: "",
        });
    }
    if !equilibrium_m.is_finite() {
        return Err(ParamError::NotFinite { field: "equilibrium_m" });
    }
    Ok(())
}

/// `init`: builds the controller into `storage` (`words` 8-byte words) or reports why not.
///
/// # Safety
/// `storage` is null or the caller's storage struct of this kind; `err` null or valid.
pub(crate) unsafe fn init<C>(
    storage: *mut u64,
    words: usize,
    kind: u8,
    build: Option<Result<C, ParamError>>,
    err: *mut PneuError,
) -> i32 {
    let Some(built) = build.filter(|_| !storage.is_null()) else {
        return report(err, PNEU_NULL_POINTER, format_args!("ctl and params must not be null"));
    };
    // SAFETY: the caller's storage (non-null, checked)
    unsafe { storage::clear(storage) };
    match built {
        Ok(c) => {
            // SAFETY: sized and aligned for the slot (each caller checks it at compile time)
            unsafe { storage::put(storage, words, kind, WithSpring { c, command: NONE }) };
            ok(err)
        }
        Err(e) => report_param(err, "", &e),
    }
}

/// `set_tuning`: the spring command for the next steps.
///
/// # Safety
/// As for [`init`].
pub(crate) unsafe fn set_tuning<C>(storage: *mut u64, kind: u8, k: f32, xe: f32, err: *mut PneuError) -> i32 {
    // SAFETY: the caller's storage of this kind, or null
    let Some(s) = (unsafe { storage::get::<WithSpring<C>>(storage, kind) }) else {
        return if storage.is_null() {
            report(err, PNEU_NULL_POINTER, format_args!("ctl must not be null"))
        } else {
            report(err, PNEU_NOT_INITIALISED, format_args!("ctl was not initialised by its init"))
        };
    };
    if let Err(e) = check(k, xe) {
        return report_param(err, "", &e);
    }
    s.command = SpringCommand { stiffness_n_per_m: k, equilibrium_m: xe };
    ok(err)
}

/// The controller in `storage`, for `step` and `reset`: `Err(code)` when there is none.
///
/// # Safety
/// As for [`init`].
pub(crate) unsafe fn get<'a, C>(storage: *mut u64, kind: u8) -> Result<&'a mut WithSpring<C>, i32> {
    if storage.is_null() {
        return Err(PNEU_NULL_POINTER);
    }
    // SAFETY: the caller's storage of this kind
    unsafe { storage::get::<WithSpring<C>>(storage, kind) }.ok_or(PNEU_NOT_INITIALISED)
}

/// `reset`: the controller's own reset, and the spring forgotten.
///
/// # Safety
/// As for [`init`].
pub(crate) unsafe fn reset<C>(storage: *mut u64, kind: u8, reset: impl FnOnce(&mut C)) -> i32 {
    // SAFETY: as above
    match unsafe { get::<C>(storage, kind) } {
        Ok(s) => {
            reset(&mut s.c);
            s.command = NONE;
            PNEU_OK
        }
        Err(code) => code,
    }
}
