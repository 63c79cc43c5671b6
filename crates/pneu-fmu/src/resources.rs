//! The names and bounds of an FMU's `resources/` folder: what the exporter writes there and
//! what the library reads back at `fmi2Instantiate`, one fact for both sides.

use std::path::Path;

/// The FMU's kind, in its resources.
pub const META: &str = "fmu.json";
/// The bench, in its resources.
pub const BENCH: &str = "bench.toml";
/// A bench FMU's imposed motion, in its resources.
pub const MOTION: &str = "motion.json";
/// The flow table a bench reads from a file, in its resources.
pub const TABLE: &str = "flow_table.csv";
/// Largest resource file the library reads (bytes): the bench files pneu writes are a few kB,
/// a flow table a few hundred.
pub const MAX_RESOURCE_BYTES: u64 = 16 << 20;

/// Reads a file of at most [`MAX_RESOURCE_BYTES`] (bounded as the simulator's readers are).
pub fn read_bounded(path: &Path) -> Result<Vec<u8>, String> {
    pneu_sim::files::read_bytes_at_most(path, MAX_RESOURCE_BYTES, "an FMU resource").map_err(|e| e.to_string())
}
