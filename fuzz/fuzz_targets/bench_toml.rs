//! The bench TOML loader: any text either loads or errs with a message, never panics; a
//! loaded bench either builds (plant, valves, controller, flow table) or errs.
#![no_main]
use libfuzzer_sys::fuzz_target;
use pneu_sim::bench::Bench;

fuzz_target!(|text: &str| {
    if let Ok(b) = Bench::from_toml(text, std::path::Path::new("fuzz.toml")) {
        let _ = b.instantiate();
    }
});
