//! The backstepping position and stiffness controller of \[Abry16\], eq. (16)-(32).
//!
//! Per sample it takes the measured `(y, v, pP, pN)` and the references
//! `(yd, vd, ad, jd, Kd, dKd/dt)` and returns the chamber mass flows `(qmP, qmN)` through the
//! inverse A-T transform (32). A flow table (see [`crate::control::ServoController`]) turns the
//! flows into valve voltages.
//!
//! # Tuning guide for `C3`, `Ki`, `C4`
//! With the law applied, the force error obeys `dz3/dt = -z2/M - C3*z3 - Ki*z3i`, so
//! `s² + C3*s + Ki` sets the force loop: pick `Ki = C3²/4` for a double root at `-C3/2`. The
//! tuning of (36)-(42) assumes `z3 ≈ 0` (Sec. VII-B), so keep `C3/2` above the position-loop
//! frequency `sqrt(Kcl/M)` but well below the valve bandwidth and the sample rate: the defaults
//! (`C3` = 200 1/s, `Ki` = 1e4 1/s², double root at 100 rad/s) suit the 500 Hz \[Abry16\] bench
//! with valves of a few ms lag. `C4` sets `dz4/dt = dKd/dt - C4*z4`; stiffness precision is
//! less critical (Sec. VIII-F), so `C4` can be smaller (default 30 1/s).

use crate::Real;
use crate::control::controller::{Controller, write_state, write_terms};
use crate::control::fault::Fault;
use crate::control::observer::ForceObserver;
use crate::control::signals::{Command, CommandKind, Control, Measurement, MeasurementBounds, Reference, References};
use crate::control::tuning::{Tuning, min_damping};
use crate::cylinder::{Cylinder, CylinderParams};
use crate::error::{ParamError, non_negative, positive};
use crate::transform::{AtFlows, ChamberFlows};

/// Parameters of the backstepping controller (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize), serde(deny_unknown_fields))]
pub struct BacksteppingParams<T> {
    /// The controller's model of the cylinder (it need not equal the plant).
    pub cylinder: CylinderParams<T>,
    /// Initial closed-loop stiffness `Kcl` (N/m), eq. (36). Default 5e5 (test 2).
    pub kcl_n_per_m: T,
    /// Initial closed-loop damping `Bcl` (N·s/m), eq. (39). Default: the (43) minimum for the
    /// default `Kcl` and `M`, 15 810 N·s/m.
    pub bcl_n_s_per_m: T,
    /// Force-error gain `C3` (1/s), eq. (28). Default 200.
    pub c3_per_s: T,
    /// Force-error integral gain `Ki` (1/s²), eq. (27). Default `C3²/4` = 1e4. May be 0.
    pub ki_per_s2: T,
    /// Stiffness-error gain `C4` (1/s), eq. (31). Default 30.
    pub c4_per_s: T,
    /// Largest mass flow magnitude per chamber (kg/s). Default 0.025, about what an
    /// MPYE-5-1/8-HF delivers (Fig. 3).
    pub max_flow_kg_s: T,
    /// Sample period `Ts` (s). Default 0.002 (500 Hz, Sec. IX).
    pub sample_period_s: T,
    /// Largest plausible velocity magnitude (m/s); beyond it the sample is a fault. Default 5,
    /// above any speed a 50 mm-stroke pneumatic cylinder reaches (typically <= 2 m/s).
    pub max_velocity_m_s: T,
    /// Optional budget (1/s) for the force loop's proportional gain `C1 + C2 + C3` of (29).
    /// `C1 + C2 = Bcl/M` grows with `Kcl`; with a budget, `C3` is lowered to
    /// `max(budget - (C1 + C2), C3/4)` and `Ki` scaled to keep `Ki/C3²`, so that valve lag and
    /// sampling do not turn high-`Kcl` settings into limit cycles (erratum A10). Default `None`
    /// (the paper's fixed `C3`, `Ki`).
    pub force_gain_budget_per_s: Option<T>,
    /// Optional bandwidth `L` (rad/s) of a [`ForceObserver`] of the external force (not in
    /// \[Abry16\]). The law (28) assumes `Fext = 0`; a force on the piston then drives the force
    /// error as `dz3/dt = ... - (C1 + C2 - b/M)*Fext`, which only the slow integral `z3i` can
    /// absorb, so a force step opens a large `z3` transient (Fig. 10). With the observer, the
    /// law adds the flow that cancels this term, `qmA += (C1 + C2 - b/M)*F̂/B1`. `Fd` (22) is
    /// unchanged, so the designed `Kcl`, `Bcl` are too. Default `None`.
    ///
    /// The estimate also holds the friction the model (5) misses; near stiction, with an
    /// unfiltered velocity and a high `Kcl`, that feedback can end in a stick-slip limit cycle
    /// (measured on the realistic bench with exact sensors at 200-250 rad/s above `Kcl` ≈ 1e6
    /// N/m). At 300 rad/s the whole test-6 range settles with exact and with bench sensors.
    pub force_observer_rad_s: Option<T>,
}

