//! The flow-table inverse (Sec. III-C of \[Abry16\]) and the one-valve coupled inverse (S4) as
//! properties over the whole table: the voltage returned realises the flow asked for, on the
//! interpolated table, wherever that flow is achievable; in a dead zone it is the voltage
//! nearest the neutral one; beyond the range it is the end voltage, flagged. The mutation run
//! (BENCHMARKS.md) found the inverses' arithmetic untested by pneu-core's own suite.
#![allow(clippy::unwrap_used)]

use pneu_core::control::{Backstepping, BacksteppingParams, Measurement, Reference, SingleValveController, Tuning};
use pneu_core::flow::{FlowTable, InverseStatus, default_table};
use pneu_core::transform::to_at;
use proptest::prelude::*;

#[test]
fn the_table_inverse_realises_every_achievable_flow_on_every_row() {
    for overlap in [false, true] {
        inverse_on(&table(overlap));
    }
    // the overlapped valve's flat stretches: no flow is met at the neutral voltage itself,
    // the largest fill at 8.5 V and the largest exhaust at 1.5 V, the ends of the flats
    // nearest neutral
    let t = table(true);
    assert_eq!(t.voltage(4e5, 0.0).voltage_v, 5.0);
    let (lo, hi) = t.flow_range(4e5);
    assert_eq!((t.voltage(4e5, hi).voltage_v, t.voltage(4e5, lo).voltage_v), (8.5, 1.5));
}

