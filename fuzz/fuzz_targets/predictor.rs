//! The pressure predictor: any input, no panic; on physical inputs a finite prediction
//! between the exhaust and supply pressures (or the start pressure's own volume change).
#![no_main]
use libfuzzer_sys::fuzz_target;
use pneu_core::predictor::{Predictor, PredictorParams, ValvePosition};

fuzz_target!(|input: (f64, f64, f64, u8, f64)| {
    let (p0, v, vdot, pos, h) = input;
    let Ok(p) = Predictor::new(PredictorParams::<f64>::default()) else { return };
    let pos = match pos % 3 {
        0 => ValvePosition::Closed,
        1 => ValvePosition::Supply,
        _ => ValvePosition::Exhaust,
    };
    let out = p.predict(p0, v, vdot, pos, h);
    let physical =
        (1e4..1e7).contains(&p0) && (1e-7..1e-2).contains(&v) && vdot.abs() < 1e-3 && (0.0..0.1).contains(&h);
    if physical {
        assert!(out.is_finite() && out > 0.0, "{out} from {input:?}");
    }
});
