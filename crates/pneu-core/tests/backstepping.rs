//! Closed-loop properties of the \[Abry16\] law on its own model, faults, precision, robustness.
#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

use pneu_core::control::{Backstepping, BacksteppingParams, Fault, Measurement, Reference, ServoController};
use pneu_core::flow::{InverseStatus, default_table};
use pneu_core::reference::{Sine, StiffnessRamp};
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

fn law() -> Backstepping<f64> {
    Backstepping::new(BacksteppingParams::default()).unwrap()
}

/// The \[Abry16\] bench's law on `CylinderParams::single_rod_example`.
fn single_rod_params() -> BacksteppingParams<f64> {
    BacksteppingParams { cylinder: pneu_core::CylinderParams::single_rod_example(), ..BacksteppingParams::default() }
}

fn reference(t: f64) -> Reference<f64> {
    let s = Sine::new(0.002, 0.005, 2.0, 0.4).unwrap().sample(t);
    let k = StiffnessRamp::new(2e5, 4e5, 0.0, 10.0).unwrap().sample(t);
    Reference {
        position_m: s.position_m,
        velocity_m_s: s.velocity_m_s,
        acceleration_m_s2: s.acceleration_m_s2,
        jerk_m_s3: s.jerk_m_s3,
        stiffness_n_per_m: k.stiffness_n_per_m,
        stiffness_rate_n_per_m_s: k.stiffness_rate_n_per_m_s,
    }
}

/// State (y, v, pP, pN, z3i), its time derivative under the law applied to the model (1)-(5)
/// with Fext = 0, and the errors as a function of (state, t).
struct Flow {
    c: Backstepping<f64>,
}

impl Flow {
    fn deriv(&self, x: [f64; 5], t: f64) -> [f64; 5] {
        let cyl = self.c.cylinder();
        let m = Measurement { position_m: x[0], velocity_m_s: x[1], pressure_p_pa: x[2], pressure_n_pa: x[3] };
        let r = reference(t);
        let e = self.c.errors(&m, &r);
        let at = self.c.law(&m, &r, &e, x[4]);
        let (vp, vn) = cyl.volumes(x[0]);
        let q = cyl.transform().from_at(vp, vn, at);
        let (dpp, dpn) = cyl.pressure_rates(x[0], x[1], x[2], x[3], q);
        [x[1], cyl.acceleration(x[1], cyl.force(x[2], x[3]), 0.0), dpp, dpn, e.z3_n]
    }
    fn errors(&self, x: [f64; 5], t: f64) -> pneu_core::control::Errors<f64> {
        let m = Measurement { position_m: x[0], velocity_m_s: x[1], pressure_p_pa: x[2], pressure_n_pa: x[3] };
        self.c.errors(&m, &reference(t))
    }
    /// (state, t) -> value, differentiated centrally along the closed-loop flow.
    fn ddt(&self, x: [f64; 5], t: f64, f: impl Fn([f64; 5], f64) -> f64) -> f64 {
        // Richardson-extrapolated central difference, O(h^4): with h = 1e-4 s the truncation
        // (~h^4·d^5z/dt^5) and the rounding (~1e-16·|z|/h) are both below 1e-6 N/s here.
        let d = self.deriv(x, t);
        let at = |s: f64| {
            let mut y = x;
            for i in 0..5 {
                y[i] += s * d[i];
            }
            f(y, t + s)
        };
        let central = |h: f64| (at(h) - at(-h)) / (2.0 * h);
        let h = 1e-4;
        (4.0 * central(h / 2.0) - central(h)) / 3.0
    }
}

