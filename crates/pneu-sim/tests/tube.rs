//! The tube model against the published step response of a dead-ended pneumatic line, and the
//! tubed plant against the plain one.
//!
//! The reference is the line of Schuder & Binder (1959), "The response of pneumatic
//! transmission lines to step inputs", J. Basic Eng. 81(4), 578-584: one-dimensional, small
//! adiabatic pressure changes, laminar (Poiseuille) friction, a pressure step at the inlet and a
//! closed far end. Its end pressure is `P_L/P_0 = 1/cosh(Γ)`, `Γ = (L/c)*sqrt(s*(s + β))`, with
//! `β = 32*ν/D²`. Inverted by residues, the step response is
//! `1 + Σ_k 2*Re[R_k*exp(s_k*t)]`: the poles `s_k = -β/2 ± i*sqrt(ω_k² - β²/4)` of the quarter
//! waves `ω_k = (2k - 1)*π*c/(2L)`, residues `R_k = 2*(-1)^(k+1)*θ_k/((L/c)²*s_k*(2*s_k + β))`,
//! `θ_k = (2k - 1)*π/2`. It is a decaying square wave of period `4L/c`.

#![allow(clippy::unwrap_used, clippy::panic)]

mod common;

use common::{bench, col, measure, run, scenario};
use pneu_sim::bench::BuiltPlant;
use pneu_sim::integrate::{System, rk4_step};
use pneu_sim::plant::chamber::{ChamberFlow, GasParams, Thermal, chamber_rates};
use pneu_sim::plant::tube::{
    AIR_CONDUCTIVITY_W_M_K, LINE_STATE_LEN, LineEnd, MAX_SEGMENTS, NUSSELT_LAMINAR, Segments, Tube, TubeSpec,
    viscosity_pa_s,
};

const L: f64 = 2.0;
const D: f64 = 4e-3;
const P0: f64 = 1e5;
const DP: f64 = 1e3;
const T: f64 = 293.0;

/// A line with its inlet node held at `P0 + DP` and a closed end of half a segment.
struct Blocked {
    tube: Tube,
    gas: GasParams,
    adiabatic: bool,
}

const S: usize = LINE_STATE_LEN + 2;

impl System<S> for Blocked {
    fn derivatives(&self, _t: f64, x: &[f64; S], dx: &mut [f64; S]) {
        let mut line = [0.0; LINE_STATE_LEN];
        line.copy_from_slice(&x[..LINE_STATE_LEN]);
        let (me, te) = (x[LINE_STATE_LEN], x[LINE_STATE_LEN + 1]);
        let ve = self.tube.chamber_share_m3();
        let end = LineEnd { pressure_pa: me * self.gas.gas_constant_j_kg_k * te / ve, temperature_k: te };
        let mut dl = [0.0; LINE_STATE_LEN];
        let none = ChamberFlow { mass_flow_kg_s: 0.0, inflow_temperature_k: T };
        let q = self.tube.rates(&line, none, end, &mut dl);
        // the inlet node is the reservoir: held
        dl[0] = 0.0;
        dl[MAX_SEGMENTS] = 0.0;
        dx[..LINE_STATE_LEN].copy_from_slice(&dl);
        let wall = if self.adiabatic {
            Thermal::Adiabatic
        } else {
            Thermal::Convective {
                heat_transfer_w_k: 0.5
                    * NUSSELT_LAMINAR
                    * AIR_CONDUCTIVITY_W_M_K
                    * std::f64::consts::PI
                    * self.tube.segment_m(),
            }
        };
        let (dm, dt) = chamber_rates(&self.gas, &wall, me, te, ve, 0.0, &[q]);
        dx[LINE_STATE_LEN] = dm;
        dx[LINE_STATE_LEN + 1] = dt;
    }
}

