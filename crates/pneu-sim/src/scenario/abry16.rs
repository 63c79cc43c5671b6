//! The six tests of [Abry16] Sec. X as schedules.

use serde::{Deserialize, Serialize};

/// The position reference.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum PositionProfile {
    /// Hold a position (m).
    Hold {
        /// Position (m).
        position_m: f64,
    },
    /// A sinusoid (m, Hz), starting at `start_s` with zero phase.
    Sine {
        /// Amplitude (m).
        amplitude_m: f64,
        /// Frequency (Hz).
        frequency_hz: f64,
        /// Start time (s); the reference holds 0 before.
        start_s: f64,
    },
}

/// A change of `(Kcl, Bcl)` at `time_s`; `bcl_n_s_per_m = None` selects the (43) minimum.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TuningStep {
    /// When (s).
    pub time_s: f64,
    /// `Kcl` (N/m).
    pub kcl_n_per_m: f64,
    /// `Bcl` (N·s/m), or the minimum.
    pub bcl_n_s_per_m: Option<f64>,
}

/// The motor force command from `time_s` on (N, positive toward -y).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForceStep {
    /// When (s).
    pub time_s: f64,
    /// Force command (N).
    pub force_n: f64,
}

/// A measurement of the closed-loop stiffness: the mean position error in `loaded` minus that
/// in `base`, under the force difference `fext_n`; transient peaks over `transient`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeasureWindow {
    /// The `Kcl` in force during the window (N/m).
    pub kcl_n_per_m: f64,
    /// The force difference between the loaded and the base window (N).
    pub fext_n: f64,
    /// The `Kpneu` reference during the window (N/m).
    pub kpneu_n_per_m: f64,
    /// Unloaded steady window `[t0, t1)` (s).
    pub base_s: (f64, f64),
    /// Loaded steady window `[t0, t1)` (s).
    pub loaded_s: (f64, f64),
    /// Window of the transient after the force step `[t0, t1)` (s).
    pub transient_s: (f64, f64),
    /// The paper's `ΔKcl` (%), when the paper gives one.
    pub paper_dkcl_pct: Option<f64>,
}

/// An [Abry16] test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Abry16Scenario {
    /// Name (`abry16_test1`, ...).
    pub name: String,
    /// Duration (s).
    pub duration_s: f64,
    /// Position reference.
    pub position: PositionProfile,
    /// Tuning schedule (the first step at t = 0).
    pub tuning: Vec<TuningStep>,
    /// `Kpneu` reference, piecewise linear through `(time_s, N/m)` points.
    pub stiffness: Vec<(f64, f64)>,
    /// Motor force schedule.
    pub force: Vec<ForceStep>,
    /// Metric windows.
    pub windows: Vec<MeasureWindow>,
    /// Injected faults (none in the papers' tests).
    #[serde(default)]
    pub faults: Vec<super::fault::FaultEvent>,
}

const KD: f64 = 3e5; // default Kpneu reference (Sec. IX)

fn steps_of(
    levels: &[(f64, f64, Option<f64>)],
    period: f64,
    fext: f64,
) -> (Vec<TuningStep>, Vec<ForceStep>, Vec<MeasureWindow>) {
    // each level: tuning at t0, force on at t0 + 0.4 P, off at t0 + 0.8 P
    let mut tuning = Vec::new();
    let mut force = vec![ForceStep { time_s: 0.0, force_n: 0.0 }];
    let mut windows = Vec::new();
    for (i, &(kcl, paper, bcl)) in levels.iter().enumerate() {
        let t0 = i as f64 * period;
        tuning.push(TuningStep { time_s: t0, kcl_n_per_m: kcl, bcl_n_s_per_m: bcl });
        let (on, off) = (t0 + 0.4 * period, t0 + 0.8 * period);
        force.push(ForceStep { time_s: on, force_n: fext });
        force.push(ForceStep { time_s: off, force_n: 0.0 });
        windows.push(MeasureWindow {
            kcl_n_per_m: kcl,
            fext_n: fext,
            kpneu_n_per_m: KD,
            base_s: (on - 0.15 * period, on),
            loaded_s: (off - 0.15 * period, off),
            transient_s: (on, on + 0.2 * period),
            paper_dkcl_pct: Some(paper),
        });
    }
    (tuning, force, windows)
}

