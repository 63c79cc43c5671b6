//! The controller's own model as a plant: [Abry16] (1)-(5) with ideal flow sources, plus the
//! motor. With exact sensors, erratum A10 says the integral term then makes `Kclm = Kcl`
//! exactly: the sanity check of the bench, and the model the NumPy comparison reimplements.

use pneu_core::Cylinder;
use pneu_core::transform::ChamberFlows;

use crate::plant::load::MotorParams;

/// State length: `[y, v, pP, pN, F_motor, ∫qP, ∫qN]`.
pub const MODEL_STATE_LEN: usize = 7;

/// The controller-model plant.
#[derive(Debug, Clone, Copy)]
pub struct ModelPlant {
    /// The cylinder model (the controller's).
    pub cylinder: Cylinder<f64>,
    /// The motor.
    pub motor: MotorParams,
}

impl ModelPlant {
    /// `dx/dt` with chamber flows `q` and motor command `motor_command_n`.
    pub fn derivatives(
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
}
