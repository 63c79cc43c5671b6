//! The multirate loop: the plant integrated by RK4 at its own step, the controller sampled at
//! its period with its commands held in between, sensors in front of it, a trace recorded at
//! every controller sample.

use std::collections::VecDeque;
use std::fmt;

use pneu_core::ParamError;
use pneu_core::control::{
    Backstepping, BacksteppingOutput, Measurement, PidSpring, PredictiveController, Reference, ServoController,
    SpringCommand, SwitchEvent,
};
use pneu_core::predictor::ValvePosition;
use pneu_core::transform::ChamberFlows;
use pneu_core::{Cylinder, CylinderParams};

use crate::bench::{Abry16Bench, Abry16Plant, TableSource, Zheng16Bench, Zheng16Controller};
use crate::characterise::characterise;
use crate::integrate::{System, rk4_step};
use crate::model_plant::{MODEL_STATE_LEN, ModelPlant};
use crate::plant::load::MotorParams;
use crate::plant::sensors::Sensors;
use crate::plant::{Actuation, Driven, LoadKind, Plant, STATE_LEN, ValveSet, ix};
use crate::record::trace::{Signal, Trace};
use crate::scenario::{Abry16Scenario, Chamber, FaultKind, SensorSignal, Zheng16Scenario};

/// A failed run, with the simulated time of the failure.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum SimError {
    /// A bench or scenario parameter is invalid.
    Param(ParamError),
    /// The bench and the scenario do not fit together.
    Mismatch(&'static str),
    /// The plant state became non-finite at `time_s`.
    NonFinite {
        /// Simulated time (s).
        time_s: f64,
        /// Which state.
        state: &'static str,
    },
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimError::Param(e) => write!(f, "invalid parameter: {e}"),
            SimError::Mismatch(m) => write!(f, "bench and scenario mismatch: {m}"),
            SimError::NonFinite { time_s, state } => {
                write!(f, "plant state {state} became non-finite at t = {time_s} s")
            }
        }
    }
}

impl std::error::Error for SimError {}

impl From<ParamError> for SimError {
    fn from(e: ParamError) -> Self {
        SimError::Param(e)
    }
}

struct HeldModel<'a> {
    plant: &'a ModelPlant,
    q: ChamberFlows<f64>,
    motor_n: f64,
}

impl System<MODEL_STATE_LEN> for HeldModel<'_> {
    fn derivatives(&self, _t: f64, x: &[f64; MODEL_STATE_LEN], dx: &mut [f64; MODEL_STATE_LEN]) {
        self.plant.derivatives(x, self.q, self.motor_n, dx);
    }
}

const STATE_NAMES: [&str; STATE_LEN] = [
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
];

fn check_finite<const N: usize>(x: &[f64; N], names: &[&'static str], t: f64) -> Result<(), SimError> {
    match x.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(SimError::NonFinite { time_s: t, state: names.get(i).copied().unwrap_or("state") }),
        None => Ok(()),
    }
}

fn steps_per_sample(ts: f64, h: f64) -> Result<usize, SimError> {
    crate::check::positive("plant_step_s", h)?;
    let n = (ts / h).round().max(1.0);
    if ((n * h - ts) / ts).abs() > 1e-9 {
        return Err(SimError::Mismatch("the controller period must be a whole number of plant steps"));
    }
    Ok(n as usize)
}

