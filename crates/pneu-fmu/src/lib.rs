//! pneu's benches and controllers as FMI 2.0 co-simulation FMUs, for Linux x86-64.
//!
//! - [`variables`]: the variables of the bench FMU (plant, valves and sensors) and the
//!   controller FMU, listed once;
//! - [`params`]: the bench's values as parameters, described by [`field_docs`];
//! - [`slave`]: one FMU instance in safe Rust (phases, checks, stepping), which the library of
//!   `crates/pneu-fmi` wraps in the FMI C functions;
//! - [`bench_slave`], [`controller_slave`]: the engines, the loop of `pneu run` cut in two;
//! - [`description`], [`archive`]: the `modelDescription.xml` and the `.fmu` zip;
//! - [`resources`]: the names and bounds of the FMU's resources, written and read back.
//!
//! The user-facing commands are `pneu fmu export` and `pneu.export_fmu`; `docs/fmu.md` says
//! how to run the FMUs in FMPy, OMSimulator and Simulink.

pub mod archive;
pub mod bench_slave;
pub mod controller_slave;
pub mod description;
pub mod field_docs;
pub mod params;
pub mod resources;
pub mod slave;
pub mod units;
pub mod variables;
