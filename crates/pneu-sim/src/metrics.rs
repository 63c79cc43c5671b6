//! Metrics of a run: closed-loop stiffness (52)-(53) from steady windows, transient peaks,
//! overshoot and settling, valve cycles and activity, supply air, force error against the
//! desired spring, hysteresis area, air bookkeeping.

use serde::Serialize;

use crate::record::Trace;
use crate::scenario::{Abry16Scenario, Zheng16Scenario};

fn window(trace: &Trace, (t0, t1): (f64, f64)) -> std::ops::Range<usize> {
    let a = trace.time_s.partition_point(|&t| t < t0);
    let b = trace.time_s.partition_point(|&t| t < t1);
    a..b.max(a)
}

fn mean(x: &[f64]) -> f64 {
    if x.is_empty() { f64::NAN } else { x.iter().sum::<f64>() / x.len() as f64 }
}

/// One stiffness measurement of an [Abry16] test (one force step).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StiffnessMeasure {
    /// Requested `Kcl` (N/m).
    pub kcl_n_per_m: f64,
    /// Force step (N).
    pub fext_n: f64,
    /// `Kpneu` reference (N/m).
    pub kpneu_n_per_m: f64,
    /// Static deflection `|Δ(y - yd)|` (m).
    pub deflection_m: f64,
    /// Measured `Kclm = Fext/|Δy|` (N/m), eq. (52).
    pub kclm_n_per_m: f64,
    /// `ΔKcl = (Kcl - Kclm)/Kcl` (%), eq. (53).
    pub dkcl_pct: f64,
    /// The paper's value (%), if any.
    pub paper_dkcl_pct: Option<f64>,
    /// Peak `|z3|` over the transient, in % of `Fext` (Fig. 10).
    pub z3_peak_pct_of_fext: f64,
    /// Peak `|qmA|` over the transient (g/s) (Table V).
    pub qma_peak_g_per_s: f64,
    /// Overshoot of the deflection beyond its final value (%).
    pub overshoot_pct: f64,
    /// Time after the step until the deflection stays within 5 % of its final value (s).
    pub settling_time_s: f64,
}

/// Evaluates every [`MeasureWindow`](crate::scenario::MeasureWindow) of `sc` on `trace`.
pub fn abry16_stiffness(trace: &Trace, sc: &Abry16Scenario) -> Vec<StiffnessMeasure> {
    let y = trace.col("position_m");
    let yd = trace.col("ref_position_m");
    let z3 = trace.col("z3_n");
    let qma = trace.col("qm_a_kg_s");
    let err: Vec<f64> = y.iter().zip(yd).map(|(a, b)| a - b).collect();
    sc.windows
        .iter()
        .map(|w| {
            let base = mean(&err[window(trace, w.base_s)]);
            let loaded = mean(&err[window(trace, w.loaded_s)]);
            let dy = (loaded - base).abs();
            let kclm = w.fext_n.abs() / dy;
            let tr = window(trace, w.transient_s);
            let z3_0 = mean(&z3[window(trace, w.base_s)]);
            let z3_peak = z3[tr.clone()].iter().map(|z| (z - z3_0).abs()).fold(0.0, f64::max);
            let qma_peak = qma[tr.clone()].iter().map(|q| q.abs()).fold(0.0, f64::max);
            // deflection response after the step, signed so the final value is positive
            let sign = (loaded - base).signum();
            let resp: Vec<f64> =
                err[tr.start..window(trace, w.loaded_s).end].iter().map(|e| sign * (e - base)).collect();
            let peak = resp.iter().copied().fold(f64::MIN, f64::max);
            let settle = resp.iter().rposition(|r| (r - dy).abs() > 0.05 * dy).map_or(0.0, |i| (i + 1) as f64);
            let ts = if trace.len() > 1 { trace.time_s[1] - trace.time_s[0] } else { 0.0 };
            StiffnessMeasure {
                kcl_n_per_m: w.kcl_n_per_m,
                fext_n: w.fext_n,
                kpneu_n_per_m: w.kpneu_n_per_m,
                deflection_m: dy,
                kclm_n_per_m: kclm,
                dkcl_pct: 100.0 * (w.kcl_n_per_m - kclm) / w.kcl_n_per_m,
                paper_dkcl_pct: w.paper_dkcl_pct.filter(|p| p.is_finite()),
                z3_peak_pct_of_fext: 100.0 * z3_peak / w.fext_n.abs(),
                qma_peak_g_per_s: 1e3 * qma_peak,
                overshoot_pct: 100.0 * (peak / dy - 1.0).max(0.0),
                settling_time_s: settle * ts,
            }
        })
        .collect()
}

/// Metrics of a [Zheng16] run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpringMetrics {
    /// Valve openings per chamber `[a, b]` (on/off valves), or command sign reversals of the
    /// proportional valve for both.
    pub valve_cycles: [u32; 2],
    /// Valve activity: total variation of the valve command per second (on/off: positions
    /// -1/0/+1 summed over both valves; proportional: the normalised command).
    pub valve_activity_per_s: f64,
    /// Valve duty: mean fraction of full opening over the run (on/off: time open, averaged
    /// over both valves; proportional: mean `|command|`).
    pub valve_duty: f64,
    /// RMS of `F - (-K*(x - xe))` over the force window (N).
    pub force_rms_error_n: f64,
    /// Maximum of `|F - (-K*(x - xe))|` over the force window (N).
    pub force_max_error_n: f64,
    /// Area of the force-position loop over the force window (J).
    pub hysteresis_area_j: f64,
    /// Air drawn from the supply over the run (g).
    pub supply_air_g: f64,
    /// Relative mass error `|m - m_target|/m_target` per chamber at the end of each command
    /// (just before the next one, or at the end of the run): `[[a, b], ...]`.
    pub target_mass_error: Vec<[f64; 2]>,
}

