//! Size probe: the pid_spring controller in f64 (see `probes.rs`).
#![no_std]
#![no_main]

#[macro_use]
#[path = "../probes.rs"]
mod probes;

probe_image!(probes::pid_spring::<f64>());
