//! The \[Abry16\] servo controller from C: the backstepping law (16)-(32) and the inverse of
//! a servovalve flow table (Sec. III-C), `f32`, in a caller-owned [`PneuServo`].

use pneu_core::control::{Backstepping, BacksteppingParams, Reference, ServoController};
use pneu_core::flow::{FlowTable, default_table};

use crate::PneuMeasurement;
use crate::error::{
    PNEU_NOT_INITIALISED, PNEU_NULL_POINTER, PNEU_TABLE_TOO_LARGE, PneuError, ok, report, report_param,
};
use crate::params::PneuBacksteppingParams;
use crate::storage;

/// The most floats a flow table may hold: `np + nu + np*nu` (the default table has 13
/// pressures × 21 voltages: 307).
pub const PNEU_MAX_TABLE_FLOATS: usize = 512;

/// 8-byte words of a [`PneuServo`].
pub const PNEU_SERVO_WORDS: usize = 320;

/// The `Bcl` (N·s/m) that asks for the minimum damping of (43), `2*sqrt(M*(Kcl - M))`, at the
/// `Kcl` given with it: in `PneuBacksteppingParams::bcl_n_s_per_m` for `pneu_servo_init` and
/// in `pneu_servo_set_tuning`, the same. Any other `Bcl` must be finite and at least that
/// minimum; NaN, an infinity and a negative value are `PNEU_INVALID_PARAMETER`.
pub const PNEU_BCL_MINIMUM: f32 = 0.0;

/// The storage of one \[Abry16\] servo controller (`sizeof(PneuServo)` = 8 ×
/// `PNEU_SERVO_WORDS` bytes), its flow table included. Opaque: set up by `pneu_servo_init`,
/// used by the other `pneu_servo_*` functions.
#[repr(C)]
pub struct PneuServo {
    /// Opaque.
    pub opaque: [u64; PNEU_SERVO_WORDS],
}

/// The references of one sample (SI): position and its first three derivatives, the
/// pneumatic-stiffness reference and its rate.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PneuReference {
    /// `yd` (m).
    pub position_m: f32,
    /// `vd` (m/s).
    pub velocity_m_s: f32,
    /// `ad` (m/s²).
    pub acceleration_m_s2: f32,
    /// `jd` (m/s³).
    pub jerk_m_s3: f32,
    /// `Kd` (N/m), the pneumatic-stiffness reference (14).
    pub stiffness_n_per_m: f32,
    /// `dKd/dt` (N/(m·s)).
    pub stiffness_rate_n_per_m_s: f32,
}

/// One sample's command and the law's main terms.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PneuServoOutput {
    /// Voltage of the valve of chamber P (V).
    pub voltage_p_v: f32,
    /// Voltage of the valve of chamber N (V).
    pub voltage_n_v: f32,
    /// Mass flow commanded into P (kg/s), from (32).
    pub qm_p_kg_s: f32,
    /// Mass flow commanded into N (kg/s).
    pub qm_n_kg_s: f32,
    /// Force error `z3` (N), (23).
    pub z3_n: f32,
    /// The pneumatic stiffness `Kpneu` (N/m), (14).
    pub kpneu_n_per_m: f32,
    /// Fault flags (`PNEU_FAULT_*`); 0 for a valid sample.
    pub fault: u32,
    /// 1 when a flow hit the valves' reach.
    pub saturated: u8,
}

/// A flow table's floats in fixed storage (pressures, voltages, flows).
#[derive(Clone, Copy)]
pub(crate) struct TableBuf {
    data: [f32; PNEU_MAX_TABLE_FLOATS],
    len: usize,
}

impl AsRef<[f32]> for TableBuf {
    fn as_ref(&self) -> &[f32] {
        // len <= PNEU_MAX_TABLE_FLOATS by construction; `get` keeps a panic path out
        self.data.get(..self.len).unwrap_or(&[])
    }
}

type Servo = ServoController<f32, TableBuf>;
const KIND: u8 = b's';
const _: () = assert!(core::mem::size_of::<storage::Slot<Servo>>() <= PNEU_SERVO_WORDS * 8);

