//! What a scenario feeds the loop at one controller sample: the controller's references, the
//! external (motor) force on the piston, and the `(Kcl, Bcl)` tuning in force. The loop of
//! [`run`](super::run) takes them from here, and so does any other master that drives the
//! bench and its controller sample by sample (an FMI co-simulation, `pneu.scenario_inputs`),
//! so that both see the same numbers.

use pneu_core::control::{Reference, References, SpringCommand};

use crate::bench::{Bench, Geometry};
use crate::scenario::Scenario;

/// The scenario's inputs at one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drive {
    /// The controller's references: position, its derivatives and the `Kpneu` reference
    /// (\[Abry16\] Sec. V-VI; the bench's default `Kpneu` where the scenario sets none), and
    /// the spring command (\[Zheng16\]), if any.
    pub references: References<f64>,
    /// The external (motor) force on the piston (N), before any motor fault.
    pub external_force_n: f64,
}

/// The scenario's inputs at time `t_s` (s) on `bench` of geometry `g`.
pub fn drive_at(bench: &Bench, g: &Geometry, sc: &Scenario, t_s: f64) -> Drive {
    let (yd, vd, ad, jd) = sc.position_at(t_s);
    let (kd, dkd) = sc.stiffness_at(t_s, |y, v| bench.default_stiffness_at(g, y, v));
    let spring = sc.spring_at(t_s);
    Drive {
        references: References {
            motion: Reference {
                position_m: yd,
                velocity_m_s: vd,
                acceleration_m_s2: ad,
                jerk_m_s3: jd,
                stiffness_n_per_m: kd,
                stiffness_rate_n_per_m_s: dkd,
            },
            spring: spring
                .map(|c| SpringCommand { stiffness_n_per_m: c.stiffness_n_per_m, equilibrium_m: c.equilibrium_m }),
        },
        external_force_n: sc.force_at(t_s),
    }
}

/// The tuning `(Kcl (N/m), Bcl (N·s/m) or None for the (43) minimum)` the loop applies at
/// the sample at `t_s` of period `ts` (s): the scenario's schedule at the sample nearest each
/// step, so a step at any time within half a period of a sample takes effect there. `None`
/// before the first step (the bench's own tuning holds).
pub fn tuning_at(sc: &Scenario, t_s: f64, ts: f64) -> Option<(f64, Option<f64>)> {
    sc.tuning_at(t_s + 0.5 * ts)
}

/// Names of the columns of [`inputs`], with units: the references and the spring command
/// named as the controller FMU's inputs, the external force as the bench FMU's
/// `force_command_n`, and the tuning in force (`kcl_n_per_m`, `bcl_n_s_per_m`; NaN before the
/// scenario's first step, and NaN Bcl for the (43) minimum).
pub const INPUT_NAMES: [&str; 13] = [
    crate::run::signals::REF_POSITION,
    "ref_velocity_m_s",
    "ref_acceleration_m_s2",
    "ref_jerk_m_s3",
    crate::run::signals::REF_STIFFNESS,
    "ref_stiffness_rate_n_per_m_s",
    "spring_command",
    crate::run::signals::SPRING_STIFFNESS,
    crate::run::signals::SPRING_EQUILIBRIUM,
    "force_command_n",
    crate::run::signals::KCL,
    crate::run::signals::BCL,
    "bcl_minimum",
];

/// The scenario's inputs at every controller sample of a run of `sc` on `bench` (checked as
/// `pneu run` checks it): `(time_s, columns in the order of INPUT_NAMES)`. What a master that
/// drives the bench and controller FMUs feeds them, sample by sample.
pub fn inputs(bench: &Bench, sc: &Scenario) -> Result<(Vec<f64>, Vec<Vec<f64>>), crate::SimError> {
    let g = bench.cylinder.geometry()?;
    crate::scenario::check::check(sc, bench, &g, false)?;
    let ts = bench.controller.sample_period_s();
    let n_f = (sc.duration_s / ts).round();
    if !(n_f <= super::MAX_ROWS as f64) {
        return Err(crate::SimError::Mismatch(format!(
            "duration_s / sample period = {n_f} samples; at most {} rows of inputs",
            super::MAX_ROWS
        )));
    }
    let n = n_f as usize;
    let mut time = Vec::with_capacity(n);
    let mut cols: Vec<Vec<f64>> = INPUT_NAMES.iter().map(|_| Vec::with_capacity(n)).collect();
    for k in 0..n {
        let t = k as f64 * ts;
        let d = drive_at(bench, &g, sc, t);
        let m = d.references.motion;
        let (on, ks, xe) = d.references.spring.map_or((0.0, 0.0, 0.0), |s| (1.0, s.stiffness_n_per_m, s.equilibrium_m));
        let (kcl, bcl, min) = match tuning_at(sc, t, ts) {
            None => (f64::NAN, f64::NAN, 0.0),
            Some((k, Some(b))) => (k, b, 0.0),
            Some((k, None)) => (k, f64::NAN, 1.0),
        };
        let row = [
            m.position_m,
            m.velocity_m_s,
            m.acceleration_m_s2,
            m.jerk_m_s3,
            m.stiffness_n_per_m,
            m.stiffness_rate_n_per_m_s,
            on,
            ks,
            xe,
            d.external_force_n,
            kcl,
            bcl,
            min,
        ];
        time.push(t);
        for (c, v) in cols.iter_mut().zip(row) {
            c.push(v);
        }
    }
    Ok((time, cols))
}
