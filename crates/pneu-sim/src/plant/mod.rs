//! The realistic plant: a two-chamber cylinder (symmetric or single-rod) with mass and energy
//! balance, heat exchange, end stops, leakage, Stribeck friction, valves with their own
//! dynamics, and a load. Richer than any controller's model on purpose (erratum A10).
//!
//! The plant holds no time or trajectory: [`Plant::derivatives`] writes `dx/dt` into a buffer
//! the caller owns, from the state and the held [`Actuation`].

pub mod chamber;
pub mod friction;
pub mod load;
pub mod sensors;
pub mod valves;

use pneu_core::ParamError;
use pneu_core::flow::{Nozzle, NozzleParams};
use pneu_core::predictor::ValvePosition;
use serde::{Deserialize, Serialize};

use crate::check;
use chamber::{ChamberFlow, GasParams, Thermal, chamber_rates};
use friction::FrictionParams;
use load::{ImposedMotion, MotorParams};
use valves::{OnOffValve, OnOffValveParams, Servovalve, ServovalvePlantParams, ValveFlows};

/// Length of the plant state vector.
pub const STATE_LEN: usize = 14;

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
    /// for a then b; the single proportional valve's spool `x`, `x'` in the first two.
    pub const VALVE: usize = 6;
    /// Motor force (N).
    pub const F_MOTOR: usize = 10;
    /// Integral of the valve flows into P / a (kg).
    pub const VALVE_MASS_P: usize = 11;
    /// Integral of the valve flows into N / b (kg).
    pub const VALVE_MASS_N: usize = 12;
    /// Air drawn from the supply (kg).
    pub const SUPPLY_MASS: usize = 13;
}

/// Cylinder geometry, end stops and leakage (SI, pressures absolute).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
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

/// The valves driving the chambers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum ValveSet {
    /// One proportional servovalve per chamber ([Abry16]).
    Servovalves(ServovalvePlantParams),
    /// One three-position on/off valve per chamber ([Zheng16]).
    OnOff(OnOffValveParams),
    /// One 5/3 proportional valve driving both chambers in opposition ([Zheng16] PID
    /// baseline): spool `x` feeds a with `x` and b with `-x`.
    Proportional(ServovalvePlantParams),
    /// Ideal flow sources: the commanded mass flows, exactly (sanity checks).
    Ideal,
}

/// What moves the piston besides the air.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum LoadKind {
    /// A mass pushed by a force-controlled motor (positive force toward `-y`, erratum A8).
    Motor(MotorParams),
    /// The piston follows an imposed motion; the pneumatic force is what is measured.
    Imposed(ImposedMotion),
}

/// Everything the plant needs (SI).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlantParams {
    /// Geometry, end stops, leakage.
    pub cylinder: CylinderGeometry,
    /// Gas properties.
    pub gas: GasParams,
    /// Heat exchange.
    pub thermal: Thermal,
    /// Friction.
    pub friction: FrictionParams,
    /// Valves.
    pub valves: ValveSet,
    /// Load.
    pub load: LoadKind,
    /// Nozzle law of the leakage paths.
    pub leak_nozzle: NozzleParams<f64>,
}

/// The actuator command, held between controller samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Actuation {
    /// Servovalve voltages (V) for P and N.
    Servo {
        /// Chamber P valve voltage (V).
        voltage_p_v: f64,
        /// Chamber N valve voltage (V).
        voltage_n_v: f64,
    },
    /// On/off valve positions as they reach the valves (after the runner's delay line).
    OnOff {
        /// Valve of chamber a.
        a: ValvePosition,
        /// Valve of chamber b.
        b: ValvePosition,
    },
    /// The single proportional valve's voltage (V).
    Proportional {
        /// Voltage (V).
        voltage_v: f64,
    },
    /// Ideal mass flows (kg/s).
    Flows {
        /// Into P (kg/s).
        qm_p_kg_s: f64,
        /// Into N (kg/s).
        qm_n_kg_s: f64,
    },
}

