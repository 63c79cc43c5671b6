//! Metrics of a run: closed-loop stiffness (52)-(53) from steady windows, transient peaks,
//! overshoot and settling, valve cycles and activity, supply air, force error against the
//! desired spring, hysteresis area, air bookkeeping.

use serde::{Deserialize, Serialize};

use crate::error::SimError;
use crate::record::Trace;
use crate::run::signals as sig;
use crate::scenario::Scenario;

fn window(trace: &Trace, (t0, t1): (f64, f64)) -> std::ops::Range<usize> {
    let a = trace.time_s.partition_point(|&t| t < t0);
    let b = trace.time_s.partition_point(|&t| t < t1);
    a..b.max(a)
}

fn mean(x: &[f64]) -> f64 {
    if x.is_empty() { f64::NAN } else { x.iter().sum::<f64>() / x.len() as f64 }
}

/// One stiffness measurement of an \[Abry16\] test (one force step).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StiffnessMeasure {
    /// The window's label (the paper's row name), if any.
    pub label: Option<String>,
    /// `Kcl` in force at the end of the loaded window (N/m); NaN without one (PVA).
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
    /// `Kclm` (52) as the bench's instruments give it (N/m): the same windows' means of the
    /// sensed position (the position sensor, with its noise and resolution) and of the motor's
    /// force (its state, as a force sensor on the rod reads it), in place of the true position
    /// and the scenario's commanded step.
    #[serde(default)]
    pub kclm_lab_n_per_m: f64,
    /// ΔKcl (53) of [`StiffnessMeasure::kclm_lab_n_per_m`] (%).
    #[serde(default)]
    pub dkcl_lab_pct: f64,
    /// The paper's value (%), if any.
    pub paper_dkcl_pct: Option<f64>,
    /// The paper's peak `|qmA|` (g/s), if any.
    pub paper_qma_peak_g_per_s: Option<f64>,
    /// Peak `|z3|` over the transient, in % of `Fext` (Fig. 10).
    pub z3_peak_pct_of_fext: f64,
    /// Peak `|qmA|` over the transient (g/s) (Table V).
    pub qma_peak_g_per_s: f64,
    /// Overshoot of the deflection beyond its final value (%).
    pub overshoot_pct: f64,
    /// Time after the step until the deflection stays within 5 % of its final value (s).
    pub settling_time_s: f64,
    /// The run's limit-cycle verdict, for a row measured alone (a `Kcl` sweep point); see
    /// [`crate::verdict`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub verdict: Option<crate::verdict::Verdict>,
}

/// Evaluates every [`MeasureWindow`](crate::scenario::MeasureWindow) of `sc` on `trace`.
/// `Kcl` and `Kpneu` are read from the run at the end of the loaded window, `Fext` is the
/// scenario's force difference between the middles of the two windows; `|z3|` and `|qmA|`
/// peaks are NaN for controllers that do not have them.
pub fn stiffness(trace: &Trace, sc: &Scenario) -> Result<Vec<StiffnessMeasure>, SimError> {
    let ts = if trace.len() > 1 { trace.time_s[1] - trace.time_s[0] } else { 0.0 };
    stiffness_in(trace, sc, ts)
}

/// The spans (s) of a run that [`stiffness`] reads, one per measure window: from the earliest
/// to the latest of its base, transient and loaded windows.
pub fn stiffness_spans(sc: &Scenario) -> Vec<(f64, f64)> {
    sc.windows
        .iter()
        .map(|w| {
            let (a, b) = [w.base_s, w.transient_s, w.loaded_s]
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &(x, y)| (a.min(x), b.max(y)));
            (a, b)
        })
        .collect()
}

