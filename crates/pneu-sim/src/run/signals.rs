//! The names of a run's recorded signals, each once: the loop writes by these constants and
//! metrics read by them. The full column list of a run is [`columns`]: these, then the
//! command's columns, then the controller's terms.

use pneu_core::control::CommandKind;

use crate::record::Signal;

/// True position (m).
pub const POSITION: &str = "position_m";
/// True velocity (m/s).
pub const VELOCITY: &str = "velocity_m_s";
/// Chamber P pressure (Pa).
pub const PRESSURE_P: &str = "pressure_p_pa";
/// Chamber N pressure (Pa).
pub const PRESSURE_N: &str = "pressure_n_pa";
/// Chamber P temperature (K).
pub const TEMPERATURE_P: &str = "temperature_p_k";
/// Chamber N temperature (K).
pub const TEMPERATURE_N: &str = "temperature_n_k";
/// Pneumatic force (N).
pub const PNEUMATIC_FORCE: &str = "pneumatic_force_n";
/// External (motor) force on the piston (N, positive toward -y).
pub const EXTERNAL_FORCE: &str = "external_force_n";
/// Measured position (m).
pub const MEAS_POSITION: &str = "meas_position_m";
/// Measured velocity (m/s).
pub const MEAS_VELOCITY: &str = "meas_velocity_m_s";
/// Measured P pressure (Pa).
pub const MEAS_PRESSURE_P: &str = "meas_pressure_p_pa";
/// Measured N pressure (Pa).
pub const MEAS_PRESSURE_N: &str = "meas_pressure_n_pa";
/// Position reference (m).
pub const REF_POSITION: &str = "ref_position_m";
/// Kpneu reference (N/m).
pub const REF_STIFFNESS: &str = "ref_stiffness_n_per_m";
/// Closed-loop stiffness in force (N/m); NaN for controllers without it.
pub const KCL: &str = "kcl_n_per_m";
/// Closed-loop damping in force (N·s/m); NaN for controllers without it.
pub const BCL: &str = "bcl_n_s_per_m";
/// Spring command: stiffness (N/m); 0 before the first command.
pub const SPRING_STIFFNESS: &str = "spring_stiffness_n_per_m";
/// Spring command: equilibrium (m).
pub const SPRING_EQUILIBRIUM: &str = "spring_equilibrium_m";
/// The desired spring force `-K*(x - xe)` at the true position (N).
pub const SPRING_FORCE: &str = "spring_force_n";
/// Valve flow into P (kg/s).
pub const VALVE_FLOW_P: &str = "valve_flow_p_kg_s";
/// Valve flow into N (kg/s).
pub const VALVE_FLOW_N: &str = "valve_flow_n_kg_s";
/// Air in P (kg): the realistic plant's mass state. The controller-model plant has no mass
/// state (its chambers follow the polytropic law (1) of \[Abry16\]), so there this is
/// `pP*VP/(R*T)`, which differs from the integrated valve flow [`VALVE_MASS_P`] by a few % when
/// the polytropic index is not 1 (2-3 % at k = 1.2): compare masses with `valve_mass_*`.
pub const CHAMBER_MASS_P: &str = "chamber_mass_p_kg";
/// Air in N (kg); on the controller-model plant `pN*VN/(R*T)` (see [`CHAMBER_MASS_P`]).
pub const CHAMBER_MASS_N: &str = "chamber_mass_n_kg";
/// Integral of the valve flow into P (kg).
pub const VALVE_MASS_P: &str = "valve_mass_p_kg";
/// Integral of the valve flow into N (kg).
pub const VALVE_MASS_N: &str = "valve_mass_n_kg";
/// Air drawn from the supply (kg).
pub const SUPPLY_AIR: &str = "supply_air_kg";
/// The supply's pressure at the valves (Pa): a regulator's reservoir, which sags under flow,
/// or the constant supply; NaN for flow sources.
pub const SUPPLY_PRESSURE: &str = "supply_pressure_pa";
/// Controller terms that metrics read when the controller has them.
pub mod terms {
    /// The force error `z3` of the \[Abry16\] law (N).
    pub const Z3: &str = "z3_n";
    /// The active flow `qmA` (kg/s).
    pub const QM_A: &str = "qm_a_kg_s";
    /// A valve switching event of chamber P (code).
    pub const EVENT_P: &str = "event_p";
    /// A valve switching event of chamber N (code).
    pub const EVENT_N: &str = "event_n";
    /// Target air mass of P (kg).
    pub const TARGET_MASS_P: &str = "target_mass_p_kg";
    /// Target air mass of N (kg).
    pub const TARGET_MASS_N: &str = "target_mass_n_kg";
    /// The proportional valve's normalised command.
    pub const VALVE_COMMAND: &str = "valve_command";
}