/// Signals recorded by [`run_abry16`].
pub const ABRY16_SIGNALS: &[Signal] = &[
    Signal { name: "position_m", group: "state" },
    Signal { name: "velocity_m_s", group: "state" },
    Signal { name: "pressure_p_pa", group: "state" },
    Signal { name: "pressure_n_pa", group: "state" },
    Signal { name: "temperature_p_k", group: "state" },
    Signal { name: "temperature_n_k", group: "state" },
    Signal { name: "pneumatic_force_n", group: "state" },
    Signal { name: "external_force_n", group: "state" },
    Signal { name: "meas_position_m", group: "measurement" },
    Signal { name: "meas_velocity_m_s", group: "measurement" },
    Signal { name: "meas_pressure_p_pa", group: "measurement" },
    Signal { name: "meas_pressure_n_pa", group: "measurement" },
    Signal { name: "ref_position_m", group: "reference" },
    Signal { name: "ref_stiffness_n_per_m", group: "reference" },
    Signal { name: "kcl_n_per_m", group: "reference" },
    Signal { name: "bcl_n_s_per_m", group: "reference" },
    Signal { name: "voltage_p_v", group: "command" },
    Signal { name: "voltage_n_v", group: "command" },
    Signal { name: "qm_p_kg_s", group: "command" },
    Signal { name: "qm_n_kg_s", group: "command" },
    Signal { name: "qm_a_kg_s", group: "controller" },
    Signal { name: "qm_t_kg_s", group: "controller" },
    Signal { name: "z1_m", group: "controller" },
    Signal { name: "z2_m_s", group: "controller" },
    Signal { name: "z3_n", group: "controller" },
    Signal { name: "z3i_n_s", group: "controller" },
    Signal { name: "z4_n_per_m", group: "controller" },
    Signal { name: "fd_n", group: "controller" },
    Signal { name: "fpneu_n", group: "controller" },
    Signal { name: "kpneu_n_per_m", group: "controller" },
    Signal { name: "fext_hat_n", group: "controller" },
    Signal { name: "fault_bits", group: "controller" },
    Signal { name: "valve_flow_p_kg_s", group: "valves" },
    Signal { name: "valve_flow_n_kg_s", group: "valves" },
    Signal { name: "chamber_mass_p_kg", group: "air" },
    Signal { name: "chamber_mass_n_kg", group: "air" },
    Signal { name: "valve_mass_p_kg", group: "air" },
    Signal { name: "valve_mass_n_kg", group: "air" },
    Signal { name: "supply_air_kg", group: "air" },
];

enum Abry16Loop {
    Realistic { plant: Plant, ctl: ServoController<f64, Vec<f64>>, x: [f64; STATE_LEN] },
    Model { plant: ModelPlant, ctl: Backstepping<f64>, x: [f64; MODEL_STATE_LEN], rt: f64 },
}

/// Runs an [Abry16] test on a bench. The trace has one row per controller sample.
pub fn run_abry16(bench: &Abry16Bench, sc: &Abry16Scenario) -> Result<Trace, SimError> {
    run_abry16_every(bench, sc, 1)
}

