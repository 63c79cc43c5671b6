//! The shipped benches and scenarios as text, listed once: TOML files under `catalogue/`,
//! compiled into the crate. Data only, below everything that reads it: a bench's `extends`
//! finds its base here, and the catalogue builds the typed benches and scenarios.

use crate::error::SimError;

macro_rules! files {
    ($dir:literal: $($name:literal),* $(,)?) => {
        &[$(($name, include_str!(concat!("../catalogue/", $dir, "/", $name, ".toml")))),*]
    };
}

/// The shipped benches: `(name, TOML text)`.
pub const BENCHES: &[(&str, &str)] = files!("benches":
    "abry16_realistic",
    "abry16_realistic_with_observer",
    "abry16_pva",
    "abry16_single_valve",
    "abry16_single_rod",
    "abry16_stiction",
    "abry16_datasheet",
    "abry16_tube",
    "abry16_regulator",
    "abry16_ideal",
    "zheng16_onoff",
    "zheng16_onoff_paper",
    "zheng16_onoff_isothermal",
    "zheng16_onoff_thermal",
    "zheng16_onoff_sized",
    "zheng16_proportional",
);

/// The shipped scenarios: `(name, TOML text)`.
pub const SCENARIOS: &[(&str, &str)] = files!("scenarios":
    "abry16_test1",
    "abry16_test2",
    "abry16_test3",
    "abry16_test4",
    "abry16_test5",
    "abry16_test6",
    "zheng16_exp1",
    "zheng16_exp2",
    "zheng16_pid",
);

/// What `pneu reproduce` runs (TOML text).
pub const REPRODUCE: &str = include_str!("../catalogue/reproduce.toml");

fn unknown(kind: &'static str, name: &str, list: &[(&str, &str)]) -> SimError {
    SimError::Unknown { kind, name: name.to_string(), known: list.iter().map(|(n, _)| n.to_string()).collect() }
}

/// The TOML text of a shipped bench.
pub fn bench_text(name: &str) -> Result<&'static str, SimError> {
    BENCHES.iter().find(|(n, _)| *n == name).map(|(_, t)| *t).ok_or_else(|| unknown("bench", name, BENCHES))
}

/// The TOML text of a shipped scenario.
pub fn scenario_text(name: &str) -> Result<&'static str, SimError> {
    SCENARIOS.iter().find(|(n, _)| *n == name).map(|(_, t)| *t).ok_or_else(|| unknown("scenario", name, SCENARIOS))
}
