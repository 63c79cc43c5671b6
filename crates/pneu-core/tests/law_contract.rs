//! The \[Abry16\] law's contract beyond its equations: what each accessor returns, the
//! force-gain schedule, the flow limits' force priority, the integrator it reports and holds,
//! and the state a checkpoint restores. The mutation run recorded in BENCHMARKS.md found these
//! untested by pneu-core's own suite; each test names the mutants it kills.
#![allow(clippy::unwrap_used)]

use pneu_core::control::{
    Backstepping, BacksteppingParams, Controller, Fault, FlowLimits, Measurement, Reference, References,
    ServoController,
};
use pneu_core::flow::default_table;
use pneu_core::transform::to_at;

fn law_with(f: impl FnOnce(&mut BacksteppingParams<f64>)) -> Backstepping<f64> {
    let mut p = BacksteppingParams::default();
    f(&mut p);
    Backstepping::new(p).unwrap()
}

fn meas(y: f64, v: f64, pp: f64, pn: f64) -> Measurement<f64> {
    Measurement { position_m: y, velocity_m_s: v, pressure_p_pa: pp, pressure_n_pa: pn }
}

fn kd(k: f64) -> Reference<f64> {
    Reference { stiffness_n_per_m: k, ..Reference::default() }
}

#[test]
fn accessors_return_the_parameters_they_name() {
    // kills: sample_period_s -> 0 (law, its Controller impl, the servo's), default_limits with
    // a sign deleted, bounds' 2*Ps replaced by 2+Ps
    let c = law_with(|_| {});
    let p = BacksteppingParams::<f64>::default();
    assert_eq!(c.sample_period_s(), 2e-3);
    assert_eq!(Controller::sample_period_s(&c), 2e-3);
    let servo = ServoController::new(c, default_table::<f64>());
    assert_eq!(Controller::sample_period_s(&servo), 2e-3);
    let lim = c.default_limits();
    assert_eq!(lim, FlowLimits { p_kg_s: (-0.025, 0.025), n_kg_s: (-0.025, 0.025) });
    let b = c.bounds();
    assert_eq!(b.max_pressure_pa, 2.0 * p.cylinder.supply_pressure_pa);
    assert_eq!((b.half_stroke_m, b.max_velocity_m_s), (p.cylinder.half_stroke_m, 5.0));
    // the floor: a hundredth of the exhaust pressure, 1 kPa; 3 bar given as 3 is a fault
    assert_eq!(b.min_pressure_pa, 0.01 * p.cylinder.exhaust_pressure_pa);
    let mut c = c;
    let bar =
        pneu_core::control::Measurement { position_m: 0.0, velocity_m_s: 0.0, pressure_p_pa: 3.0, pressure_n_pa: 3.0 };
    let out = c.step(&bar, &pneu_core::control::Reference { stiffness_n_per_m: 3e5, ..Default::default() });
    assert_eq!(out.fault, pneu_core::control::Fault::PRESSURE_OUT_OF_RANGE);
    assert_eq!((out.flows.qm_p_kg_s, out.flows.qm_n_kg_s), (0.0, 0.0));
}

#[test]
fn the_force_gain_budget_schedules_c3_and_ki_by_hand() {
    // C3eff = clamp(budget - (C1 + C2), C3/4, C3), Ki scaled by (C3eff/C3)^2; recomputed at
    // each retune. Kills every arithmetic mutant of `scheduled` and `force_gains -> 0`.
    let mut c = law_with(|p| p.force_gain_budget_per_s = Some(250.0));
    let c12 = c.tuning().c1() + c.tuning().c2();
    // Kcl = 5e5, minimal Bcl: C1 = C2 = 63.24 1/s, so 250 - 126.5 = 123.5 is inside [50, 200]
    let want = 250.0 - c12;
    assert!((50.0..200.0).contains(&want));
    let (c3, ki) = c.force_gains();
    assert!((c3 - want).abs() < 1e-12, "C3eff {c3} against {want}");
    assert!((ki - 1e4 * (want / 200.0).powi(2)).abs() < 1e-9, "Ki {ki}");
    // Kcl = 1e6: C1 + C2 = 178.9, 250 - 178.9 = 71.1, still inside
    c.set_tuning_min_damping(1e6).unwrap();
    let c12 = c.tuning().c1() + c.tuning().c2();
    assert!((c.force_gains().0 - (250.0 - c12)).abs() < 1e-12);
    // Kcl = 2e6 with Bcl of 1e5: the budget is spent, C3 floors at C3/4 and Ki at Ki/16
    c.set_tuning(2e6, 1e5).unwrap();
    assert_eq!(c.force_gains(), (50.0, 1e4 / 16.0));
    // without a budget the gains are the parameters
    assert_eq!(law_with(|_| {}).force_gains(), (200.0, 1e4));
}

