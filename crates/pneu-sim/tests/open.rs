//! The simulator open to other actuators (issue 12): any supply, infeasible scenarios refused
//! with the quantity named (and run when allowed), mismatched benches refused, the PVA
//! baseline in the same loop.
#![allow(clippy::unwrap_used, clippy::panic)]

mod common;

use common::{bench, col, scenario};
use pneu_sim::bench::stability::PlantStep;
use pneu_sim::bench::{ControllerSpec, controller::PredictiveSpec};
use pneu_sim::{RunOptions, SimError, run};

#[test]
fn any_supply_from_3_to_10_bar_runs_test1_scaled_to_the_force_capacity() {
    for ps in [3e5, 4e5, 5e5, 6e5, 8e5, 10e5] {
        let mut b = bench("abry16_realistic");
        b.supply.pressure_pa = ps;
        b.supply.atmosphere_pa = 1e5;
        let g = b.cylinder.geometry().unwrap();
        let (cap, _) = g.force_capacity_n(ps, 1e5);
        let mut sc = scenario("abry16_test1");
        // a fifth of the capacity, and the bench's own stiffness as the Kpneu reference
        let f = 0.2 * cap;
        for s in &mut sc.force {
            if s.force_n != 0.0 {
                s.force_n = f;
            }
        }
        sc.stiffness.clear();
        let out = run(&b, &sc, &RunOptions::default()).unwrap_or_else(|e| panic!("{ps} Pa: {e}"));
        let tr = &out.trace;
        assert!(col(tr, "fault_bits").iter().all(|&x| x == 0.0), "{ps} Pa: fault flags");
        // the reference the run used is the bench's own
        assert_eq!(col(tr, "ref_stiffness_n_per_m")[0], b.natural_stiffness(&g));
        for m in pneu_sim::metrics::stiffness(tr, &sc).unwrap() {
            assert_eq!(m.fext_n, f);
            // the paper's claim, on any supply: |dKcl| <= 10 %
            assert!(m.dkcl_pct.abs() <= 10.0, "{ps} Pa, Kcl {}: dKcl {} %", m.kcl_n_per_m, m.dkcl_pct);
        }
    }
}

fn infeasible(e: SimError) -> &'static str {
    match e {
        SimError::Infeasible { quantity, .. } => quantity,
        other => panic!("expected an infeasible scenario, got {other}"),
    }
}

#[test]
fn infeasible_scenarios_are_refused_by_name_and_run_when_allowed() {
    let b = bench("abry16_realistic");
    let allow = RunOptions { allow_infeasible: true, ..RunOptions::default() };
    // a force beyond (7 - 1) bar * 7238 mm² = 4343 N
    let mut force = scenario("abry16_test2");
    force.duration_s = 3.0;
    force.force[1].force_n = 5000.0;
    let e = run(&b, &force, &RunOptions::default()).unwrap_err();
    // four significant digits, the side of the limit, and what would carry it: a supply of
    // 1e5 + 5000/7.238e-3 Pa, or 5000 N / 6e5 Pa of area
    let msg = e.to_string();
    assert!(msg.contains("external force = 5000 N at t = 1.000 s is above the maximum 4343 N"), "{msg}");
    assert!(msg.contains("a supply above 7.908e5 Pa absolute, or an effective area above 0.008333 m²"), "{msg}");
    assert_eq!(infeasible(e), "external force");
    let mut pull = force.clone();
    pull.force[1].force_n = -5000.0;
    let msg = run(&b, &pull, &RunOptions::default()).unwrap_err().to_string();
    assert!(msg.contains("= -5000 N at t = 1.000 s is below the minimum -4343 N"), "{msg}");
    assert!(run(&b, &force, &allow).is_ok());
    // a Kpneu reference above 4.38e5 N/m, the reach at mid-stroke with both chambers at 7 bar
    let mut kpneu = scenario("abry16_test2");
    kpneu.duration_s = 1.0;
    kpneu.stiffness = vec![(0.0, 4.5e5)];
    let e = run(&b, &kpneu, &RunOptions::default()).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("Kpneu reference = 4.500e5 N/m at t = 0 s is above the maximum 4.380e5 N/m"), "{msg}");
    // test 2 holds y = 0, so the band is (14) at mid-stroke: 6.257e4 .. 4.380e5 N/m
    assert!(msg.contains("A [stiffness] reference between 6.257e4 and 4.380e5 N/m is reachable"), "{msg}");
    assert_eq!(infeasible(e), "Kpneu reference");
    assert!(run(&b, &kpneu, &allow).is_ok());
    // the user's own inputs are checked first: a position beyond the stroke at 0.5 s is
    // reported before a Kpneu reference that is out of reach from 0 s
    let mut both = kpneu.clone();
    both.position = pneu_sim::scenario::PositionProfile::Hold { position_m: 0.03 };
    assert_eq!(infeasible(run(&b, &both, &RunOptions::default()).unwrap_err()), "position reference");
    // a position reference beyond the 25 mm half stroke
    let mut pos = scenario("abry16_test5");
    pos.duration_s = 1.0;
    pos.position = pneu_sim::scenario::PositionProfile::Hold { position_m: 0.03 };
    let e = run(&b, &pos, &RunOptions::default()).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("position reference = 0.03000 m at t = 0 s is above the maximum 0.02500 m"), "{msg}");
    assert!(msg.contains("or use a cylinder with a stroke longer than 0.06000 m"), "{msg}");
    assert_eq!(infeasible(e), "position reference");
    // allowed, it runs: the controller flags the reference and holds the chambers closed
    let tr = run(&b, &pos, &allow).unwrap().trace;
    assert!(col(&tr, "fault_bits").iter().all(|&x| x == 8.0));
}