impl<T: Real> Default for BacksteppingParams<T> {
    fn default() -> Self {
        let cylinder = CylinderParams::<T>::default();
        let kcl = T::from_f64(5e5);
        BacksteppingParams {
            cylinder,
            kcl_n_per_m: kcl,
            bcl_n_s_per_m: min_damping(cylinder.mass_kg, kcl),
            c3_per_s: T::from_f64(200.0),
            ki_per_s2: T::from_f64(1e4),
            c4_per_s: T::from_f64(30.0),
            max_flow_kg_s: T::from_f64(0.025),
            sample_period_s: T::from_f64(0.002),
            max_velocity_m_s: T::from_f64(5.0),
            force_gain_budget_per_s: None,
            force_observer_rad_s: None,
        }
    }
}

/// The error variables of the backstepping design, eq. (16)-(31), at one sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Errors<T> {
    /// `z1 = y - yd` (m), eq. (16).
    pub z1_m: T,
    /// `z2 = v - vd + C1*z1` (m/s), eq. (19).
    pub z2_m_s: T,
    /// `z3 = Fpneu - Fd` (N), eq. (23).
    pub z3_n: T,
    /// `z4 = Kpneu - Kd` (N/m), eq. (31).
    pub z4_n_per_m: T,
    /// Desired force `Fd` (N), eq. (22).
    pub fd_n: T,
    /// Measured pneumatic force `Fpneu` (N), eq. (3).
    pub fpneu_n: T,
    /// Measured pneumatic stiffness `Kpneu` (N/m), eq. (14).
    pub kpneu_n_per_m: T,
}

/// Flow limits per chamber (kg/s), `min <= 0 <= max`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlowLimits<T> {
    /// `(min, max)` for chamber P (kg/s).
    pub p_kg_s: (T, T),
    /// `(min, max)` for chamber N (kg/s).
    pub n_kg_s: (T, T),
}

/// What one controller sample returns: the command and every intermediate term, for logging.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BacksteppingOutput<T> {
    /// Commanded chamber flows `(qmP, qmN)` after the limits (kg/s); zero on a fault.
    pub flows: ChamberFlows<T>,
    /// The law's transformed flows `(qmA, qmT)` before the limits (kg/s), eq. (28), (31).
    pub at: AtFlows<T>,
    /// The error variables.
    pub errors: Errors<T>,
    /// Integral `z3i` of the force error (N·s), eq. (26), used in this sample.
    pub z3i_n_s: T,
    /// The [`ForceObserver`]'s estimate of `Fext` (N) used in this sample; 0 without one.
    pub external_force_n: T,
    /// `true` when a limit changed the commanded flows.
    pub saturated: bool,
    /// `true` when the limits prevented the active flow `qmA`; the integrator was frozen.
    pub force_saturated: bool,
    /// Fault flags; when any is set `flows` is the safe command (both zero).
    pub fault: Fault,
}

/// Names, with units, of [`BacksteppingOutput::terms`] in order: for logs and bindings.
pub const BACKSTEPPING_TERM_NAMES: [&str; 14] = [
    "qm_p_kg_s",
    "qm_n_kg_s",
    "qm_a_kg_s",
    "qm_t_kg_s",
    "z1_m",
    "z2_m_s",
    "z3_n",
    "z3i_n_s",
    "z4_n_per_m",
    "fd_n",
    "fpneu_n",
    "kpneu_n_per_m",
    "fext_hat_n",
    "fault_bits",
];

