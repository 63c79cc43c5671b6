//! # pneu-sim
//!
//! The simulated test bench of pneu (issue 4): for now only the fixed-step RK4 integrator the
//! plant will use. The realistic plant, the papers' benches and scenarios, and MCAP logs come
//! next.
#![deny(missing_docs)]

pub mod integrate;
