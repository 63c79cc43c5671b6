//! The [Abry16] bench (Secs. II, IX; Tables I, II): a 100/28 mm through-rod cylinder, 50 mm
//! stroke, 125 kg moving mass, two MPYE-5-1/8-HF servovalves at 7 bar absolute, a TB30N
//! linear motor as the disturbance, 500 Hz control.

use pneu_core::control::BacksteppingParams;
use pneu_core::flow::NozzleParams;
use serde::{Deserialize, Serialize};

use crate::plant::chamber::{GasParams, Thermal};
use crate::plant::friction::FrictionParams;
use crate::plant::load::MotorParams;
use crate::plant::sensors::{SensorParams, VelocityEstimator};
use crate::plant::valves::ServovalvePlantParams;
use crate::plant::{CylinderGeometry, LoadKind, PlantParams, ValveSet};

/// Which plant the bench simulates.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum Abry16Plant {
    /// The realistic plant (energy balance, valve dynamics, Stribeck friction, ...).
    Realistic(PlantParams),
    /// The controller's own model (1)-(5) with ideal flow sources: the sanity bench.
    ControllerModel,
}

/// Where the controller's flow table comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TableSource {
    /// Measured on the simulated servovalve at steady state, 1-7 bar × 0-10 V, as the paper
    /// measured its valves (Sec. III-C). The interpolation error is then realistic.
    Characterised,
    /// Core's generated default table.
    Default,
}

/// An [Abry16] bench.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Abry16Bench {
    /// The plant.
    pub plant: Abry16Plant,
    /// The sensors.
    pub sensors: SensorParams,
    /// The controller (its own model of the cylinder, tuning, gains, sample period).
    pub controller: BacksteppingParams<f64>,
    /// The controller's flow table (ignored with ideal flow sources).
    pub table: TableSource,
    /// Plant integration step (s). Default 1e-3, 2 steps per 2 ms sample: halving it changes
    /// the Table III results by under 0.03 % (test `plant_step_converged_for_table_iii`), and
    /// it stays inside RK4's stability bound (|h*lambda| < 2.8) for the stiffest modes: the
    /// Stribeck regularisation (960 1/s: 0.96), the end-stop contact (894 rad/s: 0.89), the
    /// 100 Hz spools (0.63).
    pub plant_step_s: f64,
    /// Initial chamber pressures (Pa absolute).
    pub initial_pressure_pa: [f64; 2],
}

/// The realistic [Abry16] plant.
///
/// Sources: area, stroke, mass, supply (Table I, Sec. IX); motor (Table II). *Assumptions*
/// (not in the paper): dead volumes 2e-5 m³ (as the controller's `V0`), friction (viscous 150
/// N·s/m, Coulomb 40 N, static 60 N, Stribeck 5 mm/s: lip seals of this size), heat exchange
/// `hA` = 0.75 W/K (about 30 W/(m²K) over 0.025 m² of wall), end stops 1e8 N/m.
pub fn realistic_plant() -> PlantParams {
    let s = 7.238e-3;
    PlantParams {
        cylinder: CylinderGeometry {
            area_p_m2: s,
            area_n_m2: s,
            half_stroke_m: 0.025,
            dead_volume_p_m3: 2.0e-5,
            dead_volume_n_m3: 2.0e-5,
            moving_mass_kg: 125.0,
            atmospheric_pressure_pa: 1e5,
            end_stop_stiffness_n_per_m: 1e8,
            end_stop_damping_n_s_per_m: 2e4,
            leak_between_m2: 0.0,
            leak_p_to_atmosphere_m2: 0.0,
            leak_n_to_atmosphere_m2: 0.0,
        },
        gas: GasParams::default(),
        thermal: Thermal::Convective { heat_transfer_w_k: 0.75 },
        friction: FrictionParams {
            viscous_n_s_per_m: 150.0,
            coulomb_n: 40.0,
            static_n: 60.0,
            stribeck_velocity_m_s: 5e-3,
            smoothing_velocity_m_s: 5e-4,
        },
        valves: ValveSet::Servovalves(ServovalvePlantParams::default()),
        load: LoadKind::Motor(MotorParams::default()),
        leak_nozzle: NozzleParams::default(),
    }
}

/// Realistic sensors of the [Abry16] bench. *Assumptions:* LVDT through a 16-bit converter
/// (0.8 µm over 50 mm) with 2 µm noise; pressure sensors with 300 Pa noise and offsets of
/// +400/-300 Pa; velocity from a 100 Hz filtered difference. No extra computation delay: the
/// command is computed within the sample (as on the paper's real-time target) and held for
/// one period. With a further one-sample delay the law's force loop, whose proportional gain
/// is `C1 + C2 + C3` (330 to 510 1/s here), loses its phase margin above `Kcl` ≈ 5e5 N/m
/// (measured; see the closing note of issue 4), so that option stays off by default.
pub fn realistic_sensors() -> SensorParams {
    SensorParams {
        position_resolution_m: 0.8e-6,
        position_noise_m: 2e-6,
        pressure_noise_pa: 300.0,
        pressure_offset_pa: [400.0, -300.0],
        velocity: VelocityEstimator::FilteredDifference { cutoff_hz: 100.0 },
        one_sample_delay: false,
        seed: 1,
    }
}

impl Abry16Bench {
    /// The default realistic bench. Its controller keeps core's default gains and adds a
    /// force-gain budget of 400 1/s: without it, `Kcl` above about 1.9e6 N/m (minimal `Bcl`)
    /// ends in a limit cycle on this plant's 100 Hz valves at 500 Hz sampling; with it, all
    /// of test 6 (3e4 to 3e6 N/m) settles (measured, see the tests).
    pub fn realistic() -> Self {
        Abry16Bench {
            plant: Abry16Plant::Realistic(realistic_plant()),
            sensors: realistic_sensors(),
            controller: BacksteppingParams { force_gain_budget_per_s: Some(400.0), ..BacksteppingParams::default() },
            table: TableSource::Characterised,
            plant_step_s: 1e-3,
            initial_pressure_pa: [4e5, 4e5],
        }
    }

    /// The realistic bench with the controller's optional external-force observer at
    /// 300 rad/s (not in [Abry16]; see `BacksteppingParams::force_observer_rad_s`). It halves
    /// the test-2 `|z3|` transient (48 % to about 25 % of `Fext`). 300 rad/s is the lowest
    /// bandwidth tried (150-400) at which test 6 settles over 3e4-3e6 N/m with exact as well
    /// as with the bench's sensors (at 200-250 rad/s exact velocity ends in stick-slip limit
    /// cycles above 1e6 N/m).
    pub fn realistic_with_observer() -> Self {
        let mut b = Self::realistic();
        b.controller.force_observer_rad_s = Some(300.0);
        b
    }

    /// The sanity bench: the controller's model as the plant, ideal flows, exact sensors.
    pub fn ideal() -> Self {
        Abry16Bench {
            plant: Abry16Plant::ControllerModel,
            sensors: SensorParams::exact(),
            controller: BacksteppingParams::default(),
            table: TableSource::Default,
            plant_step_s: 1e-4,
            initial_pressure_pa: [4e5, 4e5],
        }
    }
}
