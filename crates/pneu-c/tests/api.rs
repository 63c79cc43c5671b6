//! The C interface's contract, called as C would call it: codes and messages on bad input,
//! nothing usable after a failed init, the safe command on a bad measurement.
// the C boundary: every call is through raw pointers
#![allow(unsafe_code)]
#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

use pneu::*;

fn servo_params() -> PneuBacksteppingParams {
    let mut p = unsafe { core::mem::zeroed::<PneuBacksteppingParams>() };
    unsafe { pneu_backstepping_params_default(&mut p) };
    p
}

fn table() -> (Vec<f32>, usize, usize, f32) {
    let mut t = vec![0.0f32; PNEU_MAX_TABLE_FLOATS];
    let (mut np, mut nu, mut neutral) = (0, 0, 0.0);
    assert_eq!(unsafe { pneu_default_table(t.as_mut_ptr(), t.len(), &mut np, &mut nu, &mut neutral) }, PNEU_OK);
    (t, np, nu, neutral)
}

#[test]
fn servo_init_validates_and_names_the_parameter() {
    let (t, np, nu, neutral) = table();
    let mut s = PneuServo { opaque: [0; PNEU_SERVO_WORDS] };
    let mut err = PneuError::ok();
    let mut p = servo_params();
    p.cylinder.half_volume_m3 = 1e-5; // below S*ymax
    let tp = t.as_ptr();
    let code = unsafe { pneu_servo_init(&mut s, &p, tp, np, tp.add(np), nu, tp.add(np + nu), neutral, &mut err) };
    assert_eq!(code, PNEU_INVALID_PARAMETER);
    assert!(err.text().starts_with("half_volume_m3 = 1e-05 must be > 0.00018095"), "{}", err.text());
    // not usable after the failure
    let m = PneuMeasurement { position_m: 0.0, velocity_m_s: 0.0, pressure_p_pa: 4e5, pressure_n_pa: 4e5 };
    let mut o = PneuServoOutput::default();
    assert_eq!(unsafe { pneu_servo_step(&mut s, &m, &PneuReference::default(), &mut o) }, PNEU_NOT_INITIALISED);
    // a table too large, a null pointer
    let code = unsafe { pneu_servo_init(&mut s, &servo_params(), tp, 30, tp, 30, tp, neutral, &mut err) };
    assert_eq!(code, PNEU_TABLE_TOO_LARGE);
    assert!(err.text().contains("PNEU_MAX_TABLE_FLOATS = 512"));
    let code = unsafe { pneu_servo_init(&mut s, core::ptr::null(), tp, np, tp, nu, tp, neutral, &mut err) };
    assert_eq!(code, PNEU_NULL_POINTER);
}

#[test]
fn servo_faults_to_the_safe_command_and_retunes_through_43() {
    let (t, np, nu, neutral) = table();
    let mut s = PneuServo { opaque: [0; PNEU_SERVO_WORDS] };
    let tp = t.as_ptr();
    let p = servo_params();
    assert_eq!(
        unsafe { pneu_servo_init(&mut s, &p, tp, np, tp.add(np), nu, tp.add(np + nu), neutral, core::ptr::null_mut()) },
        PNEU_OK
    );
    let r = PneuReference { stiffness_n_per_m: 3e5, ..Default::default() };
    let mut o = PneuServoOutput::default();
    let bad = PneuMeasurement { position_m: f32::NAN, velocity_m_s: 0.0, pressure_p_pa: 4e5, pressure_n_pa: 4e5 };
    assert_eq!(unsafe { pneu_servo_step(&mut s, &bad, &r, &mut o) }, PNEU_OK);
    assert_eq!(o.fault, PNEU_FAULT_NON_FINITE_MEASUREMENT);
    assert_eq!((o.voltage_p_v, o.voltage_n_v, o.qm_p_kg_s), (5.0, 5.0, 0.0)); // the safe command
    let mut err = PneuError::ok();
    assert_eq!(unsafe { pneu_servo_set_tuning(&mut s, 1e5, 1e3, &mut err) }, PNEU_INVALID_PARAMETER);
    assert!(err.text().starts_with("bcl_n_s_per_m = 1000 must be >= 7066."), "{}", err.text());
    assert_eq!(unsafe { pneu_servo_set_tuning(&mut s, 1e6, PNEU_BCL_MINIMUM, &mut err) }, PNEU_OK);
    assert_eq!(err.code, PNEU_OK);
    // issue 35: NaN was taken as "the minimum" (Python refuses it), and so was any Bcl <= 0;
    // now only PNEU_BCL_MINIMUM (0) is, here as in init
    for bad in [f32::NAN, f32::INFINITY, -1.0] {
        assert_eq!(unsafe { pneu_servo_set_tuning(&mut s, 1e6, bad, &mut err) }, PNEU_INVALID_PARAMETER, "{bad}");
        assert!(err.text().starts_with("bcl_n_s_per_m = "), "{}", err.text());
        assert!(err.text().contains("PNEU_BCL_MINIMUM = 0 selects the (43) minimum"), "{}", err.text());
    }
    assert_eq!(unsafe { pneu_servo_reset(&mut s) }, PNEU_OK);
}

