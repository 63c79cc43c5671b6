//! [`SingleValveController`]: the \[Abry16\] position and force loop on one 5/3 proportional
//! valve, the SISO law the paper leaves as future work (Sec. XI). Not in \[Abry16\].
//!
//! One spool drives both chambers in opposition: chamber P sees the spool at `x`, chamber N at
//! `-x`. With the measured flow table `q(p, u)` of one side (flow into a chamber at pressure `p`
//! for voltage `u`, symmetric about the neutral voltage `u0`), the two flows are
//!
//! - (S1) `qmP(u) = q(pP, u)`, `qmN(u) = q(pN, 2*u0 - u)`.
//!
//! Through the A-T transform (7)-(8) the valve's active and stiffness flows are
//!
//! - (S2) `qmA(u) = V0*(qmP(u)/VP - qmN(u)/VN)`, non-decreasing in `u` (more `u` fills P and
//!   empties N);
//! - (S3) `qmT(u) = V0*(qmP(u)/VP + qmN(u)/VN)`, whatever the valve gives.
//!
//! Only the force channel is controllable. The law (16)-(31) runs as on two valves, with each
//! chamber's flow limits from its table row (the spool's end positions reach both rows' ends
//! at once, so the range of `qmA` is the two-valve range and the anti-windup is unchanged), and
//! gives the active flow it needs, `qmA*` (after its force-priority limits).
//!
//! - (S4) **Inverse.** At the table's voltage columns `u_j`, `a_j = qmA(u_j)`. Between two
//!   columns both rows of (S1) are linear in `u` (the mirrored axis maps segments onto
//!   segments), so `qmA` is too, and the segment with `a_j <= qmA* <= a_(j+1)` gives `u` by
//!   linear interpolation, exactly on the table's model. Where `qmA(u)` is flat at `qmA*` (the
//!   spool's overlap), the voltage closest to `u0` is taken; beyond the range, the end voltage,
//!   flagged as saturated.
//!
//! The stiffness reference is not tracked: `z4` (31) is computed and logged, but no actuator
//! acts on it, and `Kpneu` drifts with the air the valve leaves in the chambers. The closed-loop
//! stiffness and damping (36)-(50) act through `z1`-`z3` alone and keep their meaning; how far
//! `Kcl` can be set from `Kpneu` is what the bench's design map shows.

use crate::Real;
use crate::control::backstepping::{BACKSTEPPING_TERM_NAMES, Backstepping, BacksteppingOutput, FlowLimits};
use crate::control::controller::{Controller, forward_to_law, write_terms};
use crate::control::fault::Fault;
use crate::control::signals::{Command, CommandKind, Control, Measurement, Reference, References};
use crate::error::ParamError;
use crate::flow::{FlowTable, InverseStatus};
use crate::transform::ChamberFlows;

/// What one [`SingleValveController`] sample returns.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SingleValveOutput<T> {
    /// The law's output (desired flows, errors, fault flags).
    pub law: BacksteppingOutput<T>,
    /// The valve voltage (V).
    pub voltage_v: T,
    /// How the inverse (S4) met the active flow.
    pub status: InverseStatus,
    /// The chamber flows the table gives at `voltage_v` (kg/s), (S1).
    pub valve_flows: ChamberFlows<T>,
}

/// Backstepping law + coupled inverse (S4) for one 5/3 proportional valve.
///
/// ```
/// use pneu_core::control::{Backstepping, BacksteppingParams, Measurement, Reference, SingleValveController};
/// use pneu_core::flow::default_table;
/// let law = Backstepping::new(BacksteppingParams::<f64>::default()).unwrap();
/// let mut c = SingleValveController::new(law, default_table::<f64>()).unwrap();
/// let m = Measurement { position_m: 0.001, velocity_m_s: 0.0, pressure_p_pa: 4e5, pressure_n_pa: 4e5 };
/// let r = Reference { stiffness_n_per_m: 3e5, ..Reference::default() };
/// // piston 1 mm too far toward +y: the spool moves toward venting P and filling N
/// assert!(c.step(&m, &r).voltage_v < 5.0);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct SingleValveController<T, S> {
    law: Backstepping<T>,
    table: FlowTable<T, S>,
}