/// As [`run_abry16`], recording only every `record_every`-th sample (long soak runs).
pub fn run_abry16_every(bench: &Abry16Bench, sc: &Abry16Scenario, record_every: usize) -> Result<Trace, SimError> {
    let record_every = record_every.max(1);
    let law = Backstepping::new(bench.controller)?;
    let ts = law.sample_period_s();
    let n_sub = steps_per_sample(ts, bench.plant_step_s)?;
    let h = ts / n_sub as f64;
    crate::check::positive("duration_s", sc.duration_s)?;
    let [p0, n0] = bench.initial_pressure_pa;
    let base_params = match bench.plant {
        Abry16Plant::Realistic(pp) => Some(pp),
        Abry16Plant::ControllerModel => None,
    };
    let mut plant_key: (Option<u64>, Option<u64>) = (None, None);
    let mut lp = match bench.plant {
        Abry16Plant::Realistic(pp) => {
            let plant = Plant::new(pp)?;
            let table = match (bench.table, &pp.valves) {
                (TableSource::Characterised, ValveSet::Servovalves(v)) => {
                    characterise(&crate::plant::valves::Servovalve::new(*v)?)?
                }
                (TableSource::Default, ValveSet::Servovalves(_)) => {
                    pneu_core::flow::default_table::<f64>().to_owned_table()
                }
                _ => return Err(SimError::Mismatch("an [Abry16] realistic bench needs servovalves")),
            };
            if !matches!(pp.load, LoadKind::Motor(_)) {
                return Err(SimError::Mismatch("an [Abry16] bench needs the motor load"));
            }
            let x = plant.rest_state(0.0, p0, n0, 0.0);
            Abry16Loop::Realistic { plant, ctl: ServoController::new(law, table), x }
        }
        Abry16Plant::ControllerModel => {
            let cylinder: Cylinder<f64> = Cylinder::new(bench.controller.cylinder)?;
            let c: &CylinderParams<f64> = cylinder.params();
            let rt = c.gas_constant_j_kg_k * c.temperature_k;
            let plant = ModelPlant { cylinder, motor: MotorParams::default() };
            Abry16Loop::Model { plant, ctl: law, x: [0.0, 0.0, p0, n0, 0.0, 0.0, 0.0], rt }
        }
    };
    let mut sensors = Sensors::new(bench.sensors);
    let n = (sc.duration_s / ts).round() as usize;
    let mut trace = Trace::new(ABRY16_SIGNALS, n / record_every + 1);
    let mut next_tuning = 0;
    let mut row = [0.0; ABRY16_ROW];
    for k in 0..n {
        let t = k as f64 * ts;
        // real-time retuning
        while next_tuning < sc.tuning.len() && sc.tuning[next_tuning].time_s <= t + 0.5 * ts {
            let s = sc.tuning[next_tuning];
            let law = match &mut lp {
                Abry16Loop::Realistic { ctl, .. } => ctl.law_mut(),
                Abry16Loop::Model { ctl, .. } => ctl,
            };
            match s.bcl_n_s_per_m {
                Some(b) => law.set_tuning(s.kcl_n_per_m, b)?,
                None => law.set_tuning_min_damping(s.kcl_n_per_m)?,
            }
            next_tuning += 1;
        }
        let (yd, vd, ad, jd) = sc.position_at(t);
        let (kd, dkd) = sc.stiffness_at(t);
        let r = Reference {
            position_m: yd,
            velocity_m_s: vd,
            acceleration_m_s2: ad,
            jerk_m_s3: jd,
            stiffness_n_per_m: kd,
            stiffness_rate_n_per_m_s: dkd,
        };
        let mut motor = sc.force_at(t);
        // the active faults, without allocating in the loop
        let active = || sc.faults.iter().filter(move |f| f.active(t)).map(|f| f.kind);
        for f in active() {
            if let FaultKind::MotorForce { force_n } = f {
                motor = force_n;
            }
        }
        match &mut lp {
            Abry16Loop::Realistic { plant, ctl, x } => {
                // faults that change the plant: rebuild it when the set changes
                let supply = active().find_map(|f| match f {
                    FaultKind::SupplyPressure { pressure_pa } => Some(pressure_pa),
                    _ => None,
                });
                let leak = active().find_map(|f| match f {
                    FaultKind::Leak { area_m2 } => Some(area_m2),
                    _ => None,
                });
                let key = (supply.map(f64::to_bits), leak.map(f64::to_bits));
                if key != plant_key {
                    if let Some(mut pp) = base_params {
                        if let (Some(s), ValveSet::Servovalves(v)) = (supply, &mut pp.valves) {
                            v.model.supply_pressure_pa = s;
                        }
                        if let Some(a) = leak {
                            pp.cylinder.leak_p_to_atmosphere_m2 = a;
                        }
                        *plant = Plant::new(pp)?;
                    }
                    plant_key = key;
                }
                let (pp, pn) = plant.pressures(x);
                let rd = sensors.sample(x[ix::Y], x[ix::V], pp, pn, ts);
                let mut m = Measurement {
                    position_m: rd.position_m,
                    velocity_m_s: rd.velocity_m_s,
                    pressure_p_pa: rd.pressure_p_pa,
                    pressure_n_pa: rd.pressure_n_pa,
                };
                for f in active() {
                    if let FaultKind::SensorNan { signal } = f {
                        match signal {
                            SensorSignal::Position => m.position_m = f64::NAN,
                            SensorSignal::Velocity => m.velocity_m_s = f64::NAN,
                            SensorSignal::PressureP => m.pressure_p_pa = f64::NAN,
                            SensorSignal::PressureN => m.pressure_n_pa = f64::NAN,
                        }
                    }
                }
                let out = ctl.step(&m, &r);
                let (mut up, mut un) = (out.voltage_p_v, out.voltage_n_v);
                for f in active() {
                    if let FaultKind::ValveStuck { chamber, voltage_v } = f {
                        match chamber {
                            Chamber::P => up = voltage_v,
                            Chamber::N => un = voltage_v,
                        }
                    }
                }
                let act = Actuation::Servo { voltage_p_v: up, voltage_n_v: un };
                let o = plant.outputs(x, &act);
                let tun = *ctl.law().tuning();
                fill_abry16_row(
                    &mut row,
                    x,
                    o.pressure_p_pa,
                    o.pressure_n_pa,
                    o.pneumatic_force_n,
                    &m,
                    &r,
                    (tun.kcl_n_per_m(), tun.bcl_n_s_per_m()),
                    (out.voltage_p_v, out.voltage_n_v),
                    &out.law,
                    (o.valve_flow_p_kg_s, o.valve_flow_n_kg_s),
                );
                if k % record_every == 0 {
                    trace.push(t, &row);
                }
                let sys = Driven { plant, actuation: act, motor_command_n: motor };
                for j in 0..n_sub {
                    rk4_step(&sys, t + j as f64 * h, x, h);
                }
                check_finite(x, &STATE_NAMES, t + ts)?;
            }
            Abry16Loop::Model { plant, ctl, x, rt } => {
                let rd = sensors.sample(x[0], x[1], x[2], x[3], ts);
                let m = Measurement {
                    position_m: rd.position_m,
                    velocity_m_s: rd.velocity_m_s,
                    pressure_p_pa: rd.pressure_p_pa,
                    pressure_n_pa: rd.pressure_n_pa,
                };
                let out = ctl.step(&m, &r);
                let c = plant.cylinder;
                let (vp, vn) = c.volumes(x[0]);
                let mut full = [0.0; STATE_LEN];
                full[ix::Y] = x[0];
                full[ix::V] = x[1];
                full[ix::M_P] = x[2] * vp / *rt;
                full[ix::T_P] = c.params().temperature_k;
                full[ix::M_N] = x[3] * vn / *rt;
                full[ix::T_N] = c.params().temperature_k;
                full[ix::F_MOTOR] = x[4];
                full[ix::VALVE_MASS_P] = x[5];
                full[ix::VALVE_MASS_N] = x[6];
                let tun = *ctl.tuning();
                fill_abry16_row(
                    &mut row,
                    &full,
                    x[2],
                    x[3],
                    c.force(x[2], x[3]),
                    &m,
                    &r,
                    (tun.kcl_n_per_m(), tun.bcl_n_s_per_m()),
                    (f64::NAN, f64::NAN),
                    &out,
                    (out.flows.qm_p_kg_s, out.flows.qm_n_kg_s),
                );
                if k % record_every == 0 {
                    trace.push(t, &row);
                }
                let sys = HeldModel { plant, q: out.flows, motor_n: motor };
                for j in 0..n_sub {
                    rk4_step(&sys, t + j as f64 * h, x, h);
                }
                check_finite(
                    x,
                    &[
                        "position_m",
                        "velocity_m_s",
                        "pressure_p_pa",
                        "pressure_n_pa",
                        "motor_force_n",
                        "valve_mass_p_kg",
                        "valve_mass_n_kg",
                    ],
                    t + ts,
                )?;
            }
        }
    }
    Ok(trace)
}

