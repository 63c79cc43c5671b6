//! # pneu-core
//!
//! Models and controllers for electro-pneumatic actuators, `no_std` and allocation-free,
//! generic over `f32` and `f64` through [`Real`]. Everything is in SI units with absolute
//! pressures (Pa): the \[Abry16\] law is not unit-invariant (erratum A5 of `EQUATIONS.md`).
//!
//! - [`cylinder`]: the symmetric cylinder model (1)-(5), (14), (15) of \[Abry16\].
//! - [`friction`]: viscous and dry friction (5) of \[Abry16\].
//! - [`transform`]: the A-T transform (7)-(9) and its inverse (32).
//! - [`control`]: the one [`Controller`](control::Controller) interface and every law on it:
//!   the \[Abry16\] backstepping law (16)-(32) with its `(Kcl, Bcl)` tuning (36)-(50), on two
//!   servovalves (table inverse) or one 5/3 valve; the external-force observer; the PVA
//!   baseline; the \[Zheng16\] predictive on/off controller and PID spring; faults and signals.
//! - [`flow`]: the nozzle law (21)-(26) of \[Zheng16\], the servovalve model, the flow table
//!   and its inverse (with CSV files under `std`), the tabulated flux function.
//! - [`reference`](mod@reference): position and stiffness reference generators.
//! - [`predictor`]: chamber pressure prediction over a valve horizon, \[Zheng16\] (20), (27)-(32).
//! - [`thermal`]: the chamber energy balance (E1)-(E4) and the air-mass estimate of the
//!   energy-balance predictor.
//! - [`spring`]: the single-rod cylinder as a variable-stiffness spring, \[Zheng16\] (1)-(19).
//! - [`check`]: the parameter checks behind every constructor's [`ParamError`].
//! - [`Real`]: the `f32`/`f64` abstraction (pure-Rust `libm` maths, the same bits everywhere).
//!
//! ```
//! use pneu_core::control::{Backstepping, BacksteppingParams, Measurement, Reference, ServoController};
//! use pneu_core::flow::default_table;
//! let law = Backstepping::new(BacksteppingParams::<f64>::default())?;
//! let mut ctl = ServoController::new(law, default_table());
//! let m = Measurement { position_m: 0.0, velocity_m_s: 0.0, pressure_p_pa: 4e5, pressure_n_pa: 4e5 };
//! let r = Reference { stiffness_n_per_m: 3e5, ..Reference::default() };
//! let out = ctl.step(&m, &r);
//! assert!(!out.law.fault.is_fault());
//! assert!(out.voltage_p_v >= 0.0 && out.voltage_p_v <= 10.0);
//! # Ok::<(), pneu_core::ParamError>(())
//! ```
//!
//! ## Features
//! - `std` (default): flow-table CSV loading and saving. Without it the crate is `no_std`
//!   and never allocates; it builds for `thumbv7em-none-eabihf`, `thumbv6m-none-eabi` and
//!   `riscv32imac-unknown-none-elf`.
//!
//! # References
//! - **\[Abry16\]** F. Abry, X. Brun, S. Sesmat, E. Bideaux, C. Ducat, "Electropneumatic Cylinder
//!   Backstepping Position Controller Design With Real-Time Closed-Loop Stiffness and Damping
//!   Tuning", IEEE Trans. Control Systems Technology 24(2):541-552, 2016.
//!   doi:10.1109/TCST.2015.2460692.
//! - **\[Zheng16\]** H. Zheng, M. Wu, X. Shen, "Pneumatic Variable Series Elastic Actuator",
//!   ASME J. Dyn. Sys., Meas., Control 138(8):081011, 2016. doi:10.1115/1.4033620.
#![cfg_attr(not(feature = "std"), no_std)]
#![deny(missing_docs)]

pub mod control;
pub mod cylinder;
mod error;
pub mod flow;
pub mod friction;
pub mod predictor;
mod real;
pub mod reference;
pub mod spring;
pub mod thermal;
pub mod transform;

pub use cylinder::{Cylinder, CylinderParams, StrictFeedbackConstants};
pub use error::ParamError;

/// The parameter checks every constructor of the crate uses (finiteness, then the bound),
/// public so that other crates' parameter structs (the simulator's) are refused with the same
/// [`ParamError`]s.
pub mod check {
    pub use crate::error::{finite, greater, non_negative, positive};
}
pub use real::Real;

/// The repository README's Rust examples, compiled and run as doctests (`cargo test --doc`).
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctests;
