//! The [Zheng16] experiments as schedules of spring commands under an imposed hand motion.

use serde::{Deserialize, Serialize};

/// A spring command from `time_s` on.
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

/// A [Zheng16] experiment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Zheng16Scenario {
    /// Name (`zheng16_exp1`, ...).
    pub name: String,
    /// Duration (s).
    pub duration_s: f64,
    /// Commands; before the first one the valves stay shut.
    pub commands: Vec<CommandStep>,
    /// Window `[t0, t1)` (s) where the force error against `-K*(x - xe)` is measured.
    pub force_window_s: (f64, f64),
}

/// Experiment 1 (Figs. 5-8): 15 N/mm at 5 mm from atmospheric chambers at t = 2 s, the piston
/// moved by hand from 3 s.
pub fn exp1() -> Zheng16Scenario {
    Zheng16Scenario {
        name: "zheng16_exp1".into(),
        duration_s: 12.0,
        commands: vec![CommandStep { time_s: 2.0, stiffness_n_per_m: 15e3, equilibrium_m: 5e-3 }],
        force_window_s: (4.0, 12.0),
    }
}

/// Experiment 2 (Figs. 9-10): 5 N/mm at 5 mm from 2 s, then 7 N/mm at 18 mm from 10 s.
pub fn exp2() -> Zheng16Scenario {
    Zheng16Scenario {
        name: "zheng16_exp2".into(),
        duration_s: 18.0,
        commands: vec![
            CommandStep { time_s: 2.0, stiffness_n_per_m: 5e3, equilibrium_m: 5e-3 },
            CommandStep { time_s: 10.0, stiffness_n_per_m: 7e3, equilibrium_m: 18e-3 },
        ],
        force_window_s: (12.0, 18.0),
    }
}

/// The PID baseline (Sec. 4, Figs. 11-14): the command of experiment 1 on the same motion.
pub fn pid() -> Zheng16Scenario {
    Zheng16Scenario { name: "zheng16_pid".into(), ..exp1() }
}

impl Zheng16Scenario {
    /// The command in force at `t_s`, if any.
    pub fn command_at(&self, t_s: f64) -> Option<CommandStep> {
        self.commands.iter().take_while(|c| c.time_s <= t_s).last().copied()
    }
}
