//! The flow-table CSV parser and, on a table it accepts, the forward map and the inverse.
#![no_main]
use libfuzzer_sys::fuzz_target;
use pneu_core::flow::{FlowTable, InverseStatus};

fuzz_target!(|input: (&str, f64, f64, f64)| {
    let (text, neutral, p, q) = input;
    if let Ok(t) = FlowTable::<f64, Vec<f64>>::from_csv(text, neutral) {
        let c = t.voltage(p, q);
        let u = t.voltages_v();
        assert!(c.voltage_v >= u[0] && c.voltage_v <= u[u.len() - 1]);
        if c.status == InverseStatus::Exact {
            let back = t.flow(p, c.voltage_v);
            let (lo, hi) = t.flow_range(p);
            let scale = lo.abs().max(hi.abs()).max(1e-300);
            assert!((back - q).abs() <= 1e-9 * scale || !scale.is_finite(), "forward(inverse) {back} vs {q}");
        }
        let _ = t.to_csv();
    }
});
