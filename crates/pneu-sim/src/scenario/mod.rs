//! A scenario: the experiment run on a bench, as data (TOML, unknown fields refused). It holds
//! the position reference or the imposed motion, the tuning schedule, the external force, the
//! stiffness reference, the \[Zheng16\] spring commands, injected faults, a duration, and the
//! windows where metrics are measured, with the paper's values where a paper gives them.
//! [`check`] tests it against a bench before a run.

pub mod check;
pub mod fault;
pub mod profile;

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::SimError;

pub use fault::{Chamber, FaultEvent, FaultKind, SensorSignal};
pub use profile::{Move, PositionProfile};

/// A change of `(Kcl, Bcl)` from `time_s`, reached linearly over `ramp_s` (0: a step);
/// `bcl_n_s_per_m` absent selects the (43) minimum at every `Kcl`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TuningStep {
    /// When (s).
    pub time_s: f64,
    /// `Kcl` (N/m).
    pub kcl_n_per_m: f64,
    /// `Bcl` (N·s/m), or the minimum.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bcl_n_s_per_m: Option<f64>,
    /// Ramp duration (s). Default 0.
    #[serde(default)]
    pub ramp_s: f64,
}

/// The external (motor) force from `time_s`, reached linearly over `ramp_s` (N, positive
/// toward `-y`, erratum A8).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForceStep {
    /// When (s).
    pub time_s: f64,
    /// Force command (N).
    pub force_n: f64,
    /// Ramp duration (s). Default 0.
    #[serde(default)]
    pub ramp_s: f64,
}

/// A \[Zheng16\] spring command from `time_s` on.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CommandStep {
    /// When (s).
    pub time_s: f64,
    /// Stiffness (N/m).
    pub stiffness_n_per_m: f64,
    /// Equilibrium (m from mid-stroke).
    pub equilibrium_m: f64,
}

/// An open-loop window: from `start_s` for `duration_s` the valves receive `command` in place
/// of the controller's (identification experiments: valve steps, closed-valve compression).
/// The controller keeps stepping on the measurements, and is reset when the window ends, so
/// that its integrators do not carry what they wound up while it was not in charge.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OpenLoop {
    /// Start (s).
    pub start_s: f64,
    /// Duration (s), > 0.
    pub duration_s: f64,
    /// The command, in the order and units of the valves' command columns: servovalves
    /// `[voltage_p_v, voltage_n_v]`, the proportional valve `[voltage_v]`, on/off valves
    /// `[valve_p, valve_n]` as codes (1 supply, 0 closed, -1 exhaust), ideal sources
    /// `[qm_p_kg_s, qm_n_kg_s]`.
    pub command: Vec<f64>,
}

/// A closed-loop stiffness measurement (52)-(53): the mean position error in `loaded_s` minus
/// that in `base_s`, under the force difference between the two windows; transient peaks over
/// `transient_s`. `Kcl` and `Kpneu` are read from the run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeasureWindow {
    /// Unloaded steady window `[t0, t1)` (s).
    pub base_s: (f64, f64),
    /// Loaded steady window `[t0, t1)` (s).
    pub loaded_s: (f64, f64),
    /// Window of the transient after the force step `[t0, t1)` (s).
    pub transient_s: (f64, f64),
    /// A label for tables (the paper's row name).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
    /// The paper's `ΔKcl` (%), when the paper gives one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub paper_dkcl_pct: Option<f64>,
    /// The paper's peak `|qmA|` (g/s), when the paper gives one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub paper_qma_peak_g_per_s: Option<f64>,
}