impl<T: Real> BacksteppingOutput<T> {
    /// Names, with units, of [`BacksteppingOutput::terms`] in order: for logs and bindings.
    pub const TERM_NAMES: [&'static str; 14] = BACKSTEPPING_TERM_NAMES;

    /// The sample's command and intermediate terms as one flat array, in the order of
    /// [`BacksteppingOutput::TERM_NAMES`] (the fault bits as a number).
    pub fn terms(&self) -> [T; 14] {
        let e = &self.errors;
        [
            self.flows.qm_p_kg_s,
            self.flows.qm_n_kg_s,
            self.at.qm_a_kg_s,
            self.at.qm_t_kg_s,
            e.z1_m,
            e.z2_m_s,
            e.z3_n,
            self.z3i_n_s,
            e.z4_n_per_m,
            e.fd_n,
            e.fpneu_n,
            e.kpneu_n_per_m,
            self.external_force_n,
            T::from_f64(f64::from(self.fault.bits())),
        ]
    }
}

/// The \[Abry16\] backstepping controller with real-time `(Kcl, Bcl)` tuning.
///
/// ```
/// use pneu_core::control::{Backstepping, BacksteppingParams, Measurement, Reference};
/// let mut c = Backstepping::new(BacksteppingParams::<f64>::default()).unwrap();
/// let m = Measurement { position_m: 0.0, velocity_m_s: 0.0, pressure_p_pa: 4e5, pressure_n_pa: 4e5 };
/// let r = Reference { stiffness_n_per_m: 3e5, ..Reference::default() };
/// let out = c.step(&m, &r);
/// assert!(!out.fault.is_fault());
/// // at rest on target with equal pressures: the force error is zero, only stiffness acts
/// assert!(out.errors.z3_n.abs() < 1e-9);
/// c.set_tuning(1e6, 3e4).unwrap(); // Kcl may change between any two samples
/// assert!(c.set_tuning(100.0, 3e4).is_err()); // Kcl <= M is rejected
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Backstepping<T> {
    cyl: Cylinder<T>,
    tuning: Tuning<T>,
    c3: T,
    ki: T,
    c4: T,
    qmax: T,
    ts: T,
    vmax: T,
    budget: Option<T>,
    c3_eff: T,
    ki_eff: T,
    z3i: T,
    observer: Option<ForceObserver<T>>,
}

impl<T: Real> Backstepping<T> {
    /// Validates the parameters: the cylinder, `(Kcl, Bcl)` against (43), `C3 > 0`, `Ki >= 0`,
    /// `C4 > 0`, `max_flow_kg_s > 0`, `sample_period_s > 0`, `max_velocity_m_s > 0`, and the
    /// optional `force_gain_budget_per_s > 0` and `force_observer_rad_s > 0`.
    pub fn new(p: BacksteppingParams<T>) -> Result<Self, ParamError> {
        let cyl = Cylinder::new(p.cylinder)?;
        let tuning = Tuning::new(p.cylinder.mass_kg, p.kcl_n_per_m, p.bcl_n_s_per_m)?;
        let ts = positive("sample_period_s", p.sample_period_s)?;
        let observer = match p.force_observer_rad_s {
            Some(l) => Some(ForceObserver::new(l, ts, p.cylinder.mass_kg)?),
            None => None,
        };
        Ok(Backstepping {
            cyl,
            tuning,
            c3: positive("c3_per_s", p.c3_per_s)?,
            ki: non_negative("ki_per_s2", p.ki_per_s2)?,
            c4: positive("c4_per_s", p.c4_per_s)?,
            qmax: positive("max_flow_kg_s", p.max_flow_kg_s)?,
            ts,
            vmax: positive("max_velocity_m_s", p.max_velocity_m_s)?,
            budget: match p.force_gain_budget_per_s {
                Some(b) => Some(positive("force_gain_budget_per_s", b)?),
                None => None,
            },
            c3_eff: p.c3_per_s,
            ki_eff: p.ki_per_s2,
            z3i: T::ZERO,
            observer,
        }
        .scheduled())
    }