#[test]
fn a_controller_that_does_not_fit_the_valves_is_refused_naming_both() {
    let mut b = bench("abry16_realistic");
    b.controller = ControllerSpec::Predictive(PredictiveSpec::default());
    let e = b.instantiate().unwrap_err().to_string();
    assert!(e.contains("predictive") && e.contains("servovalves"), "{e}");
    // a scenario that does not fit the bench: spring commands for a position controller
    let e = run(&bench("abry16_realistic"), &scenario("zheng16_exp1"), &RunOptions::default()).unwrap_err();
    assert!(e.to_string().contains("motor"), "{e}");
    // a field that would not act is refused: a flow table with ideal flow sources
    let mut b = bench("abry16_ideal");
    common::backstepping(&mut b).table = Some(pneu_sim::bench::TableSource::Default);
    let e = b.instantiate().unwrap_err().to_string();
    assert!(e.contains("table") && e.contains("servovalves"), "{e}");
    // a single-rod cylinder is no longer refused for the [Abry16] law (issue 27): its model
    // carries both areas and mid-stroke volumes
    let mut b = bench("abry16_realistic");
    b.cylinder.area_n_m2 = Some(6e-3);
    b.instantiate().unwrap();
    let m = b.controller_model().unwrap().unwrap();
    assert_eq!((m.area_m2, m.area_n_m2), (7.238e-3, Some(6e-3)));
    assert_eq!(m.half_volume_n_m3, Some(2e-5 + 6e-3 * 0.025));
    // ... and a rod in chamber P (SN > SP) is refused by name, with the fix
    let mut b = bench("abry16_realistic");
    b.cylinder.area_n_m2 = Some(8e-3);
    let e = b.instantiate().unwrap_err().to_string();
    assert!(e.contains("area_n_m2") && e.contains("SN <= SP"), "{e}");
}

#[test]
fn pva_baseline_runs_in_the_same_loop_and_tracks_the_sine() {
    let b = bench("abry16_pva");
    let sc = scenario("abry16_test5");
    let tr = run(&b, &sc, &RunOptions::default()).unwrap().trace;
    assert!(col(&tr, "fault_bits").iter().all(|&x| x == 0.0));
    // no Kcl for PVA: the column is NaN, and the stiffness it shows is far above test 5's
    // 5e5 N/m (the force integrates the active flow, so a constant load leaves little error):
    // measured 3.7e8 N/m, a 2.7 um shift under 1000 N; at least 100x test 5's Kcl
    assert!(col(&tr, "kcl_n_per_m").iter().all(|x| x.is_nan()));
    let m = pneu_sim::metrics::stiffness(&tr, &sc).unwrap().remove(0);
    assert!(m.kclm_n_per_m > 5e7, "PVA Kclm {}", m.kclm_n_per_m);
    // tracking of the 3 Hz, 5 mm sine before the load: measured 0.34 mm worst, bound 0.45 mm
    let (y, yd) = (col(&tr, "position_m"), col(&tr, "ref_position_m"));
    let worst = (1000..2000).map(|i| (y[i] - yd[i]).abs()).fold(0.0, f64::max);
    assert!(worst < 0.45e-3, "PVA tracking error {worst} m");
    // and a tuning schedule is refused for it
    let e = run(&b, &scenario("abry16_test1"), &RunOptions::default()).unwrap_err();
    assert!(e.to_string().contains("no such tuning"), "{e}");
}