/// Columns before the command: (name, group).
pub const HEAD: [(&str, &str); 19] = [
    (POSITION, "state"),
    (VELOCITY, "state"),
    (PRESSURE_P, "state"),
    (PRESSURE_N, "state"),
    (TEMPERATURE_P, "state"),
    (TEMPERATURE_N, "state"),
    (PNEUMATIC_FORCE, "state"),
    (EXTERNAL_FORCE, "state"),
    (MEAS_POSITION, "measurement"),
    (MEAS_VELOCITY, "measurement"),
    (MEAS_PRESSURE_P, "measurement"),
    (MEAS_PRESSURE_N, "measurement"),
    (REF_POSITION, "reference"),
    (REF_STIFFNESS, "reference"),
    (KCL, "reference"),
    (BCL, "reference"),
    (SPRING_STIFFNESS, "reference"),
    (SPRING_EQUILIBRIUM, "reference"),
    (SPRING_FORCE, "reference"),
];

/// Columns after the controller terms.
pub const TAIL: [(&str, &str); 8] = [
    (VALVE_FLOW_P, "valves"),
    (VALVE_FLOW_N, "valves"),
    (CHAMBER_MASS_P, "air"),
    (CHAMBER_MASS_N, "air"),
    (VALVE_MASS_P, "air"),
    (VALVE_MASS_N, "air"),
    (SUPPLY_AIR, "air"),
    (SUPPLY_PRESSURE, "air"),
];

/// The columns of a run whose controller commands `kind` and logs `terms`.
pub fn columns(kind: CommandKind, terms: &[&'static str]) -> Vec<Signal> {
    let mut v: Vec<Signal> = HEAD.iter().map(|&(name, group)| Signal { name, group }).collect();
    v.extend(kind.column_names().iter().map(|&name| Signal { name, group: "command" }));
    v.extend(terms.iter().map(|&name| Signal { name, group: "controller" }));
    v.extend(TAIL.iter().map(|&(name, group)| Signal { name, group }));
    v
}

/// Most terms a run-time controller may name ([`crate::run::external`]).
pub const MAX_EXTERNAL_TERMS: usize = 64;
/// Longest term name (bytes) a run-time controller may give.
pub const MAX_TERM_NAME: usize = 64;

static INTERNED: std::sync::Mutex<Vec<&'static str>> = std::sync::Mutex::new(Vec::new());

/// The run-time controller term `name` as a signal name: each distinct name is stored once
/// for the life of the process, so that traces keep `&'static str` names. A name must be
/// 1 to [`MAX_TERM_NAME`] bytes of `[a-z0-9_]`, not a fixed column or a command's.
pub fn external_term(name: &str) -> Result<&'static str, String> {
    let ok = !name.is_empty()
        && name.len() <= MAX_TERM_NAME
        && name.bytes().all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'_');
    if !ok {
        return Err(format!("term name {name:?} must be 1 to {MAX_TERM_NAME} characters of a-z, 0-9 and _"));
    }
    if let Some(s) = known(name).filter(|s| s.group != "controller") {
        return Err(format!("term name {name:?} is a {} column of every run", s.group));
    }
    let mut v = INTERNED.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    if let Some(s) = v.iter().find(|s| **s == name) {
        return Ok(s);
    }
    let s: &'static str = Box::leak(name.to_string().into_boxed_str());
    v.push(s);
    Ok(s)
}

/// A trace read back from named columns (a pickle, a file), each name resolved by [`known`].
pub fn trace_from_columns(
    time_s: Vec<f64>,
    columns: Vec<(String, Vec<f64>)>,
) -> Result<crate::record::Trace, crate::error::SimError> {
    crate::record::Trace::from_columns(time_s, columns, known)
}

/// Every signal a run can record, with its group: the fixed columns, every command kind's
/// columns and every controller's terms. A name is in at most one place, so a signal read
/// back from a file or a pickle gets the same group it was written with.
pub fn known(name: &str) -> Option<Signal> {
    let fixed = HEAD.iter().chain(TAIL.iter()).map(|&(name, group)| Signal { name, group });
    let kinds = [CommandKind::Servo, CommandKind::OnOff, CommandKind::Proportional, CommandKind::Flows];
    let commands =
        kinds.into_iter().flat_map(|k| k.column_names().iter()).map(|&name| Signal { name, group: "command" });
    // every registered controller type's terms: a new controller is known with no edit here
    let terms =
        crate::bench::Built::term_names().into_iter().flatten().map(|&name| Signal { name, group: "controller" });
    let found = fixed.chain(commands).chain(terms).find(|s| s.name == name);
    found.or_else(|| {
        let v = INTERNED.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        v.iter().find(|s| **s == name).map(|&name| Signal { name, group: "controller" })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_column_of_every_command_kind_is_known_with_its_group() {
        let kinds = [CommandKind::Servo, CommandKind::OnOff, CommandKind::Proportional, CommandKind::Flows];
        for k in kinds {
            for s in columns(k, pneu_core::control::BACKSTEPPING_TERM_NAMES.as_slice()) {
                assert_eq!(known(s.name), Some(s), "{}", s.name);
            }
        }
        assert_eq!(known("event_p").map(|s| s.group), Some("controller"));
        assert_eq!(known("no_such_signal_m"), None);
    }
}
