//! The identification readers on arbitrary text: a log CSV (read, then resampled), an MCAP
//! byte stream, a measured flow characterisation (read, then projected). None may panic; a
//! projection it accepts must be a valid table no farther from the data than the data's span.
#![no_main]
use std::path::Path;

use libfuzzer_sys::fuzz_target;
use pneu_sim::identify::flow_fit::fit_flow_table;
use pneu_sim::identify::log::{ColumnMap, Log};

fuzz_target!(|input: (&str, &[u8], &str, f64)| {
    let (csv, mcap, table, period) = input;
    let map = ColumnMap::identity();
    if let Ok(mut log) = Log::from_csv_text(csv, Path::new("log.csv"), &map, 1e5) {
        let _ = log.resample(period.abs().clamp(1e-4, 1.0), &["position_m"], &["pressure_p_pa"], &["voltage_p_v"]);
    }
    let _ = Log::from_mcap_bytes(mcap, Path::new("log.mcap"), &map, 1e5);
    if let Ok(p) = fit_flow_table(table, Path::new("t.csv"), &[], 5.0, 1e5) {
        let (lo, hi) = p.moves.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), m| (a.min(m.2), b.max(m.2)));
        assert!(p.max_move_kg_s <= (hi - lo) * 1.000001 + 1e-300 || !(hi - lo).is_finite());
    }
});
