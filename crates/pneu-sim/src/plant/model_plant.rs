//! The controller's own model as a plant: \[Abry16\] (1)-(5) with ideal flow sources, plus the
//! motor. With exact sensors, erratum A10 says the integral term then makes `Kclm = Kcl`
//! exactly: the sanity check of the bench, and the model the NumPy comparison reimplements.
//! A bench selects it with `plant_model = "controller_model"`.

use pneu_core::control::{Command, CommandKind};
use pneu_core::transform::ChamberFlows;
use pneu_core::{Cylinder, ParamError};

use crate::plant::load::{LoadDrive, MotionSource, MotorParams};
use crate::plant::{Observation, SimPlant};

/// State length: `[y, v, pP, pN, F_motor, ∫qP, ∫qN, qP, qN]`, the last two the lagged flows
/// of ideal valves with a time constant (unused without).
pub const MODEL_STATE_LEN: usize = 9;

const NAMES: [&str; MODEL_STATE_LEN] = [
    "position_m",
    "velocity_m_s",
    "pressure_p_pa",
    "pressure_n_pa",
    "motor_force_n",
    "valve_mass_p_kg",
    "valve_mass_n_kg",
    "lagged_flow_p_kg_s",
    "lagged_flow_n_kg_s",
];

/// The controller-model plant.
#[derive(Debug, Clone, Copy)]
pub struct ModelPlant {
    /// The cylinder model (the controller's).
    pub cylinder: Cylinder<f64>,
    /// The motor.
    pub motor: MotorParams,
    /// The ideal valves (with their optional lag).
    pub valves: crate::plant::valves::IdealSource,
}

impl ModelPlant {
    /// `dx/dt` with chamber flows `q` and motor command `motor_command_n`.
    pub fn rates(
        &self,
        x: &[f64; MODEL_STATE_LEN],
        q: ChamberFlows<f64>,
        motor_command_n: f64,
        dx: &mut [f64; MODEL_STATE_LEN],
    ) {
        let c = &self.cylinder;
        let (dpp, dpn) = c.pressure_rates(x[0], x[1], x[2], x[3], q);
        dx[0] = x[1];
        dx[1] = c.acceleration(x[1], c.force(x[2], x[3]), x[4]);
        dx[2] = dpp;
        dx[3] = dpn;
        dx[4] = self.motor.force_rate(x[4], motor_command_n);
        dx[5] = q.qm_p_kg_s;
        dx[6] = q.qm_n_kg_s;
    }

    /// The flows into the chambers at state `x` under `cmd` (the command, or its lag).
    fn flows(&self, x: &[f64; MODEL_STATE_LEN], cmd: &Command<f64>) -> ChamberFlows<f64> {
        let (p, n) = self.valves.flows(&[x[7], x[8], 0.0, 0.0], cmd);
        ChamberFlows { qm_p_kg_s: p.net_kg_s, qm_n_kg_s: n.net_kg_s }
    }
}

impl SimPlant<MODEL_STATE_LEN> for ModelPlant {
    fn state_names(&self) -> &'static [&'static str] {
        &NAMES
    }

    fn command_kind(&self) -> CommandKind {
        CommandKind::Flows
    }

    fn rest_state(&self, y_m: f64, [pp, pn]: [f64; 2], _motion: Option<&dyn MotionSource>) -> [f64; MODEL_STATE_LEN] {
        [y_m, 0.0, pp, pn, 0.0, 0.0, 0.0, 0.0, 0.0]
    }

    fn derivatives(
        &self,
        t_s: f64,
        x: &[f64; MODEL_STATE_LEN],
        cmd: &Command<f64>,
        load: LoadDrive<'_>,
        dx: &mut [f64; MODEL_STATE_LEN],
    ) {
        let f = match load {
            LoadDrive::Force(f) => f,
            LoadDrive::Applied(f) => f.force_at(t_s).0,
            LoadDrive::Motion(_) => 0.0,
        };
        self.rates(x, self.flows(x, cmd), f, dx);
        let (a, b) = self.valves.rates((x[7], x[8]), cmd);
        dx[7] = a;
        dx[8] = b;
    }

    fn sense(&self, x: &[f64; MODEL_STATE_LEN]) -> [f64; 4] {
        [x[0], x[1], x[2], x[3]]
    }

    fn dead_time_s(&self) -> f64 {
        0.0
    }

    fn idle_command(&self) -> Command<f64> {
        Command::Flows { qm_p_kg_s: 0.0, qm_n_kg_s: 0.0 }
    }

    fn observe(&self, x: &[f64; MODEL_STATE_LEN], cmd: &Command<f64>) -> Observation {
        let c = &self.cylinder;
        let p = c.params();
        let rt = p.gas_constant_j_kg_k * p.temperature_k;
        let (vp, vn) = c.volumes(x[0]);
        let q = self.flows(x, cmd);
        Observation {
            position_m: x[0],
            velocity_m_s: x[1],
            pressure_p_pa: x[2],
            pressure_n_pa: x[3],
            temperature_p_k: p.temperature_k,
            temperature_n_k: p.temperature_k,
            pneumatic_force_n: c.force(x[2], x[3]),
            external_force_n: x[4],
            valve_flow_p_kg_s: q.qm_p_kg_s,
            valve_flow_n_kg_s: q.qm_n_kg_s,
            chamber_mass_p_kg: x[2] * vp / rt,
            chamber_mass_n_kg: x[3] * vn / rt,
            valve_mass_p_kg: x[5],
            valve_mass_n_kg: x[6],
            supply_air_kg: 0.0,
            supply_pressure_pa: f64::NAN,
        }
    }

    fn faulted(&self, supply_pa: Option<f64>, leak_m2: Option<f64>) -> Result<Self, ParamError> {
        if supply_pa.is_some() || leak_m2.is_some() {
            return Err(ParamError::Infeasible {
                field: "faults",
                reason: "the controller-model plant has no supply or leak to fault",
            });
        }
        Ok(*self)
    }
}