fn inverse_on(t: &FlowTable<f64, Vec<f64>>) {
    let u0 = t.neutral_voltage_v();
    let ps = t.pressures_pa().to_vec();
    // every row, the top one included, and a point between each pair of rows
    let mut pressures = ps.clone();
    pressures.extend(ps.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    for p in pressures {
        let (lo, hi) = t.flow_range(p);
        for k in 0..=200 {
            let q = if k == 200 { hi } else { lo + (hi - lo) * k as f64 / 200.0 };
            let c = t.voltage(p, q);
            assert_eq!(c.status, InverseStatus::Exact, "p {p} q {q}");
            let back = t.flow(p, c.voltage_v);
            assert!((back - q).abs() <= 1e-12 * (hi - lo), "p {p}: q {q} -> {} V -> {back}", c.voltage_v);
            // a flow that the neutral voltage gives is met there (the dead zone's choice)
            if t.flow(p, u0) == q {
                assert_eq!(c.voltage_v, u0, "p {p} q {q}");
            }
            // no voltage nearer the neutral one gives q: the midpoint towards it differs
            let mid = 0.5 * (c.voltage_v + u0);
            if mid != c.voltage_v {
                assert!(t.flow(p, mid) != q, "p {p} q {q}: {mid} V is nearer neutral and gives it too");
            }
        }
        let below = t.voltage(p, lo - 1e-6);
        assert_eq!((below.voltage_v, below.status), (t.voltages_v()[0], InverseStatus::SaturatedLow));
        let above = t.voltage(p, hi + 1e-6);
        assert_eq!((above.voltage_v, above.status), (*t.voltages_v().last().unwrap(), InverseStatus::SaturatedHigh));
    }
}

#[test]
fn non_finite_inputs_give_no_flow_and_the_neutral_voltage() {
    let t = default_table::<f64>();
    assert!(!t.is_empty() && t.len() == t.pressures_pa().len() * t.voltages_v().len());
    for (p, u) in [(f64::NAN, 7.0), (4e5, f64::NAN), (f64::INFINITY, 7.0), (4e5, f64::NEG_INFINITY)] {
        assert_eq!(t.flow(p, u), 0.0, "flow({p}, {u})");
    }
    assert!(t.flow(4e5, 7.0) > 0.0);
    for (p, q) in [(f64::NAN, 1e-3), (4e5, f64::NAN)] {
        let c = t.voltage(p, q);
        assert_eq!((c.voltage_v, c.status), (t.neutral_voltage_v(), InverseStatus::InvalidInput));
    }
}

#[test]
fn gains_are_ordered_whatever_order_they_come_in() {
    // (39): C1 is the larger root; from_gains sorts them (kills >= -> < in from_gains)
    for (a, b) in [(10.0, 20.0), (20.0, 10.0)] {
        let t = Tuning::from_gains(125.0_f64, a, b).unwrap();
        assert_eq!((t.c1(), t.c2()), (20.0, 10.0));
        assert_eq!((t.kcl_n_per_m(), t.bcl_n_s_per_m()), (125.0 * 201.0, 125.0 * 30.0));
    }
}

/// The default table, or one of a valve with a spool overlap and a flow that saturates: no
/// flow within 0.5 V of the 5 V neutral, fill and exhaust rising linearly beyond it to their
/// largest at 1.5 V and 8.5 V, flat from there to the ends (symmetric voltages).
fn table(overlap: bool) -> FlowTable<f64, Vec<f64>> {
    if !overlap {
        let t = default_table::<f64>();
        let data = [t.pressures_pa(), t.voltages_v(), t.flows_kg_s()].concat();
        return FlowTable::new(t.pressures_pa().len(), t.voltages_v().len(), data, 5.0).unwrap();
    }
    let ps = [1e5, 2.5e5, 4e5, 5.5e5, 7e5];
    let us = [0.0, 1.5, 3.0, 4.5, 5.0, 5.5, 7.0, 8.5, 10.0];
    let mut data: Vec<f64> = ps.iter().chain(&us).copied().collect();
    for p in ps {
        let (fill, exhaust) = (0.02 * (0.2 + (7e5 - p) / 6e5), 0.02 * (0.2 + (p - 1e5) / 6e5));
        for u in us {
            data.push(if u > 5.5 {
                fill * ((u - 5.5) / 3.0).min(1.0)
            } else if u < 4.5 {
                -exhaust * ((4.5 - u) / 3.0).min(1.0)
            } else {
                0.0
            });
        }
    }
    FlowTable::new(ps.len(), us.len(), data, 5.0).unwrap()
}

fn one_valve(overlap: bool) -> SingleValveController<f64, Vec<f64>> {
    let law = Backstepping::new(BacksteppingParams::<f64>::default()).unwrap();
    SingleValveController::new(law, table(overlap)).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    /// (S1)-(S4): the one voltage returned gives, through both table rows (N seeing the
    /// mirrored voltage), the active flow the law asked for; the flows reported are the
    /// table's at that voltage; saturation is the end voltage with the flow out of reach.
    #[test]
    fn the_coupled_inverse_realises_the_laws_active_flow(
        y in -0.02_f64..0.02, v in -0.05_f64..0.05, pp in 1.2e5_f64..6.8e5, pn in 1.2e5_f64..6.8e5,
        yd in -0.01_f64..0.01, scale in prop::sample::select(vec![1e-6, 1e-5, 1e-4, 1e-3]),
        overlap in any::<bool>(),
    ) {
        let mut c = one_valve(overlap);
        let t = c.table().clone();
        let u = t.voltages_v();
        let u0 = t.neutral_voltage_v();
        // small errors reach the dead zone and the exact segments, large ones saturate
        let m = Measurement { position_m: y, velocity_m_s: v, pressure_p_pa: pp, pressure_n_pa: pn };
        let yr = (y - 1e3 * scale * yd).clamp(-0.024, 0.024);
        let r = Reference { position_m: yr, stiffness_n_per_m: 3e5, ..Reference::default() };
        let o = c.step(&m, &r);
        prop_assert!(!o.law.fault.is_fault());
        let cyl = c.law().cylinder();
        let v0 = cyl.params().half_volume_m3;
        let (vp, vn) = cyl.volumes(y);
        let qa = |x: f64| to_at(v0, vp, vn, pneu_core::transform::ChamberFlows {
            qm_p_kg_s: t.flow(pp, x), qm_n_kg_s: t.flow(pn, 2.0 * u0 - x) }).qm_a_kg_s;
        let target = to_at(v0, vp, vn, o.law.flows).qm_a_kg_s;
        let x = o.voltage_v;
        prop_assert!((u[0]..=u[u.len() - 1]).contains(&x));
        // the reported valve flows are the table's at x
        prop_assert!((o.valve_flows.qm_p_kg_s - t.flow(pp, x)).abs() <= 1e-12);
        prop_assert!((o.valve_flows.qm_n_kg_s - t.flow(pn, 2.0 * u0 - x)).abs() <= 1e-12);
        let span = qa(u[u.len() - 1]) - qa(u[0]);
        match o.status {
            InverseStatus::Exact => {
                prop_assert!((qa(x) - target).abs() <= 1e-9 * span, "u {} gives {} for {}", x, qa(x), target);
                let mid = 0.5 * (x + u0);
                if mid != x {
                    prop_assert!((qa(mid) - target).abs() > 1e-12 * span, "{} V is nearer neutral", mid);
                }
            }
            InverseStatus::SaturatedLow => prop_assert!(x == u[0] && target < qa(u[0])),
            InverseStatus::SaturatedHigh => prop_assert!(x == u[u.len() - 1] && target > qa(x)),
            InverseStatus::InvalidInput => prop_assert!(false, "invalid input on a valid sample"),
        }
    }
}

#[test]
fn the_coupled_inverse_property_sees_every_branch() {
    // The property above is only as good as its samples. On a grid of the same inputs both
    // reachable branches of (S4) are taken: an exact segment, and on the overlapped valve the
    // flat stretch, where the neutral voltage is chosen. The saturated branches are not
    // reachable from the law: its force-priority limits keep the chamber flows inside each
    // row's range, so their active flow is inside [qmA(u_min), qmA(u_max)] (the branches
    // stay for rounding and are recorded as such in BENCHMARKS.md).
    let mut seen = [0usize; 4];
    for overlap in [false, true] {
        for i in 0..41 {
            // 0 (the law at rest asks for qmA = 0 exactly), then 1e-7 to 1e-2 m either way
            let e = if i == 40 { 0.0 } else { 1e-7 * 10f64.powf(i as f64 / 8.0) * if i % 2 == 0 { 1.0 } else { -1.0 } };
            let mut c = one_valve(overlap);
            let m = Measurement { position_m: 0.0, velocity_m_s: 0.0, pressure_p_pa: 4e5, pressure_n_pa: 4e5 };
            let r = Reference { position_m: e, stiffness_n_per_m: 3e5, ..Reference::default() };
            let o = c.step(&m, &r);
            let k = match o.status {
                InverseStatus::SaturatedLow => 0,
                InverseStatus::SaturatedHigh => 1,
                InverseStatus::Exact if o.voltage_v == c.table().neutral_voltage_v() => 2,
                InverseStatus::Exact => 3,
                InverseStatus::InvalidInput => panic!("invalid input"),
            };
            seen[k] += 1;
        }
    }
    assert!(seen[2] > 0 && seen[3] > 0, "low, high, neutral, exact: {seen:?}");
    // at rest the law asks for qmA = 0 exactly, which the overlapped valve gives on the whole
    // overlap [4.5, 5.5] V: the neutral voltage itself, not the overlap's edge
    let mut c = one_valve(true);
    let m = Measurement { position_m: 0.0, velocity_m_s: 0.0, pressure_p_pa: 4e5, pressure_n_pa: 4e5 };
    let o = c.step(&m, &Reference { stiffness_n_per_m: 3e5, ..Reference::default() });
    assert_eq!((o.law.at.qm_a_kg_s, o.voltage_v, o.status), (0.0, 5.0, InverseStatus::Exact));
    // a saturated law on the overlapped valve asks for the largest active flow, which the
    // valve gives on the whole flat stretch [8.5, 10] V (or [0, 1.5] V the other way): the voltage
    // nearest neutral, 8.5 V (1.5 V)
    for (e, want) in [(-0.01, 1.5), (0.01, 8.5)] {
        let mut c = one_valve(true);
        let m = Measurement { position_m: 0.0, velocity_m_s: 0.0, pressure_p_pa: 4e5, pressure_n_pa: 4e5 };
        let o = c.step(&m, &Reference { position_m: e, stiffness_n_per_m: 3e5, ..Reference::default() });
        assert!(o.law.saturated);
        assert_eq!((o.voltage_v, o.status), (want, InverseStatus::Exact), "e {e}");
    }
}

#[test]
fn the_one_valve_controller_samples_at_the_laws_period() {
    use pneu_core::control::Controller;
    assert_eq!(Controller::sample_period_s(&one_valve(false)), 2e-3);
}