/// [`stiffness`] with the time between recorded rows `ts` (s) given: `trace` needs to hold
/// every row of the [`stiffness_spans`] and the row before each, and may leave out the rest.
pub fn stiffness_in(trace: &Trace, sc: &Scenario, ts: f64) -> Result<Vec<StiffnessMeasure>, SimError> {
    let y = trace.col(sig::POSITION)?;
    let y_sensed = trace.col(sig::MEAS_POSITION)?;
    let f_motor = trace.col(sig::EXTERNAL_FORCE)?;
    let yd = trace.col(sig::REF_POSITION)?;
    let kcl = trace.col(sig::KCL)?;
    let kpneu = trace.col(sig::REF_STIFFNESS)?;
    let z3 = trace.column(sig::terms::Z3);
    let qma = trace.column(sig::terms::QM_A);
    let err: Vec<f64> = y.iter().zip(yd).map(|(a, b)| a - b).collect();
    let err_sensed: Vec<f64> = y_sensed.iter().zip(yd).map(|(a, b)| a - b).collect();
    let mid = |(a, b): (f64, f64)| 0.5 * (a + b);
    let peak = |c: Option<&[f64]>, r: std::ops::Range<usize>, c0: f64| {
        c.map_or(f64::NAN, |c| c[r].iter().map(|z| (z - c0).abs()).fold(0.0, f64::max))
    };
    Ok(sc
        .windows
        .iter()
        .map(|w| {
            let fext = sc.force_at(mid(w.loaded_s)) - sc.force_at(mid(w.base_s));
            let lw = window(trace, w.loaded_s);
            let at_end = |c: &[f64]| if lw.end > 0 { c[lw.end - 1] } else { f64::NAN };
            let (kcl_w, kpneu_w) = (at_end(kcl), at_end(kpneu));
            let base = mean(&err[window(trace, w.base_s)]);
            let loaded = mean(&err[lw.clone()]);
            let dy = (loaded - base).abs();
            let kclm = fext.abs() / dy;
            let (bw, lw_) = (window(trace, w.base_s), lw.clone());
            let f_lab = mean(&f_motor[lw_.clone()]) - mean(&f_motor[bw.clone()]);
            let dy_lab = (mean(&err_sensed[lw_]) - mean(&err_sensed[bw])).abs();
            let kclm_lab = f_lab.abs() / dy_lab;
            let tr = window(trace, w.transient_s);
            let z3_0 = z3.map_or(0.0, |z| mean(&z[window(trace, w.base_s)]));
            let z3_peak = peak(z3, tr.clone(), z3_0);
            let qma_peak = peak(qma, tr.clone(), 0.0);
            // deflection response after the step, signed so the final value is positive
            let sign = (loaded - base).signum();
            let resp: Vec<f64> = err[tr.start..lw.end.max(tr.start)].iter().map(|e| sign * (e - base)).collect();
            let pk = resp.iter().copied().fold(f64::MIN, f64::max);
            let settle = resp.iter().rposition(|r| (r - dy).abs() > 0.05 * dy).map_or(0.0, |i| (i + 1) as f64);
            StiffnessMeasure {
                label: w.label.clone(),
                kcl_n_per_m: kcl_w,
                fext_n: fext,
                kpneu_n_per_m: kpneu_w,
                deflection_m: dy,
                kclm_n_per_m: kclm,
                dkcl_pct: 100.0 * (kcl_w - kclm) / kcl_w,
                kclm_lab_n_per_m: kclm_lab,
                dkcl_lab_pct: 100.0 * (kcl_w - kclm_lab) / kcl_w,
                paper_dkcl_pct: w.paper_dkcl_pct.filter(|p| p.is_finite()),
                paper_qma_peak_g_per_s: w.paper_qma_peak_g_per_s,
                z3_peak_pct_of_fext: 100.0 * z3_peak / fext.abs(),
                qma_peak_g_per_s: 1e3 * qma_peak,
                overshoot_pct: 100.0 * (pk / dy - 1.0).max(0.0),
                settling_time_s: settle * ts,
                verdict: None,
            }
        })
        .collect())
}

/// Metrics of a \[Zheng16\] run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
    /// Relative mass error `|m - m_target|/m_target` (%) per chamber at the end of each
    /// command (just before the next one, or at the end of the run): `[[a, b], ...]`.
    pub target_mass_error_pct: Vec<[f64; 2]>,
}

/// Evaluates a \[Zheng16\] run: on/off valves when the trace has `valve_p`/`valve_n`,
/// the proportional valve when it has `valve_command`.
pub fn spring(trace: &Trace, sc: &Scenario) -> Result<SpringMetrics, SimError> {
    let mut tally = SpringTally::new(trace.signals(), sc)?;
    trace.for_each_row(|t, row| tally.push(t, row));
    Ok(tally.metrics())
}