impl<T: Real, S: AsRef<[T]>> SingleValveController<T, S> {
    /// Combines a validated law and a validated table whose voltage axis is symmetric about
    /// its neutral voltage (within 1e-6 of the span), as (S1) needs.
    pub fn new(law: Backstepping<T>, table: FlowTable<T, S>) -> Result<Self, ParamError> {
        let u = table.voltages_v();
        let nu = u.len();
        let (u0, span) = (table.neutral_voltage_v(), u[nu - 1] - u[0]);
        let tol = T::from_f64(1e-6) * span;
        if (0..nu).any(|j| !((u[j] + u[nu - 1 - j] - T::TWO * u0).abs() <= tol)) {
            return Err(ParamError::Infeasible {
                field: "voltages_v",
                reason: "a 5/3 valve's table needs voltages symmetric about the neutral voltage",
            });
        }
        Ok(SingleValveController { law, table })
    }

    /// The law (for `set_tuning`, `reset`, ...).
    #[inline]
    pub fn law_mut(&mut self) -> &mut Backstepping<T> {
        &mut self.law
    }
    /// The law.
    #[inline]
    pub fn law(&self) -> &Backstepping<T> {
        &self.law
    }
    /// The flow table (one side of the valve).
    #[inline]
    pub fn table(&self) -> &FlowTable<T, S> {
        &self.table
    }

    /// One sample: the law with each chamber's table range as its limits, then the coupled
    /// inverse (S4). Never panics, never allocates; on a fault, the neutral voltage (spool
    /// centred, both chambers closed) with the law's flags.
    pub fn step(&mut self, m: &Measurement<T>, r: &Reference<T>) -> SingleValveOutput<T> {
        let t = &self.table;
        let (rp, rn) = (t.at(m.pressure_p_pa), t.at(m.pressure_n_pa));
        let lim = FlowLimits { p_kg_s: t.flow_range_at(&rp), n_kg_s: t.flow_range_at(&rn) };
        let law = self.law.step_with_limits(m, r, &lim);
        let u0 = t.neutral_voltage_v();
        let safe =
            |law: BacksteppingOutput<T>| SingleValveOutput { law, voltage_v: u0, ..SingleValveOutput::default() };
        if law.fault.is_fault() {
            return safe(law);
        }
        let cyl = self.law.cylinder();
        let tr = cyl.transform();
        let (vp, vn) = cyl.volumes(m.position_m);
        let target = tr.to_at(vp, vn, law.flows).qm_a_kg_s;
        let u = t.voltages_v();
        let nu = u.len();
        // (S1), (S2) at column j
        let flows = |j: usize| ChamberFlows { qm_p_kg_s: t.row_at(&rp, j), qm_n_kg_s: t.row_at(&rn, nu - 1 - j) };
        let a = |j: usize| tr.to_at(vp, vn, flows(j)).qm_a_kg_s;
        let at_voltage = |voltage_v: T, status: InverseStatus, j: usize, s: T| {
            let (f0, f1) = (flows(j), flows((j + 1).min(nu - 1)));
            let valve_flows = ChamberFlows {
                qm_p_kg_s: f0.qm_p_kg_s + s * (f1.qm_p_kg_s - f0.qm_p_kg_s),
                qm_n_kg_s: f0.qm_n_kg_s + s * (f1.qm_n_kg_s - f0.qm_n_kg_s),
            };
            SingleValveOutput { law, voltage_v, status, valve_flows }
        };
        if !target.is_finite() {
            let law =
                BacksteppingOutput { fault: Fault::NON_FINITE_OUTPUT, z3i_n_s: law.z3i_n_s, ..Default::default() };
            return safe(law);
        }
        if target < a(0) {
            return at_voltage(u[0], InverseStatus::SaturatedLow, 0, T::ZERO);
        }
        if target > a(nu - 1) {
            return at_voltage(u[nu - 1], InverseStatus::SaturatedHigh, nu - 1, T::ZERO);
        }
        // lowest crossing: the first column k >= 1 with a(k) >= target
        let (mut lo_k, mut hi_k) = (1, nu - 1);
        while lo_k < hi_k {
            let mid = (lo_k + hi_k) / 2;
            if a(mid) >= target { hi_k = mid } else { lo_k = mid + 1 }
        }
        let j = lo_k - 1;
        let (aj, aj1) = (a(j), a(j + 1));
        let frac =
            |aj: T, aj1: T| if aj1 > aj { ((target - aj) / (aj1 - aj)).clamp_to(T::ZERO, T::ONE) } else { T::ZERO };
        let s = frac(aj, aj1);
        let lo = u[j] + s * (u[j + 1] - u[j]);
        if aj < target && target < aj1 {
            return at_voltage(lo, InverseStatus::Exact, j, s);
        }
        // a flat stretch at the target (the overlap): the highest crossing, then the point of
        // [lo, hi] nearest the neutral voltage
        let (mut lo_k, mut hi_k) = (0, nu - 2);
        while lo_k < hi_k {
            let mid = (lo_k + hi_k).div_ceil(2);
            if a(mid) <= target { lo_k = mid } else { hi_k = mid - 1 }
        }
        let (ak, ak1) = (a(lo_k), a(lo_k + 1));
        let hi = if ak1 > ak { u[lo_k] + frac(ak, ak1) * (u[lo_k + 1] - u[lo_k]) } else { u[lo_k + 1] };
        let v = u0.clamp_to(lo, hi.max(lo));
        // the flows at v: on the flat stretch they give the target's qmA; interpolate in the
        // segment that holds v
        let k = (0..nu - 1).find(|&k| v <= u[k + 1]).unwrap_or(nu - 2);
        let sk = ((v - u[k]) / (u[k + 1] - u[k])).clamp_to(T::ZERO, T::ONE);
        at_voltage(v, InverseStatus::Exact, k, sk)
    }
}

