//! Plant invariants: end stops hold without tunnelling, leakage drains, closed chambers keep
//! their air, the thermal model relaxes to the wall temperature.
#![allow(clippy::unwrap_used)]

mod common;

use pneu_core::control::Command;
use pneu_sim::bench::Bench;
use pneu_sim::integrate::rk4_step;
use pneu_sim::plant::chamber::Thermal;
use pneu_sim::plant::load::LoadDrive;
use pneu_sim::plant::valves::ValveSpec;
use pneu_sim::plant::{Driven, Plant, STATE_LEN, SimPlant, ix};

fn plant(edit: impl FnOnce(&mut Bench)) -> Plant {
    let mut b = common::bench("abry16_realistic");
    edit(&mut b);
    let g = b.cylinder.geometry().unwrap();
    Plant::new(b.plant_params(&g), b.valves.build(&b.supply()).unwrap()).unwrap()
}

fn simulate(plant: &Plant, cmd: Command<f64>, motor_n: f64, x0: [f64; STATE_LEN], secs: f64) -> Vec<[f64; STATE_LEN]> {
    let mut x = x0;
    let h = 1e-5;
    let mut out = Vec::new();
    let sys = Driven { plant, command: cmd, load: LoadDrive::Force(motor_n) };
    for k in 0..(secs / h) as usize {
        rk4_step(&sys, k as f64 * h, &mut x, h);
        out.push(x);
    }
    out
}

const CLOSED: Command<f64> = Command::Flows { qm_p_kg_s: 0.0, qm_n_kg_s: 0.0 };

#[test]
fn end_stop_holds_a_full_force_impact_without_tunnelling() {
    // the motor (4500 N) and the air (P vented, N at supply: 4343 N) drive the piston into
    // the -y stop
    let plant = plant(|_| {});
    let mut x0 = plant.rest_state(0.0, [1e5, 1e5], None);
    x0[ix::F_MOTOR] = 4500.0;
    let cmd = Command::Servo { voltage_p_v: 0.0, voltage_n_v: 10.0 };
    let traj = simulate(&plant, cmd, 4500.0, x0, 1.0);
    let ymin = traj.iter().map(|x| x[ix::Y]).fold(f64::MAX, f64::min);
    // impact at ~1.9 m/s: the damped contact stops it within 2 mm, short of the
    // 2.8 mm dead-volume length, so the chamber volume never collapses (no tunnelling)
    assert!(ymin > -0.025 - 2e-3, "penetration {} m", -0.025 - ymin);
    let (vp, _) = plant.volumes(ymin);
    assert!(vp > 0.3 * 2.0e-5, "chamber P keeps a third of its dead volume: {vp}");
    assert!(traj.iter().all(|x| x.iter().all(|v| v.is_finite())));
    let last = traj.last().unwrap();
    assert!(last[ix::V].abs() < 1e-3, "comes to rest against the stop");
    // at rest: about (4500 + 4343) N / 1e8 N/m = 88 µm static penetration
    let pen = -0.025 - last[ix::Y];
    assert!(pen > 5e-5 && pen < 1.2e-4, "static penetration {pen}");
}

#[test]
fn leakage_drains_a_closed_chamber_and_the_closed_one_keeps_its_air() {
    let plant = plant(|b| {
        b.valves = ValveSpec::Ideal(pneu_sim::plant::valves::IdealSpec { time_constant_s: 0.0 });
        b.cylinder.leak_p_to_atmosphere_m2 = 1e-8;
    });
    let x0 = plant.rest_state(0.0, [5e5, 5e5], None);
    let traj = simulate(&plant, CLOSED, 0.0, x0, 0.2);
    let last = traj.last().unwrap();
    assert!(last[ix::M_P] < x0[ix::M_P], "chamber P leaks");
    assert_eq!(last[ix::M_N], x0[ix::M_N], "chamber N has no leak path");
}

#[test]
fn a_heated_closed_chamber_cools_to_the_wall() {
    let plant = plant(|b| {
        b.valves = ValveSpec::Ideal(pneu_sim::plant::valves::IdealSpec { time_constant_s: 0.0 });
        b.thermal = Thermal::Convective { heat_transfer_w_k: 0.75 };
    });
    let mut x0 = plant.rest_state(0.0, [4e5, 4e5], None);
    x0[ix::T_P] = 350.0;
    x0[ix::T_N] = 350.0;
    let traj = simulate(&plant, CLOSED, 0.0, x0, 5.0);
    let last = traj.last().unwrap();
    // closed, still chamber: m*cv*dT/dt = hA*(Tw - T), an exponential with tau = m*cv/hA
    let tau = x0[ix::M_P] * 287.0 / 0.4 / 0.75;
    let want = 57.0 * (-5.0 / tau).exp();
    assert!(((last[ix::T_P] - 293.0) - want).abs() < 0.01 * want, "dT {} vs {want}", last[ix::T_P] - 293.0);
    assert_eq!(last[ix::M_P], x0[ix::M_P]);
}