    /// Recomputes the effective `C3`, `Ki` from the budget and the current tuning.
    fn scheduled(mut self) -> Self {
        let (c3, ki) = (self.c3, self.ki);
        (self.c3_eff, self.ki_eff) = match self.budget {
            None => (c3, ki),
            Some(b) => {
                let c12 = self.tuning.c1() + self.tuning.c2();
                let c3e = (b - c12).min(c3).max(c3 * T::from_f64(0.25));
                (c3e, ki * (c3e / c3) * (c3e / c3))
            }
        };
        self
    }

    /// The parameters this law was built from, with the current tuning `(Kcl, Bcl)`: what
    /// rebuilds the same law elsewhere (another precision, a firmware).
    pub fn params(&self) -> BacksteppingParams<T> {
        BacksteppingParams {
            cylinder: *self.cyl.params(),
            kcl_n_per_m: self.tuning.kcl_n_per_m(),
            bcl_n_s_per_m: self.tuning.bcl_n_s_per_m(),
            c3_per_s: self.c3,
            ki_per_s2: self.ki,
            c4_per_s: self.c4,
            max_flow_kg_s: self.qmax,
            sample_period_s: self.ts,
            max_velocity_m_s: self.vmax,
            force_gain_budget_per_s: self.budget,
            force_observer_rad_s: self.observer.as_ref().map(|o| o.bandwidth_rad_s()),
        }
    }

    /// The `(C3, Ki)` in use (after the optional force-gain budget).
    pub fn force_gains(&self) -> (T, T) {
        (self.c3_eff, self.ki_eff)
    }

    /// The controller's cylinder model.
    #[inline]
    pub fn cylinder(&self) -> &Cylinder<T> {
        &self.cyl
    }
    /// The current tuning.
    #[inline]
    pub fn tuning(&self) -> &Tuning<T> {
        &self.tuning
    }
    /// The sample period `Ts` (s).
    #[inline]
    pub fn sample_period_s(&self) -> T {
        self.ts
    }
    /// The integrator state `z3i` (N·s).
    #[inline]
    pub fn z3i_n_s(&self) -> T {
        self.z3i
    }
    /// The symmetric default flow limits `±max_flow_kg_s` for both chambers.
    #[inline]
    pub fn default_limits(&self) -> FlowLimits<T> {
        FlowLimits { p_kg_s: (-self.qmax, self.qmax), n_kg_s: (-self.qmax, self.qmax) }
    }

    /// Changes `(Kcl, Bcl)` for the next sample, validated by (43). On error the tuning is kept.
    pub fn set_tuning(&mut self, kcl_n_per_m: T, bcl_n_s_per_m: T) -> Result<(), ParamError> {
        self.tuning = Tuning::new(self.tuning.mass_kg(), kcl_n_per_m, bcl_n_s_per_m)?;
        *self = self.scheduled();
        Ok(())
    }

    /// Changes `Kcl` with the minimal `Bcl` of (43) (the paper's "Bcl minimal").
    pub fn set_tuning_min_damping(&mut self, kcl_n_per_m: T) -> Result<(), ParamError> {
        self.tuning = Tuning::with_min_damping(self.tuning.mass_kg(), kcl_n_per_m)?;
        *self = self.scheduled();
        Ok(())
    }

    /// Clears the integrator `z3i` and the force observer.
    pub fn reset(&mut self) {
        self.z3i = T::ZERO;
        if let Some(o) = self.observer.as_mut() {
            o.reset();
        }
    }

    /// The force observer, if configured.
    #[inline]
    pub fn observer(&self) -> Option<&ForceObserver<T>> {
        self.observer.as_ref()
    }

    /// The plausibility bounds of a measurement ([`MeasurementBounds::of`]): the model's
    /// stroke, pressures from a hundredth of its exhaust to twice its supply,
    /// `max_velocity_m_s`.
    #[inline]
    pub fn bounds(&self) -> MeasurementBounds<T> {
        let p = self.cyl.params();
        MeasurementBounds::of(p.half_stroke_m, p.supply_pressure_pa, p.exhaust_pressure_pa, self.vmax)
    }

