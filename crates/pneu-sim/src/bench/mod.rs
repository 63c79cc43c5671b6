//! A bench: one actuator on its supply, with its valves, load, sensors and controller, each
//! described once (SI units, pressures absolute). Files are TOML with unknown fields refused;
//! `extends = "NAME"` (a shipped bench) or `extends = "base.toml"` (relative to the file)
//! starts from another bench and changes only what it lists.
//!
//! Everything the controller needs derives from the plant: its cylinder model (areas, half
//! volume, stroke, mass, friction, polytropic index), the supply, the spring model, the flow
//! table characterised at the bench's own supply. `[controller.model]` lists only what the
//! controller believes differently.

pub mod controller;
pub mod cylinder;
pub mod kpneu;
pub mod new;
pub mod paths;
pub mod stability;
pub mod summary;

use std::path::Path;

use pneu_core::CylinderParams;
use pneu_core::control::CommandKind;
use pneu_core::spring::SpringParams;
use serde::{Deserialize, Serialize};

use crate::error::SimError;
use crate::error::within;
use crate::files::{parse, read_text, stem_name, to_toml_text};
use crate::plant::chamber::{GasParams, Thermal};
use crate::plant::friction::Friction;
use crate::plant::load::LoadKind;
use crate::plant::model_plant::ModelPlant;
use crate::plant::sensors::SensorParams;
use crate::plant::tube::{Tube, TubeSpec};
use crate::plant::tubed::TubedPlant;
use crate::plant::valves::{Supply, ValveSpec, Valves};
use crate::plant::{CylinderGeometry, Plant, PlantParams};

pub use controller::{Built, ControllerSpec, TableSource};

use std::sync::atomic::{AtomicUsize, Ordering};

/// Benches parsed (a TOML document, with its `extends` chain, or a JSON one) in this process.
static PARSES: AtomicUsize = AtomicUsize::new(0);
/// Benches built ([`Bench::instantiate`]) in this process.
static BUILDS: AtomicUsize = AtomicUsize::new(0);

/// `(parsed, built)`: how many benches this process has parsed and built so far. Building is
/// the costly part (a servovalve bench characterises its flow table); a caller that holds a
/// built bench ([`Bench::from_toml_built`]) runs it without another
/// ([`run_built`](crate::run::run_built)). The Python package's test counts them for one
/// `pneu run`.
pub fn counts() -> (usize, usize) {
    (PARSES.load(Ordering::Relaxed), BUILDS.load(Ordering::Relaxed))
}
pub use cylinder::{CylinderSpec, Geometry};

fn default_atmosphere() -> f64 {
    101_325.0
}
fn default_temperature() -> f64 {
    293.0
}

/// The air supply and the atmosphere.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SupplySpec {
    /// Supply pressure (Pa absolute), 3e5 to 10e5 typical.
    pub pressure_pa: f64,
    /// Atmospheric (exhaust) pressure (Pa absolute). Default 101 325.
    #[serde(default = "default_atmosphere")]
    pub atmosphere_pa: f64,
    /// Supply air temperature (K). Default 293.
    #[serde(default = "default_temperature")]
    pub temperature_k: f64,
    /// A regulator and reservoir between the supply and the valves
    /// ([`RegulatorSpec`](crate::plant::regulator::RegulatorSpec)); `pressure_pa` is then its
    /// set pressure, and the valves see the reservoir's pressure, which sags under flow.
    /// Default: none, a constant supply.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub regulator: Option<crate::plant::regulator::RegulatorSpec>,
}

/// The gas.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GasSpec {
    /// Specific gas constant `r` (J/(kg·K)). Default 287.
    pub gas_constant_j_kg_k: f64,
    /// Ratio of specific heats `γ`. Default 1.4.
    pub heat_capacity_ratio: f64,
    /// Wall and ambient temperature (K). Default 293.
    pub wall_temperature_k: f64,
}

