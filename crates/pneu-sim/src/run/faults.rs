//! Fault injection at run time: the scenario's [`FaultEvent`]s active at a sample, applied to
//! the part each one describes (the load's command, the plant, a sensor, a valve). Nothing
//! here allocates: the events are filtered in place every sample.

use pneu_core::control::{Command, Measurement};

use crate::scenario::{Chamber, FaultEvent, FaultKind, SensorSignal};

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

    /// The motor force command at `t_s`: `command_n`, or the one a `MotorForce` fault imposes.
    pub fn motor(&self, t_s: f64, command_n: f64) -> f64 {
        self.active(t_s).fold(command_n, |f, k| if let FaultKind::MotorForce { force_n } = k { force_n } else { f })
    }

    /// The plant faults at `t_s`: a supply pressure (Pa) and a leak area from P (m²).
    pub fn plant(&self, t_s: f64) -> (Option<f64>, Option<f64>) {
        let (mut supply, mut leak) = (None, None);
        for k in self.active(t_s) {
            match k {
                FaultKind::SupplyPressure { pressure_pa } => supply = Some(pressure_pa),
                FaultKind::Leak { area_m2 } => leak = Some(area_m2),
                _ => {}
            }
        }
        (supply, leak)
    }

    /// Sensor dropouts at `t_s`: the signals they hit read NaN.
    pub fn sensors(&self, t_s: f64, m: &mut Measurement<f64>) {
        for k in self.active(t_s) {
            if let FaultKind::SensorNan { signal } = k {
                match signal {
                    SensorSignal::Position => m.position_m = f64::NAN,
                    SensorSignal::Velocity => m.velocity_m_s = f64::NAN,
                    SensorSignal::PressureP => m.pressure_p_pa = f64::NAN,
                    SensorSignal::PressureN => m.pressure_n_pa = f64::NAN,
                }
            }
        }
    }

    /// A servovalve stuck at a voltage at `t_s` overrides its command (the scenario check
    /// refuses a stuck-valve fault on a bench without servovalves).
    pub fn valves(&self, t_s: f64, cmd: &mut Command<f64>) {
        for k in self.active(t_s) {
            if let (FaultKind::ValveStuck { chamber, voltage_v }, Command::Servo { voltage_p_v, voltage_n_v }) =
                (k, &mut *cmd)
            {
                match chamber {
                    Chamber::P => *voltage_p_v = voltage_v,
                    Chamber::N => *voltage_n_v = voltage_v,
                }
            }
        }
    }
}