#[derive(Debug, Clone, Copy)]
enum Valves {
    Servo(Servovalve),
    OnOff(OnOffValve),
    Proportional(Servovalve),
    Ideal,
}

/// The plant with its inputs held over an integration step: the [`System`] that
/// [`rk4_step`](crate::integrate::rk4_step) integrates.
#[derive(Debug, Clone, Copy)]
pub struct Driven<'a> {
    /// The plant.
    pub plant: &'a Plant,
    /// The held actuator command.
    pub actuation: Actuation,
    /// The held motor force command (N).
    pub motor_command_n: f64,
}

impl crate::integrate::System<STATE_LEN> for Driven<'_> {
    fn derivatives(&self, t_s: f64, x: &[f64; STATE_LEN], dx: &mut [f64; STATE_LEN]) {
        self.plant.derivatives(t_s, x, &self.actuation, self.motor_command_n, dx);
    }
}

/// Instantaneous outputs of the plant at a state (for sensors and records).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlantOutputs {
    /// Chamber pressures (Pa).
    pub pressure_p_pa: f64,
    /// Chamber pressures (Pa).
    pub pressure_n_pa: f64,
    /// Pneumatic force `pP*AP - pN*AN - Patm*(AP - AN)` (N).
    pub pneumatic_force_n: f64,
    /// Valve flow into P (kg/s).
    pub valve_flow_p_kg_s: f64,
    /// Valve flow into N (kg/s).
    pub valve_flow_n_kg_s: f64,
}

/// A validated plant.
#[derive(Debug, Clone, Copy)]
pub struct Plant {
    p: PlantParams,
    valves: Valves,
    leak: Nozzle<f64>,
}

impl Plant {
    /// Validates the parameters (positive areas, masses, volumes; valid valves).
    pub fn new(p: PlantParams) -> Result<Self, ParamError> {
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
        check::greater("heat_capacity_ratio", p.gas.heat_capacity_ratio, 1.0)?;
        check::positive("supply_temperature_k", p.gas.supply_temperature_k)?;
        check::positive("wall_temperature_k", p.gas.wall_temperature_k)?;
        if let Thermal::Convective { heat_transfer_w_k } = p.thermal {
            check::non_negative("heat_transfer_w_k", heat_transfer_w_k)?;
        }
        check::non_negative("viscous_n_s_per_m", p.friction.viscous_n_s_per_m)?;
        check::non_negative("coulomb_n", p.friction.coulomb_n)?;
        check::non_negative("static_n", p.friction.static_n)?;
        check::positive("stribeck_velocity_m_s", p.friction.stribeck_velocity_m_s)?;
        check::positive("smoothing_velocity_m_s", p.friction.smoothing_velocity_m_s)?;
        let valves = match p.valves {
            ValveSet::Servovalves(v) => Valves::Servo(Servovalve::new(v)?),
            ValveSet::OnOff(v) => Valves::OnOff(OnOffValve::new(v)?),
            ValveSet::Proportional(v) => Valves::Proportional(Servovalve::new(v)?),
            ValveSet::Ideal => Valves::Ideal,
        };
        match p.load {
            LoadKind::Motor(m) => {
                check::positive("time_constant_s", m.time_constant_s)?;
                check::positive("max_force_n", m.max_force_n)?;
            }
            LoadKind::Imposed(m) => {
                check::non_negative("amplitude_m", m.amplitude_m)?;
                check::positive("frequency_hz", m.frequency_hz)?;
                if m.centre_m.abs() + m.amplitude_m >= c.half_stroke_m {
                    return Err(ParamError::TooLarge {
                        field: "amplitude_m",
                        value: m.centre_m.abs() + m.amplitude_m,
                        bound: c.half_stroke_m,
                        inclusive: false,
                        rule: "imposed motion inside the stroke",
                    });
                }
            }
        }
        Ok(Plant { p, valves, leak: Nozzle::new(p.leak_nozzle)? })
    }

