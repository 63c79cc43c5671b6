//! The C interface (crates/pneu-c) with arbitrary parameter structs, tables, tunings and
//! measurements, as a C caller could pass them: `init` either succeeds or returns an error
//! code with a NUL-terminated message; every `step` of an initialised controller returns
//! `PNEU_OK` and either finite commands or a fault flag; nothing panics.
#![no_main]

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use pneu::*;

#[derive(Arbitrary, Debug)]
struct Input {
    scale: [f32; 12],
    gains: [f32; 10],
    table_noise: Vec<f32>,
    steps: Vec<([f32; 4], [f32; 6])>,
    tuning: [f32; 2],
}

fn finite_or_fault(xs: &[f32], fault: u32) -> bool {
    fault != 0 || xs.iter().all(|x| x.is_finite())
}

fuzz_target!(|inp: Input| {
    let mut err = PneuError::ok();
    // [Abry16] servo: defaults scaled field by field, the default table perturbed
    let mut p = unsafe {
        let mut p = core::mem::zeroed::<PneuBacksteppingParams>();
        pneu_backstepping_params_default(&mut p);
        p
    };
    let c = &mut p.cylinder;
    for (f, s) in [
        &mut c.area_m2,
        &mut c.half_volume_m3,
        &mut c.half_stroke_m,
        &mut c.mass_kg,
        &mut c.viscous_n_s_per_m,
        &mut c.dry_friction_n,
        &mut c.friction_velocity_m_s,
        &mut c.polytropic_index,
        &mut c.gas_constant_j_kg_k,
        &mut c.temperature_k,
        &mut c.supply_pressure_pa,
        &mut c.exhaust_pressure_pa,
    ]
    .into_iter()
    .zip(inp.scale)
    {
        *f *= s;
    }
    for (f, s) in [
        &mut p.kcl_n_per_m,
        &mut p.bcl_n_s_per_m,
        &mut p.c3_per_s,
        &mut p.ki_per_s2,
        &mut p.c4_per_s,
        &mut p.max_flow_kg_s,
        &mut p.sample_period_s,
        &mut p.max_velocity_m_s,
        &mut p.force_gain_budget_per_s,
        &mut p.force_observer_rad_s,
    ]
    .into_iter()
    .zip(inp.gains)
    {
        *f = if s.is_finite() && s.abs() < 8.0 { *f * s } else { s };
    }
    let mut table = [0.0f32; PNEU_MAX_TABLE_FLOATS];
    let (mut np, mut nu, mut neutral) = (0usize, 0usize, 0.0f32);
    assert_eq!(unsafe { pneu_default_table(table.as_mut_ptr(), table.len(), &mut np, &mut nu, &mut neutral) }, PNEU_OK);
    for (t, n) in table.iter_mut().zip(&inp.table_noise) {
        *t += *n;
    }
    let mut servo = PneuServo { opaque: [0; PNEU_SERVO_WORDS] };
    let t = table.as_ptr();
    let code = unsafe { pneu_servo_init(&mut servo, &p, t, np, t.add(np), nu, t.add(np + nu), neutral, &mut err) };
    assert!(code == PNEU_OK || (!err.text().is_empty() && err.code == code), "{code} {}", err.text());
    let _ = unsafe { pneu_servo_set_tuning(&mut servo, inp.tuning[0], inp.tuning[1], &mut err) };
    let mut pred = PneuPredictive { opaque: [0; PNEU_PREDICTIVE_WORDS] };
    let mut pp = unsafe { core::mem::zeroed::<PneuPredictiveParams>() };
    unsafe { pneu_predictive_params_default(&mut pp) };
    pp.valve_area_m2 *= inp.scale[0];
    pp.control_period_s *= inp.scale[1];
    assert_eq!(unsafe { pneu_predictive_init(&mut pred, &pp, &mut err) } == PNEU_OK, err.code == PNEU_OK);
    let _ = unsafe { pneu_predictive_set_tuning(&mut pred, inp.tuning[0], inp.tuning[1], &mut err) };
    for (m, r) in inp.steps.iter().take(256) {
        let m = PneuMeasurement { position_m: m[0], velocity_m_s: m[1], pressure_p_pa: m[2], pressure_n_pa: m[3] };
        let r = PneuReference {
            position_m: r[0],
            velocity_m_s: r[1],
            acceleration_m_s2: r[2],
            jerk_m_s3: r[3],
            stiffness_n_per_m: r[4],
            stiffness_rate_n_per_m_s: r[5],
        };
        let mut o = PneuServoOutput::default();
        let s = unsafe { pneu_servo_step(&mut servo, &m, &r, &mut o) };
        if code == PNEU_OK {
            assert_eq!(s, PNEU_OK);
            assert!(finite_or_fault(&[o.voltage_p_v, o.voltage_n_v, o.qm_p_kg_s, o.qm_n_kg_s], o.fault), "{o:?}");
        } else {
            assert_eq!(s, PNEU_NOT_INITIALISED);
        }
        let mut q = PneuPredictiveOutput::default();
        let s = unsafe { pneu_predictive_step(&mut pred, &m, &mut q) };
        assert!(s == PNEU_OK || s == PNEU_NOT_INITIALISED);
        assert!((-1..=1).contains(&q.valve_a) && (-1..=1).contains(&q.valve_b));
    }
});