/// A scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name (for reports).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub name: String,
    /// What it is, with its source in the paper.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// Duration (s).
    pub duration_s: f64,
    /// Position reference of a position controller. Default: hold 0.
    #[serde(default)]
    pub position: PositionProfile,
    /// Tuning schedule; empty: the bench's `Kcl`, `Bcl` throughout.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub tuning: Vec<TuningStep>,
    /// `Kpneu` reference, piecewise linear through `[time_s, N/m]` points; empty: the bench's
    /// stiffness at mid-stroke with both chambers at the mean of supply and atmosphere.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub stiffness: Vec<(f64, f64)>,
    /// External force schedule (motor benches).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub force: Vec<ForceStep>,
    /// \[Zheng16\] spring commands; before the first one the valves stay shut.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub spring: Vec<CommandStep>,
    /// Imposed piston motion (benches whose load is `imposed`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motion: Option<PositionProfile>,
    /// Open-loop windows, in time order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub open_loop: Vec<OpenLoop>,
    /// Injected faults.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub faults: Vec<FaultEvent>,
    /// Stiffness measurement windows.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub windows: Vec<MeasureWindow>,
    /// Window `[t0, t1)` (s) where the spring force error against `-K*(x - xe)` is measured.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub force_window_s: Option<(f64, f64)>,
}

fn ramp(prev: f64, next: f64, t0: f64, ramp_s: f64, t: f64) -> f64 {
    if ramp_s > 0.0 && t < t0 + ramp_s { prev + (next - prev) * (t - t0) / ramp_s } else { next }
}

impl Scenario {
    /// The position reference `(yd, vd, ad, jd)` at `t_s`.
    #[inline]
    pub fn position_at(&self, t_s: f64) -> (f64, f64, f64, f64) {
        self.position.at(t_s)
    }

    /// The `Kpneu` reference (N/m) and its rate (N/m/s) at `t_s`: piecewise linear through the
    /// `[stiffness]` points; without points, `default(yd, vd)` at the reference position
    /// and velocity (the bench's [`crate::bench::Bench::default_stiffness_at`]).
    pub fn stiffness_at(&self, t_s: f64, default: impl Fn(f64, f64) -> (f64, f64)) -> (f64, f64) {
        let pts = &self.stiffness;
        match pts.iter().position(|&(t, _)| t > t_s) {
            None => match pts.last() {
                Some(p) => (p.1, 0.0),
                None => {
                    let (yd, vd, _, _) = self.position_at(t_s);
                    default(yd, vd)
                }
            },
            Some(0) => (pts[0].1, 0.0),
            Some(i) => {
                let ((t0, k0), (t1, k1)) = (pts[i - 1], pts[i]);
                let rate = (k1 - k0) / (t1 - t0);
                (k0 + rate * (t_s - t0), rate)
            }
        }
    }

    /// The force command at `t_s` (N).
    pub fn force_at(&self, t_s: f64) -> f64 {
        let i = self.force.partition_point(|s| s.time_s <= t_s);
        if i == 0 {
            return 0.0;
        }
        let s = self.force[i - 1];
        let prev = if i >= 2 { self.force[i - 2].force_n } else { 0.0 };
        ramp(prev, s.force_n, s.time_s, s.ramp_s, t_s)
    }

    /// The tuning `(Kcl, Bcl or None for the minimum)` in force at `t_s`, if the schedule has
    /// started.
    pub fn tuning_at(&self, t_s: f64) -> Option<(f64, Option<f64>)> {
        let i = self.tuning.partition_point(|s| s.time_s <= t_s);
        if i == 0 {
            return None;
        }
        let s = self.tuning[i - 1];
        if i >= 2 && s.ramp_s > 0.0 {
            let p = self.tuning[i - 2];
            let k = ramp(p.kcl_n_per_m, s.kcl_n_per_m, s.time_s, s.ramp_s, t_s);
            let b = match (p.bcl_n_s_per_m, s.bcl_n_s_per_m) {
                (Some(a), Some(b)) => Some(ramp(a, b, s.time_s, s.ramp_s, t_s)),
                _ => s.bcl_n_s_per_m,
            };
            return Some((k, b));
        }
        Some((s.kcl_n_per_m, s.bcl_n_s_per_m))
    }

    /// The open-loop window `t_s` falls in, if any.
    pub fn open_loop_at(&self, t_s: f64) -> Option<&OpenLoop> {
        let i = self.open_loop.partition_point(|w| w.start_s <= t_s);
        let w = self.open_loop.get(i.checked_sub(1)?)?;
        (t_s < w.start_s + w.duration_s).then_some(w)
    }

    /// The spring command in force at `t_s`, if any.
    pub fn spring_at(&self, t_s: f64) -> Option<CommandStep> {
        self.spring.iter().take_while(|c| c.time_s <= t_s).last().copied()
    }