/// Checks the closed-loop error dynamics of (28) and (31) at state `x` and time `t` for the
/// law built from `p` (see `error_dynamics_follow_the_design` for the tolerances).
fn error_dynamics(p: BacksteppingParams<f64>, x: [f64; 5], t: f64) -> Result<(), TestCaseError> {
    let fl = Flow { c: Backstepping::new(p).unwrap() };
    let z3i = x[4];
    let e = fl.errors(x, t);
    let m = p.cylinder.mass_kg;
    let dz3 = fl.ddt(x, t, |s, tt| fl.errors(s, tt).z3_n);
    let want3 = -e.z2_m_s / m - p.c3_per_s * e.z3_n - p.ki_per_s2 * z3i;
    // tight enough to see the small coupling term -z2/M (of order 1e-4..2e-3 N/s)
    let scale3 = (p.c3_per_s * e.z3_n).abs() + (p.ki_per_s2 * z3i).abs();
    prop_assert!((dz3 - want3).abs() <= 1e-11 * scale3 + 2e-5, "dz3 {} want {} diff {}", dz3, want3, dz3 - want3);
    let dz4 = fl.ddt(x, t, |s, tt| fl.errors(s, tt).z4_n_per_m);
    let want4 = -p.c4_per_s * e.z4_n_per_m;
    prop_assert!((dz4 - want4).abs() <= 1e-6 * (want4.abs() + 1e5), "dz4 {} want {}", dz4, want4);
    // dKpneu/dt = dKd/dt - C4*z4
    let dk = fl.ddt(x, t, |s, tt| fl.errors(s, tt).kpneu_n_per_m);
    let want_k = reference(t).stiffness_rate_n_per_m_s - p.c4_per_s * e.z4_n_per_m;
    prop_assert!((dk - want_k).abs() <= 1e-6 * (want_k.abs() + 1e5));
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, rng_seed: RngSeed::Fixed(42), failure_persistence: None, ..ProptestConfig::default() })]

    /// The law makes dz3/dt = -z2/M - C3*z3 - Ki*z3i, (28), and dKpneu/dt = dKd/dt - C4*z4, i.e.
    /// dz4/dt = -C4*z4, (31). |v| > vL so that dFdry/dt = 0 (erratum A7). The tolerances sit
    /// above the finite-difference error (see `ddt`) and below the smallest term of the
    /// design, the coupling -z2/M (a wrong f2 in (29), erratum A4, fails this test).
    #[test]
    fn error_dynamics_follow_the_design(
        y in -0.02_f64..0.02, vabs in 0.006_f64..0.3, vneg in any::<bool>(),
        pp in 1.5e5_f64..6.5e5, pn in 1.5e5_f64..6.5e5, z3i in -5.0_f64..5.0, t in 0.1_f64..9.0,
    ) {
        let v = if vneg { -vabs } else { vabs };
        error_dynamics(BacksteppingParams::default(), [y, v, pp, pn, z3i], t)?;
    }

    /// The same design holds on a single-rod cylinder, whose law solves (31) on the general
    /// stiffness channel (`pneu_core::cylinder` docs): same tolerances, same reasons.
    #[test]
    fn single_rod_error_dynamics_follow_the_design(
        y in -0.02_f64..0.02, vabs in 0.006_f64..0.3, vneg in any::<bool>(),
        pp in 1.5e5_f64..6.5e5, pn in 1.5e5_f64..6.5e5, z3i in -5.0_f64..5.0, t in 0.1_f64..9.0,
    ) {
        let v = if vneg { -vabs } else { vabs };
        error_dynamics(single_rod_params(), [y, v, pp, pn, z3i], t)?;
    }

    /// Lyapunov function V = (z1² + z2² + z3² + Ki*z3i² + z4²)/2 of \[Abry16\] Sec. VI has
    /// dV/dt = -C1*z1² - C2*z2² - C3*z3² - C4*z4² <= 0 along the closed loop.
    #[test]
    fn lyapunov_derivative_is_negative(
        y in -0.02_f64..0.02, vabs in 0.006_f64..0.3, vneg in any::<bool>(),
        pp in 1.5e5_f64..6.5e5, pn in 1.5e5_f64..6.5e5, z3i in -5.0_f64..5.0, t in 0.1_f64..9.0,
    ) {
        let v = if vneg { -vabs } else { vabs };
        let fl = Flow { c: law() };
        let p = BacksteppingParams::<f64>::default();
        let ki = p.ki_per_s2;
        let lyap = |s: [f64; 5], tt: f64| {
            let e = fl.errors(s, tt);
            0.5 * (e.z1_m.powi(2) + e.z2_m_s.powi(2) + e.z3_n.powi(2) + ki * s[4].powi(2) + e.z4_n_per_m.powi(2))
        };
        let x = [y, v, pp, pn, z3i];
        let e = fl.errors(x, t);
        let tun = fl.c.tuning();
        let want = -tun.c1() * e.z1_m.powi(2) - tun.c2() * e.z2_m_s.powi(2) - p.c3_per_s * e.z3_n.powi(2) - p.c4_per_s * e.z4_n_per_m.powi(2);
        let dv = fl.ddt(x, t, lyap);
        // the closed form holds along the loop's own flow (a finite difference of V, not the
        // law's algebra), and so the measured dV/dt is not positive
        prop_assert!((dv - want).abs() <= 1e-6 * want.abs() + 1e-3, "dV {} want {}", dv, want);
        prop_assert!(dv <= 1e-3, "dV/dt = {} > 0 at {:?}", dv, x);
    }
}

