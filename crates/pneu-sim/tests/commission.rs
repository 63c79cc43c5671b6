//! Commissioning a user's cylinder (issue 33, part 1): `pneu bench new` derives its default
//! tuning from the bench's own design map, and that tuning holds on a scenario with a sine,
//! force steps and a `Kcl` step, judged settled with no warning; three times the boundary is
//! judged unstable, with the warning saying so.
#![allow(clippy::unwrap_used, clippy::panic)]

use pneu_sim::bench::Bench;
use pneu_sim::bench::kpneu::DefaultKpneu;
use pneu_sim::bench::new::{NewBench, ValveChoice};
use pneu_sim::design::commission::{Commissioning, commented_toml, commission};
use pneu_sim::plant::friction::Friction;
use pneu_sim::report::RunReport;
use pneu_sim::scenario::{ForceStep, MeasureWindow, PositionProfile, Scenario};
use pneu_sim::verdict::Verdict;
use pneu_sim::{RunOptions, run};

fn new_bench(bore: f64, rod: f64, stroke: f64, mass: f64, supply: f64) -> Bench {
    NewBench {
        bore_m: bore,
        rod_m: rod,
        stroke_m: stroke,
        mass_kg: mass,
        supply_pa: supply,
        valve: ValveChoice::Servovalves,
        through_rod: true,
        datasheet: None,
        tubes: None,
        regulator: None,
    }
    .bench()
    .unwrap()
}

/// A 1 Hz sine over a fifth of the half stroke for 2.75 s, then the hold: a force step of the
/// probe's size, `Kpneu` stepped up 30 % in real time, the same force step again; the bench's
/// default tuning throughout, and 4 s after the last input for the loop to come to rest (a 1 kg
/// loop on low-friction seals creeps its last microns with a time constant of about 0.5 s:
/// the regularised friction's slope `Fc/v_eps` over `Kcl`).
/// Each step is measured in its window (52)-(53).
fn acceptance_scenario(b: &Bench, c: &Commissioning) -> Scenario {
    let half = b.cylinder.geometry().unwrap().half_stroke_m;
    let mut sc = Scenario::from_toml("duration_s = 14.0\n", std::path::Path::new("<acceptance>")).unwrap();
    sc.name = "acceptance".into();
    // 2.75 periods: the reference comes to rest at -A at 2.75 s and holds there
    sc.position =
        PositionProfile::Sine { amplitude_m: 0.2 * half, frequency_hz: 1.0, start_s: 0.0, cycles: Some(2.75) };
    let f = c.probe_force_n;
    let step = |t, force_n| ForceStep { time_s: t, force_n, ramp_s: 0.0 };
    sc.force = vec![step(0.0, 0.0), step(4.5, f), step(6.0, 0.0), step(8.5, f), step(10.0, 0.0)];
    // the pneumatic stiffness stepped in real time at the hold, Kcl at its default: the
    // reference at the hold position, then 30 % above it (both inside (14)'s band over the
    // sine's span of a fifth of the half stroke)
    let g = b.cylinder.geometry().unwrap();
    let (k0, _) = b.default_stiffness_at(&g, -0.2 * half, 0.0);
    sc.stiffness = vec![(0.0, k0), (6.8, k0), (6.9, 1.3 * k0)];
    sc.windows = vec![
        MeasureWindow {
            base_s: (4.0, 4.5),
            loaded_s: (5.5, 6.0),
            transient_s: (4.5, 5.5),
            label: None,
            paper_dkcl_pct: None,
            paper_qma_peak_g_per_s: None,
        },
        MeasureWindow {
            base_s: (8.0, 8.5),
            loaded_s: (9.5, 10.0),
            transient_s: (8.5, 9.5),
            label: None,
            paper_dkcl_pct: None,
            paper_qma_peak_g_per_s: None,
        },
    ];
    sc
}

fn judged(b: &Bench, sc: &Scenario, opt: &RunOptions) -> RunReport {
    let out = run(b, sc, opt).unwrap_or_else(|e| panic!("{}: {e}", b.name));
    RunReport::of(&b.name, "", b, sc, &out.trace, out.notes).unwrap()
}

fn accept(name: &str, mut b: Bench) {
    b.name = name.into();
    let c = commission(&mut b, None).unwrap();
    assert!(c.verified, "{name}: not verified\n{}", c.comment());
    // the margin the rule promises, against the lowest boundary the map found
    let margin = c.margin.unwrap_or_else(|| panic!("{name}: no boundary on the grid\n{}", c.comment()));
    assert!(margin >= 2.0, "{name}: margin {margin}");
    // the acceptance: the linear boundary (small-signal friction) within 25 % of the
    // simulated one, or the map says why not (grid points with no rest point to linearise)
    match (c.linear_small_signal_kcl, c.simulated_kcl) {
        (Some(l), Some(s)) => assert!((l / s - 1.0).abs() <= 0.25, "{name}: linear {l:.4e}, simulated {s:.4e}"),
        _ => assert!(c.linear_without_rest_point[1] > 0, "{name}: no linear boundary and no reason\n{}", c.comment()),
    }
    // the file holds the choice and says why, and reads back to the same bench
    let text = commented_toml(&b, &c);
    assert!(text.contains("# Kcl and Bcl chosen by `pneu bench new`"), "{text}");
    assert_eq!(Bench::from_toml(&text, std::path::Path::new("x.toml")).unwrap(), b);
    let sc = acceptance_scenario(&b, &c);
    let r = judged(&b, &sc, &RunOptions::default());
    let v = r.oscillation.as_ref().map(|o| o.verdict);
    assert_eq!(r.stiffness.len(), 2);
    assert!(r.warnings.is_empty(), "{name}: {:?}", r.warnings);
    assert_eq!(v, Some(Verdict::Settled), "{name}: {r:?}");
    for m in &r.stiffness {
        // the acceptance: |dKcl| <= 5 % in every window
        assert!(m.dkcl_pct.abs() <= 5.0, "{name}: Kcl {} dKcl {} %", m.kcl_n_per_m, m.dkcl_pct);
    }
    // three times the simulated boundary: judged unstable, and a warning says so
    let k3 = 3.0 * c.simulated_kcl.unwrap();
    let opt = RunOptions { tuning: Some((k3, None)), allow_infeasible: true, ..RunOptions::default() };
    let r3 = judged(&b, &sc, &opt);
    let v3 = r3.oscillation.as_ref().map(|o| o.verdict);
    assert!(matches!(v3, Some(Verdict::LimitCycle | Verdict::Diverged)), "{name} at {k3:.3e}: {v3:?}");
    assert!(
        r3.warnings.iter().any(|w| w.contains("limit cycle") || w.contains("diverge")),
        "{name} at {k3:.3e}: {:?}",
        r3.warnings
    );
}

