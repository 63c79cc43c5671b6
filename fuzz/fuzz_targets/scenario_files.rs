//! Scenario files (issue 35): any TOML text and any waveform CSV text either parse or err
//! with a message, never panic or allocate past the bounds. A waveform the profile check
//! accepts gives finite references at any time; a parsed scenario runs (20 ms at most, on
//! the realistic [Abry16] bench with its waveform) or is refused, without a panic or a hang.
//!
//! The input is the scenario TOML, a NUL byte, then the waveform CSV, so that the seeds in
//! `seeds/scenario_files` are real files and the fuzzer mutates from there.
#![no_main]
use std::path::Path;

use libfuzzer_sys::fuzz_target;
use pneu_sim::scenario::{PositionProfile, Scenario, parse_waveform};

fuzz_target!(|bytes: &[u8]| {
    let Ok(text) = std::str::from_utf8(bytes) else { return };
    let (toml, csv) = text.split_once('\0').unwrap_or((text, ""));
    let waveform = parse_waveform(csv, Path::new("wave.csv")).ok().map(|points| {
        assert!(points.len() <= pneu_sim::scenario::MAX_WAVEFORM_POINTS);
        PositionProfile::Waveform { csv: None, points }
    });
    if let Some(w) = &waveform {
        if let (Ok(()), PositionProfile::Waveform { points, .. }) = (w.check(), w) {
            // at, between and beyond every point
            let times = points.windows(2).map(|p| 0.5 * (p[0][0] + p[1][0]));
            for t in points.iter().map(|p| p[0]).chain(times).chain([f64::MIN, f64::MAX]) {
                let (y, v, a, j) = w.at(t);
                assert!(y.is_finite() && v.is_finite() && a.is_finite() && j.is_finite(), "{t}: {y} {v} {a} {j}");
            }
        }
    }
    let Ok(mut sc) = Scenario::from_toml(toml, Path::new("fuzz.toml")) else { return };
    if let Some(w) = waveform {
        sc.position = w;
    }
    // bounded: 20 ms of simulated time whatever the file says
    sc.duration_s = if sc.duration_s.is_finite() { sc.duration_s.clamp(0.0, 0.02) } else { sc.duration_s };
    let Ok(b) = pneu_sim::catalogue::bench("abry16_realistic") else { return };
    let _ = pneu_sim::run(&b, &sc, &pneu_sim::RunOptions::default());
});
