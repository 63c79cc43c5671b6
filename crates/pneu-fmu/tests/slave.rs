//! The FMU instances in safe Rust: the loop of `pneu run` cut in two gives `pneu run`'s trace
//! bit for bit, and every misuse is an error that names the variable or the value.
#![allow(clippy::unwrap_used, clippy::panic)]

use pneu_core::control::{Controller, Measurement, References};
use pneu_fmu::slave::{Description, Phase, Slave};
use pneu_fmu::variables::{Kind, Value};
use pneu_sim::run::drive;
use pneu_sim::{RunOptions, catalogue};

fn desc(bench: &str, kind: Kind) -> Description {
    let b = catalogue::bench(bench).unwrap();
    let hash = pneu_sim::report::content_hash(&b.to_toml());
    Description::new(kind, &b, None, hash).unwrap()
}

fn vr(s: &Slave, name: &str) -> u32 {
    s.description().variable(name).unwrap_or_else(|| panic!("no variable {name}")).0
}

fn real(s: &Slave, name: &str) -> f64 {
    match s.get(vr(s, name)).unwrap() {
        Value::Real(x) => *x,
        v => panic!("{name} = {v:?}"),
    }
}

fn started(d: Description) -> Slave {
    let mut s = Slave::new(d);
    s.setup_experiment(0.0, Some(1.0)).unwrap();
    s.enter_initialization().unwrap();
    s.exit_initialization().unwrap();
    s
}

/// The two FMUs stepped as `pneu.cosimulate` steps them, on the first 0.5 s of [Abry16]
/// test 1 (a force step at 2.5 s is outside: this is the hold at Kcl = 1e5 with its
/// retune at t = 0), against `pneu run`'s trace: every shared column bit for bit.
#[test]
fn the_two_fmus_in_a_loop_are_pneu_run_bit_for_bit() {
    let bench = catalogue::bench("abry16_realistic").unwrap();
    let mut sc = catalogue::scenario("abry16_test1").unwrap();
    sc.duration_s = 0.5;
    let run = pneu_sim::run(&bench, &sc, &RunOptions::default()).unwrap();
    let (time, cols) = drive::inputs(&bench, &sc).unwrap();
    let col = |n: &str| &cols[drive::INPUT_NAMES.iter().position(|x| *x == n).unwrap()];
    let mut plant = started(desc("abry16_realistic", Kind::Bench));
    let mut ctl = started(desc("abry16_realistic", Kind::Controller));
    let ts = real(&ctl, "sample_period_s");
    let readings = ["meas_position_m", "meas_velocity_m_s", "meas_pressure_p_pa", "meas_pressure_n_pa"];
    let refs =
        ["ref_position_m", "ref_velocity_m_s", "ref_acceleration_m_s2", "ref_jerk_m_s3", "ref_stiffness_n_per_m"];
    let compared = ["position_m", "pressure_p_pa", "meas_pressure_n_pa", "voltage_p_v", "voltage_n_v", "z3_n"];
    for (k, &t) in time.iter().enumerate() {
        let (kcl, min) = (col("kcl_n_per_m")[k], col("bcl_minimum")[k]);
        assert_eq!(min, 1.0, "test 1 tunes at the minimum Bcl");
        ctl.set(vr(&ctl, "bcl_minimum"), Value::Boolean(true)).unwrap();
        ctl.set(vr(&ctl, "kcl_n_per_m"), Value::Real(kcl)).unwrap();
        for n in readings {
            ctl.set(vr(&ctl, n), Value::Real(real(&plant, n))).unwrap();
        }
        for n in refs {
            ctl.set(vr(&ctl, n), Value::Real(col(n)[k])).unwrap();
        }
        ctl.do_step(t, ts).unwrap();
        for n in compared {
            let from = if plant
                .description()
                .variable(n)
                .is_some_and(|(_, v)| v.causality == pneu_fmu::variables::Causality::Output)
            {
                &plant
            } else {
                &ctl
            };
            let want = run.trace.col(n).unwrap()[k];
            assert_eq!(real(from, n).to_bits(), want.to_bits(), "{n} at sample {k}: {} vs {want}", real(from, n));
        }
        for n in ["voltage_p_v", "voltage_n_v"] {
            plant.set(vr(&plant, n), Value::Real(real(&ctl, n))).unwrap();
        }
        plant.set(vr(&plant, "force_command_n"), Value::Real(col("force_command_n")[k])).unwrap();
        plant.do_step(t, ts).unwrap();
    }
}