/// Columns of an [Abry16] row: 18 before the controller terms, 13 terms, 7 after.
const ABRY16_ROW: usize = 18 + 14 + 7;

#[allow(clippy::too_many_arguments)]
fn fill_abry16_row(
    row: &mut [f64; ABRY16_ROW],
    x: &[f64; STATE_LEN],
    pp: f64,
    pn: f64,
    fpneu: f64,
    m: &Measurement<f64>,
    r: &Reference<f64>,
    (kcl, bcl): (f64, f64),
    (up, un): (f64, f64),
    o: &BacksteppingOutput<f64>,
    (qp, qn): (f64, f64),
) {
    let head = [
        x[ix::Y],
        x[ix::V],
        pp,
        pn,
        x[ix::T_P],
        x[ix::T_N],
        fpneu,
        x[ix::F_MOTOR],
        m.position_m,
        m.velocity_m_s,
        m.pressure_p_pa,
        m.pressure_n_pa,
        r.position_m,
        r.stiffness_n_per_m,
        kcl,
        bcl,
        up,
        un,
    ];
    let tail = [qp, qn, x[ix::M_P], x[ix::M_N], x[ix::VALVE_MASS_P], x[ix::VALVE_MASS_N], x[ix::SUPPLY_MASS]];
    row[..18].copy_from_slice(&head);
    row[18..32].copy_from_slice(&o.terms());
    row[32..].copy_from_slice(&tail);
}