    /// Checks a measurement (see [`MeasurementBounds::check`]) and a reference (finite, `yd`
    /// inside the stroke, `Kd > 0`); returns the faults found.
    pub fn check(&self, m: &Measurement<T>, r: &Reference<T>) -> Fault {
        let p = self.cyl.params();
        let mut f = self.bounds().check(m);
        let rv = [
            r.position_m,
            r.velocity_m_s,
            r.acceleration_m_s2,
            r.jerk_m_s3,
            r.stiffness_n_per_m,
            r.stiffness_rate_n_per_m_s,
        ];
        if !rv.iter().all(|x| x.is_finite())
            || !(r.position_m.abs() < p.half_stroke_m)
            || !(r.stiffness_n_per_m > T::ZERO)
        {
            f |= Fault::INVALID_REFERENCE;
        }
        f
    }

    /// The error variables (16)-(31) at a valid sample, without touching the integrator.
    pub fn errors(&self, m: &Measurement<T>, r: &Reference<T>) -> Errors<T> {
        let p = self.cyl.params();
        let (c1, c2) = (self.tuning.c1(), self.tuning.c2());
        let (y, v) = (m.position_m, m.velocity_m_s);
        let fpneu = self.cyl.force(m.pressure_p_pa, m.pressure_n_pa);
        let kpneu = self.cyl.stiffness(y, m.pressure_p_pa, m.pressure_n_pa);
        let z1 = y - r.position_m;
        let z2 = v - r.velocity_m_s + c1 * z1;
        // (22): Fd = M*(ad - z2*(C1+C2) + z1*(C1² - 1)) + b*v + Fdry(v)
        let fd = p.mass_kg * (r.acceleration_m_s2 - z2 * (c1 + c2) + z1 * (c1 * c1 - T::ONE)) + self.cyl.friction(v);
        Errors {
            z1_m: z1,
            z2_m_s: z2,
            z3_n: fpneu - fd,
            z4_n_per_m: kpneu - r.stiffness_n_per_m,
            fd_n: fd,
            fpneu_n: fpneu,
            kpneu_n_per_m: kpneu,
        }
    }

    /// The law's transformed flows `(qmA, qmT)`, eq. (28)-(29) and (31), for given errors and
    /// integrator state. Pure: used by [`Backstepping::step`] and by the analytic tests.
    pub fn law(&self, m: &Measurement<T>, r: &Reference<T>, e: &Errors<T>, z3i_n_s: T) -> AtFlows<T> {
        let qma = self.active_flow(m, r, e, z3i_n_s);
        self.with_total_flow(m, r, e, qma)
    }

    /// The active flow `qmA` (kg/s) of (28)-(29).
    fn active_flow(&self, m: &Measurement<T>, r: &Reference<T>, e: &Errors<T>, z3i_n_s: T) -> T {
        let p = self.cyl.params();
        let k = self.cyl.constants();
        let (c1, c2) = (self.tuning.c1(), self.tuning.c2());
        let (mm, b) = (p.mass_kg, p.viscous_n_s_per_m);
        let v = m.velocity_m_s;
        let fdry = self.cyl.friction(v) - b * v;
        // (29) with erratum A4 for f2
        let f0 =
            (mm * mm * r.jerk_m_s3 + mm * e.kpneu_n_per_m * v - b * b * v - b * fdry + b * e.fpneu_n) / (mm * k.b1);
        let f1 = -mm * (c1 * c1 * c1 - T::TWO * c1 - c2) / k.b1;
        let f2 = (mm * mm * (c1 * c1 + c1 * c2 + c2 * c2 - T::ONE) - T::ONE) / (mm * k.b1);
        let f3 = -(c1 + c2 + self.c3_eff) / k.b1;
        let f4 = -self.ki_eff / k.b1;
        f0 + f1 * e.z1_m + f2 * e.z2_m_s + f3 * e.z3_n + f4 * z3i_n_s
    }