#[test]
fn bad_values_steps_and_phases_are_refused_by_name() {
    let mut s = Slave::new(desc("abry16_realistic", Kind::Bench));
    let f = vr(&s, "force_command_n");
    let e = s.set(f, Value::Real(f64::NAN)).unwrap_err();
    assert!(e.contains("force_command_n = NaN is not finite"), "{e}");
    // a servovalve takes 0 to 10 V
    let e = s.set(vr(&s, "voltage_p_v"), Value::Real(12.0)).unwrap_err();
    assert!(e.contains("voltage_p_v = 12 is outside its range [0, 10]"), "{e}");
    s.set(vr(&s, "voltage_p_v"), Value::Real(10.0)).unwrap();
    let e = s.set(f, Value::Integer(1)).unwrap_err();
    assert!(e.contains("force_command_n is not of the type set"), "{e}");
    let e = s.set(vr(&s, "position_m"), Value::Real(0.0)).unwrap_err();
    assert!(e.contains("position_m cannot be set"), "{e}");
    let e = s.do_step(0.0, 2e-3).unwrap_err();
    assert!(e.contains("before initialisation"), "{e}");
    let e = s.get(10_000).unwrap_err();
    assert!(e.contains("no variable with value reference 10000"), "{e}");
    // a bench value the bench refuses is refused when initialisation ends, by the bench
    s.set(vr(&s, "bench.cylinder.stroke_m"), Value::Real(-0.1)).unwrap();
    s.setup_experiment(0.0, Some(0.01)).unwrap();
    s.enter_initialization().unwrap();
    let e = s.exit_initialization().unwrap_err();
    assert!(e.contains("stroke_m"), "{e}");
    s.reset();
    assert_eq!(s.phase(), Phase::Instantiated);
    assert_eq!(real(&s, "bench.cylinder.stroke_m"), catalogue::bench("abry16_realistic").unwrap().cylinder.stroke_m);
    s.setup_experiment(0.0, Some(0.01)).unwrap();
    s.enter_initialization().unwrap();
    s.exit_initialization().unwrap();
    // a fixed parameter is fixed once initialisation ends
    let e = s.set(vr(&s, "bench.supply.pressure_pa"), Value::Real(6e5)).unwrap_err();
    assert!(e.contains("bench.supply.pressure_pa is a fixed parameter"), "{e}");
    let ts = real(&s, "sample_period_s");
    for (t, h, why) in [
        (0.0, 1e-3, "whole number of the sample period"),
        (0.0, 0.0, "must be > 0"),
        (ts, ts, "the FMU is at 0 s"),
        (0.0, 0.02, "passes the stop time"),
        (0.0, 1e9, "at most 50000000 in one step"),
    ] {
        let e = s.do_step(t, h).unwrap_err();
        assert!(e.contains(why), "step ({t}, {h}): {e}");
    }
    // two samples in one step are two samples
    s.do_step(0.0, 2.0 * ts).unwrap();
    s.do_step(2.0 * ts, ts).unwrap();
}

