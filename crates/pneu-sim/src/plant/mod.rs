//! The realistic plant: a two-chamber cylinder (symmetric or single-rod) with mass and energy
//! balance, heat exchange, end stops, leakage, friction, valves with their own dynamics, and a
//! load. Richer than any controller's model on purpose (erratum A10).
//!
//! The plant holds no time or trajectory: [`SimPlant::derivatives`] writes `dx/dt` into a
//! buffer the caller owns, from the state, the held [`Command`] and the load's input.

pub mod chamber;
pub mod friction;
pub mod load;
pub mod model_plant;
pub mod regulator;
pub mod sampled;
pub mod sensors;
pub mod tube;
pub mod tubed;
pub mod valves;

use pneu_core::ParamError;
use pneu_core::control::{Command, CommandKind};
use pneu_core::flow::{Nozzle, NozzleParams};

use chamber::{ChamberFlow, GasParams, Thermal, chamber_rates};
use friction::Friction;
use load::{LoadDrive, LoadKind};
use pneu_core::check;
use regulator::{Regulator, RegulatorSpec};
use valves::Valves;

/// Length of the plant state vector.
pub const STATE_LEN: usize = 16;

/// Indices into the plant state vector.
pub mod ix {
    /// Position `y` (m).
    pub const Y: usize = 0;
    /// Velocity (m/s).
    pub const V: usize = 1;
    /// Mass in chamber P / a (kg).
    pub const M_P: usize = 2;
    /// Temperature of chamber P / a (K).
    pub const T_P: usize = 3;
    /// Mass in chamber N / b (kg).
    pub const M_N: usize = 4;
    /// Temperature of chamber N / b (K).
    pub const T_N: usize = 5;
    /// Valve states: servo spool `x`, `x'` for P then N; on/off openings (supply, exhaust)
    /// for P then N; the single proportional valve's spool `x`, `x'` in the first two.
    pub const VALVE: usize = 6;
    /// Motor force (N).
    pub const F_MOTOR: usize = 10;
    /// Integral of the valve flows into P / a (kg).
    pub const VALVE_MASS_P: usize = 11;
    /// Integral of the valve flows into N / b (kg).
    pub const VALVE_MASS_N: usize = 12;
    /// Air drawn from the supply (kg).
    pub const SUPPLY_MASS: usize = 13;
    /// LuGre bristle deflection `z` (m); stays 0 under the static friction laws.
    pub const BRISTLE: usize = 14;
    /// The supply's pressure at the valves (Pa): a regulator's reservoir
    /// ([`regulator`](super::regulator)); without one the valves' own supply pressure, which
    /// never moves (0 for flow sources, which see none).
    pub const SUPPLY_P: usize = 15;
}

/// Names of the state components, for error messages.
pub const STATE_NAMES: [&str; STATE_LEN] = [
    "position_m",
    "velocity_m_s",
    "chamber_mass_p_kg",
    "temperature_p_k",
    "chamber_mass_n_kg",
    "temperature_n_k",
    "valve_state_0",
    "valve_state_1",
    "valve_state_2",
    "valve_state_3",
    "motor_force_n",
    "valve_mass_p_kg",
    "valve_mass_n_kg",
    "supply_air_kg",
    "bristle_deflection_m",
    "supply_pressure_pa",
];

/// What a plant shows at a state under a command: the true signals a run records.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Observation {
    /// Position (m).
    pub position_m: f64,
    /// Velocity (m/s).
    pub velocity_m_s: f64,
    /// Chamber P pressure (Pa).
    pub pressure_p_pa: f64,
    /// Chamber N pressure (Pa).
    pub pressure_n_pa: f64,
    /// Chamber P temperature (K).
    pub temperature_p_k: f64,
    /// Chamber N temperature (K).
    pub temperature_n_k: f64,
    /// Pneumatic force `pP*AP - pN*AN - Patm*(AP - AN)` (N).
    pub pneumatic_force_n: f64,
    /// The motor's force on the piston (N, positive toward `-y`); 0 under imposed motion.
    pub external_force_n: f64,
    /// Valve flow into P (kg/s).
    pub valve_flow_p_kg_s: f64,
    /// Valve flow into N (kg/s).
    pub valve_flow_n_kg_s: f64,
    /// Air in P (kg).
    pub chamber_mass_p_kg: f64,
    /// Air in N (kg).
    pub chamber_mass_n_kg: f64,
    /// Integral of the valve flows into P (kg).
    pub valve_mass_p_kg: f64,
    /// Integral of the valve flows into N (kg).
    pub valve_mass_n_kg: f64,
    /// Air drawn from the supply (kg).
    pub supply_air_kg: f64,
    /// The supply's pressure at the valves (Pa): the regulator's reservoir, or the constant
    /// supply; NaN for flow sources, which see none.
    pub supply_pressure_pa: f64,
}

