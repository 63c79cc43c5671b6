//! Processor-in-the-loop (PIL): the controller runs on an emulated microcontroller (the
//! firmware's `pil` image under QEMU), the realistic bench on the host (pneu-sim). Each
//! sample, the host sends the measurement and references and the target answers with its
//! command; the trace must equal the host-only run of the same `f32` controller bit for bit.
//!
//! This crate is the protocol both sides share ([`frame`], [`message`]); with the `host`
//! feature it is also the host side ([`host`] and the `pneu-pil` program).
#![cfg_attr(not(feature = "std"), no_std)]

pub mod frame;
pub mod message;

#[cfg(feature = "host")]
pub mod host;
#[cfg(feature = "host")]
pub mod run;