#[test]
fn a_dead_time_too_long_for_its_delay_line_is_refused_not_a_panic() {
    // the fmu_inputs fuzz campaign: an on/off valve's delay of 1e15 s sized the dead-time line
    // past isize::MAX ("capacity overflow" in SampledPlant::new); the bench validates it, the
    // stepper now bounds it (at most 1e5 controller periods)
    let mut s = Slave::new(desc("zheng16_onoff", Kind::Bench));
    s.set(vr(&s, "bench.valves.delay_s"), Value::Real(1e15)).unwrap();
    s.setup_experiment(0.0, None).unwrap();
    s.enter_initialization().unwrap();
    let e = s.exit_initialization().unwrap_err();
    assert!(e.contains("a valve dead time of 1000000000000000 s") && e.contains("at most 100000"), "{e}");
}

#[test]
fn an_on_off_command_must_be_a_valve_code() {
    let mut s = started(desc("zheng16_onoff", Kind::Bench));
    // the bench's load is a hand: without a carried motion, the motion is an input
    assert!(s.description().variable("motion_position_m").is_some());
    assert!(s.description().variable("force_command_n").is_none());
    s.set(vr(&s, "valve_p"), Value::Real(0.5)).unwrap();
    let ts = real(&s, "sample_period_s");
    let e = s.do_step(0.0, ts).unwrap_err();
    assert!(e.contains("valve_p = 0.5") && e.contains("codes 1 (supply), 0 (closed) and -1 (exhaust)"), "{e}");
    s.set(vr(&s, "valve_p"), Value::Real(1.0)).unwrap();
    s.do_step(0.0, ts).unwrap();
}

#[test]
fn the_tuning_is_checked_when_it_is_applied() {
    let mut s = started(desc("abry16_realistic", Kind::Controller));
    let ts = real(&s, "sample_period_s");
    // Bcl far below the minimum of (43)
    s.set(vr(&s, "bcl_n_s_per_m"), Value::Real(1.0)).unwrap();
    let e = s.do_step(0.0, ts).unwrap_err();
    assert!(e.contains("bcl_n_s_per_m") && e.contains("kcl_n_per_m"), "{e}");
    s.set(vr(&s, "bcl_minimum"), Value::Boolean(true)).unwrap();
    s.do_step(0.0, ts).unwrap();
    let e = s.do_step(ts, 2.0 * ts).unwrap_err();
    assert!(e.contains("once per sample period"), "{e}");
}

#[test]
fn a_saved_state_continues_as_the_original() {
    let mut s = started(desc("abry16_realistic", Kind::Bench));
    let ts = real(&s, "sample_period_s");
    s.set(vr(&s, "voltage_p_v"), Value::Real(7.0)).unwrap();
    for k in 0..10 {
        s.do_step(k as f64 * ts, ts).unwrap();
    }
    let saved = s.clone();
    for k in 10..20 {
        s.do_step(k as f64 * ts, ts).unwrap();
    }
    let mut back = saved;
    for k in 10..20 {
        back.do_step(k as f64 * ts, ts).unwrap();
    }
    for n in ["position_m", "pressure_p_pa", "meas_pressure_p_pa", "supply_air_kg"] {
        assert_eq!(real(&s, n).to_bits(), real(&back, n).to_bits(), "{n}");
    }
}

/// The controller FMU steps the bench's own controller: its first command equals the one a
/// freshly built controller gives on the same inputs.
#[test]
fn the_controller_fmu_is_the_benchs_controller() {
    let bench = catalogue::bench("zheng16_onoff").unwrap();
    let mut s = started(desc("zheng16_onoff", Kind::Controller));
    assert!(s.description().variable("kcl_n_per_m").is_none(), "the predictive controller has no (Kcl, Bcl)");
    let m = Measurement::from_array([0.0, 0.0, 2e5, 2e5]);
    for (n, x) in ["meas_position_m", "meas_velocity_m_s", "meas_pressure_p_pa", "meas_pressure_n_pa"]
        .iter()
        .zip([0.0, 0.0, 2e5, 2e5])
    {
        s.set(vr(&s, n), Value::Real(x)).unwrap();
    }
    s.set(vr(&s, "spring_command"), Value::Boolean(true)).unwrap();
    s.set(vr(&s, "spring_stiffness_n_per_m"), Value::Real(15e3)).unwrap();
    s.set(vr(&s, "spring_equilibrium_m"), Value::Real(5e-3)).unwrap();
    s.do_step(0.0, real(&s, "sample_period_s")).unwrap();
    let inst = bench.instantiate().unwrap();
    let pneu_sim::bench::Built::Predictive(mut c) = inst.controller else { panic!("predictive") };
    let r = References {
        motion: Default::default(),
        spring: Some(pneu_core::control::SpringCommand { stiffness_n_per_m: 15e3, equilibrium_m: 5e-3 }),
    };
    let mut terms = vec![0.0; 16];
    let out = Controller::step(&mut c, &m, &r, &mut terms);
    let [p, n] = out.command.values();
    assert_eq!((real(&s, "valve_p"), real(&s, "valve_n")), (p, n));
    assert!(p != 0.0 || n != 0.0, "the command charges or vents a chamber");
}

