//! The industrial baseline: linear position-velocity-acceleration (PVA) state feedback on two
//! servovalves, through the same flow-table inverse as the \[Abry16\] law. Not in either paper;
//! it is the usual servo-pneumatic positioning law, and the literature's standard baseline.
//!
//! # Derivation
//! With the active flow `qmA` of (7), the strict-feedback model (15) of \[Abry16\] gives the
//! force rate `dFpneu/dt = -Kpneu*v + B1*qmA` and the motion `M*dv/dt = Fpneu - b*v - Fext`.
//! Linearised about a rest point with `Kpneu = K0`, the position answers the active flow as
//!
//! ```text
//! (P1)   y(s) = B1*qmA(s) / (s*(M*s² + b*s + K0)).
//! ```
//!
//! The PVA law feeds the position, velocity and acceleration errors back into a force rate
//! `u` (N/s) and commands `qmA = u/B1`:
//!
//! ```text
//! (P2)   u = Kp*(yd - y) + Kv*(vd - v) + Ka*(ad - a) + uff,
//! (P3)   uff = M*jd + b*ad + Kpneu*vd        (feedforward, optional),
//! ```
//!
//! so that the error `e = yd - y` obeys `M*e''' + (b + Ka)*e'' + (K0 + Kv)*e' + Kp*e = 0` for
//! `Fext = 0`. Placing the three poles at `-w`:
//!
//! ```text
//! (P4)   Ka = 3*M*w - b,   Kv = 3*M*w² - K0,   Kp = M*w³.
//! ```
//!
//! With two servovalves the total flow `qmT` of (8) is free. Left at zero, the mean pressure
//! drifts with the valves' leakage until one chamber reaches the supply or the exhaust and
//! the active flow can no longer be delivered (seen on the realistic bench). By (13) at rest,
//! `d((pP + pN)/2)/dt = k*r*T/(2*V0)*qmT`, so the law holds the mean pressure at `pm`, the
//! mean of supply and exhaust, at rate `lambda`:
//!
//! ```text
//! (P5)   qmT = 2*V0/(k*r*T) * lambda * (pm - (pP + pN)/2),
//! ```
//!
//! limited, like the \[Abry16\] law's, to the range that keeps `qmA` exact with both chamber
//! flows inside the table's reach (from (32)). A constant `Fext` is held with zero steady
//! position error in the linear model (the force integrates `qmA`), so the PVA law has no
//! tunable closed-loop stiffness: what the bench measures comes from what the model leaves
//! out (leakage, table error, friction).
//!
//! # Discretisation
//! The acceleration `a` is the backward difference of the measured velocity through a
//! first-order low-pass `a[k] = a[k-1] + alpha*((v[k] - v[k-1])/Ts - a[k-1])`, with
//! `alpha = 1 - exp(-2*pi*fc*Ts)`. The chamber flows are `(qmP, qmN)` of (32); when no `qmT`
//! keeps both inside the table's reach, each is clamped to it.
//!
//! ```
//! use pneu_core::control::{Controller, Measurement, Pva, PvaParams, Reference, References};
//! use pneu_core::flow::default_table;
//! let mut c = Pva::new(PvaParams::<f64>::default(), default_table::<f64>())?;
//! let m = Measurement { position_m: 0.001, velocity_m_s: 0.0, pressure_p_pa: 4e5, pressure_n_pa: 4e5 };
//! let r = References { motion: Reference { stiffness_n_per_m: 3e5, ..Reference::default() }, spring: None };
//! let mut terms = [0.0; 6];
//! let out = c.step(&m, &r, &mut terms);
//! // 1 mm too far toward +y: vent P, fill N
//! let pneu_core::control::Command::Servo { voltage_p_v, voltage_n_v } = out.command else { unreachable!() };
//! assert!(voltage_p_v < 5.0 && voltage_n_v > 5.0);
//! # Ok::<(), pneu_core::ParamError>(())
//! ```

use crate::Real;
use crate::control::controller::{Controller, write_state, write_terms};
use crate::control::fault::Fault;
use crate::control::signals::{Command, CommandKind, Control, Measurement, MeasurementBounds, References};
use crate::cylinder::{Cylinder, CylinderParams};
use crate::error::{ParamError, finite, positive};
use crate::flow::FlowTable;
use crate::transform::AtFlows;

