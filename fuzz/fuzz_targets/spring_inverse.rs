//! The [Zheng16] spring inverse: accepted targets realise the requested stiffness and
//! equilibrium; everything else errs without panicking.
#![no_main]
use libfuzzer_sys::fuzz_target;
use pneu_core::spring::{Spring, SpringParams, StiffnessAt};

fuzz_target!(|input: (f64, f64, f64, bool)| {
    let (k, xe, x, at_xe) = input;
    let Ok(s) = Spring::new(SpringParams::<f64>::default()) else { return };
    let at = if at_xe { StiffnessAt::Equilibrium } else { StiffnessAt::CurrentPosition };
    if let Ok(m) = s.masses_for(k, xe, x, at) {
        let xs = if at_xe { xe } else { x };
        assert!((s.stiffness(m, xs) - k).abs() <= 1e-8 * k.abs());
        let e = s.equilibrium(m).expect("a feasible target has its equilibrium in the stroke");
        assert!((e - xe).abs() <= 1e-9, "{e} vs {xe}");
    }
});