#[test]
fn the_model_description_lists_every_variable_with_its_unit() {
    let d = desc("abry16_realistic", Kind::Bench);
    let xml = pneu_fmu::description::model_description(&d, "2026-12-17T00:00:00Z").unwrap();
    assert_eq!(xml.matches("<ScalarVariable ").count(), d.variables.len());
    assert!(xml.contains(r#"<Unit name="Pa">"#) && xml.contains(r#"<BaseUnit kg="1" m="-1" s="-2"/>"#), "{xml}");
    assert!(xml.contains(r#"name="pressure_p_pa""#));
    assert!(xml.contains(&format!(r#"guid="{}""#, d.guid())));
    // every output is listed in the model structure
    let outputs = d.variables.iter().filter(|v| v.causality == pneu_fmu::variables::Causality::Output).count();
    let structure = &xml[xml.find("<Outputs>").unwrap()..xml.find("</Outputs>").unwrap()];
    assert_eq!(structure.matches("<Unknown ").count(), outputs);
    // the same bench gives the same GUID; another bench another
    assert_eq!(d.guid(), desc("abry16_realistic", Kind::Bench).guid());
    assert_ne!(d.guid(), desc("abry16_single_rod", Kind::Bench).guid());
    assert_ne!(d.guid(), desc("abry16_realistic", Kind::Controller).guid());
}

/// A motion given as inputs (here a hold at 3 mm: exact at constant acceleration) drives the
/// bench FMU exactly as the same motion carried by the FMU.
#[test]
fn an_imposed_motion_as_inputs_equals_the_same_motion_carried() {
    let b = catalogue::bench("zheng16_onoff").unwrap();
    let hash = pneu_sim::report::content_hash(&b.to_toml());
    let hold = pneu_sim::scenario::PositionProfile::Hold { position_m: 3e-3 };
    let carried = Description::new(Kind::Bench, &b, Some(hold), hash.clone()).unwrap();
    assert!(carried.variable("motion_position_m").is_none());
    let mut a = started(carried);
    let mut s = Slave::new(Description::new(Kind::Bench, &b, None, hash).unwrap());
    s.set(vr(&s, "motion_position_m"), Value::Real(3e-3)).unwrap();
    s.setup_experiment(0.0, None).unwrap();
    s.enter_initialization().unwrap();
    s.exit_initialization().unwrap();
    let ts = real(&s, "sample_period_s");
    for x in [&mut a, &mut s] {
        x.set(vr(x, "valve_p"), Value::Real(1.0)).unwrap();
    }
    for k in 0..200 {
        a.do_step(k as f64 * ts, ts).unwrap();
        s.do_step(k as f64 * ts, ts).unwrap();
    }
    assert_eq!(real(&a, "position_m"), 3e-3);
    for n in ["position_m", "pressure_p_pa", "meas_pressure_p_pa", "pneumatic_force_n"] {
        assert_eq!(real(&a, n).to_bits(), real(&s, n).to_bits(), "{n}");
    }
    assert!(real(&a, "pressure_p_pa") > 3e5, "chamber P fills");
}