#[test]
fn servo_init_takes_the_minimum_bcl_as_set_tuning_does() {
    let (t, np, nu, neutral) = table();
    let tp = t.as_ptr();
    let mut p = servo_params();
    p.bcl_n_s_per_m = PNEU_BCL_MINIMUM;
    let mut a = PneuServo { opaque: [0; PNEU_SERVO_WORDS] };
    let mut err = PneuError::ok();
    let code = unsafe { pneu_servo_init(&mut a, &p, tp, np, tp.add(np), nu, tp.add(np + nu), neutral, &mut err) };
    assert_eq!(code, PNEU_OK, "{}", err.text());
    // the same law as one initialised with any Bcl and retuned to the minimum at its Kcl
    let mut b = PneuServo { opaque: [0; PNEU_SERVO_WORDS] };
    let q = servo_params();
    assert_eq!(
        unsafe { pneu_servo_init(&mut b, &q, tp, np, tp.add(np), nu, tp.add(np + nu), neutral, &mut err) },
        PNEU_OK
    );
    assert_eq!(unsafe { pneu_servo_set_tuning(&mut b, q.kcl_n_per_m, PNEU_BCL_MINIMUM, &mut err) }, PNEU_OK);
    let m = PneuMeasurement { position_m: 1e-3, velocity_m_s: 0.0, pressure_p_pa: 4e5, pressure_n_pa: 4e5 };
    let r = PneuReference { stiffness_n_per_m: 3e5, ..Default::default() };
    let (mut oa, mut ob) = (PneuServoOutput::default(), PneuServoOutput::default());
    for _ in 0..5 {
        assert_eq!(unsafe { pneu_servo_step(&mut a, &m, &r, &mut oa) }, PNEU_OK);
        assert_eq!(unsafe { pneu_servo_step(&mut b, &m, &r, &mut ob) }, PNEU_OK);
    }
    assert_eq!(
        (oa.voltage_p_v.to_bits(), oa.voltage_n_v.to_bits()),
        (ob.voltage_p_v.to_bits(), ob.voltage_n_v.to_bits())
    );
    // NaN at init is refused, naming the field
    p.bcl_n_s_per_m = f32::NAN;
    let code = unsafe { pneu_servo_init(&mut a, &p, tp, np, tp.add(np), nu, tp.add(np + nu), neutral, &mut err) };
    assert_eq!(code, PNEU_INVALID_PARAMETER);
    assert!(err.text().contains("bcl_n_s_per_m"), "{}", err.text());
}

#[test]
fn servo_steps_bit_for_bit_as_the_rust_law() {
    steps_as_the_rust_law(pneu_core::control::BacksteppingParams::<f32>::default());
}

#[test]
fn servo_takes_both_areas_of_a_single_rod_cylinder() {
    // area_n_m2 and half_volume_n_m3 in PneuCylinderParams: the law on the generalised A-T
    // transform, bit for bit as in Rust
    let p = pneu_fw_common::single_rod_params();
    let c = PneuCylinderParams::from(&p.cylinder);
    assert_eq!((c.area_n_m2, c.half_volume_n_m3), (7.238e-3, p.cylinder.half_volume_n_m3.unwrap()));
    steps_as_the_rust_law(p);
    // and a rod side larger than the cap side is refused by name
    let (t, np, nu, neutral) = table();
    let tp = t.as_ptr();
    let mut s = PneuServo { opaque: [0; PNEU_SERVO_WORDS] };
    let mut err = PneuError::ok();
    let mut bad = servo_params();
    bad.cylinder.area_n_m2 = 2.0 * bad.cylinder.area_m2;
    let code = unsafe { pneu_servo_init(&mut s, &bad, tp, np, tp.add(np), nu, tp.add(np + nu), neutral, &mut err) };
    assert_eq!(code, PNEU_INVALID_PARAMETER);
    assert!(err.text().starts_with("area_n_m2 = "), "{}", err.text());
}