#[test]
fn polytropic_thermal_law_reproduces_the_control_model_pressure_rate() {
    // Thermal::Polytropic must give dp/dt of (1): k*r*T/V*(q - S*p*v/(r*T)) for chamber P
    let plant = plant(|b| {
        b.valves = ValveSpec::Ideal(pneu_sim::plant::valves::IdealSpec { time_constant_s: 0.0 });
        b.thermal = Thermal::Polytropic { index: 1.2 };
    });
    let mut x = plant.rest_state(0.0, [4e5, 3e5], None);
    x[ix::V] = 0.1;
    x[ix::T_P] = 300.0;
    let q = 0.01;
    let mut dx = [0.0; STATE_LEN];
    plant.derivatives(0.0, &x, &Command::Flows { qm_p_kg_s: q, qm_n_kg_s: 0.0 }, LoadDrive::Force(0.0), &mut dx);
    let (vp, _) = plant.volumes(0.0);
    let p = plant.pressures(&x).0;
    let (r, s) = (287.0, 7.238e-3);
    // p = m r T / V: dp/dt = r/V*(T dm + m dT) - p*S*v/V
    let dp = r / vp * (x[ix::T_P] * dx[ix::M_P] + x[ix::M_P] * dx[ix::T_P]) - p * s * 0.1 / vp;
    let want = 1.2 * r * 293.0 / vp * (q - s * p * 0.1 / (r * 293.0));
    assert!((dp - want).abs() < 1e-9 * want.abs(), "{dp} vs {want}");
}

// ---- the sampled plant: one controller period, the one stepper of every caller ----

/// The stepper is the loop's: one period of `advance` equals `n` RK4 steps of the driven
/// plant written out by hand, bit for bit, and a dead time delays the command.
#[test]
fn advance_is_n_rk4_steps_under_the_delayed_command() {
    let bench = pneu_sim::catalogue::bench("zheng16_onoff").expect("shipped bench");
    let inst = bench.instantiate().expect("builds");
    let pneu_sim::bench::BuiltPlant::Realistic(plant) = inst.plant else { panic!("realistic plant") };
    let ts = 1e-3;
    let x0 = plant.rest_state(0.0, inst.initial_pressure_pa, None);
    let mut s =
        pneu_sim::plant::sampled::SampledPlant::new(&plant, x0, pneu_sim::plant::sensors::SensorParams::exact(), ts, 4)
            .unwrap();
    assert_eq!((s.period_s(), s.plant_step_s()), (ts, ts / 4.0));
    let open = Command::OnOff {
        p: pneu_core::predictor::ValvePosition::Supply,
        n: pneu_core::predictor::ValvePosition::Exhaust,
    };
    let lag = (plant.dead_time_s() / ts).round() as usize;
    assert!(lag >= 1, "the on/off bench has a dead time");
    let mut x = x0;
    for k in 0..lag + 3 {
        let held = s.advance(&plant, k as f64 * ts, open, LoadDrive::Force(0.0)).expect("finite");
        assert_eq!(held == open, k >= lag, "sample {k}");
        let sys = Driven { plant: &plant, command: held, load: LoadDrive::Force(0.0) };
        for j in 0..4 {
            rk4_step(&sys, k as f64 * ts + j as f64 * ts / 4.0, &mut x, ts / 4.0);
        }
        assert_eq!(s.x, x);
    }
    assert!(s.x != x0, "the open valves moved the plant");
}

#[test]
fn a_non_finite_state_names_the_state_and_the_time() {
    let bench = pneu_sim::catalogue::bench("abry16_realistic").expect("shipped bench");
    let inst = bench.instantiate().expect("builds");
    let pneu_sim::bench::BuiltPlant::Realistic(plant) = inst.plant else { panic!("realistic plant") };
    let mut x = plant.rest_state(0.0, inst.initial_pressure_pa, None);
    x[0] = f64::NAN;
    let mut s = pneu_sim::plant::sampled::SampledPlant::new(
        &plant,
        x,
        pneu_sim::plant::sensors::SensorParams::exact(),
        2e-3,
        2,
    )
    .unwrap();
    let idle = plant.idle_command();
    match s.advance(&plant, 1.0, idle, LoadDrive::Force(0.0)) {
        Err(pneu_sim::SimError::NonFinite { time_s, state }) => {
            assert_eq!(time_s, 1.002);
            assert_eq!(state, plant.state_names()[0]);
        }
        other => panic!("expected NonFinite, got {other:?}"),
    }
}