#[test]
fn a_reference_on_the_stroke_end_is_invalid() {
    // |yd| < ymax strictly (kills `<` -> `<=` in check)
    let c = law_with(|_| {});
    let ymax = c.cylinder().params().half_stroke_m;
    let m = meas(0.0, 0.0, 4e5, 4e5);
    let at = |yd: f64| c.check(&m, &Reference { position_m: yd, ..kd(3e5) });
    assert_eq!(at(ymax), Fault::INVALID_REFERENCE);
    assert_eq!(at(-ymax), Fault::INVALID_REFERENCE);
    assert_eq!(at(0.999 * ymax), Fault::NONE);
}

#[test]
fn the_output_reports_the_integrator_it_used_and_reset_clears_it() {
    // kills: the output's z3i field deleted (normal and fault paths), reset -> () (law and
    // Controller impl)
    let mut c = law_with(|_| {});
    let m = meas(0.001, 0.0, 4e5, 3.8e5);
    let r = kd(3e5);
    let first = c.step(&m, &r);
    assert_eq!(first.z3i_n_s, 0.0);
    let z3i = c.z3i_n_s();
    assert!((z3i - 2e-3 * first.errors.z3_n).abs() <= 1e-12 * z3i.abs(), "z3i {z3i}");
    let second = c.step(&m, &r);
    assert_eq!(second.z3i_n_s, z3i);
    let bad = c.step(&meas(f64::NAN, 0.0, 4e5, 4e5), &r);
    assert_eq!((bad.fault, bad.z3i_n_s), (Fault::NON_FINITE_MEASUREMENT, c.z3i_n_s()));
    c.reset();
    assert_eq!(c.z3i_n_s(), 0.0);
    c.step(&m, &r);
    assert!(c.z3i_n_s() != 0.0);
    Controller::reset(&mut c);
    assert_eq!(c.z3i_n_s(), 0.0);
    let mut obs = law_with(|p| p.force_observer_rad_s = Some(300.0));
    for _ in 0..3 {
        obs.step(&meas(0.001, 0.01, 4e5, 3.8e5), &r);
    }
    assert!(obs.observer().unwrap().estimate() != 0.0);
    Controller::reset(&mut obs);
    assert_eq!((obs.z3i_n_s(), obs.observer().unwrap().estimate()), (0.0, 0.0));
}

#[test]
fn a_restored_state_continues_the_same_trajectory() {
    // kills: state -> None / Some(0) / Some(1), set_state -> (), the observer's state and
    // set_state replaced; a checkpoint restored into a fresh law steps bit for bit as the
    // original
    for observer in [None, Some(300.0)] {
        let mut a = law_with(|p| p.force_observer_rad_s = observer);
        let r = References { motion: kd(3e5), spring: None };
        let mut terms = [0.0; 14];
        for k in 0..20 {
            Controller::step(&mut a, &meas(1e-4 * k as f64, 0.01, 4e5, 3.8e5), &r, &mut terms);
        }
        let mut s = [0.0; 8];
        let n = Controller::state(&a, &mut s).unwrap();
        assert_eq!(n, if observer.is_some() { 4 } else { 1 });
        assert_eq!(s[0], a.z3i_n_s());
        assert!(s[..n].iter().all(|x| *x != 0.0), "{:?}", &s[..n]);
        let mut b = law_with(|p| p.force_observer_rad_s = observer);
        Controller::set_state(&mut b, &s[..n]);
        let mut back = [0.0; 8];
        assert_eq!(Controller::state(&b, &mut back), Some(n));
        assert_eq!(back, s);
        let m = meas(0.003, -0.02, 4.2e5, 3.6e5);
        let (mut ta, mut tb) = ([0.0; 14], [0.0; 14]);
        assert_eq!(Controller::step(&mut a, &m, &r, &mut ta), Controller::step(&mut b, &m, &r, &mut tb));
        assert_eq!(ta, tb);
    }
}

#[test]
fn the_controller_tuning_is_the_laws_and_retunes_through_43() {
    // kills: tuning -> None / (0, 0), set_tuning -> Ok(()) without effect
    let mut c = law_with(|_| {});
    let t = *c.tuning();
    assert_eq!(Controller::tuning(&c), Some((5e5, t.bcl_n_s_per_m())));
    Controller::set_tuning(&mut c, 1e6, Some(3e4)).unwrap();
    assert_eq!(Controller::tuning(&c), Some((1e6, 3e4)));
    Controller::set_tuning(&mut c, 2e5, None).unwrap();
    let bmin = 2.0 * (125.0_f64 * (2e5 - 125.0)).sqrt();
    let (k, b) = Controller::tuning(&c).unwrap();
    assert_eq!(k, 2e5);
    assert!((b - bmin).abs() < 1e-9 * bmin);
    assert!(Controller::set_tuning(&mut c, 1e5, Some(1e3)).is_err());
    assert_eq!(Controller::tuning(&c), Some((k, b)), "a refused tuning keeps the old one");
}