/// The \[Abry16\] law on one 5/3 proportional valve.
impl<T: Real, S: AsRef<[T]>> Controller<T> for SingleValveController<T, S> {
    const COMMAND: CommandKind = CommandKind::Proportional;
    const TERM_NAMES: &'static [&'static str] = &BACKSTEPPING_TERM_NAMES;

    #[inline]
    fn sample_period_s(&self) -> T {
        self.law.sample_period_s()
    }

    fn step(&mut self, m: &Measurement<T>, r: &References<T>, terms: &mut [T]) -> Control<T> {
        let out = SingleValveController::step(self, m, &r.motion);
        write_terms(terms, &out.law.terms());
        Control { command: Command::Proportional { voltage_v: out.voltage_v }, fault: out.law.fault }
    }

    forward_to_law!();
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::BacksteppingParams;
    use crate::flow::default_table;

    fn ctl() -> SingleValveController<f64, [f64; crate::flow::DEFAULT_TABLE_LEN]> {
        let law = Backstepping::new(BacksteppingParams::<f64>::default()).unwrap();
        SingleValveController::new(law, default_table::<f64>()).unwrap()
    }

    fn meas(y: f64, pp: f64, pn: f64) -> Measurement<f64> {
        Measurement { position_m: y, velocity_m_s: 0.0, pressure_p_pa: pp, pressure_n_pa: pn }
    }

    #[test]
    fn the_voltage_gives_the_law_its_active_flow_when_it_is_reachable() {
        let mut c = ctl();
        let r = Reference { stiffness_n_per_m: 3e5, ..Reference::default() };
        let mut exact = 0;
        for k in 0..200 {
            let y = -0.02 + 2e-4 * k as f64;
            let m = meas(y * 0.05, 3e5 + 1e3 * k as f64, 5e5 - 1e3 * k as f64);
            let o = c.step(&m, &r);
            assert!(!o.law.fault.is_fault());
            let (vp, vn) = c.law().cylinder().volumes(m.position_m);
            let tr = c.law().cylinder().transform();
            let want = tr.to_at(vp, vn, o.law.flows).qm_a_kg_s;
            let got = tr.to_at(vp, vn, o.valve_flows).qm_a_kg_s;
            if o.status == InverseStatus::Exact {
                exact += 1;
                assert!((got - want).abs() <= 1e-9 * want.abs().max(1e-3), "{k}: {got} vs {want}");
            } else {
                // saturated: the end voltage, with the valve's extreme flow
                assert!(o.voltage_v == 0.0 || o.voltage_v == 10.0);
            }
        }
        assert!(exact > 100);
    }

    #[test]
    fn a_fault_centres_the_spool_and_an_asymmetric_table_is_refused() {
        let mut c = ctl();
        let r = Reference { stiffness_n_per_m: 3e5, ..Reference::default() };
        let o = c.step(&meas(f64::NAN, 3e5, 3e5), &r);
        assert!(o.law.fault.is_fault());
        assert_eq!(o.voltage_v, 5.0);
        // a table centred at 4 V on a 0-10 V axis
        let t = default_table::<f64>();
        let shifted = FlowTable::from_axes(t.pressures_pa(), t.voltages_v(), t.flows_kg_s(), 4.0).unwrap();
        let law = Backstepping::new(BacksteppingParams::<f64>::default()).unwrap();
        assert_eq!(SingleValveController::new(law, shifted).unwrap_err().field(), "voltages_v");
    }
}
