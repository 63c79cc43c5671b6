//! The bench TOML loader: any text either loads or errs with a message, never panics; a
//! loaded bench's plant validates or errs.
#![no_main]
use libfuzzer_sys::fuzz_target;
use pneu_sim::bench::{Abry16Bench, Abry16Plant, Zheng16Bench, from_toml};

fuzz_target!(|text: &str| {
    let path = std::path::Path::new("fuzz.toml");
    if let Ok(b) = from_toml::<Abry16Bench>(text, path) {
        if let Abry16Plant::Realistic(p) = b.plant {
            let _ = pneu_sim::plant::Plant::new(p);
        }
        let _ = pneu_core::control::Backstepping::new(b.controller);
    }
    if let Ok(b) = from_toml::<Zheng16Bench>(text, path) {
        let _ = pneu_sim::plant::Plant::new(b.plant);
    }
});