impl Default for GasSpec {
    fn default() -> Self {
        let g = GasParams::default();
        GasSpec {
            gas_constant_j_kg_k: g.gas_constant_j_kg_k,
            heat_capacity_ratio: g.heat_capacity_ratio,
            wall_temperature_k: g.wall_temperature_k,
        }
    }
}

/// Which plant a bench integrates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlantModel {
    /// The realistic plant: mass and energy balance per chamber, valve dynamics, end stops.
    #[default]
    Realistic,
    /// The controller's own model (1)-(5) of \[Abry16\] as the plant, with ideal flow sources:
    /// the sanity bench of erratum A10. Needs `valves = ideal`, a backstepping controller and
    /// no leakage; the model has no end stops.
    ControllerModel,
}

/// A bench, as a file describes it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bench {
    /// Name (for reports).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub name: String,
    /// What the bench is, with its sources.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// The cylinder.
    pub cylinder: CylinderSpec,
    /// Supply and atmosphere.
    pub supply: SupplySpec,
    /// The gas.
    #[serde(default)]
    pub gas: GasSpec,
    /// Heat exchange of the chambers.
    pub thermal: Thermal,
    /// The plant's friction.
    pub friction: Friction,
    /// The valves.
    pub valves: ValveSpec,
    /// The load.
    pub load: LoadKind,
    /// The sensors.
    pub sensors: SensorParams,
    /// The controller.
    pub controller: ControllerSpec,
    /// Plant integration step (s), or `"auto"` for the largest stable one
    /// ([`stability::PlantStep`]); the controller period must be a whole number of steps.
    pub plant_step_s: stability::PlantStep,
    /// Initial chamber pressures `[P, N]` (Pa absolute). Default: both at the mean of supply
    /// and atmosphere.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial_pressure_pa: Option<[f64; 2]>,
    /// Which plant is integrated. Default `realistic`.
    #[serde(default)]
    pub plant_model: PlantModel,
    /// The `Kpneu` reference of a scenario that sets none ([`kpneu::DefaultKpneu`]).
    /// Default `mid_stroke`.
    #[serde(default, skip_serializing_if = "kpneu::DefaultKpneu::is_mid_stroke")]
    pub default_kpneu: kpneu::DefaultKpneu,
    /// The tube from each valve port to its chamber ([`TubeSpec`]). Default: none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tubes: Option<TubeSpec>,
}

/// The plant a bench builds.
#[derive(Debug, Clone)]
pub enum BuiltPlant {
    /// The realistic plant.
    Realistic(Plant),
    /// The controller-model plant.
    Model(ModelPlant),
    /// The realistic plant with a tube between each valve port and its chamber.
    Tubed(TubedPlant),
}

/// A bench built and validated: what a run needs.
#[derive(Debug, Clone)]
pub struct Instance {
    /// The plant.
    pub plant: BuiltPlant,
    /// The controller.
    pub controller: Built,
    /// Initial chamber pressures (Pa).
    pub initial_pressure_pa: [f64; 2],
    /// The cylinder geometry.
    pub geometry: Geometry,
}

impl Bench {
    /// The supply as the valves see it.
    pub fn supply(&self) -> Supply {
        Supply {
            pressure_pa: self.supply.pressure_pa,
            atmosphere_pa: self.supply.atmosphere_pa,
            temperature_k: self.supply.temperature_k,
            gas_constant_j_kg_k: self.gas.gas_constant_j_kg_k,
            heat_capacity_ratio: self.gas.heat_capacity_ratio,
        }
    }

    /// The polytropic index a controller model takes from the thermal law: 1 isothermal, `γ`
    /// adiabatic, the index of a polytropic law, and 1.2 for convective exchange (between the
    /// two; the value usually identified on real cylinders).
    pub fn polytropic_index(&self) -> f64 {
        match self.thermal {
            Thermal::Isothermal => 1.0,
            Thermal::Adiabatic => self.gas.heat_capacity_ratio,
            Thermal::Polytropic { index } => index,
            Thermal::Convective { .. } => 1.2,
        }
    }