#[test]
fn a_full_stroke_move_with_no_reachable_constant_kpneu_says_so() {
    // a 50 mm bore, 20 mm rod, 500 mm stroke cylinder: near the ends the chambers are so
    // unequal that the least Kpneu (14) there exceeds the most at mid-stroke, so no constant
    // reference serves a move from end to end, and the bench's default is out of reach
    let nb = pneu_sim::bench::new::NewBench {
        bore_m: 0.05,
        rod_m: 0.02,
        stroke_m: 0.5,
        mass_kg: 8.0,
        supply_pa: 6e5,
        valve: pneu_sim::bench::new::ValveChoice::Servovalves,
        through_rod: true,
        datasheet: None,
        tubes: None,
        regulator: None,
    };
    let b = nb.bench().unwrap();
    let g = b.cylinder.geometry().unwrap();
    let k = b.polytropic_index();
    let end = g.kpneu_range_n_per_m(0.24, 6e5, 1e5, k);
    let mid = g.kpneu_range_n_per_m(0.0, 6e5, 1e5, k);
    assert!(end.0 > mid.1, "ends {end:?}, mid-stroke {mid:?}");
    let mut sc = scenario("abry16_test2");
    sc.duration_s = 2.0;
    sc.force.clear();
    sc.stiffness.clear();
    sc.tuning =
        vec![pneu_sim::scenario::TuningStep { time_s: 0.0, kcl_n_per_m: 2e4, bcl_n_s_per_m: None, ramp_s: 0.0 }];
    sc.windows.clear();
    sc.position =
        toml::from_str("kind = \"min_jerk\"\nmoves = [{ start_s = 0.2, duration_s = 1.0, to_m = 0.24 }]").unwrap();
    let msg = run(&b, &sc, &RunOptions::default()).unwrap_err().to_string();
    assert!(msg.contains("The scenario sets no Kpneu reference, so the bench's default"), "{msg}");
    assert!(msg.contains("No constant reference is reachable over the whole motion"), "{msg}");
    assert!(msg.contains("that follows the position"), "{msg}");
}

