//! The workloads the firmware runs, in `f32`, exactly as the host runs them to produce the
//! expected digests: the same source, the same `libm`, IEEE `f32` on both sides, so the
//! digests must match bit for bit.
//!
//! - [`abry16_closed_loop`]: the \[Abry16\] backstepping controller with the flow-table inverse,
//!   on the paper's cylinder or on a single-rod one ([`single_rod_params`]),
//!   in closed loop with a small on-target plant (the controller's model (1)-(5), flows from
//!   the same table's forward map, RK4 at 4 substeps per 2 ms sample).
//! - [`abry16_single_valve_loop`]: the same loop with the law on one 5/3 valve.
//! - [`zheng16_replay`]: the \[Zheng16\] predictive valve controller on a recorded measurement
//!   sequence (generated on the host by pneu-sim).
#![no_std]

use pneu_core::Cylinder;
use pneu_core::control::{
    Backstepping, BacksteppingParams, Measurement, PredictiveController, PredictiveParams, Reference, ServoController,
    SingleValveController, SpringCommand,
};
use pneu_core::flow::FlowTable;
use pneu_core::predictor::ValvePosition;
use pneu_core::transform::ChamberFlows;

/// FNV-1a over the bits of every output.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Digest(pub u64);

impl Digest {
    /// The FNV-1a offset basis.
    pub const fn new() -> Self {
        Digest(0xcbf2_9ce4_8422_2325)
    }
    /// Mixes 32 bits.
    pub fn push(&mut self, v: u32) {
        for b in v.to_le_bytes() {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    /// Mixes an `f32` by its bits.
    pub fn push_f32(&mut self, x: f32) {
        self.push(x.to_bits());
    }
}

impl Default for Digest {
    fn default() -> Self {
        Self::new()
    }
}

/// Samples of the \[Abry16\] closed loop.
pub const ABRY16_SAMPLES: usize = 2500;

/// The reference of the closed loop at sample `k`: 3 mm steps every second, a 2e5 -> 4e5 N/m
/// stiffness ramp, Kcl changes handled by the caller.
fn reference(k: usize) -> Reference<f32> {
    let t = k as f32 * 0.002;
    let yd = if (k / 500) % 2 == 1 { 0.003 } else { -0.002 };
    let kd = 2e5 + 2e5 * (t / 5.0).min(1.0);
    Reference {
        position_m: yd,
        stiffness_n_per_m: kd,
        stiffness_rate_n_per_m_s: if t < 5.0 { 4e4 } else { 0.0 },
        ..Reference::default()
    }
}

/// The \[Abry16\] law's parameters on a single-rod cylinder: the paper's 100 mm bore with its
/// 28 mm rod on one side only (areas 7854 / 7238 mm²), dead volumes 20 and 30 cm³.
pub fn single_rod_params() -> BacksteppingParams<f32> {
    BacksteppingParams { cylinder: pneu_core::CylinderParams::single_rod_example(), ..BacksteppingParams::default() }
}

/// Runs the \[Abry16\] closed loop of the law built from `params` (the paper's
/// `BacksteppingParams::default()`, or [`single_rod_params`]: the plant is the law's own
/// cylinder model); `on_step(k, &servo, &m, &r)` is called before each sample (used by the
/// firmware to time and measure the controller). Returns the digest of every voltage and flow
/// command.
pub fn abry16_closed_loop<S: AsRef<[f32]>>(
    params: BacksteppingParams<f32>,
    table: FlowTable<f32, S>,
    mut on_step: impl FnMut(
        &mut ServoController<f32, S>,
        &Measurement<f32>,
        &Reference<f32>,
    ) -> pneu_core::control::ServoOutput<f32>,
) -> Digest {
    let law = match Backstepping::new(params) {
        Ok(l) => l,
        Err(_) => return Digest(0),
    };
    let mut servo = ServoController::new(law, table);
    let step = |s: &mut ServoController<f32, S>, k: usize, m: &Measurement<f32>, r: &Reference<f32>, d: &mut Digest| {
        if k == 1250 {
            let _ = s.law_mut().set_tuning_min_damping(1e6);
        }
        let out = on_step(s, m, r);
        d.push_f32(out.voltage_p_v);
        d.push_f32(out.voltage_n_v);
        d.push_f32(out.law.flows.qm_p_kg_s);
        d.push_f32(out.law.flows.qm_n_kg_s);
        d.push(out.law.fault.bits() as u32);
        // each valve passes the table's flow at its voltage
        (out.voltage_p_v, out.voltage_n_v)
    };
    closed_loop(*law.cylinder(), &mut servo, step, |s, p, u| s.table().flow(p, u))
}

/// The same closed loop with the \[Abry16\] law on one 5/3 valve
/// ([`SingleValveController`]): the plant's chamber P passes the table's flow at the
/// voltage `u`, chamber N at the mirrored `2*u0 - u`. Digest of every voltage and flow.
pub fn abry16_single_valve_loop<S: AsRef<[f32]>>(
    table: FlowTable<f32, S>,
    mut on_step: impl FnMut(
        &mut SingleValveController<f32, S>,
        &Measurement<f32>,
        &Reference<f32>,
    ) -> pneu_core::control::SingleValveOutput<f32>,
) -> Digest {
    let Ok(law) = Backstepping::new(BacksteppingParams::<f32>::default()) else { return Digest(0) };
    let Ok(mut c) = SingleValveController::new(law, table) else { return Digest(0) };
    let step =
        |c: &mut SingleValveController<f32, S>, k: usize, m: &Measurement<f32>, r: &Reference<f32>, d: &mut Digest| {
            if k == 1250 {
                let _ = c.law_mut().set_tuning_min_damping(1e6);
            }
            let out = on_step(c, m, r);
            d.push_f32(out.voltage_v);
            d.push_f32(out.valve_flows.qm_p_kg_s);
            d.push_f32(out.valve_flows.qm_n_kg_s);
            d.push(out.law.fault.bits() as u32);
            (out.voltage_v, 2.0 * c.table().neutral_voltage_v() - out.voltage_v)
        };
    closed_loop(*law.cylinder(), &mut c, step, |c, p, u| c.table().flow(p, u))
}

/// The closed loop both workloads share: per 2 ms sample, `step(ctl, k, &m, &r, &mut digest)`
/// runs the controller and returns the voltages chambers P and N see; the plant (the
/// controller's model (1)-(5)) takes `flow(ctl, p, u)` into each chamber and integrates by RK4
/// in 4 x 0.5 ms with a 300 N force from sample 300. The digest ends with the final position.
fn closed_loop<C>(
    cyl: Cylinder<f32>,
    ctl: &mut C,
    mut step: impl FnMut(&mut C, usize, &Measurement<f32>, &Reference<f32>, &mut Digest) -> (f32, f32),
    flow: impl Fn(&C, f32, f32) -> f32,
) -> Digest {
    let mut x = [0.0_f32, 0.0, 4e5, 4e5]; // y, v, pP, pN
    let mut d = Digest::new();
    for k in 0..ABRY16_SAMPLES {
        let m = Measurement { position_m: x[0], velocity_m_s: x[1], pressure_p_pa: x[2], pressure_n_pa: x[3] };
        let (up, un) = step(ctl, k, &m, &reference(k), &mut d);
        let fext = if k >= 300 { 300.0 } else { 0.0 };
        let h = 0.0005_f32;
        let c: &C = ctl;
        let f = |s: &[f32; 4]| {
            let q = ChamberFlows { qm_p_kg_s: flow(c, s[2], up), qm_n_kg_s: flow(c, s[3], un) };
            let (dp, dn) = cyl.pressure_rates(s[0], s[1], s[2], s[3], q);
            [s[1], cyl.acceleration(s[1], cyl.force(s[2], s[3]), fext), dp, dn]
        };
        for _ in 0..4 {
            let k1 = f(&x);
            let k2 = f(&add(&x, &k1, 0.5 * h));
            let k3 = f(&add(&x, &k2, 0.5 * h));
            let k4 = f(&add(&x, &k3, h));
            for i in 0..4 {
                x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
    }
    d.push_f32(x[0]);
    d
}

fn add(x: &[f32; 4], k: &[f32; 4], s: f32) -> [f32; 4] {
    [x[0] + s * k[0], x[1] + s * k[1], x[2] + s * k[2], x[3] + s * k[3]]
}

/// Runs the \[Zheng16\] predictive controller over `seq` (`[x, v, pa, pb]` per sample); the
/// command 15 N/mm at 5 mm starts at sample `command_at`. Digest of valve positions and
/// predicted pressures.
pub fn zheng16_replay(seq: &[f32], command_at: usize) -> Digest {
    let p = PredictiveParams::<f32> { control_period_s: 0.5e-3, opening_time_s: 1e-3, ..PredictiveParams::default() };
    let Ok(mut c) = PredictiveController::new(p) else { return Digest(0) };
    let mut d = Digest::new();
    for (k, s) in seq.chunks_exact(4).enumerate() {
        let m = Measurement { position_m: s[0], velocity_m_s: s[1], pressure_p_pa: s[2], pressure_n_pa: s[3] };
        if k < command_at {
            continue;
        }
        let out = c.update(&m, &SpringCommand { stiffness_n_per_m: 15e3, equilibrium_m: 5e-3 });
        let code = |v: ValvePosition| match v {
            ValvePosition::Closed => 0u32,
            ValvePosition::Supply => 1,
            ValvePosition::Exhaust => 2,
        };
        d.push(code(out.a.valve) | code(out.b.valve) << 2 | (out.fault.bits() as u32) << 4);
        d.push_f32(out.a.predicted_pressure_pa);
        d.push_f32(out.b.predicted_pressure_pa);
    }
    d
}

/// Samples of each controller in the C-interface workload.
pub const CAPI_SAMPLES: usize = 1000;

/// The measurement of sample `k` of the C-interface workload: saw-tooth positions,
/// velocities and pressures from integer arithmetic only, so that C computes the same floats
/// (`crates/pneu-c/examples/c/demo.c` builds the same sequence); a NaN position at sample 700
/// exercises the fault path. `spring` selects the \[Zheng16\] cylinder's pressure range.
pub fn capi_measurement(k: usize, spring: bool) -> Measurement<f32> {
    let y = if k == 700 { f32::NAN } else { ((k % 200) as f32 - 100.0) * 1e-5 };
    let v = ((k % 50) as f32 - 25.0) * 1e-3;
    let (p0, dp) = if spring { (101_325.0, 500.0) } else { (4e5, 100.0) };
    Measurement {
        position_m: y,
        velocity_m_s: v,
        pressure_p_pa: p0 + (k % 100) as f32 * dp,
        pressure_n_pa: p0 + (k % 70) as f32 * dp,
    }
}

/// The C-interface workload through pneu-core directly: the \[Abry16\] servo controller
/// (defaults, default table; position steps of 2 mm every 250 samples, `Kcl` changed to 1e6
/// N/m with minimal `Bcl` at sample 500), the \[Zheng16\] predictive controller and the PID
/// spring (both set to 15 N/mm at 5 mm). Digests of every output, in the order the C example
/// pushes them: `[servo, predictive, pid]`.
pub fn capi_workload() -> [Digest; 3] {
    use pneu_core::control::{PidSpring, PidSpringParams};
    let mut d = [Digest::new(); 3];
    let (Ok(law), Ok(mut pred), Ok(mut pid)) = (
        Backstepping::new(BacksteppingParams::<f32>::default()),
        PredictiveController::new(PredictiveParams::<f32>::default()),
        PidSpring::new(PidSpringParams::<f32>::default()),
    ) else {
        return [Digest(0); 3];
    };
    let mut servo = ServoController::new(law, pneu_core::flow::default_table::<f32>());
    let spring = SpringCommand { stiffness_n_per_m: 15e3, equilibrium_m: 5e-3 };
    for k in 0..CAPI_SAMPLES {
        if k == 500 {
            let _ = servo.law_mut().set_tuning_min_damping(1e6);
        }
        let r = Reference {
            position_m: if (k / 250) % 2 == 1 { 0.002 } else { 0.0 },
            stiffness_n_per_m: 3e5,
            ..Reference::default()
        };
        let o = servo.step(&capi_measurement(k, false), &r);
        for x in [o.voltage_p_v, o.voltage_n_v, o.law.flows.qm_p_kg_s, o.law.flows.qm_n_kg_s] {
            d[0].push_f32(x);
        }
        d[0].push(o.law.fault.bits() as u32);
        let m = capi_measurement(k, true);
        let p = pred.update(&m, &spring);
        d[1].push((p.a.valve.code() as i32) as u32);
        d[1].push((p.b.valve.code() as i32) as u32);
        d[1].push_f32(p.a.predicted_pressure_pa);
        d[1].push_f32(p.b.predicted_pressure_pa);
        d[1].push(p.fault.bits() as u32);
        let q = pid.step(&m, &spring);
        d[2].push_f32(q.command);
        d[2].push_f32(q.voltage_v);
        d[2].push(q.fault.bits() as u32);
    }
    d
}
