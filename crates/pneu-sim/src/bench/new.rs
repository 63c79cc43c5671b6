//! `pneu bench new`: a complete bench for a user's cylinder from its data-sheet numbers. What
//! the data sheet does not give is scaled from the \[Abry16\] bench and marked in the
//! description: the dry friction with the bore's area (the same breakaway pressure), the
//! viscous friction with the bore, heat exchange with the wall area, dead volumes as 5 mm of
//! piston travel per chamber.
//!
//! *Why the dry friction goes with the area.* Catalogues state a cylinder's friction as its
//! minimum operating (breakaway) pressure, and within a series that pressure is about the same
//! at every bore (standard seals about 0.05 MPa, low-friction series a tenth of that). The
//! \[Abry16\] bench's 60 N static friction over its 100 mm bore is 7.6 kPa, a low-friction
//! servo cylinder, and a new bench is assumed to be one of the same class. Scaled with the bore
//! instead (the seal's circumference at a fixed contact load), a 25 mm cylinder would carry
//! four times the \[Abry16\] bench's friction for its thrust.
//!
//! The plant step is the largest that keeps RK4 stable for the bench's stiffest mode
//! ([`crate::bench::stability`]). A new bench whose step would fall below
//! [`MIN_PLANT_STEP_S`] is refused: a moving mass far too light for its bore (1 kg on a 1 m
//! bore: the friction scaled to that bore, 6 kN, through zero velocity is a mode of
//! 1.2e7 1/s) would have its commissioning run for minutes at a fraction of a microsecond a
//! step. The error names `mass_kg` and the lightest mass the bore allows.

use serde::{Deserialize, Serialize};

use crate::bench::controller::{BacksteppingSpec, PidSpringSpec, PredictiveSpec};
use crate::bench::kpneu::DefaultKpneu;
use crate::bench::stability::PlantStep;
use crate::bench::{Bench, ControllerSpec, CylinderSpec, GasSpec, PlantModel, SupplySpec};
use crate::error::SimError;
use crate::plant::chamber::Thermal;
use crate::plant::friction::{Friction, FrictionParams};
use crate::plant::load::LoadKind;
use crate::plant::sensors::{SensorParams, VelocityEstimator};
use crate::plant::tube::TubeSpec;
use crate::plant::valves::{OnOffSpec, ProportionalSpec, ServovalveSpec, ValveDatasheet, ValveSpec};

/// The valve family of a new bench; it also picks the controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ValveChoice {
    /// Two MPYE-class servovalves, \[Abry16\] backstepping control (through-rod cylinders).
    Servovalves,
    /// Two on/off valves, \[Zheng16\] predictive spring control.
    OnOff,
    /// One 5/3 proportional valve, the \[Zheng16\] PID spring.
    Proportional,
}

impl ValveChoice {
    /// Every choice's name (`pneu bench new --valve NAME`), in declaration order.
    pub const NAMES: [&'static str; 3] = ["servovalves", "on_off", "proportional"];

    /// The choice named `name`; an unknown name lists the choices.
    pub fn named(name: &str) -> Result<Self, SimError> {
        serde_json::from_value(serde_json::Value::String(name.to_string())).map_err(|_| SimError::Unknown {
            kind: "valve choice",
            name: name.to_string(),
            known: Self::NAMES.iter().map(|n| n.to_string()).collect(),
        })
    }
}

/// The finest plant step (s) a new bench may need: 1 µs, a thousand RK4 steps a millisecond of
/// simulated time. The commissioning simulates about a minute of it, and every bench of an
/// ISO 15552 bore (up to 320 mm) with a moving mass of at least 1 kg needs no finer than
/// about 2 µs ([`NewBench::bench`] refuses a finer one).
pub const MIN_PLANT_STEP_S: f64 = 1e-6;

/// The numbers `pneu bench new` asks for (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewBench {
    /// Bore (m).
    pub bore_m: f64,
    /// Rod diameter (m).
    pub rod_m: f64,
    /// Stroke (m).
    pub stroke_m: f64,
    /// Moving mass (kg).
    pub mass_kg: f64,
    /// Supply pressure (Pa absolute).
    pub supply_pa: f64,
    /// The valves (and so the controller).
    pub valve: ValveChoice,
    /// A through-rod (symmetric) cylinder, as \[Abry16\]'s, rather than the single-rod one
    /// (the rod in chamber N) that ISO 15552 and ISO 6432 cylinders are and `false` gives.
    pub through_rod: bool,
    /// The valves' flow from their datasheet (ISO 6358 `C` and `b`, or `Cv`, `Kv`, `Qn`) in
    /// place of the default orifices; `None` keeps those.
    pub datasheet: Option<ValveDatasheet>,
    /// A tube from each valve port to its chamber (`[tubes]`); `None`: the valves at the
    /// cylinder.
    pub tubes: Option<TubeSpec>,
    /// A regulator and reservoir between the supply and the valves (`[supply.regulator]`),
    /// `supply_pa` its set pressure; `None`: a constant supply.
    pub regulator: Option<crate::plant::regulator::RegulatorSpec>,
}