/// Writes the default flow table (the MPYE-like table pneu-core generates: 13 pressures ×
/// 21 voltages, neutral at 5 V) into `out`: the pressures (Pa absolute), then the voltages
/// (V), then the flows (kg/s, row by pressure), and its shape into `*np`, `*nu`, `*neutral_v`.
/// `capacity` is the length of `out` in floats (307 are needed). Returns `PNEU_OK`,
/// `PNEU_NULL_POINTER` or `PNEU_TABLE_TOO_LARGE`.
///
/// # Safety
/// `out` is null or valid for `capacity` floats; the other pointers are null or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn pneu_default_table(
    out: *mut f32,
    capacity: usize,
    np: *mut usize,
    nu: *mut usize,
    neutral_v: *mut f32,
) -> i32 {
    if out.is_null() || np.is_null() || nu.is_null() || neutral_v.is_null() {
        return PNEU_NULL_POINTER;
    }
    let t = default_table::<f32>();
    let parts = [t.pressures_pa(), t.voltages_v(), t.flows_kg_s()];
    let n: usize = parts.iter().map(|p| p.len()).sum();
    if n > capacity {
        return PNEU_TABLE_TOO_LARGE;
    }
    // SAFETY: valid for `capacity >= n` floats (the C contract), the others checked non-null
    unsafe {
        let dst = core::slice::from_raw_parts_mut(out, n);
        let mut k = 0;
        for part in parts {
            dst[k..k + part.len()].copy_from_slice(part);
            k += part.len();
        }
        *np = t.pressures_pa().len();
        *nu = t.voltages_v().len();
        *neutral_v = t.neutral_voltage_v();
    }
    crate::error::PNEU_OK
}

/// Sets up `*servo` from `*params` and a flow table: `np` pressures (Pa absolute,
/// increasing), `nu` voltages (V, increasing), `np*nu` flows (kg/s into the chamber, row by
/// pressure, non-decreasing in voltage), and the neutral voltage (V); `pneu_default_table`
/// gives pneu's default one. Returns `PNEU_OK`, or an error code with the message in `*err`
/// (may be null) naming the parameter and its bound; `*servo` is then not usable. The table
/// is copied: its arrays need not outlive the call.
///
/// # Safety
/// `servo`, `params` and `err` are null or valid; the three arrays hold `np`, `nu` and
/// `np*nu` floats.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn pneu_servo_init(
    servo: *mut PneuServo,
    params: *const PneuBacksteppingParams,
    pressures_pa: *const f32,
    np: usize,
    voltages_v: *const f32,
    nu: usize,
    flows_kg_s: *const f32,
    neutral_voltage_v: f32,
    err: *mut PneuError,
) -> i32 {
    if servo.is_null() || params.is_null() || pressures_pa.is_null() || voltages_v.is_null() || flows_kg_s.is_null() {
        return report(err, PNEU_NULL_POINTER, format_args!("servo, params and the table's arrays must not be null"));
    }
    // SAFETY: checked non-null; valid by the C contract
    let (storage_ptr, p) = unsafe { ((*servo).opaque.as_mut_ptr(), &*params) };
    // SAFETY: the struct's own storage
    unsafe { storage::clear(storage_ptr) };
    let fits = np.checked_mul(nu).and_then(|c| c.checked_add(np + nu)).filter(|&n| n <= PNEU_MAX_TABLE_FLOATS);
    if fits.is_none() {
        return report(
            err,
            PNEU_TABLE_TOO_LARGE,
            format_args!(
                "a flow table of {np} x {nu} needs more than PNEU_MAX_TABLE_FLOATS = {PNEU_MAX_TABLE_FLOATS} floats"
            ),
        );
    }
    let mut buf = TableBuf { data: [0.0; PNEU_MAX_TABLE_FLOATS], len: 0 };
    // SAFETY: the caller's arrays of the stated lengths
    let parts = unsafe {
        [
            core::slice::from_raw_parts(pressures_pa, np),
            core::slice::from_raw_parts(voltages_v, nu),
            core::slice::from_raw_parts(flows_kg_s, np * nu),
        ]
    };
    for part in parts {
        // fits (checked above); zip rather than a range index keeps a panic path out
        for (d, x) in buf.data.iter_mut().skip(buf.len).zip(part) {
            *d = *x;
        }
        buf.len += part.len();
    }
    let table = match FlowTable::new(np, nu, buf, neutral_voltage_v) {
        Ok(t) => t,
        Err(e) => return report_param(err, "flow table", &e),
    };
    let mut params = BacksteppingParams::from(p);
    if params.bcl_n_s_per_m == PNEU_BCL_MINIMUM {
        params.bcl_n_s_per_m = pneu_core::control::min_damping(params.cylinder.mass_kg, params.kcl_n_per_m);
    }
    let law = match Backstepping::new(params) {
        Ok(l) => l,
        Err(e) => return report_param(err, "", &e),
    };
    // SAFETY: the struct's storage, sized and aligned for a Slot<Servo> (checked above)
    unsafe { storage::put(storage_ptr, PNEU_SERVO_WORDS, KIND, ServoController::new(law, table)) };
    ok(err)
}