/// The simulated end pressure rise over `DP` at `t` for `n` segments.
fn simulated(n: usize, adiabatic: bool, t_end: f64, dt: f64) -> Vec<f64> {
    let gas = GasParams { supply_temperature_k: T, wall_temperature_k: T, ..GasParams::default() };
    let spec = TubeSpec {
        length_m: L,
        inner_diameter_m: D,
        roughness_m: 0.0,
        fittings_loss_coefficient: 0.0,
        segments: Segments::Count(n),
    };
    let tube = spec.build(n, &gas).unwrap();
    let tube = if adiabatic { tube.adiabatic() } else { tube };
    let mut x = [0.0; S];
    x[..LINE_STATE_LEN].copy_from_slice(&tube.rest(P0, T));
    x[0] = (P0 + DP) * tube.node_volume_m3(0) / (gas.gas_constant_j_kg_k * T);
    x[LINE_STATE_LEN] = P0 * tube.chamber_share_m3() / (gas.gas_constant_j_kg_k * T);
    x[LINE_STATE_LEN + 1] = T;
    let sys = Blocked { tube, gas, adiabatic };
    let steps = (t_end / dt).round() as usize;
    let mut out = Vec::with_capacity(steps + 1);
    let end =
        |x: &[f64; S]| x[LINE_STATE_LEN] * gas.gas_constant_j_kg_k * x[LINE_STATE_LEN + 1] / tube.chamber_share_m3();
    out.push((end(&x) - P0) / DP);
    // 20 RK4 steps per output sample: far finer than the fastest segment mode needs
    let sub = 20;
    for k in 0..steps {
        for j in 0..sub {
            rk4_step(&sys, (k * sub + j) as f64 * dt / sub as f64, &mut x, dt / sub as f64);
        }
        out.push((end(&x) - P0) / DP);
    }
    out
}

fn sound_speed() -> f64 {
    (1.4f64 * 287.0 * T).sqrt()
}

fn beta() -> f64 {
    let rho = P0 / (287.0 * T);
    32.0 * viscosity_pa_s(T) / rho / (D * D)
}

/// The published dead-ended line's step response (module docs), 4000 quarter-wave modes.
fn published(t: f64) -> f64 {
    let (c, b) = (sound_speed(), beta());
    let tl = L / c;
    let mut y = 1.0;
    for k in 1..=4000 {
        let th = (2 * k - 1) as f64 * std::f64::consts::FRAC_PI_2;
        let w = th / tl;
        let be = (w * w - b * b / 4.0).sqrt();
        let num = 2.0 * if k % 2 == 1 { 1.0 } else { -1.0 } * th;
        // (L/c)^2 * s * (2s + b) with s = -b/2 + i*be: a + i*d
        let a = -2.0 * be * be * tl * tl;
        let d = -b * be * tl * tl;
        y += 2.0 * (-b * t / 2.0).exp() * num / (a * a + d * d) * (a * (be * t).cos() + d * (be * t).sin());
    }
    y
}

/// A zero-phase Gaussian smoothing of `y` (sampled every `dt`) with width `sigma`; the last
/// value continues past the end and the response is 0 before it starts.
fn smooth(y: &[f64], dt: f64, sigma: f64) -> Vec<f64> {
    let k = (4.0 * sigma / dt).ceil() as isize;
    let w: Vec<f64> = (-k..=k).map(|i| (-(i as f64 * dt).powi(2) / (2.0 * sigma * sigma)).exp()).collect();
    let sum: f64 = w.iter().sum();
    (0..y.len() as isize)
        .map(|i| {
            (-k..=k)
                .map(|j| {
                    let idx = i + j;
                    let v = if idx < 0 { 0.0 } else { y[(idx as usize).min(y.len() - 1)] };
                    v * w[(j + k) as usize]
                })
                .sum::<f64>()
                / sum
        })
        .collect()
}