/// Test 1 (Table III, Fig. 8): y held at 0, `Kcl` stepped 1e5, 5e5, 10e5, 15e5 N/m in real
/// time with minimal `Bcl`, a 500 N step at each level. 6.25 s per level, 25 s in all.
pub fn test1() -> Abry16Scenario {
    let levels = [(1e5, -6.36, None), (5e5, -1.11, None), (10e5, 3.66, None), (15e5, 5.57, None)];
    let (tuning, force, windows) = steps_of(&levels, 6.25, 500.0);
    Abry16Scenario {
        name: "abry16_test1".into(),
        faults: Vec::new(),
        duration_s: 25.0,
        position: PositionProfile::Hold { position_m: 0.0 },
        tuning,
        stiffness: vec![(0.0, KD)],
        force,
        windows,
    }
}

/// Test 2 (Table IV, Figs. 9-10): `Kcl` = 5e5 N/m, force steps of 500, 1000, 1500 N.
pub fn test2() -> Abry16Scenario {
    let mut force = vec![ForceStep { time_s: 0.0, force_n: 0.0 }];
    let mut windows = Vec::new();
    let period = 5.0;
    for (i, &(f, paper)) in [(500.0, -0.60), (1000.0, -2.46), (1500.0, -5.86)].iter().enumerate() {
        let t0 = i as f64 * period;
        let (on, off) = (t0 + 1.0, t0 + 4.0);
        force.push(ForceStep { time_s: on, force_n: f });
        force.push(ForceStep { time_s: off, force_n: 0.0 });
        windows.push(MeasureWindow {
            kcl_n_per_m: 5e5,
            fext_n: f,
            kpneu_n_per_m: KD,
            base_s: (on - 0.5, on),
            loaded_s: (off - 1.0, off),
            transient_s: (on, on + 1.0),
            paper_dkcl_pct: Some(paper),
        });
    }
    Abry16Scenario {
        name: "abry16_test2".into(),
        faults: Vec::new(),
        duration_s: 15.0,
        position: PositionProfile::Hold { position_m: 0.0 },
        tuning: vec![TuningStep { time_s: 0.0, kcl_n_per_m: 5e5, bcl_n_s_per_m: None }],
        stiffness: vec![(0.0, KD)],
        force,
        windows,
    }
}

/// Test 3 (Fig. 11): `Kcl` = 1e5 N/m, `Bcl` = 7.07e3 (the (43) minimum; the paper's 6.8e3
/// is below it, erratum A6, and is rejected), 12e3 and 24e3 N·s/m, a 500 N step each.
pub fn test3() -> Abry16Scenario {
    let levels = [(1e5, f64::NAN, None), (1e5, f64::NAN, Some(12e3)), (1e5, f64::NAN, Some(24e3))];
    let (tuning, force, mut windows) = steps_of(&levels, 6.0, 500.0);
    for w in &mut windows {
        w.paper_dkcl_pct = None;
    }
    Abry16Scenario {
        name: "abry16_test3".into(),
        faults: Vec::new(),
        duration_s: 18.0,
        position: PositionProfile::Hold { position_m: 0.0 },
        tuning,
        stiffness: vec![(0.0, KD)],
        force,
        windows,
    }
}

/// Test 4 (Table V, Figs. 12-13): `Kcl` = 3.5e5 N/m, `Bcl` = 1.5e4 N·s/m; the `Kpneu`
/// reference moves 1.5e5 -> 3e5 -> 4e5 N/m between 500 N steps (rising at 2.5, 12.5,
/// 22.5 s). Table V's top level 4.5e5 is out of reach of this bench's chambers below 7 bar
/// while delivering 500 N (erratum A9: the paper's own text says 3.5e5), so 4e5 stands in.
pub fn test4() -> Abry16Scenario {
    let levels = [(1.5e5, 4.3), (3e5, 1.4), (4e5, -0.6)];
    let mut force = vec![ForceStep { time_s: 0.0, force_n: 0.0 }];
    let mut windows = Vec::new();
    for (i, &(k, paper)) in levels.iter().enumerate() {
        let on = 2.5 + 10.0 * i as f64;
        force.push(ForceStep { time_s: on, force_n: 500.0 });
        force.push(ForceStep { time_s: on + 5.0, force_n: 0.0 });
        windows.push(MeasureWindow {
            kcl_n_per_m: 3.5e5,
            fext_n: 500.0,
            kpneu_n_per_m: k,
            base_s: (on - 1.0, on),
            loaded_s: (on + 4.0, on + 5.0),
            transient_s: (on, on + 1.0),
            paper_dkcl_pct: Some(paper),
        });
    }
    Abry16Scenario {
        name: "abry16_test4".into(),
        faults: Vec::new(),
        duration_s: 30.0,
        position: PositionProfile::Hold { position_m: 0.0 },
        tuning: vec![TuningStep { time_s: 0.0, kcl_n_per_m: 3.5e5, bcl_n_s_per_m: Some(1.5e4) }],
        stiffness: vec![(0.0, 1.5e5), (8.0, 1.5e5), (10.5, 3e5), (18.0, 3e5), (20.5, 4e5), (30.0, 4e5)],
        force,
        windows,
    }
}

