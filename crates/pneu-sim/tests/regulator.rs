//! The supply regulator and its reservoir (`[supply.regulator]`): the reservoir's time
//! constant and its steady sag against hand computations, and a run's supply bounded by the
//! pressure at the valves' full draw.
#![allow(clippy::unwrap_used)]

mod common;

use common::{bench, col, run, scenario};
use pneu_core::control::Command;
use pneu_core::predictor::ValvePosition;
use pneu_sim::bench::Bench;
use pneu_sim::integrate::rk4_step;
use pneu_sim::plant::load::LoadDrive;
use pneu_sim::plant::regulator::RegulatorSpec;
use pneu_sim::plant::{Driven, Plant, STATE_LEN, SimPlant, ix};

const SPEC: RegulatorSpec = RegulatorSpec { reservoir_volume_m3: 1e-3, droop_pa: 1e5, rated_flow_l_min: 1400.0 };

/// The regulator's conductance by hand: 1.185 kg/m³ (ISO 8778) × 1400 l/min over 1 bar.
const G: f64 = 1.185 * 1400.0 / 60_000.0 / 1e5;

fn plant(mut b: Bench) -> Plant {
    b.supply.regulator = Some(SPEC);
    let g = b.cylinder.geometry().unwrap();
    Plant::new(b.plant_params(&g), b.valves.build(&b.supply()).unwrap()).unwrap()
}

/// `n` RK4 steps of `h` from `x`.
fn integrate(plant: &Plant, cmd: Command<f64>, x: &mut [f64; STATE_LEN], n: usize, h: f64) {
    let sys = Driven { plant, command: cmd, load: LoadDrive::Force(0.0) };
    for k in 0..n {
        rk4_step(&sys, k as f64 * h, x, h);
    }
}

#[test]
fn with_the_valves_closed_the_reservoir_recovers_with_its_time_constant() {
    let b = bench("zheng16_onoff");
    let set = b.supply.pressure_pa;
    let (r, t) = (b.gas.gas_constant_j_kg_k, b.supply.temperature_k);
    let p = plant(b);
    // tau = V/(G r T) by hand: 1e-3 / (2.765e-7 × 287 × 293) = 43 ms
    let tau = 1e-3 / (G * r * t);
    assert!((1.0 / p.regulator().unwrap().rate_per_s() - tau).abs() < 1e-12 * tau);
    let mut x = p.rest_state(0.0, [3e5, 3e5], None);
    assert_eq!(x[ix::SUPPLY_P], set, "the reservoir starts at the set pressure");
    x[ix::SUPPLY_P] = set - 1e5;
    let closed = Command::OnOff { p: ValvePosition::Closed, n: ValvePosition::Closed };
    // closed on/off valves draw nothing: p_r = set - 1e5 exp(-t/tau); RK4 at h/tau = 2e-4 is
    // exact to far below the 1e-9 asked
    let (n, h) = (8000, 1e-5);
    integrate(&p, closed, &mut x, n, h);
    let want = set - 1e5 * (-(n as f64) * h / tau).exp();
    assert!((x[ix::SUPPLY_P] - want).abs() < 1e-9 * 1e5, "{} vs {want}", x[ix::SUPPLY_P]);
    assert_eq!(x[ix::SUPPLY_MASS], 0.0, "no air was drawn");
}

#[test]
fn a_steady_draw_sags_the_supply_by_the_draw_over_the_conductance() {
    let mut b = bench("abry16_realistic");
    // a large leak from P to the atmosphere, P's valve open to the supply: a steady draw
    b.cylinder.leak_p_to_atmosphere_m2 = 5e-6;
    let set = b.supply.pressure_pa;
    let p = plant(b);
    let mut x = p.rest_state(0.0, [4e5, 4e5], None);
    let open = Command::Servo { voltage_p_v: 10.0, voltage_n_v: 0.0 };
    // the piston sits on its +y stop; the reservoir settles in 43 ms, but the chamber's air,
    // heated by the filling, cools to the wall over seconds and moves the draw with it: sag - q/G
    // measured 1.3e-3 of the sag at 1 s, a tenth of that each second after, 1.4e-7 at 5 s
    integrate(&p, open, &mut x, 500_000, 1e-5);
    let mut dx = [0.0; STATE_LEN];
    p.derivatives(5.0, &x, &open, LoadDrive::Force(0.0), &mut dx);
    let draw = dx[ix::SUPPLY_MASS];
    let sag = set - x[ix::SUPPLY_P];
    assert!(draw > 5e-3, "the valve feeds the leak: {draw} kg/s");
    // the straight-line droop: sag = q/G, to 1e-4 of the sag
    assert!((sag - draw / G).abs() < 1e-4 * sag, "sag {sag} Pa against q/G = {} Pa", draw / G);
    let o = p.observe(&x, &open);
    assert_eq!(o.supply_pressure_pa, x[ix::SUPPLY_P], "the run records the reservoir's pressure");
}

#[test]
fn a_run_sags_the_supply_but_never_below_the_full_draw_pressure() {
    let b = bench("abry16_regulator");
    let s = b.summary().unwrap();
    let r = s.regulator.unwrap();
    // both valves choked into the atmosphere from 7 bar: about 50 g/s; 1 bar per 1400 l/min
    assert!(r.pressure_at_full_draw_pa > 5.0e5 && r.pressure_at_full_draw_pa < 6.0e5, "{r:?}");
    assert!((r.time_constant_s - 0.0433).abs() < 1e-3, "{r:?}");
    let tr = run(&b, &scenario("abry16_test1"));
    let ps = col(&tr, "supply_pressure_pa");
    let lowest = ps.iter().copied().fold(f64::INFINITY, f64::min);
    // a first-order reservoir whose draw never exceeds the full draw stays above its steady
    // pressure (comparison principle), and the test's moves do draw
    assert!(lowest >= r.pressure_at_full_draw_pa, "{lowest} below {}", r.pressure_at_full_draw_pa);
    assert!(lowest < b.supply.pressure_pa - 1e3, "the moves sag the supply: lowest {lowest} Pa");
    // without a regulator the column is the constant supply, exactly
    let plain = run(&bench("abry16_realistic"), &scenario("abry16_test1"));
    assert!(col(&plain, "supply_pressure_pa").iter().all(|&p| p == 7e5));
}

#[test]
fn valves_that_see_no_supply_refuse_a_regulator_by_name() {
    // flow sources on the realistic plant, and the controller-model plant
    let mut b = bench("abry16_realistic");
    b.valves = pneu_sim::plant::valves::ValveSpec::Ideal(pneu_sim::plant::valves::IdealSpec { time_constant_s: 0.0 });
    b.controller = bench("abry16_ideal").controller;
    b.supply.regulator = Some(SPEC);
    let e = b.instantiate().unwrap_err().to_string();
    assert!(e.contains("regulator") && e.contains("do not see the supply"), "{e}");
    let mut m = bench("abry16_ideal");
    m.supply.regulator = Some(SPEC);
    let e = m.instantiate().unwrap_err().to_string();
    assert!(e.contains("[supply.regulator]"), "{e}");
}
