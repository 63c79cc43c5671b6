//! The worked example of `docs/extending.md`: a controller kind in one file, registered by one
//! entry of `controllers!` (compiled in test builds only).
//!
//! The controller holds both chamber pressures at a target `p*` with a proportional mass
//! flow per chamber, `qm_i = g (p* - p_i)` (kg/s), clamped to `±qmax`, on ideal flow sources.
//! On a closed chamber of volume `V` the polytropic law (1) of \[Abry16\] gives
//! `dp/dt = k r T qm / V`, so each pressure settles to `p*` as a first-order lag of time
//! constant `tau = V / (k r T g)`.

use pneu_core::control::{Command, CommandKind, Control, Controller, Fault, Measurement, References};
use serde::{Deserialize, Serialize};

use super::{Built, Capabilities, Context, ControllerUnit, ReferenceKind, mismatch};
use crate::SimError;
use crate::error::within;
use crate::plant::valves::{ValveSpec, Valves};

/// The core controller: `qm_i = clamp(g (p* - p_i), ±qmax)` per chamber (kg/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProportionalFlow {
    spec: ExampleSpec,
}

impl Controller<f64> for ProportionalFlow {
    const COMMAND: CommandKind = CommandKind::Flows;
    const TERM_NAMES: &'static [&'static str] = &["pressure_error_p_pa", "pressure_error_n_pa"];

    fn sample_period_s(&self) -> f64 {
        self.spec.sample_period_s
    }

    /// Safe command on a non-finite pressure: both flows 0 (chambers closed).
    fn step(&mut self, m: &Measurement<f64>, _r: &References<f64>, terms: &mut [f64]) -> Control<f64> {
        let s = &self.spec;
        let e = [s.target_pressure_pa - m.pressure_p_pa, s.target_pressure_pa - m.pressure_n_pa];
        if !(e[0].is_finite() && e[1].is_finite()) {
            let command = Command::Flows { qm_p_kg_s: 0.0, qm_n_kg_s: 0.0 };
            return Control { command, fault: Fault::NON_FINITE_MEASUREMENT };
        }
        for (t, v) in terms.iter_mut().zip(e) {
            *t = v;
        }
        let q = |e: f64| (s.gain_kg_s_per_pa * e).clamp(-s.max_flow_kg_s, s.max_flow_kg_s);
        Control { command: Command::Flows { qm_p_kg_s: q(e[0]), qm_n_kg_s: q(e[1]) }, fault: Fault::NONE }
    }

    fn reset(&mut self) {}
}

/// `[controller] kind = "example"`: the bench-file fields and their defaults.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExampleSpec {
    /// Target pressure `p*` of both chambers (Pa absolute). Default 5e5.
    pub target_pressure_pa: f64,
    /// Flow gain `g` (kg/(s·Pa)). Default 1e-8.
    pub gain_kg_s_per_pa: f64,
    /// Largest flow per chamber `qmax` (kg/s). Default 0.01.
    pub max_flow_kg_s: f64,
    /// Sample period (s). Default 1e-3.
    pub sample_period_s: f64,
}

impl Default for ExampleSpec {
    fn default() -> Self {
        ExampleSpec { target_pressure_pa: 5e5, gain_kg_s_per_pa: 1e-8, max_flow_kg_s: 0.01, sample_period_s: 1e-3 }
    }
}

impl ControllerUnit for ExampleSpec {
    fn sample_period_s(&self) -> f64 {
        self.sample_period_s
    }

    /// It follows no position or stiffness: a position scenario without a tuning schedule.
    fn capabilities(&self, _valves: &ValveSpec) -> Capabilities {
        Capabilities { reference: ReferenceKind::Position, tuning: false, tracks_stiffness: false }
    }

    fn max_flow_kg_s(&self) -> f64 {
        self.max_flow_kg_s
    }

    fn build(&self, ctx: &Context<'_>) -> Result<Built, SimError> {
        let ctl = within("controller");
        for (field, v) in [
            ("target_pressure_pa", self.target_pressure_pa),
            ("gain_kg_s_per_pa", self.gain_kg_s_per_pa),
            ("max_flow_kg_s", self.max_flow_kg_s),
            ("sample_period_s", self.sample_period_s),
        ] {
            pneu_core::check::positive(field, v).map_err(&ctl)?;
        }
        match ctx.valves {
            Valves::Ideal(_) => Ok(Built::Example(ProportionalFlow { spec: *self })),
            v => Err(mismatch("example", "ideal flow sources", v)),
        }
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    use crate::bench::Bench;
    use crate::scenario::Scenario;

    /// The example kind from a bench file: both chambers settle to `p*` as the first-order lag
    /// of the module doc, the trace carries its terms, and bad input names its field.
    #[test]
    fn the_example_kind_runs_from_a_bench_file() {
        let bench = r#"
            extends = "abry16_ideal"
            plant_model = "realistic"
            [controller]
            kind = "example"
            target_pressure_pa = 5e5
        "#;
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
        assert!(e.contains("controller example needs ideal flow sources"), "{e}");
    }
}