#[test]
fn terms_are_in_the_order_of_their_names() {
    // kills: terms -> [0; 14]
    let mut c = law_with(|p| p.force_observer_rad_s = Some(300.0));
    let r = Reference { stiffness_rate_n_per_m_s: 1e5, ..kd(3e5) };
    c.step(&meas(0.001, 0.01, 4e5, 3.8e5), &r);
    let o = c.step(&meas(0.001, 0.01, 4e5, 3.8e5), &r);
    let t = o.terms();
    let e = o.errors;
    let want = [
        ("qm_p_kg_s", o.flows.qm_p_kg_s),
        ("qm_n_kg_s", o.flows.qm_n_kg_s),
        ("qm_a_kg_s", o.at.qm_a_kg_s),
        ("qm_t_kg_s", o.at.qm_t_kg_s),
        ("z1_m", e.z1_m),
        ("z2_m_s", e.z2_m_s),
        ("z3_n", e.z3_n),
        ("z3i_n_s", o.z3i_n_s),
        ("z4_n_per_m", e.z4_n_per_m),
        ("fd_n", e.fd_n),
        ("fpneu_n", e.fpneu_n),
        ("kpneu_n_per_m", e.kpneu_n_per_m),
        ("fext_hat_n", o.external_force_n),
        ("fault_bits", 0.0),
    ];
    for (i, (name, v)) in want.iter().enumerate() {
        assert_eq!(pneu_core::control::BacksteppingOutput::<f64>::TERM_NAMES[i], *name);
        assert_eq!(t[i], *v, "{name}");
    }
    assert!(t[..13].iter().all(|x| *x != 0.0), "{t:?}");
}

#[test]
fn the_observer_adds_its_estimate_to_the_active_flow_as_designed() {
    // qmA += (C1 + C2 - b/M) * F^ / b1 (kills the sign and operator mutants of that line)
    let mut with = law_with(|p| p.force_observer_rad_s = Some(300.0));
    let mut without = law_with(|_| {});
    let r = kd(3e5);
    let m = meas(0.001, 0.01, 4e5, 3.8e5);
    for _ in 0..3 {
        with.step(&m, &r);
        without.step(&m, &r);
    }
    // the same integrator in both, so the difference is the observer's term alone
    let mut s = [0.0; 4];
    Controller::state(&with, &mut s);
    Controller::set_state(&mut without, &s[..1]);
    let (a, b) = (with.step(&m, &r), without.step(&m, &r));
    let p = BacksteppingParams::<f64>::default();
    let t = with.tuning();
    let gain = (t.c1() + t.c2() - p.cylinder.viscous_n_s_per_m / p.cylinder.mass_kg) / with.cylinder().constants().b1;
    assert!(a.external_force_n != 0.0);
    let want = b.at.qm_a_kg_s + gain * a.external_force_n;
    assert!((a.at.qm_a_kg_s - want).abs() <= 1e-12 * want.abs(), "{} against {want}", a.at.qm_a_kg_s);
    // held at a constant velocity, the motion equation (4) M*dv/dt = Fpneu - Ffric(v) - Fext
    // leaves Fext = Fpneu - Ffric(v), which the estimate converges to (300 rad/s: 2 s is 600
    // time constants)
    for _ in 0..1000 {
        with.step(&m, &r);
    }
    let cyl = with.cylinder();
    let want = cyl.force(4e5, 3.8e5) - cyl.friction(0.01);
    let got = with.observer().unwrap().estimate();
    assert!((got - want).abs() <= 1e-9 * want.abs(), "F^ {got} against Fpneu - Ffric = {want}");
}

/// The law's active flow recovered from the commanded chamber flows, eq. (8).
fn active_of(c: &Backstepping<f64>, y: f64, flows: pneu_core::transform::ChamberFlows<f64>) -> f64 {
    let (vp, vn) = c.cylinder().volumes(y);
    to_at(c.cylinder().params().half_volume_m3, vp, vn, flows).qm_a_kg_s
}

#[test]
fn limits_give_the_force_priority_over_the_stiffness() {
    // Flows outside the limits: qmT moves first, to the nearest value that keeps qmA exact
    // (one chamber ends on its limit); only when no qmT can are both clamped, and then z3i
    // freezes. Kills the mutants of the inside test, of the feasible qmT range and of
    // `sanitize`.
    // mirrored states: P vents and N fills, then P fills and N vents
    for (y, pp, pn) in [(2e-4, 4e5, 3.8e5), (-2e-4, 3.8e5, 4e5)] {
        limits_at(meas(y, 0.0, pp, pn));
    }
}

