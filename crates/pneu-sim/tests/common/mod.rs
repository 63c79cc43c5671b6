//! Helpers shared by the integration tests: shipped benches and scenarios by name, a run, a
//! column, the stiffness measurements.
#![allow(dead_code, clippy::unwrap_used, clippy::panic)]

use pneu_sim::bench::Bench;
use pneu_sim::metrics::StiffnessMeasure;
use pneu_sim::record::Trace;
use pneu_sim::scenario::Scenario;
use pneu_sim::{RunOptions, catalogue};

pub fn bench(name: &str) -> Bench {
    catalogue::bench(name).unwrap()
}

pub fn scenario(name: &str) -> Scenario {
    catalogue::scenario(name).unwrap()
}

pub fn run_with(b: &Bench, sc: &Scenario, opt: &RunOptions) -> Trace {
    pneu_sim::run(b, sc, opt).unwrap_or_else(|e| panic!("{}: {e}", sc.name)).trace
}

pub fn run(b: &Bench, sc: &Scenario) -> Trace {
    run_with(b, sc, &RunOptions::default())
}

pub fn col<'a>(tr: &'a Trace, name: &str) -> &'a [f64] {
    tr.col(name).unwrap()
}

pub fn measure(b: &Bench, sc: &Scenario) -> Vec<StiffnessMeasure> {
    pneu_sim::metrics::stiffness(&run(b, sc), sc).unwrap()
}

/// One point of test 6: the `abry16_test6` scenario at `kcl` with minimal `Bcl`.
pub fn test6_point(b: &Bench, kcl: f64) -> StiffnessMeasure {
    let sc = scenario("abry16_test6");
    let tr = run_with(b, &sc, &RunOptions { tuning: Some((kcl, None)), ..RunOptions::default() });
    pneu_sim::metrics::stiffness(&tr, &sc).unwrap().remove(0)
}

/// The test 6 `Kcl` values: `n` log-spaced from 3e4 to 3e6 N/m.
pub fn test6_kcls(n: usize) -> Vec<f64> {
    pneu_sim::reproduce::KclSweep { from: 3e4, to: 3e6, n }.values()
}

/// The backstepping spec of a bench (panics on another controller).
pub fn backstepping(b: &mut Bench) -> &mut pneu_sim::bench::controller::BacksteppingSpec {
    match &mut b.controller {
        pneu_sim::bench::ControllerSpec::Backstepping(s) => s,
        _ => panic!("not a backstepping bench"),
    }
}