    /// `(qmA, qmT)` with the total flow `qmT` (kg/s) of (31) for a given `qmA`.
    fn with_total_flow(&self, m: &Measurement<T>, r: &Reference<T>, e: &Errors<T>, qma: T) -> AtFlows<T> {
        let k = self.cyl.constants();
        let (y, v) = (m.position_m, m.velocity_m_s);
        let want = r.stiffness_rate_n_per_m_s - self.c4 * e.z4_n_per_m;
        if !self.cyl.is_symmetric() {
            // (31) on the general stiffness channel: D + GA*qmA + GT*qmT = dKd/dt - C4*z4
            let ch = self.cyl.stiffness_channel(y, v, m.pressure_p_pa, m.pressure_n_pa);
            let qmt = (want - ch.drift - ch.gain_active * qma) / ch.gain_total;
            return AtFlows { qm_a_kg_s: qma, qm_t_kg_s: qmt };
        }
        // (31)
        let (vp, vn) = self.cyl.volumes(y);
        let qmt = (k.a2 * e.fpneu_n * v + vn * vp * want - k.a1 * e.kpneu_n_per_m * v * y + k.b2 * y * qma) / k.b3;
        AtFlows { qm_a_kg_s: qma, qm_t_kg_s: qmt }
    }

    /// One sample with the symmetric limits `±max_flow_kg_s`. See [`Backstepping::step_with_limits`].
    #[inline]
    pub fn step(&mut self, m: &Measurement<T>, r: &Reference<T>) -> BacksteppingOutput<T> {
        let lim = self.default_limits();
        self.step_with_limits(m, r, &lim)
    }

    /// One control sample: errors, law, inverse A-T transform (32), limits, integrator update.
    ///
    /// Limits give the force priority: when `(qmP, qmN)` leave their limits, `qmT` (stiffness)
    /// is moved first, inside the range that keeps `qmA` exact; only if no `qmT` can do that
    /// are both flows clamped, and then the integrator `z3i` is frozen (anti-windup). The
    /// limits used are the intersection of `lim` with `±max_flow_kg_s`.
    ///
    /// Never panics, never allocates. On a fault (see [`Fault`]) it returns zero flows (both
    /// chambers closed, holding their air) with the flags set, leaves `z3i` unchanged, and
    /// resumes normally at the next valid sample.
    pub fn step_with_limits(
        &mut self,
        m: &Measurement<T>,
        r: &Reference<T>,
        lim: &FlowLimits<T>,
    ) -> BacksteppingOutput<T> {
        let fault = self.check(m, r);
        if fault.is_fault() {
            return BacksteppingOutput { fault, z3i_n_s: self.z3i, ..BacksteppingOutput::default() };
        }
        let e = self.errors(m, r);
        let mut qma = self.active_flow(m, r, &e, self.z3i);
        let mut fext = T::ZERO;
        if let Some(o) = self.observer.as_mut() {
            let p = self.cyl.params();
            let v = m.velocity_m_s;
            fext = o.step(v, e.fpneu_n - self.cyl.friction(v));
            let c12 = self.tuning.c1() + self.tuning.c2();
            qma += (c12 - p.viscous_n_s_per_m / p.mass_kg) * fext / self.cyl.constants().b1;
        }
        let at = self.with_total_flow(m, r, &e, qma);
        if !(at.qm_a_kg_s.is_finite() && at.qm_t_kg_s.is_finite()) {
            // the backstop: the parameters' ranges keep the law finite for checked inputs
            return BacksteppingOutput {
                fault: Fault::NON_FINITE_OUTPUT,
                z3i_n_s: self.z3i,
                ..BacksteppingOutput::default()
            };
        }
        let tr = self.cyl.transform();
        let (vp, vn) = self.cyl.volumes(m.position_m);
        let (plo, phi) = sanitize(lim.p_kg_s, self.qmax);
        let (nlo, nhi) = sanitize(lim.n_kg_s, self.qmax);
        let want = tr.from_at(vp, vn, at);
        let inside =
            |q: ChamberFlows<T>| q.qm_p_kg_s >= plo && q.qm_p_kg_s <= phi && q.qm_n_kg_s >= nlo && q.qm_n_kg_s <= nhi;
        let (flows, saturated, force_saturated) =
            if inside(want) && want.qm_p_kg_s.is_finite() && want.qm_n_kg_s.is_finite() {
                (want, false, false)
            } else {
                // range of qmT keeping both chambers feasible for this qmA, from (32)
                let qa = at.qm_a_kg_s;
                let (lo, hi) = tr.total_flow_range(vp, vn, qa, (plo, phi), (nlo, nhi));
                if lo <= hi && qa.is_finite() {
                    let qt = at.qm_t_kg_s.clamp_to(lo, hi);
                    let q = tr.from_at(vp, vn, AtFlows { qm_a_kg_s: qa, qm_t_kg_s: qt });
                    // rounding may leave q a few ulps outside: clamp (does not change qmA materially)
                    (
                        ChamberFlows {
                            qm_p_kg_s: q.qm_p_kg_s.clamp_to(plo, phi),
                            qm_n_kg_s: q.qm_n_kg_s.clamp_to(nlo, nhi),
                        },
                        true,
                        false,
                    )
                } else {
                    let q = ChamberFlows {
                        qm_p_kg_s: want.qm_p_kg_s.clamp_to(plo, phi),
                        qm_n_kg_s: want.qm_n_kg_s.clamp_to(nlo, nhi),
                    };
                    (q, true, true)
                }
            };
        let z3i_used = self.z3i;
        if !force_saturated {
            let next = self.z3i + self.ts * e.z3_n;
            if next.is_finite() {
                self.z3i = next;
            }
        }
        BacksteppingOutput {
            flows,
            at,
            errors: e,
            z3i_n_s: z3i_used,
            external_force_n: fext,
            saturated,
            force_saturated,
            fault,
        }
    }
}

/// The law alone, commanding ideal flow sources (the controller-model bench, erratum A10).
impl<T: Real> Controller<T> for Backstepping<T> {
    const COMMAND: CommandKind = CommandKind::Flows;
    const TERM_NAMES: &'static [&'static str] = &BACKSTEPPING_TERM_NAMES;

