//! Fault injection at run time: the scenario's [`FaultEvent`]s active at a sample, each
//! applied through its kind's action to the part it describes (the load's command, the plant,
//! a sensor, a valve). Nothing here allocates: the events are filtered in place every sample.

use pneu_core::control::{Command, Measurement};

use crate::scenario::fault::PlantFaults;
use crate::scenario::{FaultEvent, FaultKind};

/// The faults of a scenario.
#[derive(Debug, Clone, Copy)]
pub struct Faults<'a> {
    events: &'a [FaultEvent],
}

impl<'a> Faults<'a> {
    /// The faults `events`.
    pub fn new(events: &'a [FaultEvent]) -> Self {
        Faults { events }
    }

    fn active(&self, t_s: f64) -> impl Iterator<Item = FaultKind> + 'a {
        self.events.iter().filter(move |f| f.active(t_s)).map(|f| f.kind)
    }

    /// The motor force command at `t_s`: `command_n`, as the active faults change it.
    pub fn motor(&self, t_s: f64, command_n: f64) -> f64 {
        self.active(t_s).fold(command_n, |f, k| k.action().motor(f))
    }

    /// The plant faults at `t_s`: a supply pressure (Pa) and a leak area from P (m²).
    pub fn plant(&self, t_s: f64) -> (Option<f64>, Option<f64>) {
        let mut p = PlantFaults::default();
        for k in self.active(t_s) {
            k.action().plant(&mut p);
        }
        (p.supply_pa, p.leak_m2)
    }

    /// The measurement at `t_s` as the active faults corrupt it.
    pub fn sensors(&self, t_s: f64, m: &mut Measurement<f64>) {
        for k in self.active(t_s) {
            k.action().sensors(m);
        }
    }

    /// The valve command at `t_s` as the active faults override it.
    pub fn valves(&self, t_s: f64, cmd: &mut Command<f64>) {
        for k in self.active(t_s) {
            k.action().valves(cmd);
        }
    }
}