    /// The frequency (Hz) that drives the tubes: the valves' fastest mode, or 100 Hz for
    /// valves without one.
    pub fn tube_drive_hz(&self) -> f64 {
        let fastest = self.valves.unit().modes().iter().map(|m| m.rate_per_s).fold(0.0, f64::max);
        if fastest > 0.0 { fastest / (2.0 * core::f64::consts::PI) } else { 100.0 }
    }

    /// The validated tube of each side, `None` without one (no `[tubes]`, or `length_m = 0`):
    /// its segments from [`TubeSpec::segment_count`] at [`Bench::tube_drive_hz`] and the sound
    /// speed at the supply temperature.
    pub fn tube(&self) -> Result<Option<Tube>, SimError> {
        let Some(spec) = self.tubes.filter(|t| t.present()) else { return Ok(None) };
        let gas = self.plant_params_gas();
        let n = spec.segment_count(self.tube_drive_hz(), gas.sound_speed_m_s(gas.supply_temperature_k));
        spec.build(n, &gas).map(Some).map_err(within("tubes"))
    }

    fn plant_params_gas(&self) -> GasParams {
        let s = self.supply();
        GasParams {
            gas_constant_j_kg_k: s.gas_constant_j_kg_k,
            heat_capacity_ratio: s.heat_capacity_ratio,
            supply_temperature_k: s.temperature_k,
            wall_temperature_k: self.gas.wall_temperature_k,
        }
    }

    /// The plant's parameters (without its valves).
    pub fn plant_params(&self, g: &Geometry) -> PlantParams {
        let c = &self.cylinder;
        let s = self.supply();
        PlantParams {
            cylinder: CylinderGeometry {
                area_p_m2: g.area_p_m2,
                area_n_m2: g.area_n_m2,
                half_stroke_m: g.half_stroke_m,
                dead_volume_p_m3: g.dead_volume_p_m3,
                dead_volume_n_m3: g.dead_volume_n_m3,
                moving_mass_kg: c.moving_mass_kg,
                atmospheric_pressure_pa: s.atmosphere_pa,
                end_stop_stiffness_n_per_m: c.end_stop_stiffness_n_per_m,
                end_stop_damping_n_s_per_m: c.end_stop_damping_n_s_per_m,
                leak_between_m2: c.leak_between_m2,
                leak_p_to_atmosphere_m2: c.leak_p_to_atmosphere_m2,
                leak_n_to_atmosphere_m2: c.leak_n_to_atmosphere_m2,
            },
            gas: self.plant_params_gas(),
            thermal: self.thermal,
            friction: self.friction,
            load: self.load,
            leak_nozzle: s.nozzle(0.8, 0.5),
            regulator: self.supply.regulator,
        }
    }

    /// The cylinder model a position controller derives from the plant, before its overrides:
    /// the plant's areas and mid-stroke volumes, symmetric when they are equal (the fields
    /// `area_n_m2`, `half_volume_n_m3` then stay unset).
    pub fn cylinder_model(&self, g: &Geometry) -> CylinderParams<f64> {
        let symmetric = g.area_p_m2 == g.area_n_m2 && g.dead_volume_p_m3 == g.dead_volume_n_m3;
        let (dry, vl) = self.friction.model_dry();
        CylinderParams {
            area_m2: g.area_p_m2,
            half_volume_m3: g.dead_volume_p_m3 + g.area_p_m2 * g.half_stroke_m,
            half_stroke_m: g.half_stroke_m,
            mass_kg: self.cylinder.moving_mass_kg,
            viscous_n_s_per_m: self.friction.viscous_n_s_per_m(),
            dry_friction_n: dry,
            friction_velocity_m_s: vl,
            polytropic_index: self.polytropic_index(),
            gas_constant_j_kg_k: self.gas.gas_constant_j_kg_k,
            temperature_k: self.supply.temperature_k,
            supply_pressure_pa: self.supply.pressure_pa,
            exhaust_pressure_pa: self.supply.atmosphere_pa,
            area_n_m2: (!symmetric).then_some(g.area_n_m2),
            half_volume_n_m3: (!symmetric).then_some(g.dead_volume_n_m3 + g.area_n_m2 * g.half_stroke_m),
        }
    }

