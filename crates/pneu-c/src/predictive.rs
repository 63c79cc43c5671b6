//! The \[Zheng16\] predictive on/off valve controller from C (Sec. 3, Fig. 3, with the
//! delay-aware horizon of erratum Z8 by default), `f32`, in a caller-owned [`PneuPredictive`].

use pneu_core::control::{PredictiveController, PredictiveParams};

use crate::PneuMeasurement;
use crate::error::{PNEU_NULL_POINTER, PNEU_OK, PneuError};
use crate::params::PneuPredictiveParams;
use crate::{spring, storage};

/// 8-byte words of a [`PneuPredictive`].
pub const PNEU_PREDICTIVE_WORDS: usize = 80;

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

const KIND: u8 = b'p';
type Slot = storage::Slot<spring::WithSpring<PredictiveController<f32>>>;
const _: () = assert!(core::mem::size_of::<Slot>() <= PNEU_PREDICTIVE_WORDS * 8);

fn slot(ctl: *mut PneuPredictive) -> *mut u64 {
    if ctl.is_null() {
        core::ptr::null_mut()
    } else {
        // SAFETY: non-null: the caller's struct
        unsafe { (*ctl).opaque.as_mut_ptr() }
    }
}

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
    // SAFETY: null or valid (the C contract)
    let built = unsafe { params.as_ref() }.map(|p| PredictiveController::new(PredictiveParams::from(p)));
    // SAFETY: the struct's own storage
    unsafe { spring::init(slot(ctl), PNEU_PREDICTIVE_WORDS, KIND, built, err) }
}

/// Sets the artificial spring: stiffness `K` (N/m, finite, >= 0) and equilibrium `xe` (m).
/// The next `pneu_predictive_step` computes its air masses and opens the valves; a target the
/// cylinder cannot hold shows as a fault of the step, not here.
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
    // SAFETY: the struct's own storage
    unsafe { spring::set_tuning::<PredictiveController<f32>>(slot(ctl), KIND, stiffness_n_per_m, equilibrium_m, err) }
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
    // SAFETY: the struct's own storage
    let s = match unsafe { spring::get::<PredictiveController<f32>>(slot(ctl), KIND) } {
        Ok(s) => s,
        Err(code) => return code,
    };
    // SAFETY: null or valid (the C contract)
    let (Some(m), Some(out)) = (unsafe { m.as_ref() }, unsafe { out.as_mut() }) else {
        return PNEU_NULL_POINTER;
    };
    let o = s.c.update(&m.into(), &s.command);
    *out = PneuPredictiveOutput {
        valve_a: o.a.valve.code(),
        valve_b: o.b.valve.code(),
        predicted_pressure_a_pa: o.a.predicted_pressure_pa,
        predicted_pressure_b_pa: o.b.predicted_pressure_pa,
        target_mass_a_kg: o.a.target_mass_kg,
        target_mass_b_kg: o.b.target_mass_kg,
        fault: u32::from(o.fault.bits()),
    };
    PNEU_OK
}

/// Forgets the valve cycles in progress (both valves close at the next step) and the spring.
///
/// # Safety
/// `ctl` is null or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn pneu_predictive_reset(ctl: *mut PneuPredictive) -> i32 {
    // SAFETY: the struct's own storage
    unsafe { spring::reset::<PredictiveController<f32>>(slot(ctl), KIND, |c| c.reset()) }
}