/// A plant the sampled-data loop can integrate: a state of `N` numbers, derivatives under a
/// held command and load input, and what it shows.
pub trait SimPlant<const N: usize>: Clone {
    /// Names of the state components (for the non-finite error).
    fn state_names(&self) -> &'static [&'static str];
    /// The command kind its valves take.
    fn command_kind(&self) -> CommandKind;
    /// A state at rest at `y_m` (the imposed motion's start when `motion` is given), both
    /// chambers at `pressures_pa`.
    fn rest_state(&self, y_m: f64, pressures_pa: [f64; 2], motion: Option<&dyn load::MotionSource>) -> [f64; N];
    /// `dx/dt` into `dx`.
    fn derivatives(&self, t_s: f64, x: &[f64; N], cmd: &Command<f64>, load: LoadDrive<'_>, dx: &mut [f64; N]);
    /// `(y, v, pP, pN)` at `x`: what the sensors see.
    fn sense(&self, x: &[f64; N]) -> [f64; 4];
    /// Dead time (s) between a command and the valves' response.
    fn dead_time_s(&self) -> f64;
    /// The command that keeps the valves shut or centred (fills the dead-time line).
    fn idle_command(&self) -> Command<f64>;
    /// The true signals at `x` under `cmd`.
    fn observe(&self, x: &[f64; N], cmd: &Command<f64>) -> Observation;
    /// The same plant under the faults `supply_pa` (a new supply pressure) and `leak_m2`
    /// (a leak from P to the atmosphere); `(None, None)` gives the plant itself.
    fn faulted(&self, supply_pa: Option<f64>, leak_m2: Option<f64>) -> Result<Self, ParamError>;
}

/// A plant with its inputs held over an integration step: the system RK4 integrates.
#[derive(Clone, Copy)]
pub struct Driven<'a, P> {
    /// The plant.
    pub plant: &'a P,
    /// The held command (after any dead time).
    pub command: Command<f64>,
    /// The load input.
    pub load: LoadDrive<'a>,
}

impl<P: SimPlant<N>, const N: usize> crate::integrate::System<N> for Driven<'_, P> {
    #[inline]
    fn derivatives(&self, t_s: f64, x: &[f64; N], dx: &mut [f64; N]) {
        self.plant.derivatives(t_s, x, &self.command, self.load, dx);
    }
}

/// Cylinder geometry, end stops and leakage of a plant (SI, pressures absolute), as derived
/// from a bench's cylinder description.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CylinderGeometry {
    /// Piston area on the P (rodless, a) side (m²).
    pub area_p_m2: f64,
    /// Piston area on the N (rod, b) side (m²); equal to `area_p_m2` for a through-rod cylinder.
    pub area_n_m2: f64,
    /// Half stroke (m); `y ∈ [-half, half]`, 0 at mid-stroke.
    pub half_stroke_m: f64,
    /// Dead volume of chamber P (m³).
    pub dead_volume_p_m3: f64,
    /// Dead volume of chamber N (m³).
    pub dead_volume_n_m3: f64,
    /// Moving mass (kg): piston, rod and load.
    pub moving_mass_kg: f64,
    /// Atmospheric pressure (Pa), acting on the rod area.
    pub atmospheric_pressure_pa: f64,
    /// End-stop contact stiffness (N/m).
    pub end_stop_stiffness_n_per_m: f64,
    /// End-stop contact damping (N·s/m).
    pub end_stop_damping_n_s_per_m: f64,
    /// Leakage area between the chambers (m²).
    pub leak_between_m2: f64,
    /// Leakage area from P to atmosphere (m²).
    pub leak_p_to_atmosphere_m2: f64,
    /// Leakage area from N to atmosphere (m²).
    pub leak_n_to_atmosphere_m2: f64,
}