fn meas(y: f64, v: f64, pp: f64, pn: f64) -> Measurement<f64> {
    Measurement { position_m: y, velocity_m_s: v, pressure_p_pa: pp, pressure_n_pa: pn }
}

#[test]
fn faults_give_the_safe_command_and_recover() {
    let mut c = law();
    let r = reference(0.0);
    let good = meas(0.001, 0.0, 4e5, 3.8e5);
    c.step(&good, &r);
    let z3i = c.z3i_n_s();
    let cases = [
        (meas(f64::NAN, 0.0, 4e5, 4e5), Fault::NON_FINITE_MEASUREMENT),
        (meas(0.0, f64::INFINITY, 4e5, 4e5), Fault::NON_FINITE_MEASUREMENT),
        (meas(0.0, 0.0, 0.0, 4e5), Fault::PRESSURE_OUT_OF_RANGE),
        (meas(0.0, 0.0, 4e5, -1.0), Fault::PRESSURE_OUT_OF_RANGE),
        (meas(0.0, 0.0, 4e5, 1.5e6), Fault::PRESSURE_OUT_OF_RANGE),
        (meas(0.025, 0.0, 4e5, 4e5), Fault::POSITION_OUT_OF_RANGE),
        (meas(-0.03, 0.0, 4e5, 4e5), Fault::POSITION_OUT_OF_RANGE),
        (meas(0.0, 50.0, 4e5, 4e5), Fault::VELOCITY_OUT_OF_RANGE),
    ];
    for (m, flag) in cases {
        let out = c.step(&m, &r);
        assert!(out.fault.contains(flag), "{m:?}: {:?}", out.fault);
        assert_eq!((out.flows.qm_p_kg_s, out.flows.qm_n_kg_s), (0.0, 0.0));
        assert_eq!(c.z3i_n_s(), z3i, "integrator must hold during a fault");
    }
    let bad_refs = [
        Reference { position_m: f64::NAN, ..r },
        Reference { position_m: 0.03, ..r },
        Reference { stiffness_n_per_m: 0.0, ..r },
        Reference { jerk_m_s3: f64::INFINITY, ..r },
    ];
    for br in bad_refs {
        assert!(c.step(&good, &br).fault.contains(Fault::INVALID_REFERENCE));
    }
    // recovery: the next valid sample is exactly what an unfaulted twin computes
    let mut twin = law();
    twin.step(&good, &r);
    assert_eq!(c.step(&good, &r), twin.step(&good, &r));

    let mut servo = ServoController::new(law(), default_table());
    let out = servo.step(&meas(f64::NAN, 0.0, 4e5, 4e5), &r);
    assert_eq!((out.voltage_p_v, out.voltage_n_v), (5.0, 5.0));
    assert!(out.law.fault.is_fault());
    assert!(!servo.step(&good, &r).law.fault.is_fault());
}

#[test]
fn real_time_retuning_changes_gains_and_rejects_invalid() {
    let mut c = law();
    c.set_tuning_min_damping(1.5e6).unwrap();
    assert_eq!(c.tuning().kcl_n_per_m(), 1.5e6);
    let before = *c.tuning();
    assert_eq!(c.set_tuning(1e5, 6.8e3).unwrap_err().field(), "bcl_n_s_per_m");
    assert_eq!(c.set_tuning(120.0, 1e4).unwrap_err().field(), "kcl_n_per_m");
    assert_eq!(*c.tuning(), before, "a rejected tuning leaves the old one in place");
}