#[test]
fn a_50_mm_300_mm_stroke_12_kg_cylinder_on_6_bar_is_commissioned() {
    let b = new_bench(0.05, 0.02, 0.3, 12.0, 6e5);
    let mut c = b.clone();
    commission(&mut c, None).unwrap();
    // on this long stroke no constant Kpneu is reachable everywhere: the reference follows
    assert_eq!(c.default_kpneu, DefaultKpneu::FollowsPosition);
    accept("c50_300_12kg", b);
}

#[test]
fn a_25_mm_100_mm_stroke_1_kg_cylinder_on_7_bar_is_commissioned() {
    // its dry friction is the [Abry16] bench's breakaway pressure over the 25 mm bore (2.5 N
    // sliding, 3.75 N static), the assumption `bench new` writes (bench/new.rs)
    let b = new_bench(0.025, 0.01, 0.1, 1.0, 7e5);
    match b.friction {
        Friction::Stribeck(f) => assert_eq!((f.coulomb_n, f.static_n), (2.5, 3.75)),
        other => panic!("{other:?}"),
    }
    accept("c25_100_1kg", b);
}

#[test]
fn the_same_1_kg_cylinder_single_rod_is_commissioned() {
    // what `pneu bench new` writes without --through-rod
    let b = NewBench {
        bore_m: 0.025,
        rod_m: 0.01,
        stroke_m: 0.1,
        mass_kg: 1.0,
        supply_pa: 7e5,
        valve: ValveChoice::Servovalves,
        through_rod: false,
        datasheet: None,
        tubes: None,
        regulator: None,
    }
    .bench()
    .unwrap();
    accept("c25_100_1kg_single_rod", b);
}

#[test]
fn with_four_times_the_friction_for_its_thrust_the_1_kg_cylinder_is_honestly_not_verified() {
    // The same cylinder with the friction scaled by the bore instead of its area (10 N
    // sliding, 15 N static: four times the [Abry16] bench's breakaway pressure). At minimal
    // Bcl this 1 kg loop then overshoots its force steps (105 % at 1.96e4 N/m, 27 % at
    // 1.15e4) and below that hunts by 30-90 µm against the stick-slip ("settling"), so no
    // candidate passes the verification, and more Bcl makes the overshoot worse (the valves
    // and the 500 Hz sample cannot follow). The bench says so instead of passing off a
    // tuning; `pneu tune` on it names "a third of the dry friction" as what would meet it.
    let mut b = new_bench(0.025, 0.01, 0.1, 1.0, 7e5);
    b.name = "c25_100_1kg_rough".into();
    if let Friction::Stribeck(f) = &mut b.friction {
        (f.coulomb_n, f.static_n) = (10.0, 15.0);
    }
    let c = commission(&mut b, None).unwrap();
    assert!(!c.verified);
    let text = commented_toml(&b, &c);
    assert!(
        text.contains("#   NOT VERIFIED: no Kcl on the map settles within 5 % with at most 25 % overshoot"),
        "{text}"
    );
    let failed = c.verify_verdict != Some(Verdict::Settled) || c.verify_overshoot_pct > 25.0;
    assert!(failed, "{c:?}");
    // the file still holds a starting point at least a factor 2 inside the boundary
    assert!(c.margin.unwrap() >= 2.0);
    // and three times the simulated boundary is flagged as before
    let sc = acceptance_scenario(&b, &c);
    let k3 = 3.0 * c.simulated_kcl.unwrap();
    let opt = RunOptions { tuning: Some((k3, None)), allow_infeasible: true, ..RunOptions::default() };
    let r3 = judged(&b, &sc, &opt);
    assert!(r3.warnings.iter().any(|w| w.contains("limit cycle") || w.contains("diverge")), "{:?}", r3.warnings);
}

#[test]
fn the_abry16_cylinder_written_anew_is_commissioned_near_the_papers_tuning() {
    // bore 100 mm, rod 25 mm: 7.36e-3 m², the paper's 7.238e-3 within 2 %
    let mut b = new_bench(0.1, 0.025, 0.05, 125.0, 7e5);
    let c = commission(&mut b.clone(), None).unwrap();
    // the paper's bench runs at Kcl = 5e5 N/m, a factor 2.5 inside the boundary this map
    // finds; the rule lands within one grid step (26 %) of it
    assert!((c.kcl_n_per_m / 5e5 - 1.0).abs() < 0.26, "{}", c.kcl_n_per_m);
    assert_eq!(c.default_kpneu, DefaultKpneu::MidStroke, "a short stroke keeps the constant");
    b.name = "abry16_new".into();
    accept("abry16_new", b);
}