/// Everything the plant needs besides its valves (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantParams {
    /// Geometry, end stops, leakage.
    pub cylinder: CylinderGeometry,
    /// Gas properties.
    pub gas: GasParams,
    /// Heat exchange.
    pub thermal: Thermal,
    /// Friction.
    pub friction: Friction,
    /// Load.
    pub load: LoadKind,
    /// Nozzle law of the leakage paths.
    pub leak_nozzle: NozzleParams<f64>,
    /// The supply's regulator and reservoir ([`regulator`]); `None`: a constant supply.
    pub regulator: Option<RegulatorSpec>,
}

/// A validated plant.
#[derive(Debug, Clone, Copy)]
pub struct Plant {
    p: PlantParams,
    valves: Valves,
    leak: Nozzle<f64>,
    regulator: Option<Regulator>,
    /// The valves' own supply pressure (Pa; the regulator's set pressure), 0 for flow sources.
    supply_pa: f64,
}

impl Plant {
    /// Validates the parameters (positive areas, masses, volumes; valid friction, thermal and
    /// load) and takes the validated valves.
    pub fn new(p: PlantParams, valves: Valves) -> Result<Self, ParamError> {
        let c = &p.cylinder;
        check::positive("area_p_m2", c.area_p_m2)?;
        check::positive("area_n_m2", c.area_n_m2)?;
        check::positive("half_stroke_m", c.half_stroke_m)?;
        check::positive("dead_volume_p_m3", c.dead_volume_p_m3)?;
        check::positive("dead_volume_n_m3", c.dead_volume_n_m3)?;
        check::positive("moving_mass_kg", c.moving_mass_kg)?;
        check::positive("atmospheric_pressure_pa", c.atmospheric_pressure_pa)?;
        check::non_negative("end_stop_stiffness_n_per_m", c.end_stop_stiffness_n_per_m)?;
        check::non_negative("end_stop_damping_n_s_per_m", c.end_stop_damping_n_s_per_m)?;
        check::non_negative("leak_between_m2", c.leak_between_m2)?;
        check::non_negative("leak_p_to_atmosphere_m2", c.leak_p_to_atmosphere_m2)?;
        check::non_negative("leak_n_to_atmosphere_m2", c.leak_n_to_atmosphere_m2)?;
        check::positive("gas_constant_j_kg_k", p.gas.gas_constant_j_kg_k)?;
        check::greater("heat_capacity_ratio", p.gas.heat_capacity_ratio, 1.0, "")?;
        check::positive("supply_temperature_k", p.gas.supply_temperature_k)?;
        check::positive("wall_temperature_k", p.gas.wall_temperature_k)?;
        match p.thermal {
            Thermal::Convective { heat_transfer_w_k } => {
                check::non_negative("heat_transfer_w_k", heat_transfer_w_k)?;
            }
            Thermal::Polytropic { index } => {
                if !(index >= 1.0 && index <= p.gas.heat_capacity_ratio) {
                    return Err(ParamError::TooLarge {
                        field: "index",
                        value: index,
                        bound: p.gas.heat_capacity_ratio,
                        inclusive: true,
                        rule: "polytropic index in [1, heat_capacity_ratio]",
                    });
                }
            }
            Thermal::Isothermal | Thermal::Adiabatic => {}
        }
        p.friction.check()?;
        if let Some(m) = p.load.motor() {
            check::positive("time_constant_s", m.time_constant_s)?;
            check::positive("max_force_n", m.max_force_n)?;
        }
        let regulator = match p.regulator {
            None => None,
            Some(r) => {
                if valves.supply_pressure_pa().is_none() {
                    return Err(ParamError::Infeasible {
                        field: "regulator",
                        reason: "flow sources (valves kind \"ideal\") do not see the supply pressure",
                    });
                }
                Some(r.build(p.gas.gas_constant_j_kg_k, p.gas.supply_temperature_k)?)
            }
        };
        let supply_pa = valves.supply_pressure_pa().unwrap_or(0.0);
        Ok(Plant { p, valves, leak: Nozzle::new(p.leak_nozzle)?, regulator, supply_pa })
    }

    /// The regulator and reservoir, if the supply has one.
    pub fn regulator(&self) -> Option<&Regulator> {
        self.regulator.as_ref()
    }