/// Parameters of the PVA law (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields))]
pub struct PvaParams<T> {
    /// The controller's model of the cylinder (for `B1`, the volumes and the stroke).
    pub cylinder: CylinderParams<T>,
    /// Position gain `Kp` (N/(m·s)), (P2). Default from (P4) with `w` = 40 rad/s: 8e6.
    pub kp_n_per_m_s: T,
    /// Velocity gain `Kv` (N/m), (P2). Default from (P4): `3*M*w² - K0`.
    pub kv_n_per_m: T,
    /// Acceleration gain `Ka` (N·s/m), (P2). Default from (P4): `3*M*w - b`.
    pub ka_n_s_per_m: T,
    /// Use the feedforward (P3). Default `true`.
    pub feedforward: bool,
    /// Cut-off of the acceleration estimate's low-pass (Hz). Default 50.
    pub acceleration_filter_hz: T,
    /// Rate `lambda` (1/s) of the mean-pressure loop (P5); 0 leaves `qmT = 0`. Default 5.
    pub mean_pressure_rate_per_s: T,
    /// Largest mass flow magnitude per chamber (kg/s). Default 0.025.
    pub max_flow_kg_s: T,
    /// Sample period `Ts` (s). Default 0.002 (500 Hz).
    pub sample_period_s: T,
    /// Largest plausible velocity magnitude (m/s); beyond it the sample is a fault. Default 5.
    pub max_velocity_m_s: T,
}

impl<T: Real> PvaParams<T> {
    /// Gains placing the three poles of the linearised loop at `-w` (P4), for the cylinder's
    /// stiffness `K0` (14) at mid-stroke with both chambers at the mean of supply and exhaust.
    pub fn pole_placement(cylinder: CylinderParams<T>, w_rad_s: T) -> Self {
        let c = &cylinder;
        let pm = (c.supply_pressure_pa + c.exhaust_pressure_pa) / T::TWO;
        let k0 = match (c.area_n_m2, c.half_volume_n_m3) {
            (None, None) => c.polytropic_index * c.area_m2 * c.area_m2 * T::TWO * pm / c.half_volume_m3,
            (sn, v0n) => {
                // (14) at y = 0 for a single-rod cylinder: k*pm*(SP²/V0P + SN²/V0N)
                let (sn, v0n) = (sn.unwrap_or(c.area_m2), v0n.unwrap_or(c.half_volume_m3));
                c.polytropic_index * pm * (c.area_m2 * c.area_m2 / c.half_volume_m3 + sn * sn / v0n)
            }
        };
        let (m, b) = (c.mass_kg, c.viscous_n_s_per_m);
        let three = T::from_f64(3.0);
        PvaParams {
            cylinder,
            kp_n_per_m_s: m * w_rad_s * w_rad_s * w_rad_s,
            kv_n_per_m: three * m * w_rad_s * w_rad_s - k0,
            ka_n_s_per_m: three * m * w_rad_s - b,
            feedforward: true,
            acceleration_filter_hz: T::from_f64(50.0),
            mean_pressure_rate_per_s: T::from_f64(5.0),
            max_flow_kg_s: T::from_f64(0.025),
            sample_period_s: T::from_f64(0.002),
            max_velocity_m_s: T::from_f64(5.0),
        }
    }
}

impl<T: Real> Default for PvaParams<T> {
    fn default() -> Self {
        Self::pole_placement(CylinderParams::default(), T::from_f64(40.0))
    }
}

/// The PVA state-feedback position controller with its flow-table inverse.
#[derive(Debug, Clone, PartialEq)]
pub struct Pva<T, S> {
    p: PvaParams<T>,
    cyl: Cylinder<T>,
    table: FlowTable<T, S>,
    alpha: T,
    last_velocity: Option<T>,
    acceleration: T,
}