/// Test 5 (Figs. 14-15): a 3 Hz sinusoid of 5 mm amplitude, `Kcl` = 5e5 N/m, 1000 N applied
/// from 4 s: the tracking error shifts by `Fext/Kcl` = 2 mm while moving.
pub fn test5() -> Abry16Scenario {
    Abry16Scenario {
        name: "abry16_test5".into(),
        faults: Vec::new(),
        duration_s: 8.0,
        position: PositionProfile::Sine { amplitude_m: 5e-3, frequency_hz: 3.0, start_s: 0.5 },
        tuning: vec![TuningStep { time_s: 0.0, kcl_n_per_m: 5e5, bcl_n_s_per_m: None }],
        stiffness: vec![(0.0, KD)],
        force: vec![ForceStep { time_s: 0.0, force_n: 0.0 }, ForceStep { time_s: 4.0, force_n: 1000.0 }],
        // whole periods of 1/3 s: 6 periods before and after the step
        windows: vec![MeasureWindow {
            kcl_n_per_m: 5e5,
            fext_n: 1000.0,
            kpneu_n_per_m: KD,
            base_s: (2.0, 4.0),
            loaded_s: (6.0, 8.0),
            transient_s: (4.0, 5.0),
            paper_dkcl_pct: None,
        }],
    }
}

/// One run of test 6 (Fig. 16): a single `Kcl` with minimal `Bcl` and one 500 N step.
pub fn test6_point(kcl_n_per_m: f64) -> Abry16Scenario {
    // settle for 10 closed-loop time constants of the slowest case (3e4 N/m: wn = 15.5 rad/s)
    Abry16Scenario {
        name: "abry16_test6".into(),
        faults: Vec::new(),
        duration_s: 4.0,
        position: PositionProfile::Hold { position_m: 0.0 },
        tuning: vec![TuningStep { time_s: 0.0, kcl_n_per_m, bcl_n_s_per_m: None }],
        stiffness: vec![(0.0, KD)],
        force: vec![ForceStep { time_s: 0.0, force_n: 0.0 }, ForceStep { time_s: 1.5, force_n: 500.0 }],
        windows: vec![MeasureWindow {
            kcl_n_per_m,
            fext_n: 500.0,
            kpneu_n_per_m: KD,
            base_s: (1.0, 1.5),
            loaded_s: (3.5, 4.0),
            transient_s: (1.5, 2.5),
            paper_dkcl_pct: None,
        }],
    }
}

/// The test 6 `Kcl` values: `n` log-spaced from 3e4 to 3e6 N/m.
pub fn test6_kcls(n: usize) -> Vec<f64> {
    let n = n.max(2);
    (0..n).map(|i| 3e4 * 100f64.powf(i as f64 / (n - 1) as f64)).collect()
}

impl Abry16Scenario {
    /// The position reference `(yd, vd, ad, jd)` at `t_s`.
    pub fn position_at(&self, t_s: f64) -> (f64, f64, f64, f64) {
        match self.position {
            PositionProfile::Hold { position_m } => (position_m, 0.0, 0.0, 0.0),
            PositionProfile::Sine { amplitude_m: a, frequency_hz, start_s } => {
                if t_s < start_s {
                    return (0.0, 0.0, 0.0, 0.0);
                }
                let w = 2.0 * std::f64::consts::PI * frequency_hz;
                let th = w * (t_s - start_s);
                (a * th.sin(), a * w * th.cos(), -a * w * w * th.sin(), -a * w * w * w * th.cos())
            }
        }
    }

    /// The `Kpneu` reference and its rate at `t_s` (piecewise linear).
    pub fn stiffness_at(&self, t_s: f64) -> (f64, f64) {
        let pts = &self.stiffness;
        match pts.iter().position(|&(t, _)| t > t_s) {
            None => (pts.last().map_or(KD, |p| p.1), 0.0),
            Some(0) => (pts[0].1, 0.0),
            Some(i) => {
                let ((t0, k0), (t1, k1)) = (pts[i - 1], pts[i]);
                let rate = (k1 - k0) / (t1 - t0);
                (k0 + rate * (t_s - t0), rate)
            }
        }
    }

    /// The motor force command at `t_s`.
    pub fn force_at(&self, t_s: f64) -> f64 {
        self.force.iter().take_while(|s| s.time_s <= t_s).last().map_or(0.0, |s| s.force_n)
    }
}