    /// The supply pressure (Pa) the valves see at state `x` (this plant's, or one that extends
    /// it): the reservoir's with a regulator, the valves' own constant supply without.
    #[inline]
    pub(crate) fn supply_at(&self, x: &[f64]) -> f64 {
        if self.regulator.is_some() { x[ix::SUPPLY_P] } else { self.supply_pa }
    }

    /// The parameters.
    pub fn params(&self) -> &PlantParams {
        &self.p
    }

    /// The valves.
    pub fn valves(&self) -> &Valves {
        &self.valves
    }

    /// Chamber volumes `(VP, VN)` (m³) at position `y`, never below the dead volumes' 1 %.
    #[inline]
    pub fn volumes(&self, y: f64) -> (f64, f64) {
        let c = &self.p.cylinder;
        let vp = c.dead_volume_p_m3 + c.area_p_m2 * (c.half_stroke_m + y);
        let vn = c.dead_volume_n_m3 + c.area_n_m2 * (c.half_stroke_m - y);
        (vp.max(0.01 * c.dead_volume_p_m3), vn.max(0.01 * c.dead_volume_n_m3))
    }

    /// Pressure (Pa) of a chamber of mass `m`, temperature `t`, volume `v`.
    #[inline]
    pub fn pressure(&self, m: f64, t: f64, v: f64) -> f64 {
        m * self.p.gas.gas_constant_j_kg_k * t / v
    }

    /// Chamber pressures `(pP, pN)` (Pa) at state `x`.
    #[inline]
    pub fn pressures(&self, x: &[f64; STATE_LEN]) -> (f64, f64) {
        let (vp, vn) = self.volumes(x[ix::Y]);
        (self.pressure(x[ix::M_P], x[ix::T_P], vp), self.pressure(x[ix::M_N], x[ix::T_N], vn))
    }

    /// The valve states `s` at the head of a plant state `x` (this plant's, or one that
    /// extends it, as [`tubed`]'s).
    #[inline]
    pub(crate) fn valve_states(x: &[f64]) -> [f64; 4] {
        [x[ix::VALVE], x[ix::VALVE + 1], x[ix::VALVE + 2], x[ix::VALVE + 3]]
    }

    /// The true signals at `x` with the valves' flows `(fp, fn_)`: the plain plant's, or a
    /// tube's at the valve ports ([`tubed`]).
    pub(crate) fn observation(
        &self,
        x: &[f64; STATE_LEN],
        (fp, fn_): (valves::ValveFlows, valves::ValveFlows),
    ) -> Observation {
        let (pp, pn) = self.pressures(x);
        Observation {
            position_m: x[ix::Y],
            velocity_m_s: x[ix::V],
            pressure_p_pa: pp,
            pressure_n_pa: pn,
            temperature_p_k: x[ix::T_P],
            temperature_n_k: x[ix::T_N],
            pneumatic_force_n: self.force(pp, pn),
            external_force_n: x[ix::F_MOTOR],
            valve_flow_p_kg_s: fp.net_kg_s,
            valve_flow_n_kg_s: fn_.net_kg_s,
            chamber_mass_p_kg: x[ix::M_P],
            chamber_mass_n_kg: x[ix::M_N],
            valve_mass_p_kg: x[ix::VALVE_MASS_P],
            valve_mass_n_kg: x[ix::VALVE_MASS_N],
            supply_air_kg: x[ix::SUPPLY_MASS],
            supply_pressure_pa: self.observed_supply(x),
        }
    }

    /// The supply pressure (Pa) a run records at `x`: [`Plant::supply_at`], NaN for flow
    /// sources.
    pub(crate) fn observed_supply(&self, x: &[f64]) -> f64 {
        if self.valves.supply_pressure_pa().is_none() { f64::NAN } else { self.supply_at(x) }
    }

    /// Pneumatic force `pP*AP - pN*AN - Patm*(AP - AN)` (N).
    #[inline]
    pub fn force(&self, pp: f64, pn: f64) -> f64 {
        let c = &self.p.cylinder;
        pp * c.area_p_m2 - pn * c.area_n_m2 - c.atmospheric_pressure_pa * (c.area_p_m2 - c.area_n_m2)
    }
}

