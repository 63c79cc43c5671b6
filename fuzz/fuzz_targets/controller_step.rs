//! The controller's step fed arbitrary sequences of measurements, references and retunings:
//! no panic, commands always finite and within the limits and the valve range.
#![no_main]
use libfuzzer_sys::fuzz_target;
use pneu_core::control::{Backstepping, BacksteppingParams, Measurement, Reference, ServoController};
use pneu_core::flow::default_table;

fuzz_target!(|samples: Vec<([f64; 4], [f64; 6], Option<(f64, f64)>)>| {
    let Ok(law) = Backstepping::new(BacksteppingParams::<f64>::default()) else { return };
    let mut c = ServoController::new(law, default_table::<f64>());
    for (m, r, tune) in samples.into_iter().take(256) {
        if let Some((k, b)) = tune {
            let _ = c.law_mut().set_tuning(k, b);
        }
        let (m, r) = (Measurement::from_array(m), Reference::from_array(r));
        let o = c.step(&m, &r);
        let q = [o.law.flows.qm_p_kg_s, o.law.flows.qm_n_kg_s];
        assert!(q.iter().all(|x| x.is_finite() && x.abs() <= 0.025), "{q:?}");
        assert!((0.0..=10.0).contains(&o.voltage_p_v) && (0.0..=10.0).contains(&o.voltage_n_v));
        assert!(c.law().z3i_n_s().is_finite());
    }
});
