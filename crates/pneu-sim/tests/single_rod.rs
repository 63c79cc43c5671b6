//! The \[Abry16\] law on single-rod cylinders (issue 27): exact on its own model, and on a
//! realistic ISO 15552 cylinder as accurate as on the through-rod cylinder of the same size,
//! with the friction named as what limits both.
#![allow(clippy::unwrap_used, clippy::panic)]

mod common;

use common::{bench, col, scenario};
use pneu_sim::bench::Bench;
use pneu_sim::bench::new::{NewBench, ValveChoice};
use pneu_sim::plant::friction::Friction;
use pneu_sim::report::RunReport;
use pneu_sim::scenario::Scenario;
use pneu_sim::verdict::Verdict;
use pneu_sim::{RunOptions, run};

/// ISO 15552, 50 mm bore, 20 mm rod, 200 mm stroke, 10 kg, 6 bar absolute supply, as
/// `pneu bench new` writes it (single-rod unless `through_rod`).
fn iso15552(through_rod: bool) -> Bench {
    NewBench {
        bore_m: 0.05,
        rod_m: 0.02,
        stroke_m: 0.2,
        mass_kg: 10.0,
        supply_pa: 6e5,
        valve: ValveChoice::Servovalves,
        through_rod,
        datasheet: None,
        tubes: None,
        regulator: None,
    }
    .bench()
    .unwrap()
}

/// The same bench on one 5/3 proportional valve (the catalogue's single-valve bench's valve).
fn on_one_valve(mut b: Bench) -> Bench {
    b.valves = bench("abry16_single_valve").valves;
    b
}

/// `b` with a tenth of its dry friction (Coulomb and static), the viscous part kept.
fn tenth_of_the_dry_friction(mut b: Bench) -> Bench {
    if let Friction::Stribeck(f) = &mut b.friction {
        f.coulomb_n /= 10.0;
        f.static_n /= 10.0;
    }
    b
}

/// Test 1's schedule on a bench of mass `M`: its four `Kcl` levels scaled by `M / 125 kg` (the
/// paper's closed-loop natural frequencies, 28 to 110 rad/s), its force steps scaled to a
/// fifth of the bench's force capacity toward `+y` (as `tests/open.rs` scales them) with the
/// sign `sign`, and the bench's own `Kpneu` reference.
fn test1(b: &Bench, sign: f64) -> Scenario {
    let mut sc = scenario("abry16_test1");
    scale(b, &mut sc, sign);
    for t in &mut sc.tuning {
        t.kcl_n_per_m *= b.cylinder.moving_mass_kg / 125.0;
    }
    sc
}

fn scale(b: &Bench, sc: &mut Scenario, sign: f64) {
    let g = b.cylinder.geometry().unwrap();
    let (cap, _) = g.force_capacity_n(b.supply.pressure_pa, b.supply.atmosphere_pa);
    for s in &mut sc.force {
        if s.force_n != 0.0 {
            s.force_n = sign * 0.2 * cap;
        }
    }
    sc.stiffness.clear();
}

/// The `dKcl` (%) of every window, after checking the run had no fault flag and was judged
/// settled or settling with no warning.
fn judged(b: &Bench, sc: &Scenario, opt: &RunOptions, what: &str) -> Vec<f64> {
    let out = run(b, sc, opt).unwrap_or_else(|e| panic!("{what}: {e}"));
    assert!(col(&out.trace, "fault_bits").iter().all(|&x| x == 0.0), "{what}: fault flags");
    let r = RunReport::of(&b.name, "", b, sc, &out.trace, out.notes).unwrap();
    let v = r.oscillation.as_ref().map(|o| o.verdict);
    assert!(matches!(v, Some(Verdict::Settled | Verdict::Settling)), "{what}: verdict {v:?}");
    assert!(r.warnings.is_empty(), "{what}: {:?}", r.warnings);
    r.stiffness.iter().map(|m| m.dkcl_pct).collect()
}

#[test]
fn on_its_own_model_the_single_rod_law_gives_kclm_equal_to_kcl() {
    // erratum A10 on a single-rod cylinder: the controller's model (1)-(5) as the plant, ideal
    // flow sources, exact sensors; a 50 mm bore, 20 mm rod cylinder in place of the paper's.
    // Measured 3e-12 % at worst: rounding (the windows' means over 1e4 samples).
    let mut b = bench("abry16_ideal");
    (b.cylinder.area_p_m2, b.cylinder.area_n_m2) = (None, None);
    (b.cylinder.bore_m, b.cylinder.rod_m) = (Some(0.05), Some(0.02));
    let m = b.controller_model().unwrap().unwrap();
    assert!(m.area_n_m2.unwrap() < m.area_m2, "the model is the single-rod one");
    let mut sc = scenario("abry16_test1");
    sc.stiffness.clear(); // 3e5 N/m is beyond this cylinder's reach; the bench's own
    for d in judged(&b, &sc, &RunOptions::default(), "ideal") {
        assert!(d.abs() < 1e-6, "ideal single-rod bench: dKcl {d} %");
    }
}

#[test]
fn the_papers_tests_on_the_single_rod_iso_15552_bench_of_the_catalogue() {
    // the catalogue's abry16_single_rod (the paper's bench with a 100/25 mm single-rod
    // cylinder): test 1 at the paper's Kcl and force, measured -0.24 .. -0.04 %, beside
    // -0.28 .. -0.03 % on the through-rod cylinder; test 2 within 0.04 %. The bound is the
    // through-rod bench's own worst of 0.28 % with margin for what the cylinder changes.
    let b = bench("abry16_single_rod");
    for name in ["abry16_test1", "abry16_test2"] {
        for d in judged(&b, &scenario(name), &RunOptions::default(), name) {
            assert!(d.abs() <= 0.5, "{name}: dKcl {d} %");
        }
    }
}

