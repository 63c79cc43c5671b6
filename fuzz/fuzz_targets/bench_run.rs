//! A bounded simulation of a shipped bench with arbitrary values in its fields (issue 19:
//! R2, R3, R7): either the bench or the run is refused with an error, or the run finishes
//! (20 ms of simulated time) without a panic, an abort or a hang.
#![no_main]
use libfuzzer_sys::fuzz_target;
use pneu_sim::bench::controller::ControllerSpec;
use pneu_sim::bench::stability::PlantStep;
use pneu_sim::plant::valves::{ProportionalSpec, ValveSpec};
use pneu_sim::scenario::{ForceStep, Scenario};

fuzz_target!(|input: (u8, Vec<(u8, f64)>, f64)| {
    let (which, edits, force) = input;
    let names: Vec<&str> = pneu_sim::catalogue::BENCHES.iter().map(|(n, _)| *n).collect();
    let Ok(mut b) = pneu_sim::catalogue::bench(names[usize::from(which) % names.len()]) else { return };
    for (i, v) in edits.into_iter().take(6) {
        match i % 9 {
            0 => b.cylinder.moving_mass_kg = v,
            1 => b.supply.pressure_pa = v,
            // a negative value asks for "auto": the step the bench's modes allow
            2 => b.plant_step_s = if v.is_sign_negative() { PlantStep::Auto } else { PlantStep::Seconds(v) },
            3 => b.sensors.position_noise_m = v,
            4 => b.initial_pressure_pa = Some([v, v]),
            5 => b.cylinder.stroke_m = v,
            6 => match &mut b.valves {
                ValveSpec::Servovalves(s) | ValveSpec::Proportional(ProportionalSpec(s)) => s.natural_frequency_hz = v,
                _ => {}
            },
            7 => {
                if let ControllerSpec::Backstepping(s) = &mut b.controller {
                    s.kcl_n_per_m = v;
                }
            }
            _ => b.supply.temperature_k = v,
        }
    }
    let Ok(mut sc) = Scenario::from_toml("name = \"fuzz\"\nduration_s = 0.02\n", std::path::Path::new("fuzz.toml"))
    else {
        return;
    };
    sc.force = vec![ForceStep { time_s: 0.005, force_n: force, ramp_s: 0.0 }];
    let opt = pneu_sim::RunOptions { allow_infeasible: true, ..pneu_sim::RunOptions::default() };
    let _ = pneu_sim::run(&b, &sc, &opt);
});