impl NewBench {
    /// The bench, validated.
    pub fn bench(&self) -> Result<Bench, SimError> {
        let scale = self.bore_m / 0.1;
        let area_p = std::f64::consts::FRAC_PI_4 * self.bore_m * self.bore_m;
        let dead = estimate(5e-3 * area_p);
        let (controller, valves, sensors) = match self.valve {
            ValveChoice::Servovalves => (
                ControllerSpec::Backstepping(BacksteppingSpec {
                    force_gain_budget_per_s: Some(400.0),
                    ..BacksteppingSpec::default()
                }),
                ValveSpec::Servovalves(ServovalveSpec::default()),
                realistic_sensors(),
            ),
            ValveChoice::OnOff => (
                ControllerSpec::Predictive(PredictiveSpec { control_period_s: 0.5e-3, ..PredictiveSpec::default() }),
                ValveSpec::OnOff(OnOffSpec::default()),
                SensorParams {
                    position_resolution_m: 0.0,
                    position_noise_m: 5e-6,
                    pressure_noise_pa: 300.0,
                    pressure_offset_pa: [0.0, 0.0],
                    velocity: VelocityEstimator::FilteredDifference { cutoff_hz: 50.0 },
                    one_sample_delay: false,
                    seed: 1,
                },
            ),
            ValveChoice::Proportional => (
                ControllerSpec::PidSpring(PidSpringSpec::default()),
                ValveSpec::Proportional(ProportionalSpec(ServovalveSpec {
                    supply_area_m2: 2.7e-6,
                    exhaust_area_m2: 2.7e-6,
                    overlap: 0.03,
                    natural_frequency_hz: 150.0,
                    leakage_area_m2: 5e-9,
                    ..ServovalveSpec::default()
                })),
                realistic_sensors(),
            ),
        };
        let mut valves = valves;
        if let Some(d) = self.datasheet {
            let nozzle = ServovalveSpec::default();
            // the datasheet replaces the orifices, so their nozzle-law fields go back to their
            // defaults (which a bench with a datasheet leaves out)
            match &mut valves {
                ValveSpec::Servovalves(spool) | ValveSpec::Proportional(ProportionalSpec(spool)) => {
                    spool.supply_area_m2 = nozzle.supply_area_m2;
                    spool.exhaust_area_m2 = nozzle.exhaust_area_m2;
                    spool.discharge_coefficient = nozzle.discharge_coefficient;
                    spool.critical_ratio = nozzle.critical_ratio;
                    spool.leakage_area_m2 = nozzle.leakage_area_m2;
                    spool.datasheet = Some(d);
                }
                ValveSpec::OnOff(o) => *o = OnOffSpec { datasheet: Some(d), ..*o },
                other => {
                    return Err(SimError::Mismatch(format!("a valve datasheet is not for {} valves", other.name())));
                }
            }
        }
        let imposed = !matches!(self.valve, ValveChoice::Servovalves);
        let b = Bench {
            name: String::new(),
            description: format!(
                "Written by `pneu bench new`: bore {} m, rod {} m, stroke {} m, {} kg, supply {} Pa absolute. \
                 Assumptions scaled from the [Abry16] bench by the bore ratio {scale:.3}: dry friction (by its square: \
                 the same breakaway pressure, a low-friction cylinder), viscous friction, heat exchange (by its square), \
                 dead volumes of 5 mm of travel. Edit them to your hardware.",
                self.bore_m, self.rod_m, self.stroke_m, self.mass_kg, self.supply_pa
            ),
            cylinder: CylinderSpec {
                bore_m: Some(self.bore_m),
                rod_m: Some(self.rod_m),
                through_rod: self.through_rod,
                area_p_m2: None,
                area_n_m2: None,
                stroke_m: self.stroke_m,
                dead_volume_p_m3: Some(dead),
                dead_volume_n_m3: Some(dead),
                dead_length_p_m: None,
                dead_length_n_m: None,
                moving_mass_kg: self.mass_kg,
                end_stop_stiffness_n_per_m: 1e8,
                end_stop_damping_n_s_per_m: 2e4,
                leak_between_m2: 0.0,
                leak_p_to_atmosphere_m2: 0.0,
                leak_n_to_atmosphere_m2: 0.0,
            },
            supply: SupplySpec {
                pressure_pa: self.supply_pa,
                atmosphere_pa: 101_325.0,
                temperature_k: 293.0,
                regulator: self.regulator,
            },
            gas: GasSpec::default(),
            thermal: Thermal::Convective { heat_transfer_w_k: estimate(0.75 * scale * scale) },
            friction: Friction::Stribeck(FrictionParams {
                viscous_n_s_per_m: estimate(150.0 * scale),
                // the same breakaway pressure (module documentation)
                coulomb_n: estimate(40.0 * scale * scale),
                static_n: estimate(60.0 * scale * scale),
                stribeck_velocity_m_s: 5e-3,
                smoothing_velocity_m_s: 5e-4,
            }),
            valves,
            load: if imposed {
                LoadKind::Imposed
            } else {
                LoadKind::Motor { time_constant_s: 8e-3, max_force_n: 4500.0 }
            },
            sensors,
            controller,
            // the largest plant step inside RK4's stability for this cylinder's stiffest mode,
            // chosen again whenever the bench changes (a study over its mass, say)
            plant_step_s: PlantStep::Auto,
            initial_pressure_pa: if imposed { Some([101_325.0, 101_325.0]) } else { None },
            plant_model: PlantModel::Realistic,
            default_kpneu: DefaultKpneu::MidStroke,
            tubes: self.tubes,
        };
        b.instantiate()?;
        check_step(&b)?;
        Ok(b)
    }
}