impl SimPlant<STATE_LEN> for Plant {
    fn state_names(&self) -> &'static [&'static str] {
        &STATE_NAMES
    }

    fn command_kind(&self) -> CommandKind {
        self.valves.kind()
    }

    fn rest_state(&self, y: f64, [pp, pn]: [f64; 2], motion: Option<&dyn load::MotionSource>) -> [f64; STATE_LEN] {
        let (y0, v0) = match motion {
            Some(m) => {
                let (y0, v0, _) = m.motion_at(0.0);
                (y0, v0)
            }
            None => (y, 0.0),
        };
        let (vp, vn) = self.volumes(y0);
        let t = self.p.gas.wall_temperature_k;
        let r = self.p.gas.gas_constant_j_kg_k;
        let mut x = [0.0; STATE_LEN];
        x[ix::Y] = y0;
        x[ix::V] = v0;
        x[ix::M_P] = pp * vp / (r * t);
        x[ix::T_P] = t;
        x[ix::M_N] = pn * vn / (r * t);
        x[ix::T_N] = t;
        x[ix::SUPPLY_P] = self.supply_pa;
        x
    }

    fn sense(&self, x: &[f64; STATE_LEN]) -> [f64; 4] {
        let (pp, pn) = self.pressures(x);
        [x[ix::Y], x[ix::V], pp, pn]
    }

    fn dead_time_s(&self) -> f64 {
        self.valves.dead_time_s()
    }

    fn idle_command(&self) -> Command<f64> {
        self.valves.idle_command()
    }

    fn observe(&self, x: &[f64; STATE_LEN], cmd: &Command<f64>) -> Observation {
        let (pp, pn) = self.pressures(x);
        let ps = self.supply_at(x);
        let flows = self.valves.flows(&Self::valve_states(x), ps, pp, x[ix::T_P], pn, x[ix::T_N], cmd);
        self.observation(x, flows)
    }

    fn faulted(&self, supply_pa: Option<f64>, leak_m2: Option<f64>) -> Result<Self, ParamError> {
        let mut p = self.p;
        let valves = match supply_pa {
            Some(s) => self.valves.with_supply(s)?,
            None => self.valves,
        };
        if let Some(a) = leak_m2 {
            p.cylinder.leak_p_to_atmosphere_m2 = a;
        }
        Plant::new(p, valves)
    }

    fn derivatives(
        &self,
        t_s: f64,
        x: &[f64; STATE_LEN],
        cmd: &Command<f64>,
        load: LoadDrive<'_>,
        dx: &mut [f64; STATE_LEN],
    ) {
        let (pp, pn) = self.pressures(x);
        let s = Self::valve_states(x);
        let (fp, fn_) = self.valves.flows(&s, self.supply_at(x), pp, x[ix::T_P], pn, x[ix::T_N], cmd);
        let ts = self.p.gas.supply_temperature_k;
        let feed = [
            ChamberFlow { mass_flow_kg_s: fp.net_kg_s, inflow_temperature_k: ts },
            ChamberFlow { mass_flow_kg_s: fn_.net_kg_s, inflow_temperature_k: ts },
        ];
        self.rates_fed(t_s, x, cmd, load, (fp, fn_), feed, dx);
    }
}

