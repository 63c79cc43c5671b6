//! The [Zheng16] bench (Table 1, Sec. 4): a Bimba 092.59-DPV single-rod cylinder moved by
//! hand, two SMC VQ1300K three-position on/off valves, 653 kPa absolute supply; and, for the
//! PID baseline, one Festo MPYE-5-M5-010-B proportional valve.

use pneu_core::control::{PidSpringParams, PredictiveParams};
use pneu_core::flow::{NozzleParams, ServovalveParams};
use serde::{Deserialize, Serialize};

use crate::plant::chamber::{GasParams, Thermal};
use crate::plant::friction::FrictionParams;
use crate::plant::load::ImposedMotion;
use crate::plant::sensors::{SensorParams, VelocityEstimator};
use crate::plant::valves::{OnOffValveParams, ServovalvePlantParams};
use crate::plant::{CylinderGeometry, LoadKind, PlantParams, ValveSet};

/// The controller of a [Zheng16] bench.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum Zheng16Controller {
    /// The predictive on/off valve controller (Sec. 3).
    Predictive(PredictiveParams<f64>),
    /// The PID force loop on a proportional valve (Sec. 4).
    Pid(PidSpringParams<f64>),
}

/// A [Zheng16] bench.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Zheng16Bench {
    /// The plant (its load is the imposed hand motion).
    pub plant: PlantParams,
    /// The sensors.
    pub sensors: SensorParams,
    /// The controller.
    pub controller: Zheng16Controller,
    /// Plant integration step (s). Default 5e-5.
    pub plant_step_s: f64,
}

const PATM: f64 = 101_325.0;
const PS: f64 = 653e3;

/// The [Zheng16] cylinder with on/off valves and the given hand motion.
///
/// Sources: areas, stroke, dead lengths, supply, `Cf`, `Cr`, `c`, `T` (Table 1). *Assumptions:*
/// moving mass 0.5 kg (irrelevant under an imposed motion); `hA` = 0.1 W/K (a 27 mm bore
/// chamber, close to isothermal as the paper's model assumes, erratum Z9); valve area, 5 ms
/// delay and 1 ms opening of a VQ1300K (see `OnOffValveParams`).
pub fn plant(valves: ValveSet, motion: ImposedMotion) -> PlantParams {
    let (aa, ab) = (572e-6, 524e-6);
    PlantParams {
        cylinder: CylinderGeometry {
            area_p_m2: aa,
            area_n_m2: ab,
            half_stroke_m: 65.8e-3 / 2.0,
            dead_volume_p_m3: aa * 3.3e-3,
            dead_volume_n_m3: ab * 3.3e-3,
            moving_mass_kg: 0.5,
            atmospheric_pressure_pa: PATM,
            end_stop_stiffness_n_per_m: 1e7,
            end_stop_damping_n_s_per_m: 1e3,
            leak_between_m2: 0.0,
            leak_p_to_atmosphere_m2: 0.0,
            leak_n_to_atmosphere_m2: 0.0,
        },
        gas: GasParams::default(),
        thermal: Thermal::Convective { heat_transfer_w_k: 0.1 },
        friction: FrictionParams::none(),
        valves,
        load: LoadKind::Imposed(motion),
        leak_nozzle: NozzleParams::default(),
    }
}

/// The hand motion: a 10 mm, 0.5 Hz reciprocation about 5 mm from 3 s (Fig. 5 shape;
/// *assumption*: the paper's motion is by hand and not given as numbers).
pub fn hand_motion() -> ImposedMotion {
    ImposedMotion { centre_m: 5e-3, amplitude_m: 10e-3, frequency_hz: 0.5, start_s: 3.0 }
}

/// Sensors: *assumption* potentiometer with 5 µm noise, 300 Pa pressure noise, 1 kHz.
pub fn sensors() -> SensorParams {
    SensorParams {
        position_resolution_m: 0.0,
        position_noise_m: 5e-6,
        pressure_noise_pa: 300.0,
        pressure_offset_pa: [0.0, 0.0],
        velocity: VelocityEstimator::FilteredDifference { cutoff_hz: 50.0 },
        one_sample_delay: false,
        seed: 2,
    }
}

/// The MPYE-5-M5-010-B-like proportional valve of the PID baseline. *Assumption:* 100 l/min
/// nominal, about a seventh of the 1/8-HF: 2.7e-6 m² per orifice, 150 Hz spool.
pub fn proportional_valve() -> ServovalvePlantParams {
    ServovalvePlantParams {
        model: ServovalveParams {
            supply_pressure_pa: PS,
            exhaust_pressure_pa: PATM,
            supply_area_m2: 2.7e-6,
            exhaust_area_m2: 2.7e-6,
            overlap: 0.03,
            ..ServovalveParams::default()
        },
        natural_frequency_hz: 150.0,
        damping_ratio: 0.7,
        leakage_area_m2: 5e-9,
    }
}

impl Zheng16Bench {
    /// The on/off valve bench with the predictive controller (delay-aware horizon).
    pub fn predictive() -> Self {
        // 2 kHz: a 1 ms decision grid is 10 % of a small chamber's charge (3 g/s choked into
        // 18 cm³); 0.5 ms keeps the nearest-sample rounding near 2.5 %. *Assumption:* the
        // paper does not give its control rate.
        let valves =
            OnOffValveParams { supply_pressure_pa: PS, exhaust_pressure_pa: PATM, ..OnOffValveParams::default() };
        let ctl = PredictiveParams::<f64> {
            control_period_s: 0.5e-3,
            open_delay_s: valves.delay_s,
            close_delay_s: valves.delay_s,
            opening_time_s: valves.opening_time_s,
            ..PredictiveParams::default()
        };
        let valves =
            OnOffValveParams { supply_pressure_pa: PS, exhaust_pressure_pa: PATM, ..OnOffValveParams::default() };
        Zheng16Bench {
            plant: plant(ValveSet::OnOff(valves), hand_motion()),
            sensors: sensors(),
            controller: Zheng16Controller::Predictive(ctl),
            plant_step_s: 5e-5,
        }
    }

    /// The same bench with the paper's fixed-horizon predictor.
    pub fn predictive_paper() -> Self {
        let mut b = Self::predictive();
        if let Zheng16Controller::Predictive(p) = b.controller {
            b.controller = Zheng16Controller::Predictive(p.paper());
        }
        b
    }

    /// The paper's modelling assumption as a bench: isothermal chambers (infinite heat
    /// exchange). Filling is then not heated, so a closed valve holds exactly the mass the
    /// predictor aimed for (erratum Z9 measures the difference).
    pub fn isothermal(mut self) -> Self {
        self.plant.thermal = Thermal::Isothermal;
        self
    }

    /// The PID baseline on a proportional valve.
    pub fn pid() -> Self {
        Zheng16Bench {
            plant: plant(ValveSet::Proportional(proportional_valve()), hand_motion()),
            sensors: sensors(),
            controller: Zheng16Controller::Pid(PidSpringParams::default()),
            plant_step_s: 5e-5,
        }
    }
}
