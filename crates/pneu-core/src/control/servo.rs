//! [`ServoController`]: the \[Abry16\] backstepping law followed by the servovalve inverse
//! (Sec. III-C, Fig. 4), one valve per chamber. This is the complete per-sample computation
//! that runs on the bench: measurements and references in, two valve voltages out.

use crate::Real;
use crate::control::backstepping::{BACKSTEPPING_TERM_NAMES, Backstepping, BacksteppingOutput, FlowLimits};
use crate::control::controller::{Controller, forward_to_law, write_terms};
use crate::control::fault::Fault;
use crate::control::signals::{Command, CommandKind, Control, Measurement, Reference, References};
use crate::error::ParamError;
use crate::flow::{FlowTable, InverseStatus};

/// What one [`ServoController`] sample returns.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ServoOutput<T> {
    /// The law's output (flows, errors, fault flags).
    pub law: BacksteppingOutput<T>,
    /// Control voltage of the chamber-P valve (V).
    pub voltage_p_v: T,
    /// Control voltage of the chamber-N valve (V).
    pub voltage_n_v: T,
    /// How the chamber-P inverse met its flow.
    pub status_p: InverseStatus,
    /// How the chamber-N inverse met its flow.
    pub status_n: InverseStatus,
}

/// Backstepping law + flow-table inverse for two identical servovalves.
///
/// The flow limits given to the law are the table's achievable range at each measured chamber
/// pressure (intersected with the law's `max_flow_kg_s`), so the integrator's anti-windup knows
/// about valve saturation. On a fault both valves get the table's neutral voltage (spool
/// centred: both chambers closed).
///
/// ```
/// use pneu_core::control::{Backstepping, BacksteppingParams, Measurement, Reference, ServoController};
/// use pneu_core::flow::default_table;
/// let law = Backstepping::new(BacksteppingParams::<f32>::default()).unwrap();
/// let mut c = ServoController::new(law, default_table::<f32>());
/// let m = Measurement { position_m: 0.001, velocity_m_s: 0.0, pressure_p_pa: 4e5, pressure_n_pa: 4e5 };
/// let r = Reference { stiffness_n_per_m: 3e5, ..Reference::default() };
/// let out = c.step(&m, &r);
/// // piston 1 mm too far toward +y: chamber P must vent, chamber N must fill
/// assert!(out.voltage_p_v < 5.0 && out.voltage_n_v > 5.0);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ServoController<T, S> {
    law: Backstepping<T>,
    table: FlowTable<T, S>,
}

impl<T: Real, S: AsRef<[T]>> ServoController<T, S> {
    /// Combines a validated law and a validated table (nothing left to check).
    pub fn new(law: Backstepping<T>, table: FlowTable<T, S>) -> Self {
        ServoController { law, table }
    }

    /// The law (for `set_tuning`, `reset`, ...).
    #[inline]
    pub fn law_mut(&mut self) -> &mut Backstepping<T> {
        &mut self.law
    }
    /// The law.
    #[inline]
    pub fn law(&self) -> &Backstepping<T> {
        &self.law
    }
    /// The flow table.
    #[inline]
    pub fn table(&self) -> &FlowTable<T, S> {
        &self.table
    }

    /// One sample: law with the table's flow limits, then the inverse for each chamber.
    /// Never panics, never allocates.
    pub fn step(&mut self, m: &Measurement<T>, r: &Reference<T>) -> ServoOutput<T> {
        // each pressure is bracketed once, for the limits and for the inverse
        let (rp, rn) = (self.table.at(m.pressure_p_pa), self.table.at(m.pressure_n_pa));
        let lim = FlowLimits { p_kg_s: self.table.flow_range_at(&rp), n_kg_s: self.table.flow_range_at(&rn) };
        let law = self.law.step_with_limits(m, r, &lim);
        if law.fault.is_fault() {
            let u0 = self.table.neutral_voltage_v();
            return ServoOutput { law, voltage_p_v: u0, voltage_n_v: u0, ..ServoOutput::default() };
        }
        let cp = self.table.voltage_at(&rp, law.flows.qm_p_kg_s);
        let cn = self.table.voltage_at(&rn, law.flows.qm_n_kg_s);
        if !(cp.voltage_v.is_finite() && cn.voltage_v.is_finite()) {
            let u0 = self.table.neutral_voltage_v();
            let law = BacksteppingOutput {
                fault: Fault::NON_FINITE_OUTPUT,
                z3i_n_s: law.z3i_n_s,
                ..BacksteppingOutput::default()
            };
            return ServoOutput { law, voltage_p_v: u0, voltage_n_v: u0, ..ServoOutput::default() };
        }
        ServoOutput {
            law,
            voltage_p_v: cp.voltage_v,
            voltage_n_v: cn.voltage_v,
            status_p: cp.status,
            status_n: cn.status,
        }
    }
}

/// The \[Abry16\] law on two servovalves: the bench's complete controller.
impl<T: Real, S: AsRef<[T]>> Controller<T> for ServoController<T, S> {
    const COMMAND: CommandKind = CommandKind::Servo;
    const TERM_NAMES: &'static [&'static str] = &BACKSTEPPING_TERM_NAMES;

    #[inline]
    fn sample_period_s(&self) -> T {
        self.law.sample_period_s()
    }

    fn step(&mut self, m: &Measurement<T>, r: &References<T>, terms: &mut [T]) -> Control<T> {
        let out = ServoController::step(self, m, &r.motion);
        write_terms(terms, &out.law.terms());
        Control {
            command: Command::Servo { voltage_p_v: out.voltage_p_v, voltage_n_v: out.voltage_n_v },
            fault: out.law.fault,
        }
    }

    forward_to_law!();
}