/// One sample: the voltages for measurement `*m` and references `*r` into `*out`. Never
/// fails on bad values: a non-finite or out-of-range measurement or reference gives the safe
/// command (both valves at the neutral voltage) with `out->fault` set. Returns `PNEU_OK`,
/// `PNEU_NULL_POINTER` or `PNEU_NOT_INITIALISED` (then `*out` is untouched). Does not allocate.
///
/// # Safety
/// Each pointer is null or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn pneu_servo_step(
    servo: *mut PneuServo,
    m: *const PneuMeasurement,
    r: *const PneuReference,
    out: *mut PneuServoOutput,
) -> i32 {
    if servo.is_null() || m.is_null() || r.is_null() || out.is_null() {
        return PNEU_NULL_POINTER;
    }
    // SAFETY: checked non-null; the struct's own storage
    let Some(s) = (unsafe { storage::get::<Servo>((*servo).opaque.as_mut_ptr(), KIND) }) else {
        return PNEU_NOT_INITIALISED;
    };
    // SAFETY: checked non-null; valid by the C contract
    let (m, r) = unsafe { (&*m, &*r) };
    let reference = Reference {
        position_m: r.position_m,
        velocity_m_s: r.velocity_m_s,
        acceleration_m_s2: r.acceleration_m_s2,
        jerk_m_s3: r.jerk_m_s3,
        stiffness_n_per_m: r.stiffness_n_per_m,
        stiffness_rate_n_per_m_s: r.stiffness_rate_n_per_m_s,
    };
    let o = s.step(&m.into(), &reference);
    // SAFETY: checked non-null
    unsafe {
        *out = PneuServoOutput {
            voltage_p_v: o.voltage_p_v,
            voltage_n_v: o.voltage_n_v,
            qm_p_kg_s: o.law.flows.qm_p_kg_s,
            qm_n_kg_s: o.law.flows.qm_n_kg_s,
            z3_n: o.law.errors.z3_n,
            kpneu_n_per_m: o.law.errors.kpneu_n_per_m,
            fault: u32::from(o.law.fault.bits()),
            saturated: u8::from(o.law.saturated),
        }
    };
    crate::error::PNEU_OK
}

/// Changes the closed-loop stiffness `Kcl` (N/m) and damping `Bcl` (N·s/m) for the next
/// sample, validated by (43) (`Kcl > M`, `Bcl >= 2*sqrt(M*(Kcl - M))`); `bcl =
/// PNEU_BCL_MINIMUM` (0) selects the (43) minimum, as in `pneu_servo_init`. NaN, an infinity
/// or a negative `Bcl` is `PNEU_INVALID_PARAMETER`. On an error the tuning is unchanged.
///
/// # Safety
/// `servo` and `err` are null or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn pneu_servo_set_tuning(
    servo: *mut PneuServo,
    kcl_n_per_m: f32,
    bcl_n_s_per_m: f32,
    err: *mut PneuError,
) -> i32 {
    if servo.is_null() {
        return report(err, PNEU_NULL_POINTER, format_args!("servo must not be null"));
    }
    // SAFETY: checked non-null; the struct's own storage
    let Some(s) = (unsafe { storage::get::<Servo>((*servo).opaque.as_mut_ptr(), KIND) }) else {
        return report(err, PNEU_NOT_INITIALISED, format_args!("servo was not initialised by pneu_servo_init"));
    };
    if !(bcl_n_s_per_m.is_finite() && bcl_n_s_per_m >= 0.0) {
        return report(
            err,
            crate::error::PNEU_INVALID_PARAMETER,
            format_args!(
                "bcl_n_s_per_m = {bcl_n_s_per_m} must be finite and >= 0 (PNEU_BCL_MINIMUM = 0 selects the (43) minimum)"
            ),
        );
    }
    let r = if bcl_n_s_per_m == PNEU_BCL_MINIMUM {
        s.law_mut().set_tuning_min_damping(kcl_n_per_m)
    } else {
        s.law_mut().set_tuning(kcl_n_per_m, bcl_n_s_per_m)
    };
    match r {
        Ok(()) => ok(err),
        Err(e) => report_param(err, "", &e),
    }
}

/// Clears the law's integrator (26). Returns `PNEU_OK`, `PNEU_NULL_POINTER` or
/// `PNEU_NOT_INITIALISED`.
///
/// # Safety
/// `servo` is null or valid.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn pneu_servo_reset(servo: *mut PneuServo) -> i32 {
    if servo.is_null() {
        return PNEU_NULL_POINTER;
    }
    // SAFETY: checked non-null; the struct's own storage
    match unsafe { storage::get::<Servo>((*servo).opaque.as_mut_ptr(), KIND) } {
        Some(s) => {
            s.law_mut().reset();
            crate::error::PNEU_OK
        }
        None => PNEU_NOT_INITIALISED,
    }
}