/// The valves' signals of a \[Zheng16\] run: the proportional valve's command, or the on/off
/// valves' events and positions with the chamber and target masses (indices in a row).
#[derive(Debug, Clone, Copy)]
enum ValveColumns {
    Proportional { u: usize },
    OnOff { ea: usize, eb: usize, va: usize, vb: usize, ma: usize, mb: usize, ta: usize, tb: usize },
}

/// [`spring`]'s sums, taken a row at a time, so that a streamed run of any length is
/// measured without its trace.
#[derive(Debug, Clone)]
pub struct SpringTally {
    f: usize,
    fd: usize,
    x: usize,
    air: usize,
    valves: ValveColumns,
    force_window: (f64, f64),
    /// The end (s) of each spring command, and its start.
    commands: Vec<(f64, f64)>,
    rows: usize,
    t_first: f64,
    t_last: f64,
    air_first: f64,
    air_last: f64,
    err_sq: f64,
    err_n: usize,
    err_max: f64,
    area: f64,
    prev: Option<Vec<f64>>,
    prev_in_window: bool,
    tv: f64,
    duty_sum: f64,
    reversals: u32,
    last_sign: f64,
    events: [u32; 2],
    /// Per command, the masses `[ma, mb, ta, tb]` and time of the last row before its end.
    at_end: Vec<Option<(f64, [f64; 4])>>,
    first_masses: Option<(f64, [f64; 4])>,
}

impl SpringTally {
    /// The tally of a run recording `signals` of scenario `sc`; a signal [`spring`] needs and
    /// the run does not record is an error naming it.
    pub fn new(signals: &[crate::record::Signal], sc: &Scenario) -> Result<Self, SimError> {
        let find = |name: &str| signals.iter().position(|s| s.name == name);
        let col = |name: &str| {
            find(name).ok_or_else(|| SimError::Unknown {
                kind: "signal",
                name: name.to_string(),
                known: signals.iter().map(|s| s.name.to_string()).collect(),
            })
        };
        let (f, fd, x) = (col(sig::PNEUMATIC_FORCE)?, col(sig::SPRING_FORCE)?, col(sig::POSITION)?);
        let air = col(sig::SUPPLY_AIR)?;
        let valves = match find(sig::terms::VALVE_COMMAND) {
            Some(u) => ValveColumns::Proportional { u },
            None => ValveColumns::OnOff {
                ea: col(sig::terms::EVENT_P)?,
                eb: col(sig::terms::EVENT_N)?,
                va: col("valve_p")?,
                vb: col("valve_n")?,
                ma: col(sig::CHAMBER_MASS_P)?,
                mb: col(sig::CHAMBER_MASS_N)?,
                ta: col(sig::terms::TARGET_MASS_P)?,
                tb: col(sig::terms::TARGET_MASS_N)?,
            },
        };
        let commands: Vec<(f64, f64)> = sc
            .spring
            .iter()
            .enumerate()
            .map(|(k, c)| (sc.spring.get(k + 1).map_or(sc.duration_s, |n| n.time_s), c.time_s))
            .collect();
        Ok(SpringTally {
            f,
            fd,
            x,
            air,
            valves,
            force_window: sc.force_window_s.unwrap_or((0.0, sc.duration_s)),
            at_end: vec![None; commands.len()],
            commands,
            rows: 0,
            t_first: 0.0,
            t_last: 0.0,
            air_first: 0.0,
            air_last: 0.0,
            err_sq: 0.0,
            err_n: 0,
            err_max: 0.0,
            area: 0.0,
            prev: None,
            prev_in_window: false,
            tv: 0.0,
            duty_sum: 0.0,
            reversals: 0,
            last_sign: 0.0,
            events: [0, 0],
            first_masses: None,
        })
    }