    /// The parameters.
    pub fn params(&self) -> &PlantParams {
        &self.p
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

    /// A state at rest at `y` with both chambers at pressures `(pp, pn)` and the wall
    /// temperature, valves closed or centred, the motor force `f_motor`.
    pub fn rest_state(&self, y: f64, pp: f64, pn: f64, f_motor: f64) -> [f64; STATE_LEN] {
        let (vp, vn) = self.volumes(y);
        let t = self.p.gas.wall_temperature_k;
        let r = self.p.gas.gas_constant_j_kg_k;
        let mut x = [0.0; STATE_LEN];
        x[ix::Y] = y;
        x[ix::M_P] = pp * vp / (r * t);
        x[ix::T_P] = t;
        x[ix::M_N] = pn * vn / (r * t);
        x[ix::T_N] = t;
        x[ix::F_MOTOR] = f_motor;
        if let (LoadKind::Imposed(m), _) = (self.p.load, ()) {
            let (y0, v0, _) = m.sample(0.0);
            x[ix::Y] = y0;
            x[ix::V] = v0;
            let (vp, vn) = self.volumes(y0);
            x[ix::M_P] = pp * vp / (r * t);
            x[ix::M_N] = pn * vn / (r * t);
        }
        x
    }

    fn valve_flows(&self, x: &[f64; STATE_LEN], pp: f64, pn: f64, act: &Actuation) -> (ValveFlows, ValveFlows) {
        let (tp, tn) = (x[ix::T_P], x[ix::T_N]);
        let s = &x[ix::VALVE..ix::VALVE + 4];
        match (&self.valves, act) {
            (Valves::Servo(v), _) => (v.flows(pp, tp, s[0]), v.flows(pn, tn, s[2])),
            (Valves::OnOff(v), _) => (v.flows(pp, tp, s[0], s[1]), v.flows(pn, tn, s[2], s[3])),
            (Valves::Proportional(v), _) => (v.flows(pp, tp, s[0]), v.flows(pn, tn, -s[0])),
            (Valves::Ideal, Actuation::Flows { qm_p_kg_s, qm_n_kg_s }) => (
                ValveFlows { net_kg_s: *qm_p_kg_s, from_supply_kg_s: qm_p_kg_s.max(0.0) },
                ValveFlows { net_kg_s: *qm_n_kg_s, from_supply_kg_s: qm_n_kg_s.max(0.0) },
            ),
            (Valves::Ideal, _) => (ValveFlows::default(), ValveFlows::default()),
        }
    }

    /// Chamber pressures `(pP, pN)` (Pa) at state `x`.
    #[inline]
    pub fn pressures(&self, x: &[f64; STATE_LEN]) -> (f64, f64) {
        let (vp, vn) = self.volumes(x[ix::Y]);
        (self.pressure(x[ix::M_P], x[ix::T_P], vp), self.pressure(x[ix::M_N], x[ix::T_N], vn))
    }

    /// Pressures, force and valve flows at state `x` under `act`.
    pub fn outputs(&self, x: &[f64; STATE_LEN], act: &Actuation) -> PlantOutputs {
        let (vp, vn) = self.volumes(x[ix::Y]);
        let pp = self.pressure(x[ix::M_P], x[ix::T_P], vp);
        let pn = self.pressure(x[ix::M_N], x[ix::T_N], vn);
        let (fp, fn_) = self.valve_flows(x, pp, pn, act);
        let c = &self.p.cylinder;
        PlantOutputs {
            pressure_p_pa: pp,
            pressure_n_pa: pn,
            pneumatic_force_n: pp * c.area_p_m2
                - pn * c.area_n_m2
                - c.atmospheric_pressure_pa * (c.area_p_m2 - c.area_n_m2),
            valve_flow_p_kg_s: fp.net_kg_s,
            valve_flow_n_kg_s: fn_.net_kg_s,
        }
    }

    /// `dx/dt` at time `t_s`, state `x`, actuation `act` and motor command `motor_command_n`.
    pub fn derivatives(
        &self,
        t_s: f64,
        x: &[f64; STATE_LEN],
        act: &Actuation,
        motor_command_n: f64,
        dx: &mut [f64; STATE_LEN],
    ) {
        let c = &self.p.cylinder;
        let gas = &self.p.gas;
        let (y, v) = (x[ix::Y], x[ix::V]);
        let (vp, vn) = self.volumes(y);
        let (dvp, dvn) = (c.area_p_m2 * v, -c.area_n_m2 * v);
        let pp = self.pressure(x[ix::M_P], x[ix::T_P], vp);
        let pn = self.pressure(x[ix::M_N], x[ix::T_N], vn);
        let (fp, fn_) = self.valve_flows(x, pp, pn, act);
        // leakage: P -> N, P -> atm, N -> atm
        let patm = c.atmospheric_pressure_pa;
        let leak = |a: f64, p1: f64, p2: f64| if a > 0.0 { self.leak.mass_flow(a, p1, p2) } else { 0.0 };
        let q_pn = leak(c.leak_between_m2, pp, pn);
        let q_pa = leak(c.leak_p_to_atmosphere_m2, pp, patm);
        let q_na = leak(c.leak_n_to_atmosphere_m2, pn, patm);
        let ts = gas.supply_temperature_k;
        let tw = gas.wall_temperature_k;
        let flows_p = [
            ChamberFlow { mass_flow_kg_s: fp.net_kg_s, inflow_temperature_k: ts },
            ChamberFlow { mass_flow_kg_s: -q_pn, inflow_temperature_k: x[ix::T_N] },
            ChamberFlow { mass_flow_kg_s: -q_pa, inflow_temperature_k: tw },
        ];
        let flows_n = [
            ChamberFlow { mass_flow_kg_s: fn_.net_kg_s, inflow_temperature_k: ts },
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
        // valves
        let s = [x[ix::VALVE], x[ix::VALVE + 1], x[ix::VALVE + 2], x[ix::VALVE + 3]];
        let mut ds = [0.0; 4];
        match (&self.valves, act) {
            (Valves::Servo(sv), Actuation::Servo { voltage_p_v, voltage_n_v }) => {
                ds = [
                    s[1],
                    sv.spool_acceleration(s[0], s[1], *voltage_p_v),
                    s[3],
                    sv.spool_acceleration(s[2], s[3], *voltage_n_v),
                ];
            }
            (Valves::OnOff(ov), Actuation::OnOff { a, b }) => {
                let (sa, ea) = ov.opening_rates(s[0], s[1], *a);
                let (sb, eb) = ov.opening_rates(s[2], s[3], *b);
                ds = [sa, ea, sb, eb];
            }
            (Valves::Proportional(sv), Actuation::Proportional { voltage_v }) => {
                ds[0] = s[1];
                ds[1] = sv.spool_acceleration(s[0], s[1], *voltage_v);
            }
            _ => {}
        }
        dx[ix::VALVE..ix::VALVE + 4].copy_from_slice(&ds);
        // mechanics
        let fpneu = pp * c.area_p_m2 - pn * c.area_n_m2 - patm * (c.area_p_m2 - c.area_n_m2);
        match self.p.load {
            LoadKind::Motor(m) => {
                dx[ix::F_MOTOR] = m.force_rate(x[ix::F_MOTOR], motor_command_n);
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
                dx[ix::Y] = v;
                dx[ix::V] = (fpneu - self.p.friction.force(v) - x[ix::F_MOTOR] + stop) / c.moving_mass_kg;
            }
            LoadKind::Imposed(m) => {
                let (_, vi, ai) = m.sample(t_s);
                dx[ix::F_MOTOR] = 0.0;
                dx[ix::Y] = vi;
                dx[ix::V] = ai;
            }
        }
    }
}