#[test]
fn a_dead_ended_line_steps_as_the_published_solution() {
    let c = sound_speed();
    let delay = L / c;
    let dt = delay / 100.0;
    let t_end = 25.0 * delay;
    let times: Vec<f64> = (0..=(t_end / dt).round() as usize).map(|k| k as f64 * dt).collect();
    let reference: Vec<f64> = times.iter().map(|&t| published(t)).collect();
    // the same smoothing on both: a Gaussian that keeps the first quarter wave (89 %) and
    // removes the third and above (>95 %), which 8 segments cannot carry (the second is off by
    // 1.4 % in frequency, the third by 4 %: sin((2k-1)π/4n)*4n/((2k-1)π) of the staggered grid)
    let w3 = 5.0 * std::f64::consts::FRAC_PI_2 * c / L;
    let sigma = 6f64.sqrt() / w3;
    let fr = smooth(&reference, dt, sigma);
    let window = (20.0 * delay / dt) as usize;
    let rms = |sim: &[f64]| {
        let fs = smooth(sim, dt, sigma);
        (fr[..window].iter().zip(&fs[..window]).map(|(a, b)| (a - b).powi(2)).sum::<f64>() / window as f64).sqrt()
    };
    let mut errors = Vec::new();
    for n in [4, 8] {
        let sim = simulated(n, true, t_end, dt);
        errors.push(rms(&sim));
        // the wave front arrives after the transport delay L/c: the raw end pressure first
        // passes half the first plateau (exp(-βL/2c)) within 10 % of the published time (the
        // segments smear the front over about one segment's transit)
        let half = (-beta() * delay / 2.0).exp();
        let first = |y: &[f64]| times[y.iter().position(|v| *v > half).unwrap()];
        let (ts, tr) = (first(&sim), first(&reference));
        assert!((ts / tr - 1.0).abs() < 0.10, "n = {n}: front at {ts:.3e} s, published {tr:.3e} s");
    }
    // the adiabatic line of 8 segments: within 4 % of the step (RMS over 20 transit times;
    // measured 2.4 %), and the error at least halves from 4 to 8 segments (the grid converges)
    assert!(errors[1] < 0.04, "8 segments: RMS {:.4} of the step", errors[1]);
    assert!(errors[1] < 0.5 * errors[0], "no convergence: 4 -> {:.4}, 8 -> {:.4}", errors[0], errors[1]);
    // the plant's line exchanges heat with its wall (Nu = 3.66), which the adiabatic reference
    // leaves out: it damps the waves more (measured 6.1 %); within 8 %
    let with_wall = rms(&simulated(8, false, t_end, dt));
    assert!(with_wall < 0.08, "8 segments with the wall exchange: RMS {with_wall:.4}");
    eprintln!(
        "filtered RMS: adiabatic 4 segments {:.4}, 8 segments {:.4}; with the wall {with_wall:.4}",
        errors[0], errors[1]
    );
}

#[test]
fn a_tube_of_zero_length_is_no_tube_bit_for_bit() {
    let plain = bench("abry16_realistic");
    let mut zero = bench("abry16_tube");
    zero.tubes.as_mut().unwrap().length_m = 0.0;
    zero.plant_step_s = plain.plant_step_s;
    assert!(matches!(zero.instantiate().unwrap().plant, BuiltPlant::Realistic(_)));
    let sc = scenario("abry16_test2");
    let (a, b) = (run(&plain, &sc), run(&zero, &sc));
    for name in ["position_m", "pressure_p_pa", "pressure_n_pa", "valve_flow_p_kg_s"] {
        let (x, y) = (col(&a, name), col(&b, name));
        assert_eq!(x.len(), y.len());
        assert!(x.iter().zip(y).all(|(u, v)| u.to_bits() == v.to_bits()), "{name} differs");
    }
}