/// [`limits_give_the_force_priority_over_the_stiffness`] at one measurement: with the error
/// one way P vents and N fills (their lower and upper limits bind), the other way the reverse.
fn limits_at(m: Measurement<f64>) {
    // the stiffness reference at the measured Kpneu: z4 = 0, so qmT is small and the chambers
    // move in opposition (one fills, one vents) whichever way the error is
    let kpneu = law_with(|_| {}).errors(&m, &kd(3e5)).kpneu_n_per_m;
    let r = Reference { stiffness_rate_n_per_m_s: 0.0, ..kd(kpneu) };
    let free = law_with(|_| {}).step(&m, &r);
    let (qp, qn) = (free.flows.qm_p_kg_s, free.flows.qm_n_kg_s);
    assert!(!free.saturated && qp.abs() > 1e-4 && qn.abs() > 1e-4, "{qp} {qn}");
    assert!(qp * qn < 0.0, "P and N in opposition: {qp} {qn}");
    assert_eq!(qp < 0.0, m.position_m > 0.0, "P vents when the piston is too far toward +y");
    // 1. limits just outside the free flows: nothing changes
    let wide = FlowLimits { p_kg_s: (-qp.abs() * 1.01, qp.abs() * 1.01), n_kg_s: (-qn.abs() * 1.01, qn.abs() * 1.01) };
    let o = law_with(|_| {}).step_with_limits(&m, &r, &wide);
    assert_eq!((o.flows, o.saturated, o.force_saturated), (free.flows, false, false));
    // 2. chamber P limited to 60 % of its flow, N free: qmA kept, P on its limit
    let p_lim = 0.6 * qp.abs();
    let tight_p = FlowLimits { p_kg_s: (-p_lim, p_lim), n_kg_s: (-0.025, 0.025) };
    let mut c = law_with(|_| {});
    let o = c.step_with_limits(&m, &r, &tight_p);
    assert!(o.saturated && !o.force_saturated);
    assert!((o.flows.qm_p_kg_s.abs() - p_lim).abs() <= 1e-12, "P at {} against {p_lim}", o.flows.qm_p_kg_s);
    let qa = active_of(&c, m.position_m, o.flows);
    assert!((qa - free.at.qm_a_kg_s).abs() <= 1e-9 * free.at.qm_a_kg_s.abs(), "qmA {qa} against {}", free.at.qm_a_kg_s);
    assert!(c.z3i_n_s() != 0.0, "the integrator runs while qmA is met");
    // the same with N limited instead
    let n_lim = 0.6 * qn.abs();
    let tight_n = FlowLimits { p_kg_s: (-0.025, 0.025), n_kg_s: (-n_lim, n_lim) };
    let mut c = law_with(|_| {});
    let o = c.step_with_limits(&m, &r, &tight_n);
    assert!(o.saturated && !o.force_saturated);
    assert!((o.flows.qm_n_kg_s.abs() - n_lim).abs() <= 1e-12);
    let qa = active_of(&c, m.position_m, o.flows);
    assert!((qa - free.at.qm_a_kg_s).abs() <= 1e-9 * free.at.qm_a_kg_s.abs());
    // 3. both chambers at 10 %: no qmT meets qmA, both clamp, z3i holds
    let both = FlowLimits { p_kg_s: (-0.1 * qp.abs(), 0.1 * qp.abs()), n_kg_s: (-0.1 * qn.abs(), 0.1 * qn.abs()) };
    let mut c = law_with(|_| {});
    let o = c.step_with_limits(&m, &r, &both);
    assert!(o.saturated && o.force_saturated);
    assert_eq!(o.flows.qm_p_kg_s, (0.1 * qp.abs()).copysign(qp));
    assert_eq!(o.flows.qm_n_kg_s, (0.1 * qn.abs()).copysign(qn));
    assert_eq!(c.z3i_n_s(), 0.0, "frozen");
    // 4. non-finite caller limits read as the law's own ±qmax: the free flows
    let nan = FlowLimits { p_kg_s: (f64::NAN, f64::INFINITY), n_kg_s: (f64::NEG_INFINITY, f64::NAN) };
    let o = law_with(|_| {}).step_with_limits(&m, &r, &nan);
    assert_eq!((o.flows, o.saturated), (free.flows, false));
    // and a qmax below the free flows bounds them from both sides
    let small = law_with(|p| p.max_flow_kg_s = 0.5 * qp.abs().min(qn.abs())).step(&m, &r);
    let q = 0.5 * qp.abs().min(qn.abs());
    assert!(small.saturated);
    assert!(small.flows.qm_p_kg_s.abs() <= q * (1.0 + 1e-12) && small.flows.qm_n_kg_s.abs() <= q * (1.0 + 1e-12));
}