/// Signals recorded by [`run_zheng16`].
pub const ZHENG16_SIGNALS: &[Signal] = &[
    Signal { name: "position_m", group: "state" },
    Signal { name: "velocity_m_s", group: "state" },
    Signal { name: "pressure_a_pa", group: "state" },
    Signal { name: "pressure_b_pa", group: "state" },
    Signal { name: "temperature_a_k", group: "state" },
    Signal { name: "temperature_b_k", group: "state" },
    Signal { name: "force_n", group: "state" },
    Signal { name: "desired_force_n", group: "reference" },
    Signal { name: "stiffness_n_per_m", group: "reference" },
    Signal { name: "equilibrium_m", group: "reference" },
    Signal { name: "valve_a", group: "command" },
    Signal { name: "valve_b", group: "command" },
    Signal { name: "valve_command", group: "command" },
    Signal { name: "event_a", group: "controller" },
    Signal { name: "event_b", group: "controller" },
    Signal { name: "target_mass_a_kg", group: "controller" },
    Signal { name: "target_mass_b_kg", group: "controller" },
    Signal { name: "fault_bits", group: "controller" },
    Signal { name: "chamber_mass_a_kg", group: "air" },
    Signal { name: "chamber_mass_b_kg", group: "air" },
    Signal { name: "valve_mass_a_kg", group: "air" },
    Signal { name: "valve_mass_b_kg", group: "air" },
    Signal { name: "supply_air_kg", group: "air" },
];

fn event_code(e: SwitchEvent) -> f64 {
    match e {
        SwitchEvent::None => 0.0,
        SwitchEvent::Opened => 1.0,
        SwitchEvent::Closed => 2.0,
        SwitchEvent::Aborted => 3.0,
    }
}

enum Zheng16Ctl {
    Predictive(PredictiveController<f64>, VecDeque<(ValvePosition, ValvePosition)>),
    Pid(PidSpring<f64>),
}

