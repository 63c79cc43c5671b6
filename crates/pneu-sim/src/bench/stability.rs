//! The plant step a bench may use: fixed-step RK4 is stable for a linear mode `λ` while
//! `h*|λ| < 2.78` on the real axis (2.83 on the imaginary one). A bench whose step puts one of
//! its stiffest modes beyond [`RK4_BOUND`] is refused when it is built, naming the mode, so
//! that a bench that validates does not go non-finite in the middle of a run. The modes are
//! linearisations (each about the point where it is stiffest):
//! - a servovalve or proportional spool: its natural frequency `wn = 2*pi*f`;
//! - an on/off valve's opening: `1/tau`;
//! - the motor's force lag: `1/tau`;
//! - the end-stop contact: `max(sqrt(k/M), c/M)`;
//! - the friction through zero velocity: `(b + Fs/v_eps)/M` (Stribeck, regularised by
//!   `tanh`), or `(b + Fs/vL)/M` (the model (5));
//! - the wall heat exchange of the smallest charge (dead volume at the atmosphere):
//!   `hA*(γ - 1)/(r*m)`.

use serde::Serialize;

use crate::bench::{Bench, Geometry, PlantModel};
use crate::error::SimError;
use crate::plant::chamber::Thermal;
use crate::plant::load::LoadKind;

/// The largest `h*|λ|` a bench may have: RK4's real-axis bound 2.785, less a small margin.
pub const RK4_BOUND: f64 = 2.7;

/// One stiff mode of a plant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Mode {
    /// What it is.
    pub name: &'static str,
    /// Its rate `|λ|` (1/s).
    pub rate_per_s: f64,
}

/// The stiffest linear modes of the bench's plant, stiffest first.
pub fn modes(b: &Bench, g: &Geometry) -> Vec<Mode> {
    let mut m = Vec::new();
    // the valves' own modes (on the controller-model plant: an ideal source's lag)
    m.extend(b.valves.unit().modes().into_iter().map(|v| Mode { name: v.name, rate_per_s: v.rate_per_s }));
    if b.plant_model == PlantModel::ControllerModel {
        if let LoadKind::Motor { time_constant_s, .. } = b.load {
            m.push(Mode { name: "motor force lag", rate_per_s: 1.0 / time_constant_s });
        }
        m.sort_by(|a, b| b.rate_per_s.total_cmp(&a.rate_per_s));
        return m;
    }
    let mass = b.cylinder.moving_mass_kg;
    if let LoadKind::Motor { time_constant_s, .. } = b.load {
        m.push(Mode { name: "motor force lag", rate_per_s: 1.0 / time_constant_s });
        let (k, c) = (b.cylinder.end_stop_stiffness_n_per_m, b.cylinder.end_stop_damping_n_s_per_m);
        m.push(Mode { name: "end-stop contact", rate_per_s: (k / mass).sqrt().max(c / mass) });
        let rate = b.friction.slope_at_zero_n_s_per_m() / mass;
        m.push(Mode { name: "friction through zero velocity", rate_per_s: rate });
    }
    if let Thermal::Convective { heat_transfer_w_k } = b.thermal {
        let r = b.gas.gas_constant_j_kg_k;
        let v = g.dead_volume_p_m3.min(g.dead_volume_n_m3);
        let m_min = b.supply.atmosphere_pa * v / (r * b.gas.wall_temperature_k);
        m.push(Mode {
            name: "wall heat exchange of the smallest charge",
            rate_per_s: heat_transfer_w_k * (b.gas.heat_capacity_ratio - 1.0) / (r * m_min),
        });
    }
    m.sort_by(|a, b| b.rate_per_s.total_cmp(&a.rate_per_s));
    m
}

/// Refuses a plant step beyond [`RK4_BOUND`] for any mode.
pub fn check(b: &Bench, g: &Geometry) -> Result<(), SimError> {
    let h = b.plant_step_s;
    for mode in modes(b, g) {
        if !(h * mode.rate_per_s <= RK4_BOUND) {
            let bound = RK4_BOUND / mode.rate_per_s;
            return Err(SimError::Mismatch(format!(
                "plant_step_s = {h} s is beyond RK4's stability for the {} ({:.4e} 1/s): h*|λ| = {:.2} > {RK4_BOUND}; \
                 take plant_step_s <= {bound:.3e} s (a divisor of the controller period)",
                mode.name,
                mode.rate_per_s,
                h * mode.rate_per_s
            )));
        }
    }
    Ok(())
}

/// The largest step of `1e-3, 5e-4, 2.5e-4, 1e-4, 5e-5, 2.5e-5, 1e-5` s that divides
/// `period_s` and keeps every mode within [`RK4_BOUND`].
pub fn choose_step(b: &Bench, g: &Geometry, period_s: f64) -> f64 {
    let worst = modes(b, g).first().map_or(0.0, |m| m.rate_per_s);
    for h in [1e-3, 5e-4, 2.5e-4, 1e-4, 5e-5, 2.5e-5, 1e-5] {
        let n = period_s / h;
        if h * worst <= RK4_BOUND && (n - n.round()).abs() < 1e-9 * n.max(1.0) {
            return h;
        }
    }
    1e-5
}
