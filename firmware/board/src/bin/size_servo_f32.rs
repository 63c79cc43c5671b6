//! Size probe: the servo controller in f32 (see `probes.rs`).
#![no_std]
#![no_main]

#[macro_use]
#[path = "../probes.rs"]
mod probes;

probe_image!(probes::servo::<f32>(data::NP, data::NU, &data::TABLE_F32[..]));
