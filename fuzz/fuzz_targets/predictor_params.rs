//! The pressure predictor with arbitrary parameters (issue 19): construction fails with a
//! named error, or on physical inputs the prediction is finite and positive.
#![no_main]
use libfuzzer_sys::fuzz_target;
use pneu_core::predictor::{Predictor, PredictorParams, ValvePosition};

fuzz_target!(|input: ([f64; 8], u32, bool, (f64, f64, f64, u8, f64))| {
    let (f, substeps, table, (p0, v, vdot, pos, h)) = input;
    let mut p = PredictorParams::<f64>::default();
    p.nozzle.discharge_coefficient = f[0];
    p.nozzle.critical_ratio = f[1];
    p.nozzle.heat_capacity_ratio = f[2];
    p.nozzle.gas_constant_j_kg_k = f[3];
    p.nozzle.temperature_k = f[4];
    p.valve_area_m2 = f[5];
    p.supply_pressure_pa = f[6];
    p.exhaust_pressure_pa = f[7];
    p.substeps = substeps;
    p.use_flux_table = table;
    let Ok(pr) = Predictor::new(p) else { return };
    let pos = match pos % 3 {
        0 => ValvePosition::Closed,
        1 => ValvePosition::Supply,
        _ => ValvePosition::Exhaust,
    };
    let out = pr.predict(p0, v, vdot, pos, h);
    let physical =
        (1e4..1e7).contains(&p0) && (1e-7..1e-2).contains(&v) && vdot.abs() < 1e-3 && (0.0..0.1).contains(&h);
    if physical {
        assert!(out.is_finite() && out > 0.0, "{out} from {p:?} {input:?}");
    }
});