/// Refuses a new bench whose stiffest mode needs a plant step below [`MIN_PLANT_STEP_S`]:
/// the mass for a mode that scales with it (friction, end stops), named with the lightest mass
/// that passes; otherwise the mode itself.
fn check_step(b: &Bench) -> Result<(), SimError> {
    use crate::bench::stability::{RK4_BOUND, modes};
    let g = b.cylinder.geometry()?;
    let fastest = |b: &Bench| modes(b, &g).first().copied();
    let Some(worst) = fastest(b) else { return Ok(()) };
    if worst.rate_per_s * MIN_PLANT_STEP_S <= RK4_BOUND {
        return Ok(());
    }
    // the lightest passing mass, to 3 significant digits: doubled until it passes, then
    // bisected (the mass modes fall as 1/M or 1/sqrt(M); a mode that does not, a spool's
    // bandwidth say, never passes and is named instead)
    let passes = |m: f64| {
        let mut t = b.clone();
        t.cylinder.moving_mass_kg = m;
        fastest(&t).is_none_or(|w| w.rate_per_s * MIN_PLANT_STEP_S <= RK4_BOUND)
    };
    let mass = b.cylinder.moving_mass_kg;
    let mut hi = mass;
    for _ in 0..40 {
        hi *= 2.0;
        if passes(hi) {
            let mut lo = hi / 2.0;
            while hi - lo > 1e-3 * hi {
                let mid = 0.5 * (lo + hi);
                if passes(mid) { hi = mid } else { lo = mid }
            }
            return Err(SimError::In {
                part: "cylinder",
                source: pneu_core::ParamError::TooSmall {
                    field: "mass_kg",
                    value: mass,
                    bound: estimate_up(hi),
                    inclusive: true,
                    rule: "the lightest moving mass for this bore whose stiffest plant mode (the friction scaled to the \
                           bore through zero velocity, or the end stops) allows a plant step of 1 µs",
                },
            });
        }
    }
    Err(SimError::Mismatch(format!(
        "the {} ({:.3e} 1/s) needs a plant step of {:.2e} s, below the {MIN_PLANT_STEP_S:e} s a new bench may need; \
         write this bench by hand",
        worst.name,
        worst.rate_per_s,
        RK4_BOUND / worst.rate_per_s
    )))
}