impl<T: Real, S: AsRef<[T]>> Pva<T, S> {
    /// Validates the cylinder, finite gains, a positive filter cut-off, flow limit, period and
    /// velocity bound.
    pub fn new(p: PvaParams<T>, table: FlowTable<T, S>) -> Result<Self, ParamError> {
        let cyl = Cylinder::new(p.cylinder)?;
        finite("kp_n_per_m_s", p.kp_n_per_m_s)?;
        finite("kv_n_per_m", p.kv_n_per_m)?;
        finite("ka_n_s_per_m", p.ka_n_s_per_m)?;
        let fc = positive("acceleration_filter_hz", p.acceleration_filter_hz)?;
        crate::error::non_negative("mean_pressure_rate_per_s", p.mean_pressure_rate_per_s)?;
        positive("max_flow_kg_s", p.max_flow_kg_s)?;
        let ts = positive("sample_period_s", p.sample_period_s)?;
        positive("max_velocity_m_s", p.max_velocity_m_s)?;
        let alpha = T::ONE - (-(T::from_f64(2.0 * core::f64::consts::PI) * fc * ts)).exp();
        Ok(Pva { p, cyl, table, alpha, last_velocity: None, acceleration: T::ZERO })
    }

    /// The validated parameters.
    #[inline]
    pub fn params(&self) -> &PvaParams<T> {
        &self.p
    }

    fn bounds(&self) -> MeasurementBounds<T> {
        let c = self.cyl.params();
        MeasurementBounds::of(c.half_stroke_m, c.supply_pressure_pa, c.exhaust_pressure_pa, self.p.max_velocity_m_s)
    }
}