    /// The \[Zheng16\] spring model of the cylinder.
    pub fn spring_model(&self, g: &Geometry) -> SpringParams<f64> {
        SpringParams {
            area_a_m2: g.area_p_m2,
            area_b_m2: g.area_n_m2,
            stroke_m: self.cylinder.stroke_m,
            dead_length_a_m: g.dead_length_p_m,
            dead_length_b_m: g.dead_length_n_m,
            atmospheric_pressure_pa: self.supply.atmosphere_pa,
            gas_constant_j_kg_k: self.gas.gas_constant_j_kg_k,
            temperature_k: self.supply.temperature_k,
            supply_pressure_pa: self.supply.pressure_pa,
        }
    }

    /// The initial chamber pressures (Pa absolute).
    pub fn initial_pressures(&self) -> [f64; 2] {
        self.initial_pressure_pa.unwrap_or({
            let m = 0.5 * (self.supply.pressure_pa + self.supply.atmosphere_pa);
            [m, m]
        })
    }

    /// The stiffness reference (N/m) a scenario without one uses at mid-stroke: the bench's
    /// `Kpneu` (\[Abry16\] (14)) at `y = 0` with both chambers at the mean of supply and
    /// atmosphere.
    pub fn natural_stiffness(&self, g: &Geometry) -> f64 {
        self.default_stiffness_at(g, 0.0, 0.0).0
    }

    /// The `Kpneu` reference (N/m) and its rate (N/m/s) a scenario without one tracks at
    /// reference position `yd_m` (m) and velocity `vd_m_s` (m/s): \[Abry16\] (14) with both
    /// chambers at the mean of supply and atmosphere, at mid-stroke or at `yd_m` as
    /// `default_kpneu` says.
    pub fn default_stiffness_at(&self, g: &Geometry, yd_m: f64, vd_m_s: f64) -> (f64, f64) {
        let pm = 0.5 * (self.supply.pressure_pa + self.supply.atmosphere_pa);
        self.default_kpneu.at(g, pm, self.polytropic_index(), yd_m, vd_m_s)
    }

    /// The controller model (after overrides), for position controllers.
    pub fn controller_model(&self) -> Result<Option<CylinderParams<f64>>, SimError> {
        let g = self.cylinder.geometry()?;
        let valves = self.valves.build(&self.supply()).map_err(within("valves"))?;
        Ok(self.controller.model(&controller::Context {
            model: self.cylinder_model(&g),
            spring: self.spring_model(&g),
            valves: &valves,
        }))
    }

