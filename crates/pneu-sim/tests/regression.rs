//! The papers' results do not move: every `pneu reproduce` number of the redesigned simulator
//! against the summary pinned from main 48b785d before the change
//! (`tests/data/reproduce_baseline.json`). Same parameters, same operations: the tolerance
//! is 1e-12 relative (measured: at most 2e-16, rounding in reordered sums).
#![allow(clippy::unwrap_used)]

#[test]
fn reproduce_matches_the_pinned_pre_redesign_summary() {
    let base: serde_json::Value = serde_json::from_str(include_str!("data/reproduce_baseline.json")).unwrap();
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * a.abs().max(1e-9);
    for name in pneu_sim::reproduce::names() {
        let (r, _) = pneu_sim::reproduce::reproduce(&name).unwrap();
        let b = &base[&name];
        let main = r.run("").unwrap();
        if let Some(rows) = b["rows"].as_array() {
            assert_eq!(rows.len(), main.stiffness.len(), "{name}");
            for (o, n) in rows.iter().zip(&main.stiffness) {
                for (k, v) in [
                    ("dkcl_pct", n.dkcl_pct),
                    ("kclm_n_per_m", n.kclm_n_per_m),
                    ("z3_peak_pct_of_fext", n.z3_peak_pct_of_fext),
                    ("qma_peak_g_per_s", n.qma_peak_g_per_s),
                    ("deflection_mm", 1e3 * n.deflection_m),
                    ("overshoot_pct", n.overshoot_pct),
                    ("settling_time_s", n.settling_time_s),
                ] {
                    assert!(close(o[k].as_f64().unwrap(), v), "{name} {k}: {} -> {v}", o[k]);
                }
            }
        }
        if let Some(obs) = b["observer_rows"].as_array() {
            for (o, n) in obs.iter().zip(&r.run("observer").unwrap().stiffness) {
                assert!(close(o["z3_peak_pct_of_fext"].as_f64().unwrap(), n.z3_peak_pct_of_fext), "{name} observer");
            }
        }
        let spring = |key: &str, b: &serde_json::Value| {
            let sp = r.run(key).unwrap().spring.clone().unwrap();
            for (k, v) in [
                ("force_rms_error_n", sp.force_rms_error_n),
                ("supply_air_g", sp.supply_air_g),
                ("valve_duty", sp.valve_duty),
                ("hysteresis_area_j", sp.hysteresis_area_j),
            ] {
                assert!(close(b[k].as_f64().unwrap(), v), "{name} {key} {k}: {} -> {v}", b[k]);
            }
            let cycles: Vec<u64> = b["valve_cycles"].as_array().unwrap().iter().map(|c| c.as_u64().unwrap()).collect();
            assert_eq!(cycles, sp.valve_cycles.iter().map(|&c| u64::from(c)).collect::<Vec<_>>(), "{name} {key}");
        };
        if name.starts_with("zheng16") {
            spring("", b);
        }
        if name == "zheng16_exp1" || name == "zheng16_exp2" {
            spring("paper_horizon", &b["paper_horizon"]);
            spring("isothermal_plant", &b["isothermal_plant"]);
        }
    }
}
