//! A C interface to the controllers of pneu-core, for firmware written in C (vendor HALs,
//! Zephyr, FreeRTOS) and for host programs.
//!
//! - Three controllers, each with `init`, `step`, `set_tuning` and `reset`: the \[Abry16\]
//!   servo controller (backstepping law (16)-(32) with the flow-table inverse of Sec. III-C,
//!   [`servo`]), the \[Zheng16\] predictive on/off valve controller ([`predictive`]) and the
//!   \[Zheng16\] PID spring on a proportional valve ([`pid_spring`]).
//! - Precision `f32`, SI units, pressures absolute Pa, as everywhere in pneu.
//! - Parameters are plain C structs ([`params`]), filled with their defaults by
//!   `pneu_*_params_default` and validated by `init`, which returns an error code and writes
//!   a message naming the parameter and its bound into a [`PneuError`].
//! - Nothing allocates. A controller lives in a caller-owned struct of the size the header
//!   states (`PneuServo`, `PneuPredictive`, `PneuPidSpring`): a static, a global or a stack
//!   variable.
//! - `step` never fails on a bad measurement: it returns the controller's safe command with
//!   fault flags, as in Rust ([`PNEU_FAULT_NON_FINITE_MEASUREMENT`] ...).
//!
//! The header `include/pneu.h` is generated from this crate by cbindgen; `cargo test -p
//! pneu-c` fails when the committed header differs.
#![cfg_attr(not(feature = "std"), no_std)]
// the C boundary: raw pointers from the caller, checked for null before use
#![allow(unsafe_code)]

pub mod error;
pub mod params;
pub mod pid_spring;
pub mod predictive;
pub mod servo;
mod spring;
mod storage;

pub use error::*;
pub use params::*;
pub use pid_spring::*;
pub use predictive::*;
pub use servo::*;

use pneu_core::control::Measurement;

/// One measurement (SI, pressures absolute Pa): what the sensors read this sample.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PneuMeasurement {
    /// Piston position (m), 0 at mid-stroke.
    pub position_m: f32,
    /// Piston velocity (m/s).
    pub velocity_m_s: f32,
    /// Pressure of chamber P (\[Abry16\]) or a (\[Zheng16\]) (Pa absolute).
    pub pressure_p_pa: f32,
    /// Pressure of chamber N or b (Pa absolute).
    pub pressure_n_pa: f32,
}

impl From<&PneuMeasurement> for Measurement<f32> {
    fn from(m: &PneuMeasurement) -> Self {
        Measurement {
            position_m: m.position_m,
            velocity_m_s: m.velocity_m_s,
            pressure_p_pa: m.pressure_p_pa,
            pressure_n_pa: m.pressure_n_pa,
        }
    }
}

/// A fault flag of a controller output: a measurement is NaN or infinite.
pub const PNEU_FAULT_NON_FINITE_MEASUREMENT: u32 = 1;
/// A fault flag: a pressure is `<= 0` Pa or above twice the supply.
pub const PNEU_FAULT_PRESSURE_OUT_OF_RANGE: u32 = 2;
/// A fault flag: the position is at or beyond the stroke limits.
pub const PNEU_FAULT_POSITION_OUT_OF_RANGE: u32 = 4;
/// A fault flag: the reference is non-finite or outside its physical range.
pub const PNEU_FAULT_INVALID_REFERENCE: u32 = 8;
/// A fault flag: the velocity magnitude exceeds the plausible maximum.
pub const PNEU_FAULT_VELOCITY_OUT_OF_RANGE: u32 = 16;
/// A fault flag: the law computed a non-finite term (a backstop).
pub const PNEU_FAULT_NON_FINITE_OUTPUT: u32 = 32;

#[cfg(not(feature = "std"))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    // unreachable through the C API (inputs are checked, the core does not panic); a firmware
    // that links its own handler builds this crate with `std` off and may override it
    loop {}
}

#[cfg(test)]
mod tests {
    use pneu_core::control::Fault;

    #[test]
    fn fault_constants_are_the_core_flags() {
        let c = [
            super::PNEU_FAULT_NON_FINITE_MEASUREMENT,
            super::PNEU_FAULT_PRESSURE_OUT_OF_RANGE,
            super::PNEU_FAULT_POSITION_OUT_OF_RANGE,
            super::PNEU_FAULT_INVALID_REFERENCE,
            super::PNEU_FAULT_VELOCITY_OUT_OF_RANGE,
            super::PNEU_FAULT_NON_FINITE_OUTPUT,
        ];
        let core: Vec<u32> = Fault::FLAGS.iter().map(|(_, f)| u32::from(f.bits())).collect();
        assert_eq!(c.to_vec(), core);
    }
}
