//! The worked examples of `docs/extending.md`, run from files as a user would.

use std::path::Path;

use crate::bench::Bench;
use crate::scenario::Scenario;

/// The page that walks through this example: its blocks are what the tests run.
const PAGE: &str = include_str!("../../../../docs/extending.md");

/// The first fenced block of language `lang` on the page.
fn docs_block(lang: &str) -> String {
    let fence = format!("```{lang}\n");
    let start = PAGE.find(&fence).map(|i| i + fence.len()).expect("the page has the block");
    let len = PAGE[start..].find("```").expect("the block ends");
    PAGE[start..start + len].to_string()
}

/// The example kind from the bench file `docs/extending.md` shows: both chambers settle to `p*` as the first-order lag
/// of the module doc, the trace carries its terms, and bad input names its field.
#[test]
fn the_example_kind_runs_from_a_bench_file() {
    let bench = docs_block("toml");
    let bench = bench.as_str();
    let b = Bench::from_toml(bench, Path::new("example.toml")).expect("the example bench builds");
    let sc = Scenario::from_toml("duration_s = 2.0", Path::new("hold.toml")).expect("scenario");
    let run = crate::run(&b, &sc, &crate::RunOptions::default()).expect("runs");
    let tr = &run.trace;
    let last = |name: &str| *tr.column(name).expect(name).last().expect("samples");
    // tau = V/(k r T g): V = 2e-5 + 7.238e-3 * 0.025 m³ at mid-stroke, k r T = 1.2*287*293,
    // g = 1e-8, so tau = 0.19 s; 2 s are ten of them and the 1e5 Pa step has fallen to
    // about 5 Pa. 500 Pa allows the lag to be twice as slow as this estimate (heat
    // exchange and the motion of the piston are left out of it).
    for p in ["pressure_p_pa", "pressure_n_pa"] {
        assert!((last(p) - 5e5).abs() < 500.0, "{p} = {}", last(p));
    }
    // after one time constant the error is near e^-1 of the step (0.2 - 0.55 of it)
    let k = tr.time_s.partition_point(|&t| t < 0.19);
    let e = tr.column("pressure_error_p_pa").expect("term")[k];
    assert!(e > 0.2e5 && e < 0.55e5, "error after one tau: {e} Pa");
    assert_eq!(crate::run::signals::known("pressure_error_p_pa").map(|s| s.group), Some("controller"));
    // refused at construction, naming the field and the bound
    let bad = bench.replace("target_pressure_pa = 5e5", "gain_kg_s_per_pa = -1.0");
    let e = Bench::from_toml(&bad, Path::new("bad.toml")).unwrap_err().to_string();
    assert!(e.contains("gain_kg_s_per_pa") && e.contains("> 0"), "{e}");
    // and on valves it cannot drive
    let onoff = "extends = \"zheng16_onoff\"\n[controller]\nkind = \"example\"\n";
    let e = Bench::from_toml(onoff, Path::new("onoff.toml")).unwrap_err().to_string();
    assert!(e.contains("controller example needs flow sources"), "{e}");
}

/// The example valve kind from the page's second bench file: the same pressure hold on flow
/// sources limited to `qmax`. Away from `p*` the command saturates, so each pressure rises at
/// the limit's rate `dp/dt = k r T qmax / V` (polytropic law (1) of \[Abry16\]) instead of
/// the controller's first-order lag.
#[test]
fn the_example_valve_limits_the_flow() {
    let text = PAGE.split("```toml\n").nth(2).and_then(|b| b.split("```").next()).expect("a second toml block");
    let b = Bench::from_toml(text, Path::new("limited.toml")).expect("the example bench builds");
    let sc = Scenario::from_toml("duration_s = 0.6", Path::new("hold.toml")).expect("scenario");
    let tr = crate::run(&b, &sc, &crate::RunOptions::default()).expect("runs").trace;
    let p = tr.column("pressure_p_pa").expect("pressure");
    let q = tr.column("valve_flow_p_kg_s").expect("flow");
    let at = |t: f64| tr.time_s.partition_point(|&x| x < t);
    // the controller asks 1e-8 * 1e5 Pa = 1e-3 kg/s; the valve passes its 1e-4
    assert!(q[at(0.1)..at(0.5)].iter().all(|&x| (x - 1e-4).abs() < 1e-12), "the flow is held at qmax");
    // k r T qmax / V = 1.2 * 287 * 293 * 1e-4 / (2e-5 + 7.238e-3 * 0.025) = 5.02e4 Pa/s; 10 %
    // allows for the chamber's heat exchange and the piston's small motion
    let rate = (p[at(0.5)] - p[at(0.1)]) / 0.4;
    assert!((rate / 5.02e4 - 1.0).abs() < 0.1, "dp/dt = {rate} Pa/s");
    let e = Bench::from_toml(&text.replace("max_flow_kg_s = 1e-4", "max_flow_kg_s = 0"), Path::new("bad.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("max_flow_kg_s"), "{e}");
}

/// The example fault kind from the page's scenario file: while it is active the controller's
/// P pressure reads `offset_pa` high, and nowhere else.
#[test]
fn the_example_fault_offsets_the_reading() {
    let text = PAGE.split("```toml\n").nth(3).and_then(|b| b.split("```").next()).expect("a third toml block");
    let sc = Scenario::from_toml(text, Path::new("drift.toml")).expect("the example scenario reads");
    let b = crate::catalogue::bench("abry16_realistic").expect("shipped bench");
    let tr = crate::run(&b, &sc, &crate::RunOptions::default()).expect("runs").trace;
    let (meas, truth) = (tr.column("meas_pressure_p_pa").expect("p"), tr.column("pressure_p_pa").expect("p"));
    let mean_gap = |t0: f64, t1: f64| {
        let (i, j) = (tr.time_s.partition_point(|&t| t < t0), tr.time_s.partition_point(|&t| t < t1));
        (i..j).map(|k| meas[k] - truth[k]).sum::<f64>() / (j - i) as f64
    };
    // the reading's gap to the truth moves by the offset (2e4 Pa); 400 Pa allows the
    // sensor noise and calibration offset, which cancel in the difference of the means, and
    // the one-sample delay while the loop answers the false reading
    let shift = mean_gap(1.2, 1.9) - mean_gap(0.4, 0.95);
    assert!((shift - 2e4).abs() < 400.0, "shift {shift} Pa");
    let bad =
        Scenario::from_toml(&text.replace("offset_pa = 2e4", "offset_pa = nan"), Path::new("bad.toml")).expect("reads");
    let e = crate::run(&b, &bad, &crate::RunOptions::default()).unwrap_err().to_string();
    assert!(e.contains("faults[0]: offset_pa = NaN must be finite"), "{e}");
}