    /// Validates every part and builds the plant and the controller. A controller that does
    /// not fit the valves, a supply the valve model cannot characterise, or a plant model
    /// that does not fit the rest is an error naming both sides.
    pub fn instantiate(&self) -> Result<Instance, SimError> {
        BUILDS.fetch_add(1, Ordering::Relaxed);
        let g = self.cylinder.geometry()?;
        let s = self.supply();
        pneu_core::check::greater("pressure_pa", s.pressure_pa, s.atmosphere_pa, "").map_err(within("supply"))?;
        pneu_core::check::positive("atmosphere_pa", s.atmosphere_pa).map_err(within("supply"))?;
        let h = self.plant_step()?;
        pneu_core::check::positive("plant_step_s", h).map_err(within("bench"))?;
        stability::check(self, &g, h)?;
        self.sensors.check().map_err(within("sensors"))?;
        let valves: Valves = self.valves.build(&s).map_err(within("valves"))?;
        let ctx =
            controller::Context { model: self.cylinder_model(&g), spring: self.spring_model(&g), valves: &valves };
        let controller = self.controller.build(&ctx)?;
        if controller.kind() != valves.kind() {
            return Err(SimError::Mismatch(format!(
                "controller {} commands {}, valves {} take {}",
                self.controller.name(),
                controller.kind().name(),
                self.valves.name(),
                valves.kind().name()
            )));
        }
        let [p0, n0] = self.initial_pressures();
        pneu_core::check::positive("initial_pressure_pa", p0).map_err(within("bench"))?;
        pneu_core::check::positive("initial_pressure_pa", n0).map_err(within("bench"))?;
        let plant = match (self.plant_model, self.tube()?) {
            (PlantModel::Realistic, _) => self.realistic_plant(&g, valves)?,
            (PlantModel::ControllerModel, Some(_)) => {
                return Err(SimError::Mismatch(
                    "the controller-model plant has no tubes: remove [tubes] or set length_m = 0".into(),
                ));
            }
            (PlantModel::ControllerModel, None) => {
                let c = &self.cylinder;
                if self.supply.regulator.is_some() {
                    return Err(SimError::Mismatch(
                        "the controller-model plant has no supply to sag: remove [supply.regulator]".into(),
                    ));
                }
                // the plant is the controller's own cylinder model, driven by mass flows
                let own_model = self.controller.unit().model_overrides().is_some();
                if !matches!(self.valves, ValveSpec::Ideal(_)) || controller.kind() != CommandKind::Flows || !own_model
                {
                    return Err(SimError::Mismatch(
                        "plant_model = \"controller_model\" needs valves of kind \"ideal\" and a backstepping controller".into(),
                    ));
                }
                if c.leak_between_m2 != 0.0 || c.leak_p_to_atmosphere_m2 != 0.0 || c.leak_n_to_atmosphere_m2 != 0.0 {
                    return Err(SimError::Mismatch(
                        "the controller-model plant has no leakage: set the leak areas to 0".into(),
                    ));
                }
                let Some(motor) = self.load.motor() else {
                    return Err(SimError::Mismatch("the controller-model plant needs the motor load".into()));
                };
                let model = self.controller_model()?.ok_or_else(|| SimError::Mismatch("no model".into()))?;
                let Valves::Ideal(ideal) = valves else {
                    return Err(SimError::Mismatch("the controller-model plant needs ideal valves".into()));
                };
                BuiltPlant::Model(ModelPlant { cylinder: pneu_core::Cylinder::new(model)?, motor, valves: ideal })
            }
        };
        Ok(Instance { plant, controller, initial_pressure_pa: [p0, n0], geometry: g })
    }

    /// The realistic plant of this bench on `valves`: the plain [`Plant`], or with a tube on
    /// each side the [`TubedPlant`], whose chambers' dead volumes hold the lines' last half
    /// segments.
    pub fn realistic_plant(&self, g: &Geometry, valves: Valves) -> Result<BuiltPlant, SimError> {
        let mut p = self.plant_params(g);
        Ok(match self.tube()? {
            None => BuiltPlant::Realistic(Plant::new(p, valves).map_err(within("plant"))?),
            Some(tube) => {
                p.cylinder.dead_volume_p_m3 += tube.chamber_share_m3();
                p.cylinder.dead_volume_n_m3 += tube.chamber_share_m3();
                BuiltPlant::Tubed(TubedPlant::new(Plant::new(p, valves).map_err(within("plant"))?, tube))
            }
        })
    }

    /// Parses a bench from TOML text and validates it (as [`Bench::instantiate`] does); `path`
    /// labels errors and anchors a relative `extends`. An invalid value is reported with the
    /// file and the line that sets it.
    pub fn from_toml(text: &str, path: &Path) -> Result<Self, SimError> {
        Self::from_toml_built(text, path).map(|(b, _)| b)
    }

    /// [`Bench::from_toml`], keeping the instance the validation built: a caller that runs
    /// the bench next needs no second build (the flow-table characterisation included).
    pub fn from_toml_built(text: &str, path: &Path) -> Result<(Self, Instance), SimError> {
        PARSES.fetch_add(1, Ordering::Relaxed);
        let mut b = Self::from_toml_within(text, path, 0)?;
        b.anchor_files(path.parent().unwrap_or(Path::new("")));
        let inst = b.instantiate().map_err(|e| e.located(path, text))?;
        Ok((b, inst))
    }

