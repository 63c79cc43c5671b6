//! The shipped benches and scenarios, listed once: TOML files under `catalogue/`, compiled
//! into the crate. `pneu reproduce`, the CLI and the Python package all read this list.

use std::path::Path;

use crate::bench::Bench;
use crate::error::SimError;
use crate::scenario::Scenario;
pub use crate::shipped::{BENCHES, REPRODUCE, SCENARIOS, bench_text, scenario_text};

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
    bench_or_file_built(s).map(|(b, _)| b)
}

/// [`bench_or_file`], keeping the instance its validation built.
pub fn bench_or_file_built(s: &str) -> Result<(Bench, crate::bench::Instance), SimError> {
    if s.ends_with(".toml") {
        Bench::load_built(Path::new(s))
    } else {
        Bench::from_toml_built(bench_text(s)?, Path::new(&format!("<catalogue>/benches/{s}.toml")))
    }
}

/// A scenario given as a shipped name or a file path (anything ending in `.toml`).
pub fn scenario_or_file(s: &str) -> Result<Scenario, SimError> {
    if s.ends_with(".toml") { Scenario::load(Path::new(s)) } else { scenario(s) }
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