/// Evaluates a [Zheng16] run.
pub fn zheng16_metrics(trace: &Trace, sc: &Zheng16Scenario) -> SpringMetrics {
    let f = trace.col("force_n");
    let fd = trace.col("desired_force_n");
    let x = trace.col("position_m");
    let w = window(trace, sc.force_window_s);
    let errs: Vec<f64> = w.clone().map(|i| f[i] - fd[i]).collect();
    let rms = (errs.iter().map(|e| e * e).sum::<f64>() / errs.len().max(1) as f64).sqrt();
    let max = errs.iter().fold(0.0_f64, |m, e| m.max(e.abs()));
    let mut area = 0.0;
    for i in w.clone().skip(1) {
        area += 0.5 * (f[i] + f[i - 1]) * (x[i] - x[i - 1]);
    }
    let (ea, eb) = (trace.col("event_a"), trace.col("event_b"));
    let va = trace.col("valve_a");
    let vb = trace.col("valve_b");
    let u = trace.col("valve_command");
    let proportional = u.iter().any(|v| v.is_finite());
    let (cycles, tv) = if proportional {
        let mut rev = 0;
        let mut tv = 0.0;
        let mut last_sign = 0.0;
        for i in 1..u.len() {
            tv += (u[i] - u[i - 1]).abs();
            let s = if u[i].abs() > 1e-3 { u[i].signum() } else { 0.0 };
            if s != 0.0 && last_sign != 0.0 && s != last_sign {
                rev += 1;
            }
            if s != 0.0 {
                last_sign = s;
            }
        }
        ([rev, rev], tv)
    } else {
        let count = |e: &[f64]| e.iter().filter(|&&v| v == 1.0).count() as u32;
        let tv: f64 = (1..va.len()).map(|i| (va[i] - va[i - 1]).abs() + (vb[i] - vb[i - 1]).abs()).sum();
        ([count(ea), count(eb)], tv)
    };
    let duty = if proportional {
        mean(&u.iter().map(|v| v.abs()).collect::<Vec<_>>())
    } else {
        0.5 * mean(&va.iter().zip(vb).map(|(a, b)| a.abs() + b.abs()).collect::<Vec<_>>())
    };
    let dur = trace.time_s.last().copied().unwrap_or(0.0) - trace.time_s.first().copied().unwrap_or(0.0);
    let air = trace.col("supply_air_kg");
    let (ma, mb) = (trace.col("chamber_mass_a_kg"), trace.col("chamber_mass_b_kg"));
    let (ta, tb) = (trace.col("target_mass_a_kg"), trace.col("target_mass_b_kg"));
    let mut target_mass_error = Vec::new();
    if !proportional {
        for (k, c) in sc.commands.iter().enumerate() {
            let end = sc.commands.get(k + 1).map_or(sc.duration_s, |n| n.time_s);
            let i = trace.time_s.partition_point(|&t| t < end).saturating_sub(1);
            if i < trace.len() && trace.time_s[i] > c.time_s {
                target_mass_error.push([(ma[i] - ta[i]).abs() / ta[i], (mb[i] - tb[i]).abs() / tb[i]]);
            }
        }
    }
    SpringMetrics {
        valve_cycles: cycles,
        valve_activity_per_s: if dur > 0.0 { tv / dur } else { 0.0 },
        valve_duty: duty,
        force_rms_error_n: rms,
        force_max_error_n: max,
        hysteresis_area_j: area.abs(),
        supply_air_g: 1e3 * (air.last().copied().unwrap_or(0.0) - air.first().copied().unwrap_or(0.0)),
        target_mass_error,
    }
}

/// Largest relative mismatch between the chamber air and its start plus the integral of the
/// valve flows, over a run without leakage (the bookkeeping invariant). Column names for
/// chambers `p`/`n` or `a`/`b` are both accepted.
pub fn mass_bookkeeping_error(trace: &Trace) -> f64 {
    let pick = |a: &str, b: &str| trace.column(a).or_else(|| trace.column(b)).unwrap_or(&[]);
    let (mp, mn) = (pick("chamber_mass_p_kg", "chamber_mass_a_kg"), pick("chamber_mass_n_kg", "chamber_mass_b_kg"));
    let (qp, qn) = (pick("valve_mass_p_kg", "valve_mass_a_kg"), pick("valve_mass_n_kg", "valve_mass_b_kg"));
    let mut worst: f64 = 0.0;
    for i in 0..mp.len().min(qp.len()) {
        let ep = (mp[i] - mp[0] - (qp[i] - qp[0])).abs() / mp[i].abs().max(1e-12);
        let en = (mn[i] - mn[0] - (qn[i] - qn[0])).abs() / mn[i].abs().max(1e-12);
        worst = worst.max(ep).max(en);
    }
    worst
}