impl Plant {
    /// `dx/dt` of the plant's own state with the valves' flows `valve` (integrated into the
    /// valve and supply masses) and the flows `feed` that reach the chambers `[P, N]`: the
    /// valves' own, or what a tube delivers ([`tubed`]).
    #[allow(clippy::too_many_arguments)]
    #[inline]
    pub(crate) fn rates_fed(
        &self,
        t_s: f64,
        x: &[f64; STATE_LEN],
        cmd: &Command<f64>,
        load: LoadDrive<'_>,
        (fp, fn_): (valves::ValveFlows, valves::ValveFlows),
        feed: [ChamberFlow; 2],
        dx: &mut [f64; STATE_LEN],
    ) {
        let c = &self.p.cylinder;
        let gas = &self.p.gas;
        let (y, v) = (x[ix::Y], x[ix::V]);
        let (vp, vn) = self.volumes(y);
        let (dvp, dvn) = (c.area_p_m2 * v, -c.area_n_m2 * v);
        let pp = self.pressure(x[ix::M_P], x[ix::T_P], vp);
        let pn = self.pressure(x[ix::M_N], x[ix::T_N], vn);
        let s = Self::valve_states(x);
        // leakage: P -> N, P -> atm, N -> atm
        let patm = c.atmospheric_pressure_pa;
        let leak = |a: f64, p1: f64, p2: f64| if a > 0.0 { self.leak.mass_flow(a, p1, p2) } else { 0.0 };
        let q_pn = leak(c.leak_between_m2, pp, pn);
        let q_pa = leak(c.leak_p_to_atmosphere_m2, pp, patm);
        let q_na = leak(c.leak_n_to_atmosphere_m2, pn, patm);
        let tw = gas.wall_temperature_k;
        let flows_p = [
            feed[0],
            ChamberFlow { mass_flow_kg_s: -q_pn, inflow_temperature_k: x[ix::T_N] },
            ChamberFlow { mass_flow_kg_s: -q_pa, inflow_temperature_k: tw },
        ];
        let flows_n = [
            feed[1],
            ChamberFlow { mass_flow_kg_s: q_pn, inflow_temperature_k: x[ix::T_P] },
            ChamberFlow { mass_flow_kg_s: -q_na, inflow_temperature_k: tw },
        ];
        let (dmp, dtp) = chamber_rates(gas, &self.p.thermal, x[ix::M_P], x[ix::T_P], vp, dvp, &flows_p);
        let (dmn, dtn) = chamber_rates(gas, &self.p.thermal, x[ix::M_N], x[ix::T_N], vn, dvn, &flows_n);
        dx[ix::M_P] = dmp;
        dx[ix::T_P] = dtp;
        dx[ix::M_N] = dmn;
        dx[ix::T_N] = dtn;
        dx[ix::VALVE_MASS_P] = fp.net_kg_s;
        dx[ix::VALVE_MASS_N] = fn_.net_kg_s;
        dx[ix::SUPPLY_MASS] = fp.from_supply_kg_s + fn_.from_supply_kg_s;
        dx[ix::SUPPLY_P] = match &self.regulator {
            Some(r) => r.pressure_rate(self.supply_pa, x[ix::SUPPLY_P], dx[ix::SUPPLY_MASS]),
            None => 0.0,
        };
        let mut ds = [0.0; 4];
        self.valves.rates(&s, cmd, &mut ds);
        dx[ix::VALVE..ix::VALVE + 4].copy_from_slice(&ds);
        // mechanics
        let fpneu = self.force(pp, pn);
        let h = c.half_stroke_m;
        let pen = if y > h {
            y - h
        } else if y < -h {
            y + h
        } else {
            0.0
        };
        let stop = if pen != 0.0 {
            let f = -c.end_stop_stiffness_n_per_m * pen - c.end_stop_damping_n_s_per_m * v;
            // contact pushes only (no sticking to the stop)
            if f * pen < 0.0 { f } else { 0.0 }
        } else {
            0.0
        };
        let (friction, bristle_rate) = self.p.friction.force_and_rate(v, x[ix::BRISTLE]);
        match (self.p.load.motor(), load) {
            (Some(m), LoadDrive::Force(command_n)) => {
                dx[ix::F_MOTOR] = m.force_rate(x[ix::F_MOTOR], command_n);
                dx[ix::Y] = v;
                dx[ix::V] = (fpneu - friction - x[ix::F_MOTOR] + stop) / c.moving_mass_kg;
                dx[ix::BRISTLE] = bristle_rate;
            }
            (_, LoadDrive::Applied(src)) => {
                let (f, rate) = src.force_at(t_s);
                dx[ix::F_MOTOR] = rate;
                dx[ix::Y] = v;
                dx[ix::V] = (fpneu - friction - f + stop) / c.moving_mass_kg;
                dx[ix::BRISTLE] = bristle_rate;
            }
            (_, LoadDrive::Motion(m)) => {
                let (_, vi, ai) = m.motion_at(t_s);
                dx[ix::F_MOTOR] = 0.0;
                dx[ix::Y] = vi;
                dx[ix::V] = ai;
                dx[ix::BRISTLE] = bristle_rate;
            }
            // a motor load driven without a force, or an imposed load without a motion, is
            // refused when the run is set up; hold still here
            (None, LoadDrive::Force(_)) => {
                dx[ix::F_MOTOR] = 0.0;
                dx[ix::Y] = 0.0;
                dx[ix::V] = 0.0;
                dx[ix::BRISTLE] = 0.0;
            }
        }
    }
}