    /// Parses a scenario from its JSON document (what `pneu.Scenario` holds); the error names
    /// the field by its path.
    pub fn from_json(text: &str) -> Result<Self, SimError> {
        crate::files::parse_json(text, "scenario")
    }

    /// Parses a scenario from TOML text; `path` labels errors and anchors waveform files.
    pub fn from_toml(text: &str, path: &Path) -> Result<Self, SimError> {
        let mut sc: Scenario = crate::files::parse(text, path)?;
        let dir = path.parent().unwrap_or(Path::new("."));
        for p in [Some(&mut sc.position), sc.motion.as_mut()].into_iter().flatten() {
            if let PositionProfile::Waveform { csv: Some(f), points } = p {
                if points.is_empty() {
                    *points = read_waveform(&dir.join(f.as_str()))?;
                }
            }
        }
        Ok(sc)
    }

    /// Reads a scenario file; without a `name` it is named after the file.
    pub fn load(path: &Path) -> Result<Self, SimError> {
        let mut sc = Self::from_toml(&crate::files::read_text(path)?, path)?;
        if sc.name.is_empty() {
            sc.name = crate::files::stem_name(path);
        }
        Ok(sc)
    }

    /// The scenario as TOML.
    pub fn to_toml(&self) -> String {
        crate::files::to_toml_text(self)
    }
}

/// Most points of a waveform (a 1 kHz waveform of 1000 s).
pub const MAX_WAVEFORM_POINTS: usize = 1_000_000;
/// Largest waveform file read (bytes): its points at some 60 characters a row.
pub const MAX_WAVEFORM_BYTES: u64 = 64 << 20;

/// Reads `time_s` and `position_m` columns (any order, comma or semicolon separated) from a
/// CSV file of at most [`MAX_WAVEFORM_BYTES`] and [`MAX_WAVEFORM_POINTS`] rows.
fn read_waveform(path: &Path) -> Result<Vec<[f64; 2]>, SimError> {
    let text = crate::files::read_text_at_most(path, MAX_WAVEFORM_BYTES, "a waveform file")?;
    parse_waveform(&text, path)
}

/// The `[time_s, position_m]` points (s, m) of a waveform CSV's text: the `time_s` and
/// `position_m` columns in any order, comma or semicolon separated, `#` comment lines
/// skipped, at most [`MAX_WAVEFORM_POINTS`] rows; every value finite. `path` labels errors.
/// The times' order is checked with the scenario ([`PositionProfile::check`]).
pub fn parse_waveform(text: &str, path: &Path) -> Result<Vec<[f64; 2]>, SimError> {
    let perr = |line: usize, message: String| SimError::Parse { path: path.into(), line: Some(line), message };
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty() && !l.starts_with('#'));
    let (hl, header) = lines.next().ok_or_else(|| perr(1, "empty waveform file".into()))?;
    let sep = if header.contains(';') { ';' } else { ',' };
    let names: Vec<&str> = header.trim_start_matches('\u{feff}').split(sep).map(str::trim).collect();
    let col = |n: &str| {
        names.iter().position(|h| *h == n).ok_or_else(|| perr(hl + 1, format!("no column {n:?} in {names:?}")))
    };
    let (it, iy) = (col("time_s")?, col("position_m")?);
    let mut out = Vec::new();
    for (i, l) in lines {
        if out.len() == MAX_WAVEFORM_POINTS {
            return Err(perr(i + 1, format!("more than {MAX_WAVEFORM_POINTS} points; a waveform has at most that")));
        }
        let cells: Vec<&str> = l.split(sep).map(str::trim).collect();
        let get = |j: usize| -> Result<f64, SimError> {
            let c = cells.get(j).ok_or_else(|| perr(i + 1, format!("missing column {j}")))?;
            let v: f64 = c.parse().map_err(|_| perr(i + 1, format!("not a number: {c:?}")))?;
            if v.is_finite() { Ok(v) } else { Err(perr(i + 1, format!("not finite: {c:?}"))) }
        };
        out.push([get(it)?, get(iy)?]);
    }
    Ok(out)
}
