//! The C interface built without its `messages` feature (a firmware short of flash): the
//! same codes, and the message is the invalid parameter's name alone. Run with
//! `cargo test -p pneu-c --no-default-features --features std --test terse` (scripts/test).
#![cfg(not(feature = "messages"))]
// the C boundary: every call is through raw pointers
#![allow(unsafe_code)]

use pneu::*;

#[test]
fn a_terse_library_keeps_the_codes_and_names_the_parameter() {
    let mut p = unsafe { core::mem::zeroed::<PneuBacksteppingParams>() };
    unsafe { pneu_backstepping_params_default(&mut p) };
    let mut t = vec![0.0f32; PNEU_MAX_TABLE_FLOATS];
    let (mut np, mut nu, mut neutral) = (0, 0, 0.0);
    assert_eq!(unsafe { pneu_default_table(t.as_mut_ptr(), t.len(), &mut np, &mut nu, &mut neutral) }, PNEU_OK);
    let tp = t.as_ptr();
    let mut s = PneuServo { opaque: [0; PNEU_SERVO_WORDS] };
    let mut err = PneuError::ok();
    let init = |s: &mut PneuServo, p: &PneuBacksteppingParams, err: &mut PneuError| unsafe {
        pneu_servo_init(s, p, tp, np, tp.add(np), nu, tp.add(np + nu), neutral, err)
    };
    // a Bcl below (43): the code, and the parameter's name with nothing after it
    let mut bad = p;
    bad.bcl_n_s_per_m = 1000.0;
    assert_eq!(init(&mut s, &bad, &mut err), PNEU_INVALID_PARAMETER);
    assert_eq!(err.text(), "bcl_n_s_per_m");
    let mut bad = p;
    bad.cylinder.half_volume_m3 = 1e-5; // below S*ymax
    assert_eq!(init(&mut s, &bad, &mut err), PNEU_INVALID_PARAMETER);
    assert_eq!(err.text(), "half_volume_m3");
    // the other codes set no message
    let code = unsafe { pneu_servo_init(&mut s, &p, tp, 30, tp, 30, tp, neutral, &mut err) };
    assert_eq!((code, err.text()), (PNEU_TABLE_TOO_LARGE, ""));
    // a valid init clears the error, and the servo steps as the full library's does
    assert_eq!(init(&mut s, &p, &mut err), PNEU_OK);
    assert_eq!((err.code, err.text()), (PNEU_OK, ""));
    let m = PneuMeasurement { position_m: 0.0, velocity_m_s: 0.0, pressure_p_pa: 4e5, pressure_n_pa: 4e5 };
    let mut o = PneuServoOutput::default();
    let r = PneuReference { stiffness_n_per_m: 3e5, ..Default::default() };
    assert_eq!(unsafe { pneu_servo_step(&mut s, &m, &r, &mut o) }, PNEU_OK);
    assert_eq!(o.fault, 0);
    assert!(o.voltage_p_v.is_finite() && o.voltage_n_v.is_finite());
}
