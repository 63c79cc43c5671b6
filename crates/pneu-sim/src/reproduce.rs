//! The papers' experiments on the default benches, with each paper value beside ours: what
//! `pneu reproduce` runs. One [`Report`] per scenario: a JSON summary (tables as `rows`, key
//! names with units) and the traces to log and plot.

use serde_json::{Value, json};

use crate::bench::{Abry16Bench, Zheng16Bench};
use crate::metrics::{SpringMetrics, StiffnessMeasure, abry16_stiffness, zheng16_metrics};
use crate::record::Trace;
use crate::scenario::{abry16, zheng16};
use crate::sweep::sweep;
use crate::{SimError, run_abry16, run_zheng16};

/// Every scenario name, in report order.
pub const SCENARIOS: [&str; 9] = [
    "abry16_test1",
    "abry16_test2",
    "abry16_test3",
    "abry16_test4",
    "abry16_test5",
    "abry16_test6",
    "zheng16_exp1",
    "zheng16_exp2",
    "zheng16_pid",
];

/// One scenario's results.
#[derive(Debug, Clone)]
pub struct Report {
    /// Scenario name.
    pub name: &'static str,
    /// Metrics, with tables as `rows`.
    pub summary: Value,
    /// Named traces (one per run; test 6 keeps none, it is a sweep of 41 runs).
    pub traces: Vec<(String, Trace)>,
}

/// Table III-V paper values of peak |qmA| (g/s), test 4.
const PAPER_QMA_G_S: [f64; 3] = [2.94, 1.97, 1.51];

fn stiffness_rows(ms: &[StiffnessMeasure], qma_paper: Option<&[f64]>) -> Value {
    Value::Array(
        ms.iter()
            .enumerate()
            .map(|(i, m)| {
                let mut r = json!({
                    "kcl_n_per_m": m.kcl_n_per_m,
                    "kclm_n_per_m": m.kclm_n_per_m,
                    "dkcl_pct": m.dkcl_pct,
                    "paper_dkcl_pct": m.paper_dkcl_pct,
                    "fext_n": m.fext_n,
                    "kpneu_n_per_m": m.kpneu_n_per_m,
                    "deflection_mm": 1e3 * m.deflection_m,
                    "z3_peak_pct_of_fext": m.z3_peak_pct_of_fext,
                    "qma_peak_g_per_s": m.qma_peak_g_per_s,
                    "overshoot_pct": m.overshoot_pct,
                    "settling_time_s": m.settling_time_s,
                });
                if let Some(q) = qma_paper {
                    r["paper_qma_peak_g_per_s"] = json!(q.get(i));
                }
                r
            })
            .collect(),
    )
}

fn spring_summary(m: &SpringMetrics) -> Value {
    json!({
        "valve_cycles": m.valve_cycles,
        "valve_activity_per_s": m.valve_activity_per_s,
        "valve_duty": m.valve_duty,
        "force_rms_error_n": m.force_rms_error_n,
        "force_max_error_n": m.force_max_error_n,
        "hysteresis_area_j": m.hysteresis_area_j,
        "supply_air_g": m.supply_air_g,
        "target_mass_error_pct": m.target_mass_error.iter().map(|e| [100.0 * e[0], 100.0 * e[1]]).collect::<Vec<_>>(),
    })
}

/// Runs one scenario by name on its default bench(es).
pub fn run(name: &str) -> Result<Report, SimError> {
    let realistic = Abry16Bench::realistic();
    let abry =
        |sc: crate::scenario::Abry16Scenario, name: &'static str, qma: Option<&[f64]>| -> Result<Report, SimError> {
            let tr = run_abry16(&realistic, &sc)?;
            let ms = abry16_stiffness(&tr, &sc);
            Ok(Report {
                name,
                summary: json!({ "bench": "abry16_realistic", "rows": stiffness_rows(&ms, qma) }),
                traces: vec![(name.to_string(), tr)],
            })
        };
    match name {
        "abry16_test1" => abry(abry16::test1(), "abry16_test1", None),
        "abry16_test2" => {
            // the paper's law, and beside it the same bench with the external-force observer
            let sc = abry16::test2();
            let mut r = abry(sc.clone(), "abry16_test2", None)?;
            let tr = run_abry16(&Abry16Bench::realistic_with_observer(), &sc)?;
            r.summary["observer_bench"] = json!("abry16_realistic_with_observer");
            r.summary["observer_rows"] = stiffness_rows(&abry16_stiffness(&tr, &sc), None);
            r.traces.push(("abry16_test2_observer".to_string(), tr));
            Ok(r)
        }
        "abry16_test3" => abry(abry16::test3(), "abry16_test3", None),
        "abry16_test4" => abry(abry16::test4(), "abry16_test4", Some(&PAPER_QMA_G_S)),
        "abry16_test5" => {
            let mut r = abry(abry16::test5(), "abry16_test5", None)?;
            let d = r.summary["rows"][0]["deflection_mm"].as_f64().unwrap_or(f64::NAN);
            r.summary["tracking_error_shift_mm"] = json!(d);
            r.summary["paper_tracking_error_shift_mm"] = json!(2.0);
            Ok(r)
        }
        "abry16_test6" => {
            let kcls = abry16::test6_kcls(41);
            let ms: Result<Vec<StiffnessMeasure>, SimError> = sweep(&kcls, None, |&k| {
                let sc = abry16::test6_point(k);
                let tr = run_abry16(&realistic, &sc)?;
                Ok(abry16_stiffness(&tr, &sc)[0])
            })
            .into_iter()
            .collect();
            let ms = ms?;
            let worst = ms.iter().map(|m| m.dkcl_pct.abs()).fold(0.0, f64::max);
            Ok(Report {
                name: "abry16_test6",
                summary: json!({ "bench": "abry16_realistic", "rows": stiffness_rows(&ms, None), "max_abs_dkcl_pct": worst, "paper_max_abs_dkcl_pct": 10.0 }),
                traces: Vec::new(),
            })
        }
        "zheng16_exp1" | "zheng16_exp2" => {
            let sc = if name == "zheng16_exp1" { zheng16::exp1() } else { zheng16::exp2() };
            let a = run_zheng16(&Zheng16Bench::predictive(), &sc)?;
            let p = run_zheng16(&Zheng16Bench::predictive_paper(), &sc)?;
            let iso = run_zheng16(&Zheng16Bench::predictive().isothermal(), &sc)?;
            let (ma, mp, mi) = (zheng16_metrics(&a, &sc), zheng16_metrics(&p, &sc), zheng16_metrics(&iso, &sc));
            let mut s = spring_summary(&ma);
            s["bench"] = json!("zheng16_onoff");
            s["paper_horizon"] = spring_summary(&mp);
            s["isothermal_plant"] = spring_summary(&mi);
            let n: &'static str = if name == "zheng16_exp1" { "zheng16_exp1" } else { "zheng16_exp2" };
            Ok(Report { name: n, summary: s, traces: vec![(n.to_string(), a), (format!("{n}_paper_horizon"), p)] })
        }
        "zheng16_pid" => {
            let sc = zheng16::pid();
            let tr = run_zheng16(&Zheng16Bench::pid(), &sc)?;
            let mut s = spring_summary(&zheng16_metrics(&tr, &sc));
            s["bench"] = json!("zheng16_proportional");
            Ok(Report { name: "zheng16_pid", summary: s, traces: vec![("zheng16_pid".to_string(), tr)] })
        }
        _ => Err(SimError::Mismatch("unknown scenario name (see reproduce::SCENARIOS)")),
    }
}