    /// A bench from its JSON form (as the Python package holds it), not yet validated.
    pub fn from_json(text: &str) -> Result<Self, SimError> {
        PARSES.fetch_add(1, Ordering::Relaxed);
        crate::files::parse_json(text, "bench")
    }

    /// Makes the files a bench names (a flow table's CSV) relative to `dir`, the bench file's
    /// folder, unless they are absolute.
    fn anchor_files(&mut self, dir: &Path) {
        let Some(table) = self.controller.unit_mut().table_source_mut() else { return };
        if let Some(TableSource::Csv(f)) = table {
            let p = Path::new(f.as_str());
            if p.is_relative() && !dir.as_os_str().is_empty() {
                *f = dir.join(p).to_string_lossy().into_owned();
            }
        }
    }

    /// Most benches a chain of `extends` may pass through (a file that extends itself ends
    /// here, with an error).
    pub const MAX_EXTENDS: usize = 8;

    pub(crate) fn from_toml_within(text: &str, path: &Path, depth: usize) -> Result<Self, SimError> {
        if depth > Self::MAX_EXTENDS {
            return Err(SimError::Parse {
                path: path.into(),
                line: None,
                message: format!("more than {} levels of extends (a cycle?)", Self::MAX_EXTENDS),
            });
        }
        let table: toml::Table = parse(text, path)?;
        match table.get("extends") {
            None => parse(text, path),
            Some(base) => {
                let base = base.as_str().ok_or_else(|| SimError::Parse {
                    path: path.into(),
                    line: None,
                    message: "extends must be a string".into(),
                })?;
                let mut merged = base_table(base, path, depth + 1)?;
                // the name and description are the base's own: a derived bench states its own
                merged.remove("name");
                merged.remove("description");
                let mut child = table;
                child.remove("extends");
                merge(&mut merged, child);
                Bench::deserialize(toml::Value::Table(merged)).map_err(|e| SimError::Parse {
                    path: path.into(),
                    line: None,
                    message: e.message().to_string(),
                })
            }
        }
    }

    /// Reads a bench file; without a `name` it is named after the file.
    pub fn load(path: &Path) -> Result<Self, SimError> {
        Self::load_built(path).map(|(b, _)| b)
    }

    /// [`Bench::load`], keeping the instance the validation built.
    pub fn load_built(path: &Path) -> Result<(Self, Instance), SimError> {
        let (mut b, inst) = Self::from_toml_built(&read_text(path)?, path)?;
        if b.name.is_empty() {
            b.name = stem_name(path);
        }
        Ok((b, inst))
    }

    /// The bench as TOML (every field written out, so the file is complete).
    pub fn to_toml(&self) -> String {
        to_toml_text(self)
    }
}

/// The merged TOML table of the bench `base` that a file at `from` extends: a shipped name,
/// or a `.toml` path relative to `from`'s folder. Bases may extend further bases.
fn base_table(base: &str, from: &Path, depth: usize) -> Result<toml::Table, SimError> {
    let (text, path) = if base.ends_with(".toml") {
        let p = from.parent().unwrap_or(Path::new(".")).join(base);
        let t = read_text(&p)?;
        (t, p)
    } else {
        (
            crate::shipped::bench_text(base)?.to_string(),
            Path::new(&format!("<catalogue>/benches/{base}.toml")).to_path_buf(),
        )
    };
    // parse through Bench so the base itself is complete and valid
    let b = Bench::from_toml_within(&text, &path, depth)?;
    let v = toml::Table::try_from(&b).map_err(|e| SimError::Parse { path, line: None, message: e.to_string() })?;
    Ok(v)
}

/// Deep-merges `over` into `base`: tables merge key by key, anything else replaces. A table
/// with a different `kind` replaces the base table whole (another valve, another controller).
fn merge(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o))
                if o.get("kind").is_none() || o.get("kind") == b.get("kind") =>
            {
                merge(b, o)
            }
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}