    #[inline]
    fn sample_period_s(&self) -> T {
        self.ts
    }

    fn step(&mut self, m: &Measurement<T>, r: &References<T>, terms: &mut [T]) -> Control<T> {
        let out = Backstepping::step(self, m, &r.motion);
        write_terms(terms, &out.terms());
        Control {
            command: Command::Flows { qm_p_kg_s: out.flows.qm_p_kg_s, qm_n_kg_s: out.flows.qm_n_kg_s },
            fault: out.fault,
        }
    }

    fn reset(&mut self) {
        Backstepping::reset(self);
    }

    /// `[z3i (N·s)]`, then the force observer's state if it has one.
    fn state(&self, out: &mut [T]) -> Option<usize> {
        match self.observer {
            Some(o) => {
                let [f, v0, u0] = o.state();
                write_state(out, &[self.z3i, f, v0, u0])
            }
            None => write_state(out, &[self.z3i]),
        }
    }

    fn set_state(&mut self, s: &[T]) {
        if let Some(z) = s.first() {
            self.z3i = *z;
        }
        if let (Some(o), Some(rest)) = (self.observer.as_mut(), s.get(1..4)) {
            o.set_state([rest[0], rest[1], rest[2]]);
        }
    }

    fn tuning(&self) -> Option<(T, T)> {
        Some((self.tuning.kcl_n_per_m(), self.tuning.bcl_n_s_per_m()))
    }

    fn set_tuning(&mut self, kcl_n_per_m: T, bcl_n_s_per_m: Option<T>) -> Result<(), ParamError> {
        match bcl_n_s_per_m {
            Some(b) => Backstepping::set_tuning(self, kcl_n_per_m, b),
            None => self.set_tuning_min_damping(kcl_n_per_m),
        }
    }
}

/// Intersects caller limits with `±qmax`, and makes them sane (`lo <= 0 <= hi`, finite).
#[inline]
fn sanitize<T: Real>((lo, hi): (T, T), qmax: T) -> (T, T) {
    let lo = if lo.is_finite() { lo.clamp_to(-qmax, T::ZERO) } else { -qmax };
    let hi = if hi.is_finite() { hi.clamp_to(T::ZERO, qmax) } else { qmax };
    (lo, hi)
}