/// Runs a [Zheng16] experiment on a bench. One row per controller sample.
pub fn run_zheng16(bench: &Zheng16Bench, sc: &Zheng16Scenario) -> Result<Trace, SimError> {
    let plant = Plant::new(bench.plant)?;
    if !matches!(bench.plant.load, LoadKind::Imposed(_)) {
        return Err(SimError::Mismatch("a [Zheng16] bench needs an imposed motion"));
    }
    crate::check::positive("duration_s", sc.duration_s)?;
    let (mut ctl, ts) = match (bench.controller, &bench.plant.valves) {
        (Zheng16Controller::Predictive(p), ValveSet::OnOff(v)) => {
            let c = PredictiveController::new(p)?;
            let delay = (v.delay_s / p.control_period_s).round() as usize;
            {
                // the valves' dead time as a delay line, sized once (no allocation per sample)
                let mut line = VecDeque::with_capacity(delay + 1);
                line.extend(std::iter::repeat_n((ValvePosition::Closed, ValvePosition::Closed), delay));
                (Zheng16Ctl::Predictive(c, line), p.control_period_s)
            }
        }
        (Zheng16Controller::Pid(p), ValveSet::Proportional(_)) => {
            (Zheng16Ctl::Pid(PidSpring::new(p)?), p.pid.sample_period_s)
        }
        _ => return Err(SimError::Mismatch("predictive control needs on/off valves, PID a proportional valve")),
    };
    let n_sub = steps_per_sample(ts, bench.plant_step_s)?;
    let h = ts / n_sub as f64;
    let patm = bench.plant.cylinder.atmospheric_pressure_pa;
    let mut x = plant.rest_state(0.0, patm, patm, 0.0);
    let mut sensors = Sensors::new(bench.sensors);
    let n = (sc.duration_s / ts).round() as usize;
    let mut trace = Trace::new(ZHENG16_SIGNALS, n);
    for k in 0..n {
        let t = k as f64 * ts;
        let (pp, pn) = plant.pressures(&x);
        let rd = sensors.sample(x[ix::Y], x[ix::V], pp, pn, ts);
        let m = Measurement {
            position_m: rd.position_m,
            velocity_m_s: rd.velocity_m_s,
            pressure_p_pa: rd.pressure_p_pa,
            pressure_n_pa: rd.pressure_n_pa,
        };
        let cmd = sc.command_at(t);
        let (act, va, vb, u, ea, eb, tgt, fault) = match &mut ctl {
            Zheng16Ctl::Predictive(c, fifo) => {
                let (out, tgt) = match cmd {
                    Some(cs) => {
                        let out = c.update(
                            &m,
                            &SpringCommand { stiffness_n_per_m: cs.stiffness_n_per_m, equilibrium_m: cs.equilibrium_m },
                        );
                        (out, c.target())
                    }
                    None => (Default::default(), Default::default()),
                };
                fifo.push_back((out.a.valve, out.b.valve));
                let (a, b) = fifo.pop_front().unwrap_or((out.a.valve, out.b.valve));
                (
                    Actuation::OnOff { a, b },
                    out.a.valve,
                    out.b.valve,
                    f64::NAN,
                    out.a.event,
                    out.b.event,
                    tgt,
                    out.fault,
                )
            }
            Zheng16Ctl::Pid(c) => {
                let out = match cmd {
                    Some(cs) => c.step(
                        &m,
                        &SpringCommand { stiffness_n_per_m: cs.stiffness_n_per_m, equilibrium_m: cs.equilibrium_m },
                    ),
                    None => pneu_core::control::PidSpringOutput { voltage_v: 5.0, ..Default::default() },
                };
                (
                    Actuation::Proportional { voltage_v: out.voltage_v },
                    ValvePosition::Closed,
                    ValvePosition::Closed,
                    out.command,
                    SwitchEvent::None,
                    SwitchEvent::None,
                    Default::default(),
                    out.fault,
                )
            }
        };
        let o = plant.outputs(&x, &act);
        let (kk, xe) = cmd.map_or((0.0, 0.0), |c| (c.stiffness_n_per_m, c.equilibrium_m));
        let row = [
            x[ix::Y],
            x[ix::V],
            o.pressure_p_pa,
            o.pressure_n_pa,
            x[ix::T_P],
            x[ix::T_N],
            o.pneumatic_force_n,
            -kk * (x[ix::Y] - xe),
            kk,
            xe,
            f64::from(va.code()),
            f64::from(vb.code()),
            u,
            event_code(ea),
            event_code(eb),
            tgt.mass_a_kg,
            tgt.mass_b_kg,
            f64::from(fault.bits()),
            x[ix::M_P],
            x[ix::M_N],
            x[ix::VALVE_MASS_P],
            x[ix::VALVE_MASS_N],
            x[ix::SUPPLY_MASS],
        ];
        trace.push(t, &row);
        let sys = Driven { plant: &plant, actuation: act, motor_command_n: 0.0 };
        for j in 0..n_sub {
            rk4_step(&sys, t + j as f64 * h, &mut x, h);
        }
        check_finite(&x, &STATE_NAMES, t + ts)?;
    }
    Ok(trace)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn abry16_row_layout_matches_the_signals() {
        assert_eq!(ABRY16_SIGNALS.len(), ABRY16_ROW);
        let names: Vec<&str> = ABRY16_SIGNALS[18..32].iter().map(|s| s.name).collect();
        assert_eq!(names, BacksteppingOutput::<f64>::TERM_NAMES);
        assert_eq!(ABRY16_SIGNALS[16].name, "voltage_p_v");
        assert_eq!(ABRY16_SIGNALS[32].name, "valve_flow_p_kg_s");
    }
}