#[test]
fn user_files_load_extend_and_name_their_errors() {
    let dir = std::env::temp_dir().join(format!("pneu-open-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // a bench that extends a shipped one and changes its supply
    std::fs::write(dir.join("mine.toml"), "extends = \"abry16_realistic\"\n[supply]\npressure_pa = 6e5\n").unwrap();
    let b = pneu_sim::bench::Bench::load(&dir.join("mine.toml")).unwrap();
    assert_eq!((b.name.as_str(), b.supply.pressure_pa, b.supply.atmosphere_pa), ("mine", 6e5, 1e5));
    // and one that extends that file: a relative path
    std::fs::write(dir.join("mine2.toml"), "extends = \"mine.toml\"\n[cylinder]\nmoving_mass_kg = 80.0\n").unwrap();
    let b2 = pneu_sim::bench::Bench::load(&dir.join("mine2.toml")).unwrap();
    assert_eq!((b2.supply.pressure_pa, b2.cylinder.moving_mass_kg), (6e5, 80.0));
    // a scenario with a waveform from CSV, columns in another order, ';' separated
    std::fs::write(dir.join("w.csv"), "position_m;time_s\n0.0;0.0\n0.004;1.0\n0.004;2.0\n").unwrap();
    std::fs::write(dir.join("w.toml"), "duration_s = 2.0\n[position]\nkind = \"waveform\"\ncsv = \"w.csv\"\n").unwrap();
    let sc = pneu_sim::scenario::Scenario::load(&dir.join("w.toml")).unwrap();
    assert_eq!(sc.position.at(0.5).0, 0.002);
    let tr = run(&b, &sc, &RunOptions::default()).unwrap().trace;
    let y = col(&tr, "position_m");
    assert!((y[y.len() - 1] - 0.004).abs() < 2e-4, "follows the waveform: {}", y[y.len() - 1]);
    // issue 35: a waveform of 10^7 rows aborted; rows and bytes are bounded before allocation
    let mut big = String::from("time_s,position_m\n");
    big.push_str(&"0,0\n".repeat(pneu_sim::scenario::MAX_WAVEFORM_POINTS + 1));
    std::fs::write(dir.join("big.csv"), big).unwrap();
    std::fs::write(dir.join("big.toml"), "duration_s = 2.0\n[position]\nkind = \"waveform\"\ncsv = \"big.csv\"\n")
        .unwrap();
    let e = pneu_sim::scenario::Scenario::load(&dir.join("big.toml")).unwrap_err().to_string();
    assert!(e.contains("big.csv") && e.contains("more than 1000000 points"), "{e}");
    #[cfg(unix)]
    {
        std::fs::write(
            dir.join("zero.toml"),
            "duration_s = 2.0\n[position]\nkind = \"waveform\"\ncsv = \"/dev/zero\"\n",
        )
        .unwrap();
        let e = pneu_sim::scenario::Scenario::load(&dir.join("zero.toml")).unwrap_err().to_string();
        assert!(e.contains("more than 67108864 bytes"), "{e}");
    }
    // a file that extends itself is refused, not a stack overflow
    std::fs::write(dir.join("loop.toml"), "extends = \"loop.toml\"\n").unwrap();
    let e = pneu_sim::bench::Bench::load(&dir.join("loop.toml")).unwrap_err().to_string();
    assert!(e.contains("levels of extends"), "{e}");
    // an unknown field is refused with the file, line and field
    std::fs::write(dir.join("bad.toml"), "duration_s = 1.0\n\nforce_n = 3.0\n").unwrap();
    let e = pneu_sim::scenario::Scenario::load(&dir.join("bad.toml")).unwrap_err().to_string();
    assert!(e.contains("bad.toml:3") && e.contains("force_n"), "{e}");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn runs_that_would_exhaust_memory_or_time_are_refused_before_they_start() {
    // a 1e9 s valve dead time would be a 2e12-entry delay line
    let mut b = bench("zheng16_onoff");
    if let pneu_sim::plant::valves::ValveSpec::OnOff(v) = &mut b.valves {
        v.delay_s = 1e9;
    }
    let e = run(&b, &scenario("zheng16_exp1"), &RunOptions::default()).unwrap_err().to_string();
    assert!(e.contains("dead time"), "{e}");
    // 300 s is 6e5 periods of 0.5 ms: beyond the 1e5 the line may hold
    if let pneu_sim::plant::valves::ValveSpec::OnOff(v) = &mut b.valves {
        v.delay_s = 300.0;
    }
    let e = run(&b, &scenario("zheng16_exp1"), &RunOptions::default()).unwrap_err().to_string();
    assert!(e.contains("is 600000 controller periods (at most 100000)"), "{e}");
    // a 1e-300 s plant step would never end; a 1e-12 s sample period would be 1.5e13 samples
    let mut b = bench("abry16_realistic");
    b.plant_step_s = PlantStep::Seconds(1e-300);
    let e = run(&b, &scenario("abry16_test2"), &RunOptions::default()).unwrap_err().to_string();
    assert!(e.contains("plant steps per controller sample"), "{e}");
    let mut b = bench("abry16_realistic");
    common::backstepping(&mut b).sample_period_s = 1e-12;
    b.plant_step_s = PlantStep::Seconds(1e-12);
    let e = run(&b, &scenario("abry16_test2"), &RunOptions::default()).unwrap_err().to_string();
    assert!(e.contains("samples"), "{e}");
    // 1e4 s at 2 ms is 5e6 samples, one row more than MAX_ROWS with the initial row: refused
    // before the run, with the way out
    let mut sc = scenario("abry16_test2");
    sc.duration_s = 1e4;
    let e = run(&bench("abry16_realistic"), &sc, &RunOptions::default()).unwrap_err().to_string();
    assert!(e.contains("5000000 samples recorded every 1 would be more than 5000000 trace rows"), "{e}");
    // a 1e300 s scenario is refused promptly (its feasibility check is bounded too)
    let mut sc = scenario("abry16_test2");
    sc.duration_s = 1e300;
    let e = run(&bench("abry16_realistic"), &sc, &RunOptions::default()).unwrap_err().to_string();
    assert!(e.contains("samples"), "{e}");
}

#[test]
fn a_plant_step_beyond_rk4_stability_is_refused_and_bench_new_picks_a_stable_one() {
    // 500 Hz spools at a 1 ms step: h*wn = 3.14, beyond RK4's bound (the plant went NaN at 1.1 s)
    let mut b = bench("abry16_realistic");
    if let pneu_sim::plant::valves::ValveSpec::Servovalves(v) = &mut b.valves {
        v.natural_frequency_hz = 500.0;
    }
    let e = b.instantiate().unwrap_err().to_string();
    assert!(e.contains("valve spool") && e.contains("plant_step_s"), "{e}");
    b.plant_step_s = PlantStep::Seconds(5e-4);
    assert!(b.instantiate().is_ok());
    // the shipped benches sit inside the bound with their documented margins
    let g = bench("abry16_realistic").cylinder.geometry().unwrap();
    let top = pneu_sim::bench::stability::modes(&bench("abry16_realistic"), &g)[0];
    assert_eq!(top.name, "friction through zero velocity");
    assert!((top.rate_per_s - 961.2).abs() < 0.1, "{}", top.rate_per_s);
    // an 8 kg mass on the default stops is a 3.5e3 rad/s contact, and its friction (15 N
    // static over 0.5 mm/s, plus the viscous part) 3.76e3 1/s: `bench new` steps at 5e-4 s
    // (h*|λ| = 1.9)
    let nb = pneu_sim::bench::new::NewBench {
        bore_m: 0.05,
        rod_m: 0.02,
        stroke_m: 0.1,
        mass_kg: 8.0,
        supply_pa: 6e5,
        valve: pneu_sim::bench::new::ValveChoice::Servovalves,
        through_rod: true,
        datasheet: None,
        tubes: None,
        regulator: None,
    };
    // bench new asks for "auto": the step is chosen again whenever the bench changes
    let mut b = nb.bench().unwrap();
    assert_eq!(b.plant_step_s, PlantStep::Auto);
    assert_eq!(b.plant_step().unwrap(), 5e-4);
    // a piston a tenth as heavy makes the friction mode ten times stiffer: a shorter step
    b.cylinder.moving_mass_kg = 0.8;
    let g = b.cylinder.geometry().unwrap();
    let worst = pneu_sim::bench::stability::modes(&b, &g)[0].rate_per_s;
    let h = b.plant_step().unwrap();
    assert!(h < 5e-4 && h * worst <= pneu_sim::bench::stability::RK4_BOUND, "h {h}, rate {worst}");
    assert!(b.instantiate().is_ok());
}

#[test]
fn sensor_parameters_are_validated() {
    // issue 19 R8: a NaN position noise made every measurement NaN; negative noise was accepted
    for edit in [
        |b: &mut pneu_sim::bench::Bench| b.sensors.position_noise_m = f64::NAN,
        |b: &mut pneu_sim::bench::Bench| b.sensors.pressure_noise_pa = -1.0,
        |b: &mut pneu_sim::bench::Bench| b.sensors.pressure_offset_pa = [f64::INFINITY, 0.0],
    ] {
        let mut b = bench("abry16_realistic");
        edit(&mut b);
        let e = b.instantiate().unwrap_err().to_string();
        assert!(e.contains("[sensors]"), "{e}");
    }
    let mut b = bench("abry16_realistic");
    b.initial_pressure_pa = Some([-1e5, 4e5]);
    assert!(b.instantiate().unwrap_err().to_string().contains("initial_pressure_pa"));
}

/// Issue 19: a bench file's invalid value is reported with the file and the line that sets
/// it, in its table or an inline table; a value from the bench it extends says so.
#[test]
fn invalid_values_name_the_file_and_line() {
    use pneu_sim::bench::Bench;
    use std::path::Path;
    let cases = [
        (
            "extends = \"abry16_realistic\"\n\n[supply]\npressure_pa = -7e5\n",
            "mine.toml:4:",
            "pressure_pa = -700000 must be > 100000",
        ),
        (
            "extends = \"abry16_realistic\"\n[cylinder]\nstroke_m = 0.05\narea_p_m2 = 7.238e-3\narea_n_m2 = 7.238e-3\ndead_volume_p_m3 = nan\ndead_volume_n_m3 = 2e-5\nmoving_mass_kg = 125.0\n",
            "mine.toml:6:",
            "dead_volume_p_m3 must be finite",
        ),
        (
            "extends = \"abry16_realistic\"\n[sensors]\nvelocity = { kind = \"filtered_difference\", cutoff_hz = 0.0 }\n",
            "mine.toml:3:",
            "cutoff_hz = 0 must be > 0",
        ),
        (
            "extends = \"abry16_realistic\"\n# a comment: position_noise_m = 1\n[sensors]\nposition_noise_m = -1\n",
            "mine.toml:4:",
            "position_noise_m = -1 must be >= 0",
        ),
    ];
    for (text, at, what) in cases {
        let e = Bench::from_toml(text, Path::new("mine.toml")).unwrap_err().to_string();
        assert!(e.starts_with(at) && e.contains(what), "{e}");
    }
    let dir = std::env::temp_dir().join(format!("pneu-locate-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("base.toml"), "extends = \"abry16_realistic\"\n[sensors]\nposition_noise_m = -1\n")
        .unwrap();
    std::fs::write(dir.join("child.toml"), "extends = \"base.toml\"\nname = \"child\"\n").unwrap();
    let e = Bench::load(&dir.join("child.toml")).unwrap_err().to_string();
    assert!(e.contains("child.toml: ") && e.contains("not set in this file"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}
