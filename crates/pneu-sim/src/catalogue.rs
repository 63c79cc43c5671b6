//! The shipped benches and scenarios, listed once: TOML files under `catalogue/`, compiled
//! into the crate. `pneu reproduce`, the CLI and the Python package all read this list.

use std::path::Path;

use crate::SimError;
use crate::bench::Bench;
use crate::plant::sensors::SensorParams;
use crate::scenario::Scenario;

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
    "abry16_ideal",
    "zheng16_onoff",
    "zheng16_onoff_paper",
    "zheng16_onoff_isothermal",
    "zheng16_onoff_thermal",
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

/// A shipped bench.
pub fn bench(name: &str) -> Result<Bench, SimError> {
    Bench::from_toml(bench_text(name)?, Path::new(&format!("<catalogue>/benches/{name}.toml")))
}

/// A shipped scenario.
pub fn scenario(name: &str) -> Result<Scenario, SimError> {
    Scenario::from_toml(scenario_text(name)?, Path::new(&format!("<catalogue>/scenarios/{name}.toml")))
}

/// A bench given as a shipped name or a file path (anything ending in `.toml`).
pub fn bench_or_file(s: &str) -> Result<Bench, SimError> {
    if s.ends_with(".toml") { Bench::load(Path::new(s)) } else { bench(s) }
}

/// A scenario given as a shipped name or a file path (anything ending in `.toml`).
pub fn scenario_or_file(s: &str) -> Result<Scenario, SimError> {
    if s.ends_with(".toml") { Scenario::load(Path::new(s)) } else { scenario(s) }
}

/// The merged TOML table of the bench `base` that a file at `from` extends: a shipped name,
/// or a `.toml` path relative to `from`'s folder. Bases may extend further bases.
pub(crate) fn bench_table(base: &str, from: &Path, depth: usize) -> Result<toml::Table, SimError> {
    let (text, path) = if base.ends_with(".toml") {
        let p = from.parent().unwrap_or(Path::new(".")).join(base);
        let t = crate::bench::read_text(&p)?;
        (t, p)
    } else {
        (bench_text(base)?.to_string(), Path::new(&format!("<catalogue>/benches/{base}.toml")).to_path_buf())
    };
    // parse through Bench so the base itself is complete and valid
    let b = Bench::from_toml_within(&text, &path, depth)?;
    let v = toml::Table::try_from(&b).map_err(|e| SimError::Parse { path, line: None, message: e.to_string() })?;
    Ok(v)
}

/// The realistic \[Abry16\] sensors (for new benches).
pub fn realistic_sensors() -> SensorParams {
    bench("abry16_realistic").map(|b| b.sensors).unwrap_or(SensorParams::exact())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shipped_bench_and_scenario_loads_and_builds() {
        for (n, _) in BENCHES {
            let b = bench(n).unwrap_or_else(|e| panic!("{n}: {e}"));
            b.instantiate().unwrap_or_else(|e| panic!("{n}: {e}"));
            assert_eq!(b.name, *n);
            // a bench written out reads back the same
            let again = Bench::from_toml(&b.to_toml(), Path::new("x.toml")).unwrap();
            assert_eq!(again, b, "{n}");
        }
        for (n, _) in SCENARIOS {
            let s = scenario(n).unwrap_or_else(|e| panic!("{n}: {e}"));
            assert_eq!(s.name, *n);
            assert_eq!(Scenario::from_toml(&s.to_toml(), Path::new("x.toml")).unwrap(), s);
        }
        assert!(bench("abry17").unwrap_err().to_string().contains("abry16_realistic"));
    }

    #[test]
    fn extends_changes_only_what_it_lists() {
        let (a, b) = (bench("abry16_realistic").unwrap(), bench("abry16_realistic_with_observer").unwrap());
        let (crate::bench::ControllerSpec::Backstepping(x), crate::bench::ControllerSpec::Backstepping(y)) =
            (a.controller, b.controller)
        else {
            panic!("both backstepping")
        };
        assert_eq!(y.force_observer_rad_s, Some(300.0));
        assert_eq!(crate::bench::controller::BacksteppingSpec { force_observer_rad_s: None, ..y }, x);
        assert_eq!((a.cylinder, a.valves, a.sensors), (b.cylinder, b.valves, b.sensors));
    }
}
