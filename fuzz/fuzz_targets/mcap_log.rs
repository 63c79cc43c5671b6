//! The MCAP log reader on arbitrary bytes (issue 35): compressed (zstd) and uncompressed
//! chunks alike either read or err with a message; no record or chunk length, however large
//! it claims to be, allocates past the bytes there are and [`MAX_CHUNK_BYTES`]. Its seed is a
//! real pneu log of 20 ms with zstd chunks, so mutations reach the decompressor.
//!
//! [`MAX_CHUNK_BYTES`]: pneu_sim::identify::log::MAX_CHUNK_BYTES
#![no_main]
use std::path::Path;

use libfuzzer_sys::fuzz_target;
use pneu_sim::identify::log::{ColumnMap, Log};

fuzz_target!(|bytes: &[u8]| {
    if let Ok(log) = Log::from_mcap_bytes(bytes, Path::new("log.mcap"), &ColumnMap::identity(), 1e5) {
        for s in log.signals.values() {
            assert_eq!(s.time_s.len(), s.values.len());
        }
    }
});