    /// One row of the run, at `t` (s), in the order of the signals.
    pub fn push(&mut self, t: f64, row: &[f64]) {
        if self.rows == 0 {
            self.t_first = t;
            self.air_first = row[self.air];
        }
        self.rows += 1;
        self.t_last = t;
        self.air_last = row[self.air];
        let (f0, f1) = self.force_window;
        let in_window = t >= f0 && t < f1;
        if in_window {
            let e = row[self.f] - row[self.fd];
            self.err_sq += e * e;
            self.err_n += 1;
            self.err_max = self.err_max.max(e.abs());
            if let (true, Some(p)) = (self.prev_in_window, &self.prev) {
                self.area += 0.5 * (row[self.f] + p[self.f]) * (row[self.x] - p[self.x]);
            }
        }
        match self.valves {
            ValveColumns::Proportional { u } => {
                let v = row[u];
                if let Some(p) = &self.prev {
                    self.tv += (v - p[u]).abs();
                    let s = if v.abs() > 1e-3 { v.signum() } else { 0.0 };
                    if s != 0.0 && self.last_sign != 0.0 && s != self.last_sign {
                        self.reversals += 1;
                    }
                    if s != 0.0 {
                        self.last_sign = s;
                    }
                }
                self.duty_sum += v.abs();
            }
            ValveColumns::OnOff { ea, eb, va, vb, ma, mb, ta, tb } => {
                self.events[0] += u32::from(row[ea] == 1.0);
                self.events[1] += u32::from(row[eb] == 1.0);
                if let Some(p) = &self.prev {
                    self.tv += (row[va] - p[va]).abs() + (row[vb] - p[vb]).abs();
                }
                self.duty_sum += row[va].abs() + row[vb].abs();
                let masses = (t, [row[ma], row[mb], row[ta], row[tb]]);
                if self.first_masses.is_none() {
                    self.first_masses = Some(masses);
                }
                for ((end, _), slot) in self.commands.iter().zip(self.at_end.iter_mut()) {
                    if t < *end {
                        *slot = Some(masses);
                    }
                }
            }
        }
        match &mut self.prev {
            Some(p) => p.copy_from_slice(row),
            None => self.prev = Some(row.to_vec()),
        }
        self.prev_in_window = in_window;
    }

    /// The metrics of the rows so far.
    pub fn metrics(&self) -> SpringMetrics {
        let n = self.rows as f64;
        let mean = |sum: f64| if self.rows == 0 { f64::NAN } else { sum / n };
        let dur = self.t_last - self.t_first;
        let (cycles, duty, target_mass_error_pct) = match self.valves {
            ValveColumns::Proportional { .. } => ([self.reversals, self.reversals], mean(self.duty_sum), Vec::new()),
            ValveColumns::OnOff { .. } => {
                let mut errs = Vec::new();
                for ((_, start), slot) in self.commands.iter().zip(&self.at_end) {
                    // the last row before the command's end, or the first row when none is
                    if let Some((t, [ma, mb, ta, tb])) = slot.or(self.first_masses)
                        && t > *start
                    {
                        errs.push([100.0 * (ma - ta).abs() / ta, 100.0 * (mb - tb).abs() / tb]);
                    }
                }
                (self.events, 0.5 * mean(self.duty_sum), errs)
            }
        };
        SpringMetrics {
            valve_cycles: cycles,
            valve_activity_per_s: if dur > 0.0 { self.tv / dur } else { 0.0 },
            valve_duty: duty,
            force_rms_error_n: (self.err_sq / self.err_n.max(1) as f64).sqrt(),
            force_max_error_n: self.err_max,
            hysteresis_area_j: self.area.abs(),
            supply_air_g: 1e3 * (self.air_last - self.air_first),
            target_mass_error_pct,
        }
    }
}

/// Largest relative mismatch between the chamber air and its start plus the integral of the
/// valve flows, over a run without leakage (the bookkeeping invariant).
pub fn mass_bookkeeping_error(trace: &Trace) -> Result<f64, SimError> {
    let (mp, mn) = (trace.col(sig::CHAMBER_MASS_P)?, trace.col(sig::CHAMBER_MASS_N)?);
    let (qp, qn) = (trace.col(sig::VALVE_MASS_P)?, trace.col(sig::VALVE_MASS_N)?);
    let mut worst: f64 = 0.0;
    for i in 0..mp.len().min(qp.len()) {
        let ep = (mp[i] - mp[0] - (qp[i] - qp[0])).abs() / mp[i].abs().max(1e-12);
        let en = (mn[i] - mn[0] - (qn[i] - qn[0])).abs() / mn[i].abs().max(1e-12);
        worst = worst.max(ep).max(en);
    }
    Ok(worst)
}