#[test]
fn saturation_freezes_the_integrator_and_keeps_flows_in_limits() {
    let mut c = law();
    let r = Reference { stiffness_n_per_m: 3e5, ..Reference::default() };
    // 10 mm away from target: the law asks for far more than 25 g/s
    let m = meas(0.01, 0.0, 4e5, 4e5);
    let out = c.step(&m, &r);
    assert!(out.saturated && out.force_saturated);
    assert!(out.flows.qm_p_kg_s.abs() <= 0.025 && out.flows.qm_n_kg_s.abs() <= 0.025);
    assert_eq!(c.z3i_n_s(), 0.0);
    // a small error: no saturation, the integrator moves by Ts*z3
    let m = meas(1e-5, 0.0, 4e5, 4e5);
    let out = c.step(&m, &r);
    assert!(!out.force_saturated);
    assert!((c.z3i_n_s() - 0.002 * out.errors.z3_n).abs() < 1e-15);
}

#[test]
fn stiffness_is_sacrificed_before_force() {
    // Only qmT is out of reach: a large stiffness error at zero position error.
    let mut c = law();
    let r = Reference { stiffness_n_per_m: 4.4e5, stiffness_rate_n_per_m_s: 5e6, ..Reference::default() };
    let m = meas(0.0, 0.0, 2e5, 2e5);
    let out = c.step(&m, &r);
    assert!(out.saturated && !out.force_saturated);
    let cyl = *c.cylinder();
    let (vp, vn) = cyl.volumes(0.0);
    let at = pneu_core::transform::to_at(cyl.params().half_volume_m3, vp, vn, out.flows);
    assert!((at.qm_a_kg_s - out.at.qm_a_kg_s).abs() < 1e-12, "qmA is delivered exactly");
}

#[test]
fn servo_voltages_realise_the_flows() {
    let table = default_table::<f64>();
    let mut s = ServoController::new(law(), table.clone());
    let r = reference(0.3);
    let m = meas(0.003, 0.02, 4.5e5, 3.5e5);
    let out = s.step(&m, &r);
    assert_eq!((out.status_p, out.status_n), (InverseStatus::Exact, InverseStatus::Exact));
    assert!((table.flow(4.5e5, out.voltage_p_v) - out.law.flows.qm_p_kg_s).abs() < 1e-12);
    assert!((table.flow(3.5e5, out.voltage_n_v) - out.law.flows.qm_n_kg_s).abs() < 1e-12);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, rng_seed: RngSeed::Fixed(9), failure_persistence: None, ..ProptestConfig::default() })]

    /// Any finite input (far outside the physical range too): no panic, finite commands
    /// within the limits and the valve range.
    #[test]
    fn any_finite_input_gives_finite_bounded_output(
        y in -1e3_f64..1e3, v in -1e6_f64..1e6, pp in -1e7_f64..1e7, pn in -1e7_f64..1e7,
        yd in -1.0_f64..1.0, vd in -1e3_f64..1e3, ad in -1e6_f64..1e6, jd in -1e12_f64..1e12,
        kd in -1e7_f64..1e7, dkd in -1e12_f64..1e12, z in -1e3_f64..1e3,
    ) {
        let mut s = ServoController::new(law(), default_table());
        let m = meas(y * 1e-4 * z.abs(), v, pp, pn);
        let r = Reference { position_m: yd, velocity_m_s: vd, acceleration_m_s2: ad, jerk_m_s3: jd, stiffness_n_per_m: kd, stiffness_rate_n_per_m_s: dkd };
        for _ in 0..3 {
            let out = s.step(&m, &r);
            prop_assert!(out.law.flows.qm_p_kg_s.is_finite() && out.law.flows.qm_n_kg_s.is_finite());
            prop_assert!(out.law.flows.qm_p_kg_s.abs() <= 0.025 && out.law.flows.qm_n_kg_s.abs() <= 0.025);
            prop_assert!((0.0..=10.0).contains(&out.voltage_p_v) && (0.0..=10.0).contains(&out.voltage_n_v));
            prop_assert!(s.law().z3i_n_s().is_finite());
        }
    }

    /// f32 and f64 agree on realistic states. The f32 inputs carry a relative rounding of
    /// 6e-8; the law amplifies it by at most its gains, so commands agree to 2e-5 kg/s
    /// (0.1 % of the 25 g/s range) and voltages to 2e-3 V (a 12-bit DAC step is 2.4 mV).
    #[test]
    fn f32_and_f64_agree(
        y in -0.02_f64..0.02, v in -0.3_f64..0.3, pp in 1.5e5_f64..6.5e5, pn in 1.5e5_f64..6.5e5,
        t in 0.0_f64..9.0,
    ) {
        let mut s64 = ServoController::new(law(), default_table::<f64>());
        let mut s32 = ServoController::new(Backstepping::new(BacksteppingParams::<f32>::default()).unwrap(), default_table::<f32>());
        let r = reference(t);
        let r32 = Reference {
            position_m: r.position_m as f32, velocity_m_s: r.velocity_m_s as f32,
            acceleration_m_s2: r.acceleration_m_s2 as f32, jerk_m_s3: r.jerk_m_s3 as f32,
            stiffness_n_per_m: r.stiffness_n_per_m as f32, stiffness_rate_n_per_m_s: r.stiffness_rate_n_per_m_s as f32,
        };
        let m = meas(y, v, pp, pn);
        let m32 = Measurement { position_m: y as f32, velocity_m_s: v as f32, pressure_p_pa: pp as f32, pressure_n_pa: pn as f32 };
        for _ in 0..5 {
            let (a, b) = (s64.step(&m, &r), s32.step(&m32, &r32));
            prop_assert_eq!(a.law.fault, b.law.fault);
            prop_assert!((a.law.flows.qm_p_kg_s - b.law.flows.qm_p_kg_s as f64).abs() <= 2e-5, "{:?} {:?}", a.law.flows, b.law.flows);
            prop_assert!((a.law.flows.qm_n_kg_s - b.law.flows.qm_n_kg_s as f64).abs() <= 2e-5);
            if a.status_p == InverseStatus::Exact && b.status_p == InverseStatus::Exact {
                prop_assert!((a.voltage_p_v - b.voltage_p_v as f64).abs() <= 2e-3, "{} {}", a.voltage_p_v, b.voltage_p_v);
            }
            if a.status_n == InverseStatus::Exact && b.status_n == InverseStatus::Exact {
                prop_assert!((a.voltage_n_v - b.voltage_n_v as f64).abs() <= 2e-3);
            }
        }
    }
}

