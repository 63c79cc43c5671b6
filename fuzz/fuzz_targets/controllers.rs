//! Every controller with arbitrary parameters (issue 19): construction either fails with a
//! named error or gives a controller whose `step` never panics and always commands finite
//! values (a measurement or reference it cannot use, or a non-finite law term, gives its safe
//! command with a fault flag).
#![no_main]
use libfuzzer_sys::fuzz_target;
use pneu_core::control::{
    Backstepping, BacksteppingParams, Command, Controller, Measurement, PidSpring, PidSpringParams,
    PredictiveController, PredictiveParams, Pva, PvaParams, Reference, References, ServoController, SpringCommand,
};
use pneu_core::flow::default_table;

/// Replaces the `i`-th of `fields` by `v`, for each `(i, v)`.
fn apply(fields: &mut [&mut f64], edits: &[(u8, f64)]) {
    let n = fields.len();
    for &(i, v) in edits {
        *fields[usize::from(i) % n] = v;
    }
}

fn run<C: Controller<f64>>(c: &mut C, samples: &[([f64; 4], [f64; 3])]) {
    let mut terms = [0.0; 16];
    for (m, r) in samples {
        let m = Measurement { position_m: m[0], velocity_m_s: m[1], pressure_p_pa: m[2], pressure_n_pa: m[3] };
        let refs = References {
            motion: Reference { position_m: r[0], velocity_m_s: r[1], stiffness_n_per_m: r[2], ..Reference::default() },
            spring: Some(SpringCommand { stiffness_n_per_m: r[2], equilibrium_m: r[0] }),
        };
        let out = c.step(&m, &refs, &mut terms);
        if !matches!(out.command, Command::OnOff { .. }) {
            let v = out.command.values();
            assert!(v.iter().all(|x| x.is_finite()), "{:?} from {m:?} {r:?}", out);
        }
    }
}

fuzz_target!(|input: (u8, Vec<(u8, f64)>, Vec<([f64; 4], [f64; 3])>)| {
    let (which, edits, samples) = input;
    let edits: Vec<(u8, f64)> = edits.into_iter().take(8).collect();
    let samples: Vec<_> = samples.into_iter().take(64).collect();
    match which % 4 {
        0 => {
            let mut p = BacksteppingParams::<f64>::default();
            let c = &mut p.cylinder;
            apply(
                &mut [
                    &mut c.area_m2,
                    &mut c.half_volume_m3,
                    &mut c.half_stroke_m,
                    &mut c.mass_kg,
                    &mut c.viscous_n_s_per_m,
                    &mut c.dry_friction_n,
                    &mut c.polytropic_index,
                    &mut c.gas_constant_j_kg_k,
                    &mut c.temperature_k,
                    &mut c.supply_pressure_pa,
                    &mut p.kcl_n_per_m,
                    &mut p.bcl_n_s_per_m,
                    &mut p.c3_per_s,
                    &mut p.ki_per_s2,
                    &mut p.c4_per_s,
                    &mut p.max_flow_kg_s,
                    &mut p.sample_period_s,
                ],
                &edits,
            );
            if let Ok(law) = Backstepping::new(p) {
                run(&mut ServoController::new(law, default_table::<f64>()), &samples);
            }
        }
        1 => {
            let mut p = PvaParams::<f64>::default();
            let c = &mut p.cylinder;
            apply(
                &mut [
                    &mut c.area_m2,
                    &mut c.half_volume_m3,
                    &mut c.mass_kg,
                    &mut c.supply_pressure_pa,
                    &mut p.kp_n_per_m_s,
                    &mut p.kv_n_per_m,
                    &mut p.ka_n_s_per_m,
                    &mut p.acceleration_filter_hz,
                    &mut p.mean_pressure_rate_per_s,
                    &mut p.max_flow_kg_s,
                    &mut p.sample_period_s,
                    &mut p.max_velocity_m_s,
                ],
                &edits,
            );
            if let Ok(mut c) = Pva::new(p, default_table::<f64>()) {
                run(&mut c, &samples);
            }
        }
        2 => {
            let mut p = PredictiveParams::<f64>::default();
            let s = &mut p.spring;
            apply(
                &mut [
                    &mut s.area_a_m2,
                    &mut s.area_b_m2,
                    &mut s.stroke_m,
                    &mut s.dead_length_a_m,
                    &mut s.supply_pressure_pa,
                    &mut s.gas_constant_j_kg_k,
                    &mut s.temperature_k,
                    &mut p.nozzle.heat_capacity_ratio,
                    &mut p.nozzle.discharge_coefficient,
                    &mut p.control_period_s,
                    &mut p.open_delay_s,
                    &mut p.opening_time_s,
                    &mut p.mass_deadband,
                    &mut p.max_velocity_m_s,
                ],
                &edits,
            );
            if let Ok(mut c) = PredictiveController::new(p) {
                run(&mut c, &samples);
            }
        }
        _ => {
            let mut p = PidSpringParams::<f64>::default();
            let s = &mut p.spring;
            apply(
                &mut [
                    &mut s.area_a_m2,
                    &mut s.area_b_m2,
                    &mut s.stroke_m,
                    &mut s.supply_pressure_pa,
                    &mut p.pid.kp,
                    &mut p.pid.ki,
                    &mut p.pid.kd,
                    &mut p.pid.derivative_filter_s,
                    &mut p.pid.sample_period_s,
                    &mut p.damping_n_s_per_m,
                    &mut p.neutral_voltage_v,
                    &mut p.half_span_v,
                    &mut p.max_velocity_m_s,
                ],
                &edits,
            );
            if let Ok(mut c) = PidSpring::new(p) {
                run(&mut c, &samples);
            }
        }
    }
});