#[test]
fn an_iso_15552_cylinder_holds_test_1_and_test_6_on_servovalves_and_on_one_valve() {
    // The acceptance: |dKcl| <= 2 % in every window, no fault, settled or settling.
    // Measured worst: test 1 1.53 % (servovalves) and 1.40 % (one 5/3 valve); test 6 1.58 % and
    // 1.56 %, at 5.2e4 N/m.
    for (what, b) in [("servovalves", iso15552(false)), ("one 5/3 valve", on_one_valve(iso15552(false)))] {
        for d in judged(&b, &test1(&b, 1.0), &RunOptions::default(), what) {
            assert!(d.abs() <= 2.0, "{what}, test 1: dKcl {d} %");
        }
        // test 6 over its Kcl range (3e4 .. 3e6 N/m at 125 kg), scaled to 10 kg
        let mut sc = scenario("abry16_test6");
        scale(&b, &mut sc, 1.0);
        for kcl in common::test6_kcls(7) {
            let k = kcl * b.cylinder.moving_mass_kg / 125.0;
            let opt = RunOptions { tuning: Some((k, None)), ..RunOptions::default() };
            let d = judged(&b, &sc, &opt, &format!("{what}, test 6 at {k:.3e}"))[0];
            assert!(d.abs() <= 2.0, "{what}, test 6 at Kcl {k:.3e}: dKcl {d} %");
        }
    }
}

/// The largest gap (percentage points) between the `dKcl` of pushing and pulling force steps
/// of the same size, over test 1's levels, and the largest `|dKcl|`.
fn push_pull(b: &Bench, what: &str) -> (f64, f64) {
    let push = judged(b, &test1(b, 1.0), &RunOptions::default(), what);
    let pull = judged(b, &test1(b, -1.0), &RunOptions::default(), what);
    let gap = push.iter().zip(&pull).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    let worst = push.iter().chain(&pull).map(|d| d.abs()).fold(0.0, f64::max);
    (gap, worst)
}

#[test]
fn extending_and_retracting_steps_agree_and_friction_is_what_separates_them() {
    // With the bench's friction and sensors the softest level is friction-limited on both
    // cylinder kinds: measured gaps 1.89 pt single-rod, 1.58 pt through-rod, worst |dKcl| 2.06
    // and 1.90 %. The law adds little to that: the single-rod gap stays within 1 pt of the
    // through-rod cylinder's, and under 2.5 % at worst.
    let (gap, worst) = push_pull(&iso15552(false), "single-rod");
    let (gap_sym, _) = push_pull(&iso15552(true), "through-rod");
    assert!(gap <= gap_sym + 1.0, "single-rod gap {gap} pt against through-rod {gap_sym} pt");
    assert!(worst <= 2.5, "single-rod worst |dKcl| {worst} %");
    // exact sensors (no noise to trigger the slips): gap measured 0.86 pt, the 1 pt
    let mut b = iso15552(false);
    b.sensors = bench("abry16_ideal").sensors;
    let (gap, _) = push_pull(&b, "exact sensors");
    assert!(gap <= 1.0, "exact sensors: gap {gap} pt");
    // a tenth of the dry friction: both directions within 0.25 % and of each other (measured
    // 0.08 % worst, 0.08 pt apart): the law itself is as exact on a single-rod cylinder
    let (gap, worst) = push_pull(&tenth_of_the_dry_friction(iso15552(false)), "a tenth of the friction");
    assert!(gap <= 0.25 && worst <= 0.25, "a tenth of the friction: gap {gap} pt, worst {worst} %");
}

#[test]
fn bench_new_commissions_a_single_rod_cylinder_and_its_loop_linearises() {
    // bench new writes single-rod by default; its commissioning (the design map at minimal
    // Bcl, then a verifying run) passes, and the linearised loop at the chosen Kcl is stable
    let mut b = iso15552(false);
    let g = b.cylinder.geometry().unwrap();
    assert!(g.area_n_m2 < g.area_p_m2);
    b.name = "iso15552_50".into();
    let c = pneu_sim::design::commission::commission(&mut b, None).unwrap();
    assert!(c.verified, "{}", c.render());
    assert!(c.boundary_kcl.is_some_and(|k| k >= 2.0 * c.kcl_n_per_m), "{}", c.render());
    let opt = pneu_sim::design::linear::LinearOptions::default();
    let lin = pneu_sim::design::linear::linearise(&b, &[(c.kcl_n_per_m, None)], &opt).unwrap();
    assert!(lin[0].stable(), "rho = {}", lin[0].spectral_radius);
}

#[test]
fn the_pva_baseline_runs_on_a_single_rod_cylinder() {
    // the PVA baseline's pole placement takes (14) from both areas, its mean-pressure loop the
    // generalised transform: test 5's 3 Hz sine before the load, tracked as on the through-rod
    // cylinder (`tests/open.rs`: 0.34 mm worst there, bound 0.45 mm; 0.33 mm here)
    let mut b = bench("abry16_pva");
    b.cylinder.area_p_m2 = Some(bench("abry16_single_rod").cylinder.area_p_m2.unwrap());
    b.cylinder.area_n_m2 = Some(bench("abry16_single_rod").cylinder.area_n_m2.unwrap());
    let sc = scenario("abry16_test5");
    let tr = run(&b, &sc, &RunOptions::default()).unwrap().trace;
    assert!(col(&tr, "fault_bits").iter().all(|&x| x == 0.0));
    let (y, yd) = (col(&tr, "position_m"), col(&tr, "ref_position_m"));
    let worst = (1000..2000).map(|i| (y[i] - yd[i]).abs()).fold(0.0, f64::max);
    assert!(worst < 0.45e-3, "PVA tracking error {worst} m");
}