#[test]
fn force_observer_adds_the_fext_flow_and_leaves_fd_alone() {
    // piston held at 1 mm with 400 N of pneumatic force: at rest the observer's estimate
    // converges to Fpneu - friction(0) = 400 N (the external force holding the piston)
    let p = BacksteppingParams { force_observer_rad_s: Some(300.0), ..BacksteppingParams::default() };
    let mut with = Backstepping::new(p).unwrap();
    let plain = law();
    let s = with.cylinder().params().area_m2;
    let (pp, pn) = (4e5 + 200.0 / s, 4e5 - 200.0 / s);
    let m = meas(1e-3, 0.0, pp, pn);
    let r = Reference { stiffness_n_per_m: 3e5, ..Reference::default() };
    let mut out = with.step(&m, &r);
    for _ in 0..400 {
        out = with.step(&m, &r);
    }
    let fhat = out.external_force_n;
    assert!((fhat - 400.0).abs() < 1e-6, "F̂ = {fhat}");
    // same errors (Fd unchanged), and qmA differs by exactly (C1 + C2 - b/M)*F̂/B1
    let e = plain.errors(&m, &r);
    assert_eq!(out.errors, e);
    let base = plain.law(&m, &r, &e, out.z3i_n_s);
    let t = plain.tuning();
    let cp = plain.cylinder().params();
    let want = (t.c1() + t.c2() - cp.viscous_n_s_per_m / cp.mass_kg) * fhat / plain.cylinder().constants().b1;
    let got = out.at.qm_a_kg_s - base.qm_a_kg_s;
    assert!((got - want).abs() <= 1e-12 * want.abs().max(1e-9), "dqmA {got} vs {want}");
    // bad bandwidths are rejected by name
    for bad in [0.0, -1.0, f64::NAN] {
        let p = BacksteppingParams { force_observer_rad_s: Some(bad), ..BacksteppingParams::default() };
        assert_eq!(Backstepping::new(p).unwrap_err().field(), "force_observer_rad_s");
    }
    // a fault leaves the estimate alone
    let before = with.observer().unwrap().estimate();
    assert!(with.step(&meas(f64::NAN, 0.0, pp, pn), &r).fault.is_fault());
    assert_eq!(with.observer().unwrap().estimate(), before);
}

