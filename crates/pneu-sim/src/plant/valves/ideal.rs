//! Ideal flow sources: each chamber receives the commanded mass flow (sanity benches, erratum
//! A10), at once or through a first-order lag `tau*dq/dt = q_cmd - q` that stands for the
//! valve dynamics a control model neglects (\[Abry16\] Sec. VIII's third limit).

use pneu_core::control::Command;

use super::ValveFlows;

/// The ideal flow source.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct IdealSource {
    /// Lag time constant `tau` (s); 0 for none (the flows are the command, stateless).
    pub time_constant_s: f64,
}

fn commanded(cmd: &Command<f64>) -> (f64, f64) {
    match *cmd {
        Command::Flows { qm_p_kg_s, qm_n_kg_s } => (qm_p_kg_s, qm_n_kg_s),
        _ => (0.0, 0.0),
    }
}

impl IdealSource {
    /// The flows: the command (zero for a command that is not [`Command::Flows`]), or with a
    /// lag the lagged flows held in the valve states `s[0]` (P), `s[1]` (N).
    #[inline]
    pub fn flows(&self, s: &[f64; 4], cmd: &Command<f64>) -> (ValveFlows, ValveFlows) {
        let (qp, qn) = if self.time_constant_s > 0.0 { (s[0], s[1]) } else { commanded(cmd) };
        (
            ValveFlows { net_kg_s: qp, from_supply_kg_s: qp.max(0.0) },
            ValveFlows { net_kg_s: qn, from_supply_kg_s: qn.max(0.0) },
        )
    }

    /// Rates of the lagged flows `(dqP/dt, dqN/dt)` (kg/s²) at states `(qP, qN)`; zero without
    /// a lag.
    #[inline]
    pub fn rates(&self, q: (f64, f64), cmd: &Command<f64>) -> (f64, f64) {
        if self.time_constant_s > 0.0 {
            let (cp, cn) = commanded(cmd);
            ((cp - q.0) / self.time_constant_s, (cn - q.1) / self.time_constant_s)
        } else {
            (0.0, 0.0)
        }
    }
}
