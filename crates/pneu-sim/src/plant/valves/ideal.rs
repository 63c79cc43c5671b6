//! Ideal flow sources: each chamber receives exactly the commanded mass flow (sanity benches,
//! erratum A10). Stateless.

use pneu_core::control::Command;

use super::ValveFlows;

/// The ideal flow source.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct IdealSource;

impl IdealSource {
    /// The commanded flows (zero for a command that is not [`Command::Flows`]).
    #[inline]
    pub fn flows(&self, cmd: &Command<f64>) -> (ValveFlows, ValveFlows) {
        match *cmd {
            Command::Flows { qm_p_kg_s, qm_n_kg_s } => (
                ValveFlows { net_kg_s: qm_p_kg_s, from_supply_kg_s: qm_p_kg_s.max(0.0) },
                ValveFlows { net_kg_s: qm_n_kg_s, from_supply_kg_s: qm_n_kg_s.max(0.0) },
            ),
            _ => (ValveFlows::default(), ValveFlows::default()),
        }
    }
}
