//! The FMU instances (issue 28, fuzzed per issue 35): any sequence of sets, steps, phase
//! changes, resets and state copies, with any values, on the bench FMU and the controller FMU
//! of a servovalve and an on/off bench, either works or errs with a message; it never
//! panics, and a refused call leaves an instance that still answers.
#![no_main]
use std::sync::OnceLock;

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use pneu_fmu::slave::{Description, Slave};
use pneu_fmu::variables::{Kind, Value};

#[derive(Arbitrary, Debug)]
enum Op {
    Real(u16, f64),
    Integer(u16, i32),
    Boolean(u16, bool),
    Get(u16),
    Setup(f64, Option<f64>),
    Enter,
    Exit,
    Step(f64, f64),
    StepOnce,
    Reset,
    Save,
    Restore,
}

fn descriptions() -> &'static [Description] {
    static D: OnceLock<Vec<Description>> = OnceLock::new();
    D.get_or_init(|| {
        let mut v = Vec::new();
        for name in ["abry16_realistic", "zheng16_onoff"] {
            let b = pneu_sim::catalogue::bench(name).expect("shipped");
            let hash = pneu_sim::report::content_hash(&b.to_toml());
            for kind in [Kind::Bench, Kind::Controller] {
                v.push(Description::new(kind, &b, None, hash.clone()).expect("a valid FMU"));
            }
        }
        v
    })
}

fuzz_target!(|input: (u8, Vec<Op>)| {
    let (which, ops) = input;
    let d = &descriptions()[which as usize % 4];
    let mut s = Slave::new(d.clone());
    let mut saved: Option<Slave> = None;
    let ts = d.sample_period_s;
    let n = d.variables.len() as u16;
    let mut t = 0.0;
    for op in ops.into_iter().take(64) {
        match op {
            Op::Real(vr, x) => drop(s.set(u32::from(vr % (n + 2)), Value::Real(x))),
            Op::Integer(vr, x) => drop(s.set(u32::from(vr % (n + 2)), Value::Integer(x))),
            Op::Boolean(vr, x) => drop(s.set(u32::from(vr % (n + 2)), Value::Boolean(x))),
            Op::Get(vr) => drop(s.get(u32::from(vr))),
            Op::Setup(a, b) => drop(s.setup_experiment(a, b)),
            Op::Enter => drop(s.enter_initialization()),
            Op::Exit => drop(s.exit_initialization()),
            // a step of up to 25 samples, or one the FMU refuses at once (a step of millions
            // of samples is legal and only slow)
            Op::Step(a, h) => {
                if !(h.abs() <= 25.0 * ts) && !(h.abs() > 1e9) && h.is_finite() {
                    continue;
                }
                drop(s.do_step(a, h))
            }
            Op::StepOnce => {
                if s.do_step(t, ts).is_ok() {
                    t += ts;
                }
            }
            Op::Reset => {
                s.reset();
                t = 0.0;
            }
            Op::Save => saved = Some(s.clone()),
            Op::Restore => {
                if let Some(x) = &saved {
                    s = x.clone();
                }
            }
        }
    }
});
