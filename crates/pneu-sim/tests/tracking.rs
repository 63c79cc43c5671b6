//! Runs whose reference moves until the end are judged by their tracking (issue 33, part 3):
//! the paper's sine is healthy with no warning; a loop made unstable (a sample of valve dead
//! time, a Kcl beyond the linear boundary without dry friction) is flagged, and its warning
//! names the frequency and amplitude that the reference does not contain.
#![allow(clippy::unwrap_used, clippy::panic)]

mod common;

use common::{bench, scenario};
use pneu_sim::plant::valves::ValveSpec;
use pneu_sim::report::RunReport;
use pneu_sim::tracking::TrackingVerdict;
use pneu_sim::{RunOptions, run};

fn judged(b: &pneu_sim::bench::Bench, opt: &RunOptions) -> RunReport {
    let sc = scenario("abry16_test5");
    let out = run(b, &sc, opt).unwrap();
    RunReport::of("t5", "", b, &sc, &out.trace, out.notes).unwrap()
}

#[test]
fn the_papers_sine_is_healthy_and_an_unstable_loop_under_it_is_flagged() {
    let b = bench("abry16_realistic");
    let r = judged(&b, &RunOptions::default());
    assert!(r.oscillation.is_none(), "the sine moves to the end");
    let t = r.tracking.unwrap();
    assert_eq!(t.verdict, TrackingVerdict::Healthy, "{t:?}");
    // measured: 2.4 µm superposed on the 5 mm sine, the command's 57 Hz line at 5.7 % of its span
    assert!(t.superposed_amplitude_m < 5e-6 && t.command_superposed_fraction < 0.1, "{t:?}");
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
    assert!(r.notes.iter().any(|n| n.contains("judged instead by its tracking")), "{:?}", r.notes);

    // one sample of valve dead time: the force loop's 0.42-sample delay margin is gone
    let mut dead = b.clone();
    if let ValveSpec::Servovalves(s) = &mut dead.valves {
        s.dead_time_s = 0.002;
    }
    let allow = RunOptions { allow_infeasible: true, ..RunOptions::default() };
    let r = judged(&dead, &allow);
    let t = r.tracking.unwrap();
    assert_eq!(t.verdict, TrackingVerdict::LimitCycle, "{t:?}");
    // a line the 3 Hz reference and its harmonics to 30 Hz do not contain, ten floors high
    assert!(t.superposed_frequency_hz > 31.0 && t.superposed_amplitude_m > 1e-5, "{t:?}");
    assert!(r.warnings.iter().any(|w| w.contains("limit cycle superposed on the tracking")), "{:?}", r.warnings);

    // Kcl = 2e6 N/m: settled at rest on the design map (its probe), but beyond the 1.24e6
    // N/m boundary without dry friction, which a sliding piston sees: flagged
    let r = judged(&b, &RunOptions { tuning: Some((2e6, None)), ..allow });
    let t = r.tracking.unwrap();
    assert!(matches!(t.verdict, TrackingVerdict::Chatter | TrackingVerdict::LimitCycle), "{t:?}");
    assert!(!r.warnings.is_empty());
}
