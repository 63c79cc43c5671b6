//! The probe run of the design map, of sizing and of commissioning: the loop holds still, an
//! external-force step arrives, and the run goes on long enough for a [`crate::verdict`] and a
//! static stiffness measurement. The map's and sizing's probes step at [`PROBE_STEP_S`]
//! ([`Probe::new`]); commissioning's and `pneu tune`'s verification steps at 1 s and is
//! measured in a window (52)-(53) with its overshoot ([`Probe::verification`]).

use crate::bench::Bench;
use crate::error::SimError;
use crate::run::{RunOptions, run};
use crate::scenario::{ForceStep, MeasureWindow, Scenario};
use crate::verdict::{Verdict, oscillation};

/// When the probe's force step arrives (s): the loop has settled from its start by then.
pub const PROBE_STEP_S: f64 = 0.5;

/// A probe: its scenario and force step.
#[derive(Debug, Clone)]
pub struct Probe {
    scenario: Scenario,
    force_n: f64,
    step_s: f64,
    duration_s: f64,
}

/// What one probe run shows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProbeResult {
    /// The verdict (a run driven non-finite has diverged).
    pub verdict: Verdict,
    /// Oscillation amplitude of the position at the end (m); NaN if diverged.
    pub amplitude_m: f64,
    /// Fraction of the final samples at a flow limit; NaN if diverged.
    pub flow_limit_fraction: f64,
    /// Measured `ΔKcl = (Kcl - Kclm)/Kcl` (%) (53), `Kclm = ΔF/|Δy|` between the second before
    /// the step (its last 0.2 s) and the run's last second; NaN unless settled.
    pub dkcl_pct: f64,
}

impl Probe {
    /// A probe with a step of `force_n` (N) at [`PROBE_STEP_S`], over `duration_s` (s).
    pub fn new(force_n: f64, duration_s: f64) -> Result<Self, SimError> {
        Self::stepping_at(force_n, PROBE_STEP_S, duration_s, "design_probe")
    }

    /// The verification probe of commissioning and `pneu tune`: a step of `force_n` (N) at
    /// 1 s over `duration_s` (s), measured in one window: base 0.5-1 s, transient 1-3 s,
    /// loaded over the last second ([`Probe::measure`]).
    pub fn verification(force_n: f64, duration_s: f64) -> Result<Self, SimError> {
        let mut p = Self::stepping_at(force_n, 1.0, duration_s, "verify")?;
        p.scenario.windows = vec![MeasureWindow {
            base_s: (0.5, 1.0),
            loaded_s: (duration_s - 1.0, duration_s),
            transient_s: (1.0, 3.0),
            label: None,
            paper_dkcl_pct: None,
            paper_qma_peak_g_per_s: None,
        }];
        Ok(p)
    }

    fn stepping_at(force_n: f64, step_s: f64, duration_s: f64, name: &str) -> Result<Self, SimError> {
        let text = format!(
            "name = \"{name}\"\ndescription = \"probe: hold, then an external-force step\"\nduration_s = {duration_s:?}\n"
        );
        let mut scenario = Scenario::from_toml(&text, std::path::Path::new("<probe>"))?;
        scenario.force = vec![
            ForceStep { time_s: 0.0, force_n: 0.0, ramp_s: 0.0 },
            ForceStep { time_s: step_s, force_n, ramp_s: 0.0 },
        ];
        Ok(Probe { scenario, force_n, step_s, duration_s })
    }

    /// The probe's run on `bench` at `(Kcl, Bcl)`; `None` when the run was driven non-finite
    /// (it diverged).
    fn simulate(&self, bench: &Bench, kcl: f64, bcl: f64) -> Result<Option<crate::run::Run>, SimError> {
        let ro = RunOptions { allow_infeasible: true, tuning: Some((kcl, Some(bcl))), ..RunOptions::default() };
        match run(bench, &self.scenario, &ro) {
            Ok(r) => Ok(Some(r)),
            Err(SimError::NonFinite { .. }) => Ok(None),
            Err(e) => Err(e),
        }
    }

    /// A [`Probe::verification`] on `bench` at `(Kcl, Bcl)`: `(verdict, ΔKcl (%), overshoot
    /// (%))` from its window (52)-(53), judged at the end; a run driven non-finite, or one
    /// that leaves no window for a verdict, has diverged (NaN measures).
    pub fn measure(&self, bench: &Bench, kcl: f64, bcl: f64) -> Result<(Verdict, f64, f64), SimError> {
        let Some(out) = self.simulate(bench, kcl, bcl)? else { return Ok((Verdict::Diverged, f64::NAN, f64::NAN)) };
        let v = oscillation(&out.trace, bench)?.map_or(Verdict::Diverged, |o| o.verdict);
        let m = crate::metrics::stiffness(&out.trace, &self.scenario)?;
        let (dkcl, overshoot) = m.first().map_or((f64::NAN, f64::NAN), |m| (m.dkcl_pct, m.overshoot_pct));
        Ok((v, dkcl, overshoot))
    }

    /// Runs the probe on `bench` at `(Kcl, Bcl)`.
    pub fn run(&self, bench: &Bench, kcl: f64, bcl: f64) -> Result<ProbeResult, SimError> {
        let Some(r) = self.simulate(bench, kcl, bcl)? else {
            let nan = f64::NAN;
            return Ok(ProbeResult {
                verdict: Verdict::Diverged,
                amplitude_m: nan,
                flow_limit_fraction: nan,
                dkcl_pct: nan,
            });
        };
        let o = oscillation(&r.trace, bench)?
            .ok_or_else(|| SimError::Mismatch("the probe left no window for a verdict".into()))?;
        let t = &r.trace.time_s;
        let y = r.trace.col(crate::run::signals::POSITION)?;
        let mean_in = |a: f64, b: f64| {
            let (i, j) = (t.partition_point(|&x| x < a), t.partition_point(|&x| x < b));
            let j = j.max(i + 1).min(y.len());
            y[i..j].iter().sum::<f64>() / (j - i) as f64
        };
        let dy = (mean_in(self.duration_s - 1.0, self.duration_s) - mean_in(self.step_s - 0.2, self.step_s)).abs();
        let dkcl_pct =
            if o.verdict == Verdict::Settled { 100.0 * (kcl - self.force_n.abs() / dy) / kcl } else { f64::NAN };
        Ok(ProbeResult {
            verdict: o.verdict,
            amplitude_m: o.position_amplitude_m,
            flow_limit_fraction: o.flow_limit_fraction,
            dkcl_pct,
        })
    }
}