impl<T: Real, S: AsRef<[T]>> Controller<T> for Pva<T, S> {
    const COMMAND: CommandKind = CommandKind::Servo;
    const TERM_NAMES: &'static [&'static str] =
        &["qm_a_kg_s", "position_error_m", "velocity_error_m_s", "acceleration_m_s2", "force_rate_n_s", "fault_bits"];

    #[inline]
    fn sample_period_s(&self) -> T {
        self.p.sample_period_s
    }

    fn step(&mut self, m: &Measurement<T>, r: &References<T>, terms: &mut [T]) -> Control<T> {
        let rf = &r.motion;
        let mut fault = self.bounds().check(m);
        let refs = [rf.position_m, rf.velocity_m_s, rf.acceleration_m_s2, rf.jerk_m_s3];
        if !refs.iter().all(|x| x.is_finite()) || !(rf.position_m.abs() < self.cyl.params().half_stroke_m) {
            fault |= Fault::INVALID_REFERENCE;
        }
        let u0 = self.table.neutral_voltage_v();
        if fault.is_fault() {
            // the filter restarts from the next valid velocity
            self.last_velocity = None;
            write_terms(terms, &[T::ZERO, T::ZERO, T::ZERO, T::ZERO, T::ZERO, T::from_f64(f64::from(fault.bits()))]);
            return Control { command: Command::Servo { voltage_p_v: u0, voltage_n_v: u0 }, fault };
        }
        let ts = self.p.sample_period_s;
        let v = m.velocity_m_s;
        if let Some(v0) = self.last_velocity {
            self.acceleration += self.alpha * ((v - v0) / ts - self.acceleration);
        }
        self.last_velocity = Some(v);
        let c = self.cyl.params();
        let (e, ev, ea) = (rf.position_m - m.position_m, rf.velocity_m_s - v, rf.acceleration_m_s2 - self.acceleration);
        let mut u = self.p.kp_n_per_m_s * e + self.p.kv_n_per_m * ev + self.p.ka_n_s_per_m * ea;
        if self.p.feedforward {
            let kpneu = self.cyl.stiffness(m.position_m, m.pressure_p_pa, m.pressure_n_pa);
            u += c.mass_kg * rf.jerk_m_s3 + c.viscous_n_s_per_m * rf.acceleration_m_s2 + kpneu * rf.velocity_m_s;
        }
        let qma = u / self.cyl.constants().b1;
        let tr = self.cyl.transform();
        let (vp, vn) = self.cyl.volumes(m.position_m);
        // (P5): the mean pressure toward the middle of supply and exhaust. At rest a total flow
        // raises it at k*r*T*qmT*(1/aP + 1/aN)/(4*V0r): 2*V0r/(k*r*T) per (Pa/s) when symmetric.
        let pm = (c.supply_pressure_pa + c.exhaust_pressure_pa) / T::TWO;
        let krt = c.polytropic_index * c.gas_constant_j_kg_k * c.temperature_k;
        let p_mean = (m.pressure_p_pa + m.pressure_n_pa) / T::TWO;
        let h = T::TWO / (T::ONE / tr.alpha_p + T::ONE / tr.alpha_n);
        let qmt_want = T::TWO * tr.v0_m3 / krt * self.p.mean_pressure_rate_per_s * (pm - p_mean) * h;
        // the range of qmT that keeps both chambers inside their reach for this qmA, from (32)
        let qmax = self.p.max_flow_kg_s;
        let lim = |(lo, hi): (T, T)| (lo.max(-qmax).min(T::ZERO), hi.min(qmax).max(T::ZERO));
        let ((plo, phi), (nlo, nhi)) =
            (lim(self.table.flow_range(m.pressure_p_pa)), lim(self.table.flow_range(m.pressure_n_pa)));
        let (lo, hi) = tr.total_flow_range(vp, vn, qma, (plo, phi), (nlo, nhi));
        let qmt = if lo <= hi { qmt_want.clamp_to(lo, hi) } else { (lo + hi) / T::TWO };
        let q = tr.from_at(vp, vn, AtFlows { qm_a_kg_s: qma, qm_t_kg_s: qmt });
        let (qp, qn) = (q.qm_p_kg_s.clamp_to(plo, phi), q.qm_n_kg_s.clamp_to(nlo, nhi));
        let qma_done = tr.to_at(vp, vn, crate::transform::ChamberFlows { qm_p_kg_s: qp, qm_n_kg_s: qn }).qm_a_kg_s;
        let (cp, cn) = (self.table.voltage(m.pressure_p_pa, qp), self.table.voltage(m.pressure_n_pa, qn));
        let (up, un) = (cp.voltage_v, cn.voltage_v);
        if !(up.is_finite() && un.is_finite() && qma.is_finite()) {
            let f = Fault::NON_FINITE_OUTPUT;
            write_terms(terms, &[T::ZERO, e, ev, self.acceleration, u, T::from_f64(f64::from(f.bits()))]);
            return Control { command: Command::Servo { voltage_p_v: u0, voltage_n_v: u0 }, fault: f };
        }
        write_terms(terms, &[qma_done, e, ev, self.acceleration, u, T::ZERO]);
        Control { command: Command::Servo { voltage_p_v: up, voltage_n_v: un }, fault }
    }

    fn reset(&mut self) {
        self.last_velocity = None;
        self.acceleration = T::ZERO;
    }

    /// `[filtered acceleration (m/s²), previous velocity (m/s)]`.
    fn state(&self, out: &mut [T]) -> Option<usize> {
        write_state(out, &[self.acceleration, self.last_velocity.unwrap_or(T::ZERO)])
    }

    fn set_state(&mut self, s: &[T]) {
        if let Some(a) = s.first() {
            self.acceleration = *a;
        }
        if let Some(v) = s.get(1) {
            self.last_velocity = Some(*v);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::Reference;
    use crate::flow::default_table;

    #[test]
    fn pole_placement_gives_a_triple_pole() {
        // M s³ + (b + Ka) s² + (K0 + Kv) s + Kp = M (s + w)³
        let p = PvaParams::<f64>::default();
        let c = p.cylinder;
        let w = 40.0;
        let k0 = c.polytropic_index * c.area_m2 * c.area_m2 * 8e5 / c.half_volume_m3;
        assert!(((c.viscous_n_s_per_m + p.ka_n_s_per_m) / c.mass_kg - 3.0 * w).abs() < 1e-9);
        assert!(((k0 + p.kv_n_per_m) / c.mass_kg - 3.0 * w * w).abs() < 1e-6);
        assert!((p.kp_n_per_m_s / c.mass_kg - w * w * w).abs() < 1e-6);
    }

    #[test]
    fn faults_give_neutral_valves_and_recover() {
        let mut c = Pva::new(PvaParams::<f64>::default(), default_table::<f64>()).unwrap();
        let r = References { motion: Reference::default(), spring: None };
        let mut t = [0.0; 6];
        let bad = Measurement { position_m: f64::NAN, velocity_m_s: 0.0, pressure_p_pa: 4e5, pressure_n_pa: 4e5 };
        let out = c.step(&bad, &r, &mut t);
        assert!(out.fault.contains(Fault::NON_FINITE_MEASUREMENT));
        assert_eq!(out.command, Command::Servo { voltage_p_v: 5.0, voltage_n_v: 5.0 });
        let good = Measurement { position_m: 0.0, velocity_m_s: 0.0, pressure_p_pa: 4e5, pressure_n_pa: 4e5 };
        assert!(!c.step(&good, &r, &mut t).fault.is_fault());
    }
}