/// The firmware workload (`pneu_fw_common::capi_measurement`: a position sweep, pressures
/// that vary, one NaN at sample 700; position steps of 2 mm; Kcl to 1e6 N/m with minimal Bcl
/// at sample 500) through the C calls and through pneu-core's ServoController, the C side's
/// cylinder built from `rust`'s.
fn steps_as_the_rust_law(rust: pneu_core::control::BacksteppingParams<f32>) {
    use pneu_core::control::{Backstepping, Reference, ServoController};
    let (t, np, nu, neutral) = table();
    let tp = t.as_ptr();
    let mut s = PneuServo { opaque: [0; PNEU_SERVO_WORDS] };
    let mut p = servo_params();
    p.cylinder = (&rust.cylinder).into();
    let init =
        unsafe { pneu_servo_init(&mut s, &p, tp, np, tp.add(np), nu, tp.add(np + nu), neutral, core::ptr::null_mut()) };
    assert_eq!(init, PNEU_OK);
    let law = Backstepping::new(rust).unwrap();
    let mut rust = ServoController::new(law, pneu_core::flow::default_table::<f32>());
    let (mut faults, mut moved) = (0, 0);
    for k in 0..pneu_fw_common::CAPI_SAMPLES {
        if k == 500 {
            assert_eq!(unsafe { pneu_servo_set_tuning(&mut s, 1e6, 0.0, core::ptr::null_mut()) }, PNEU_OK);
            rust.law_mut().set_tuning_min_damping(1e6).unwrap();
        }
        let yd = if (k / 250) % 2 == 1 { 0.002 } else { 0.0 };
        let m = pneu_fw_common::capi_measurement(k, false);
        let cm = PneuMeasurement {
            position_m: m.position_m,
            velocity_m_s: m.velocity_m_s,
            pressure_p_pa: m.pressure_p_pa,
            pressure_n_pa: m.pressure_n_pa,
        };
        let cr = PneuReference { position_m: yd, stiffness_n_per_m: 3e5, ..Default::default() };
        let mut o = PneuServoOutput::default();
        assert_eq!(unsafe { pneu_servo_step(&mut s, &cm, &cr, &mut o) }, PNEU_OK);
        let w = rust.step(&m, &Reference { position_m: yd, stiffness_n_per_m: 3e5, ..Reference::default() });
        let c = [o.voltage_p_v, o.voltage_n_v, o.qm_p_kg_s, o.qm_n_kg_s, o.z3_n, o.kpneu_n_per_m];
        let r = [
            w.voltage_p_v,
            w.voltage_n_v,
            w.law.flows.qm_p_kg_s,
            w.law.flows.qm_n_kg_s,
            w.law.errors.z3_n,
            w.law.errors.kpneu_n_per_m,
        ];
        assert_eq!(c.map(f32::to_bits), r.map(f32::to_bits), "sample {k}: C {c:?}, Rust {r:?}");
        assert_eq!((o.fault, o.saturated), (u32::from(w.law.fault.bits()), u8::from(w.law.saturated)), "sample {k}");
        faults += usize::from(o.fault != 0);
        moved += usize::from(o.voltage_p_v != 5.0);
    }
    // the workload reaches both the fault path (the NaN) and the law's own commands
    assert_eq!(faults, 1);
    assert!(moved > 900, "{moved} samples drove the valve");
}

#[test]
fn spring_controllers_refuse_bad_springs_and_work_after_init() {
    let mut c = PneuPredictive { opaque: [0; PNEU_PREDICTIVE_WORDS] };
    let mut err = PneuError::ok();
    assert_eq!(unsafe { pneu_predictive_set_tuning(&mut c, 15e3, 5e-3, &mut err) }, PNEU_NOT_INITIALISED);
    let mut p = unsafe { core::mem::zeroed::<PneuPredictiveParams>() };
    unsafe { pneu_predictive_params_default(&mut p) };
    assert_eq!(unsafe { pneu_predictive_init(&mut c, &p, &mut err) }, PNEU_OK);
    assert_eq!(unsafe { pneu_predictive_set_tuning(&mut c, -1.0, 5e-3, &mut err) }, PNEU_INVALID_PARAMETER);
    assert_eq!(err.text(), "stiffness_n_per_m = -1 must be >= 0");
    assert_eq!(unsafe { pneu_predictive_set_tuning(&mut c, 15e3, f32::INFINITY, &mut err) }, PNEU_INVALID_PARAMETER);
    assert_eq!(err.text(), "equilibrium_m must be finite (got NaN or inf)");
    assert_eq!(unsafe { pneu_predictive_set_tuning(&mut c, 15e3, 5e-3, &mut err) }, PNEU_OK);
    // from atmospheric chambers both valves open to the supply
    let m = PneuMeasurement { position_m: 0.0, velocity_m_s: 0.0, pressure_p_pa: 101_325.0, pressure_n_pa: 101_325.0 };
    let mut o = PneuPredictiveOutput::default();
    assert_eq!(unsafe { pneu_predictive_step(&mut c, &m, &mut o) }, PNEU_OK);
    assert_eq!((o.valve_a, o.valve_b, o.fault), (1, 1, 0));
    assert!(o.target_mass_a_kg > 0.0 && o.target_mass_b_kg > 0.0);

    let mut q = PneuPidSpring { opaque: [0; PNEU_PID_SPRING_WORDS] };
    let mut sp = unsafe { core::mem::zeroed::<PneuPidSpringParams>() };
    unsafe { pneu_pid_spring_params_default(&mut sp) };
    sp.pid.sample_period_s = -1.0;
    assert_eq!(unsafe { pneu_pid_spring_init(&mut q, &sp, &mut err) }, PNEU_INVALID_PARAMETER);
    assert!(err.text().starts_with("sample_period_s = -1 must be > 0"), "{}", err.text());
    let mut out = PneuPidSpringOutput::default();
    assert_eq!(unsafe { pneu_pid_spring_step(&mut q, &m, &mut out) }, PNEU_NOT_INITIALISED);
}
