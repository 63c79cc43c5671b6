//! The \[Zheng16\] predictive on/off valve controller from C (Sec. 3, Fig. 3, with the
//! delay-aware horizon of erratum Z8 by default), `f32`, in a caller-owned [`PneuPredictive`].

use pneu_core::control::{PredictiveController, PredictiveParams, SpringCommand};

use crate::PneuMeasurement;
use crate::error::{PNEU_NOT_INITIALISED, PNEU_NULL_POINTER, PNEU_OK, PneuError, ok, report, report_param};
use crate::params::PneuPredictiveParams;
use crate::storage;

/// 8-byte words of a [`PneuPredictive`].
pub const PNEU_PREDICTIVE_WORDS: usize = 64;

/// The storage of one predictive controller (`sizeof(PneuPredictive)` = 8 ×
/// `PNEU_PREDICTIVE_WORDS` bytes). Opaque: set up by `pneu_predictive_init`.
#[repr(C)]
pub struct PneuPredictive {
    /// Opaque.
    pub opaque: [u64; PNEU_PREDICTIVE_WORDS],
}

/// One control period's valve commands: each valve `1` (to supply), `0` (closed) or `-1`
/// (to exhaust), with the pressure the predictor expects at closing (Pa absolute).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PneuPredictiveOutput {
    /// Valve of chamber a.
    pub valve_a: i8,
    /// Valve of chamber b.
    pub valve_b: i8,
    /// Chamber a's predicted pressure at closing (Pa), (27)-(32).
    pub predicted_pressure_a_pa: f32,
    /// Chamber b's predicted pressure at closing (Pa).
    pub predicted_pressure_b_pa: f32,
    /// Target air mass of chamber a (kg), (16)-(19).
    pub target_mass_a_kg: f32,
    /// Target air mass of chamber b (kg).
    pub target_mass_b_kg: f32,
    /// Fault flags (`PNEU_FAULT_*`); on a fault both valves close.
    pub fault: u32,
}

/// The controller and the spring it is set to.
struct Predictive {
    c: PredictiveController<f32>,
    command: SpringCommand<f32>,
}

const KIND: u8 = b'p';
const _: () = assert!(core::mem::size_of::<storage::Slot<Predictive>>() <= PNEU_PREDICTIVE_WORDS * 8);

/// Sets up `*ctl` from `*params`. The spring is unset (zero stiffness: valves closed) until
/// `pneu_predictive_set_tuning`. Returns `PNEU_OK`, or an error code with the message in
/// `*err` (may be null) naming the parameter and its bound.
///
/// # Safety
/// Each pointer is null or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn pneu_predictive_init(
    ctl: *mut PneuPredictive,
    params: *const PneuPredictiveParams,
    err: *mut PneuError,
) -> i32 {
    if ctl.is_null() || params.is_null() {
        return report(err, PNEU_NULL_POINTER, format_args!("ctl and params must not be null"));
    }
    // SAFETY: checked non-null; valid by the C contract
    let (storage_ptr, p) = unsafe { ((*ctl).opaque.as_mut_ptr(), &*params) };
    // SAFETY: the struct's own storage
    unsafe { storage::clear(storage_ptr) };
    match PredictiveController::new(PredictiveParams::from(p)) {
        Ok(c) => {
            let command = SpringCommand { stiffness_n_per_m: 0.0, equilibrium_m: 0.0 };
            // SAFETY: sized and aligned for the slot (checked above)
            unsafe { storage::put(storage_ptr, PNEU_PREDICTIVE_WORDS, KIND, Predictive { c, command }) };
            ok(err)
        }
        Err(e) => report_param(err, "", &e),
    }
}

/// Sets the artificial spring: stiffness `K` (N/m) and equilibrium `xe` (m). The next
/// `pneu_predictive_step` computes its air masses and opens the valves; a target the cylinder
/// cannot hold shows as a fault of the step, not here. Negative or non-finite values are
/// refused with `PNEU_INVALID_PARAMETER`.
///
/// # Safety
/// `ctl` and `err` are null or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn pneu_predictive_set_tuning(
    ctl: *mut PneuPredictive,
    stiffness_n_per_m: f32,
    equilibrium_m: f32,
    err: *mut PneuError,
) -> i32 {
    if ctl.is_null() {
        return report(err, PNEU_NULL_POINTER, format_args!("ctl must not be null"));
    }
    // SAFETY: checked non-null; the struct's own storage
    let Some(s) = (unsafe { storage::get::<Predictive>((*ctl).opaque.as_mut_ptr(), KIND) }) else {
        return report(err, PNEU_NOT_INITIALISED, format_args!("ctl was not initialised by pneu_predictive_init"));
    };
    if let Err(e) = crate::params::check_spring(stiffness_n_per_m, equilibrium_m) {
        return report_param(err, "", &e);
    }
    s.command = SpringCommand { stiffness_n_per_m, equilibrium_m };
    ok(err)
}

/// One control period. Returns `PNEU_OK`, `PNEU_NULL_POINTER` or `PNEU_NOT_INITIALISED`.
/// Does not allocate.
///
/// # Safety
/// Each pointer is null or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn pneu_predictive_step(
    ctl: *mut PneuPredictive,
    m: *const PneuMeasurement,
    out: *mut PneuPredictiveOutput,
) -> i32 {
    if ctl.is_null() || m.is_null() || out.is_null() {
        return PNEU_NULL_POINTER;
    }
    // SAFETY: checked non-null; the struct's own storage
    let Some(s) = (unsafe { storage::get::<Predictive>((*ctl).opaque.as_mut_ptr(), KIND) }) else {
        return PNEU_NOT_INITIALISED;
    };
    // SAFETY: checked non-null
    let o = s.c.update(&unsafe { &*m }.into(), &s.command);
    // SAFETY: checked non-null
    unsafe {
        *out = PneuPredictiveOutput {
            valve_a: o.a.valve.code(),
            valve_b: o.b.valve.code(),
            predicted_pressure_a_pa: o.a.predicted_pressure_pa,
            predicted_pressure_b_pa: o.b.predicted_pressure_pa,
            target_mass_a_kg: o.a.target_mass_kg,
            target_mass_b_kg: o.b.target_mass_kg,
            fault: u32::from(o.fault.bits()),
        }
    };
    PNEU_OK
}

/// Forgets the valve cycles in progress (both valves close at the next step) and the spring.
///
/// # Safety
/// `ctl` is null or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn pneu_predictive_reset(ctl: *mut PneuPredictive) -> i32 {
    if ctl.is_null() {
        return PNEU_NULL_POINTER;
    }
    // SAFETY: checked non-null; the struct's own storage
    match unsafe { storage::get::<Predictive>((*ctl).opaque.as_mut_ptr(), KIND) } {
        Some(s) => {
            s.c.reset();
            s.command = SpringCommand { stiffness_n_per_m: 0.0, equilibrium_m: 0.0 };
            PNEU_OK
        }
        None => PNEU_NOT_INITIALISED,
    }
}