/// `x` rounded up to 3 significant digits (a bound that passes as it reads).
fn estimate_up(x: f64) -> f64 {
    let k = 2 - x.abs().log10().floor() as i32;
    (x * 10f64.powi(k)).ceil() / 10f64.powi(k)
}

/// An assumption scaled from the \[Abry16\] bench, to 4 significant digits: it is an estimate,
/// and the file then reads `0.12`, not the product's `0.11999999999999998` (issue 31). The
/// division of the rounded integer by an exact power of ten gives the double nearest the
/// decimal, the one the decimal reads back as.
fn estimate(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let k = 3 - x.abs().log10().floor() as i32;
    if k >= 0 { (x * 10f64.powi(k)).round() / 10f64.powi(k) } else { (x / 10f64.powi(-k)).round() * 10f64.powi(-k) }
}

/// The realistic \[Abry16\] sensors (a new bench's), read from the shipped bench's file.
fn realistic_sensors() -> SensorParams {
    let text = crate::shipped::bench_text("abry16_realistic").unwrap_or_default();
    crate::files::parse::<Bench>(text, std::path::Path::new("abry16_realistic.toml"))
        .map_or(SensorParams::exact(), |b| b.sensors)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn estimates_have_four_significant_digits_and_no_float_noise() {
        assert_eq!(estimate(0.75 * 0.4 * 0.4), 0.12);
        assert_eq!(estimate(150.0 * 0.4), 60.0);
        assert_eq!(estimate(40.0 * 0.4), 16.0);
        assert_eq!(estimate(5e-3 * std::f64::consts::FRAC_PI_4 * 0.04 * 0.04), 6.283e-6);
        assert_eq!(estimate(123_456.0), 123_500.0);
        assert_eq!(estimate(-0.000_123_456), -0.000_123_5);
        assert_eq!(format!("{}", estimate(0.75 * 0.32 * 0.32)), "0.0768");
    }

    #[test]
    fn a_mass_far_too_light_for_its_bore_is_refused_with_the_lightest_that_passes() {
        let one = |bore_m: f64, mass_kg: f64| {
            NewBench {
                bore_m,
                rod_m: 0.2 * bore_m,
                stroke_m: 0.1,
                mass_kg,
                supply_pa: 6e5,
                valve: ValveChoice::Servovalves,
                through_rod: false,
                datasheet: None,
                tubes: None,
                regulator: None,
            }
            .bench()
        };
        // 1 kg on a 1 m bore: 6 kN of scaled friction through zero velocity (1.2e7 1/s)
        let e = one(1.0, 1.0).unwrap_err();
        assert_eq!(e.field(), Some((Some("cylinder"), "mass_kg")), "{e}");
        let SimError::In { source: pneu_core::ParamError::TooSmall { bound, .. }, .. } = e else { panic!("{e}") };
        // the friction mode (Fs/v_eps + b)/M = (6e3/5e-4 + 1.5e3)/M must be <= 2.7/1e-6:
        // M >= 4.45 kg; the bound is the bisection's, rounded up, so it passes and 1 % below fails
        assert!((4.4..4.5).contains(&bound), "{bound}");
        assert!(one(1.0, bound).is_ok());
        assert!(one(1.0, 0.99 * bound).is_err());
        // the largest ISO 15552 bore on a 1 kg mass passes, and so does the [Abry16] class
        assert!(one(0.32, 1.0).is_ok());
        assert!(one(0.1, 1.0).is_ok());
    }

    #[test]
    fn every_choice_name_reads_back_and_an_unknown_one_lists_them() {
        let all: Vec<ValveChoice> =
            ValveChoice::NAMES.iter().map(|n| ValveChoice::named(n).expect("a choice")).collect();
        assert_eq!(all, [ValveChoice::Servovalves, ValveChoice::OnOff, ValveChoice::Proportional]);
        let e = ValveChoice::named("servo").unwrap_err().to_string();
        assert!(e.contains("servovalves, on_off, proportional"), "{e}");
    }
}
