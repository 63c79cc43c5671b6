//! The probe run of the design map and of sizing: the loop holds still, an external-force
//! step arrives at [`PROBE_STEP_S`], and the run goes on long enough for a
//! [`crate::verdict`] and a static stiffness measurement.

use crate::bench::Bench;
use crate::error::SimError;
use crate::run::{RunOptions, run};
use crate::scenario::{ForceStep, Scenario};
use crate::verdict::{Verdict, oscillation};

/// When the probe's force step arrives (s): the loop has settled from its start by then.
pub const PROBE_STEP_S: f64 = 0.5;

/// A probe: its scenario and force step.
#[derive(Debug, Clone)]
pub struct Probe {
    scenario: Scenario,
    force_n: f64,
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
    /// A probe with a step of `force_n` (N) over `duration_s` (s).
    pub fn new(force_n: f64, duration_s: f64) -> Result<Self, SimError> {
        let text = format!(
            "name = \"design_probe\"\ndescription = \"probe: hold, then an external-force step\"\nduration_s = {duration_s:?}\n"
        );
        let mut scenario = Scenario::from_toml(&text, std::path::Path::new("<probe>"))?;
        scenario.force = vec![
            ForceStep { time_s: 0.0, force_n: 0.0, ramp_s: 0.0 },
            ForceStep { time_s: PROBE_STEP_S, force_n, ramp_s: 0.0 },
        ];
        Ok(Probe { scenario, force_n, duration_s })
    }

    /// Runs the probe on `bench` at `(Kcl, Bcl)`.
    pub fn run(&self, bench: &Bench, kcl: f64, bcl: f64) -> Result<ProbeResult, SimError> {
        let ro = RunOptions { allow_infeasible: true, tuning: Some((kcl, Some(bcl))), ..RunOptions::default() };
        let r = match run(bench, &self.scenario, &ro) {
            Ok(r) => r,
            Err(SimError::NonFinite { .. }) => {
                let nan = f64::NAN;
                return Ok(ProbeResult {
                    verdict: Verdict::Diverged,
                    amplitude_m: nan,
                    flow_limit_fraction: nan,
                    dkcl_pct: nan,
                });
            }
            Err(e) => return Err(e),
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
        let dy = (mean_in(self.duration_s - 1.0, self.duration_s) - mean_in(PROBE_STEP_S - 0.2, PROBE_STEP_S)).abs();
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