#[test]
fn params_rebuild_the_same_law() {
    use pneu_core::control::{Backstepping, BacksteppingParams};
    let p = BacksteppingParams::<f64> {
        force_gain_budget_per_s: Some(400.0),
        force_observer_rad_s: Some(300.0),
        ..Default::default()
    };
    let mut a = Backstepping::new(p).unwrap();
    a.set_tuning_min_damping(1e6).unwrap();
    let q = a.params();
    assert_eq!(q.kcl_n_per_m, 1e6);
    assert_eq!(q.force_observer_rad_s, Some(300.0));
    assert_eq!(BacksteppingParams { kcl_n_per_m: p.kcl_n_per_m, bcl_n_s_per_m: p.bcl_n_s_per_m, ..q }, p);
    let b = Backstepping::new(q).unwrap();
    assert_eq!(a.force_gains(), b.force_gains());
}

#[test]
fn single_valve_faults_centre_the_spool_and_recover() {
    use pneu_core::control::SingleValveController;
    let r = reference(0.0);
    let good = meas(0.001, 0.0, 4e5, 3.8e5);
    let mut c = SingleValveController::new(law(), default_table()).unwrap();
    let mut twin = SingleValveController::new(law(), default_table()).unwrap();
    c.step(&good, &r);
    twin.step(&good, &r);
    for m in
        [meas(f64::NAN, 0.0, 4e5, 4e5), meas(0.0, 0.0, 0.0, 4e5), meas(0.03, 0.0, 4e5, 4e5), meas(0.0, 50.0, 4e5, 4e5)]
    {
        let out = c.step(&m, &r);
        assert!(out.law.fault.is_fault(), "{m:?}");
        assert_eq!(out.voltage_v, 5.0);
    }
    assert!(c.step(&good, &Reference { position_m: f64::NAN, ..r }).law.fault.contains(Fault::INVALID_REFERENCE));
    // recovery: the next valid sample is what an unfaulted twin computes
    assert_eq!(c.step(&good, &r), twin.step(&good, &r));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, rng_seed: RngSeed::Fixed(11), failure_persistence: None, ..ProptestConfig::default() })]

    /// The single-valve law under any finite input: no panic, a voltage inside the valve's
    /// range, finite flows; and where the inverse is exact, the table's flows at that voltage
    /// give the law's active flow (S2), (S4).
    #[test]
    fn single_valve_any_finite_input_gives_a_bounded_voltage(
        y in -1e3_f64..1e3, v in -1e6_f64..1e6, pp in -1e7_f64..1e7, pn in -1e7_f64..1e7,
        yd in -1.0_f64..1.0, kd in -1e7_f64..1e7, z in -1e3_f64..1e3,
    ) {
        use pneu_core::control::SingleValveController;
        use pneu_core::transform::to_at;
        let mut s = SingleValveController::new(law(), default_table()).unwrap();
        let m = meas(y * 1e-4 * z.abs(), v, pp, pn);
        let r = Reference { position_m: yd, stiffness_n_per_m: kd, ..Reference::default() };
        for _ in 0..3 {
            let out = s.step(&m, &r);
            prop_assert!((0.0..=10.0).contains(&out.voltage_v), "{}", out.voltage_v);
            prop_assert!(out.valve_flows.qm_p_kg_s.is_finite() && out.valve_flows.qm_n_kg_s.is_finite());
            prop_assert!(s.law().z3i_n_s().is_finite());
            if out.status == InverseStatus::Exact && !out.law.fault.is_fault() {
                let cyl = s.law().cylinder();
                let (vp, vn) = cyl.volumes(m.position_m);
                let v0 = cyl.params().half_volume_m3;
                let (want, got) = (to_at(v0, vp, vn, out.law.flows).qm_a_kg_s, to_at(v0, vp, vn, out.valve_flows).qm_a_kg_s);
                prop_assert!((want - got).abs() <= 1e-9 + 1e-9 * want.abs(), "{} {}", want, got);
            }
        }
    }
}