/// `plant` held at rest under `cmd` from `p0` for `steps` of `h`: the state at the end and
/// the first time chamber P's pressure has risen 100 Pa.
fn open_loop<P: pneu_sim::plant::SimPlant<N>, const N: usize>(
    plant: &P,
    p0: [f64; 2],
    cmd: pneu_core::control::Command<f64>,
    h: f64,
    steps: usize,
) -> ([f64; N], f64) {
    use pneu_sim::plant::load::LoadDrive;
    struct Sys<'a, P>(&'a P, pneu_core::control::Command<f64>);
    impl<P: pneu_sim::plant::SimPlant<N>, const N: usize> System<N> for Sys<'_, P> {
        fn derivatives(&self, t: f64, x: &[f64; N], dx: &mut [f64; N]) {
            self.0.derivatives(t, x, &self.1, LoadDrive::Force(0.0), dx);
        }
    }
    let sys = Sys(plant, cmd);
    let mut x = plant.rest_state(0.0, p0, None);
    let pc0 = plant.sense(&x)[2];
    let mut rise = f64::NAN;
    for k in 0..steps {
        rk4_step(&sys, k as f64 * h, &mut x, h);
        if rise.is_nan() && plant.sense(&x)[2] > pc0 + 100.0 {
            rise = (k + 1) as f64 * h;
        }
    }
    (x, rise)
}

#[test]
fn the_tubed_plant_conserves_air_and_delays_the_chamber_by_the_transport_delay() {
    use pneu_core::control::Command;
    let tubed = bench("abry16_tube");
    let BuiltPlant::Tubed(plant) = tubed.instantiate().unwrap().plant else { panic!("tubed") };
    let BuiltPlant::Realistic(plain) = bench("abry16_realistic").instantiate().unwrap().plant else { panic!() };
    assert_eq!(plant.tube().segments(), 5);
    let p0 = tubed.initial_pressures();
    // a servo command that fills P and exhausts N, the motor pushing nothing
    let cmd = Command::Servo { voltage_p_v: 8.0, voltage_n_v: 2.0 };
    let (x, rise_tube) = open_loop(&plant, p0, cmd, 1e-5, 3000);
    let x0 = pneu_sim::plant::SimPlant::rest_state(&plant, 0.0, p0, None);
    let air =
        |x: &[f64; pneu_sim::plant::tubed::TUBED_STATE_LEN]| x[2] + x[4] + plant.line_masses_kg(x).iter().sum::<f64>();
    // air: chambers + lines = the start + what the valves passed (the bench has no leaks
    // between the chambers or to the atmosphere), to 1e-9 of the charge
    let passed = x[11] + x[12];
    assert!(((air(&x) - air(&x0)) - passed).abs() < 1e-9 * air(&x0), "{} vs {passed}", air(&x) - air(&x0));
    // the chamber feels the valve a transport delay L/c later than without the tube (the
    // spool's own lag is in both), within 30 % (the segments smear the front)
    let (_, rise_plain) = open_loop(&plain, p0, cmd, 1e-5, 3000);
    let delay = plant.tube().transport_delay_s(293.0);
    let late = rise_tube - rise_plain;
    assert!((late / delay - 1.0).abs() < 0.3, "{late:.4e} s later, L/c = {delay:.4e} s");
}

#[test]
fn two_metres_of_tube_take_the_abry16_stiffness_test_out_of_its_settled_regime_at_high_kcl() {
    // what the tube does to [Abry16] test 1 (minimal Bcl): without it every level is within
    // 0.3 % of Kcl; with 2 m of 6 mm bore the 5.8 ms transport delay and the 43 Hz quarter
    // wave sit inside the force loop, and at 1e6 and 1.5e6 N/m the measured stiffness is off
    // by more than 30 % (measured +57 % to +87 % over plant steps of 0.125-1 ms and 1 to 8
    // segments: the loop hunts, so the figure itself is not steady, its size is)
    let rows = measure(&bench("abry16_tube"), &scenario("abry16_test1"));
    let plain = measure(&bench("abry16_realistic"), &scenario("abry16_test1"));
    for (r, p) in rows.iter().zip(&plain) {
        eprintln!("Kcl {:.3e}: tube {:+.2} %, plain {:+.2} %", r.kcl_n_per_m, r.dkcl_pct, p.dkcl_pct);
        assert!(p.dkcl_pct.abs() < 0.5, "{p:?}");
    }
    assert!(rows[2].dkcl_pct.abs() > 30.0 && rows[3].dkcl_pct.abs() > 30.0, "{rows:?}");
}
