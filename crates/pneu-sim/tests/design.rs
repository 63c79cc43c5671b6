//! The design map (issue 13): static limits against hand calculations, the linearisation
//! against the poles the law is designed for, the linear boundary against the nonlinear one,
//! and the limit-cycle verdict.
#![allow(clippy::unwrap_used, clippy::too_many_arguments)]

mod common;

use common::{backstepping, bench};
use pneu_sim::bench::controller::ControllerSpec;
use pneu_sim::bench::cylinder::CylinderSpec;
use pneu_sim::bench::stability::PlantStep;
use pneu_sim::design::limits::{force_rate_per_newton, static_limits};
use pneu_sim::design::linear::{DryFriction, LinearOptions, linearise};
use pneu_sim::design::map::{Boundary, MapOptions, design_map};
use pneu_sim::plant::valves::ValveSpec;
use pneu_sim::scenario::Scenario;
use pneu_sim::verdict::{Verdict, oscillation};
use pneu_sim::{RunOptions, run};

/// Kpneu by (14) generalised, by hand: `k*(AP²*p/(V0P + AP*(L/2 + y)) + AN²*p/(V0N + AN*(L/2 - y)))`.
fn kpneu(k: f64, ap: f64, an: f64, v0p: f64, v0n: f64, half: f64, y: f64, p: f64) -> f64 {
    k * (ap * ap * p / (v0p + ap * (half + y)) + an * an * p / (v0n + an * (half - y)))
}

#[test]
fn static_limits_match_hand_calculations_on_two_cylinders() {
    // [Abry16]: 7238 mm² both sides, 50 mm stroke, 20 cm³ dead volumes, 7 bar, k = 1.2
    let b = bench("abry16_realistic");
    let ys = [-0.01, 0.0, 0.015];
    let l = static_limits(&b, &ys).unwrap();
    let a = 7.238e-3;
    assert!((l.force_capacity_n[0] - 6e5 * a).abs() < 1e-9 * 6e5 * a);
    assert!((l.force_capacity_n[1] - 6e5 * a).abs() < 1e-9 * 6e5 * a);
    for (r, &y) in l.kpneu.iter().zip(&ys) {
        let lo = kpneu(1.2, a, a, 2e-5, 2e-5, 0.025, y, 1e5);
        let hi = kpneu(1.2, a, a, 2e-5, 2e-5, 0.025, y, 7e5);
        assert!((r.min_n_per_m - lo).abs() < 1e-9 * lo, "{y}: {} vs {lo}", r.min_n_per_m);
        assert!((r.max_n_per_m - hi).abs() < 1e-9 * hi, "{y}: {} vs {hi}", r.max_n_per_m);
    }
    // a 50/20 mm single-rod cylinder, 200 mm stroke, 6 bar, 5 cm³ dead volumes
    let mut s = bench("abry16_realistic");
    s.cylinder = CylinderSpec {
        bore_m: Some(0.05),
        rod_m: Some(0.02),
        through_rod: false,
        area_p_m2: None,
        area_n_m2: None,
        stroke_m: 0.2,
        dead_volume_p_m3: Some(5e-6),
        dead_volume_n_m3: Some(5e-6),
        dead_length_p_m: None,
        dead_length_n_m: None,
        moving_mass_kg: 20.0,
        ..b.cylinder
    };
    s.supply.pressure_pa = 6e5;
    s.plant_step_s = PlantStep::Seconds(2e-4); // the lighter piston's friction mode needs a shorter step
    backstepping(&mut s).kcl_n_per_m = 1e5;
    let ys = [-0.05, 0.0, 0.08];
    let l = static_limits(&s, &ys).unwrap();
    let ap = std::f64::consts::PI / 4.0 * 0.05 * 0.05;
    let an = ap - std::f64::consts::PI / 4.0 * 0.02 * 0.02;
    assert!((l.force_capacity_n[0] - 5e5 * ap).abs() < 1e-9 * 5e5 * ap);
    assert!((l.force_capacity_n[1] - 5e5 * an).abs() < 1e-9 * 5e5 * an);
    for (r, &y) in l.kpneu.iter().zip(&ys) {
        let lo = kpneu(1.2, ap, an, 5e-6, 5e-6, 0.1, y, 1e5);
        let hi = kpneu(1.2, ap, an, 5e-6, 5e-6, 0.1, y, 6e5);
        assert!((r.min_n_per_m - lo).abs() < 1e-9 * lo && (r.max_n_per_m - hi).abs() < 1e-9 * hi, "{y}");
    }
    // (L3) is (43)
    assert!((l.min_bcl_n_s_per_m(1e5) - 2.0 * (20.0_f64 * (1e5 - 20.0)).sqrt()).abs() < 1e-9);
}

#[test]
fn force_rate_and_force_step_follow_the_closed_loop_response() {
    // overdamped M a + B v + K y = -1: closed form with roots r1, r2
    let (m, b, k, c): (f64, f64, f64, f64) = (125.0, 150.0, 5e5, 4e4);
    let d = (c * c - 4.0 * m * k).sqrt();
    let (r1, r2) = ((-c + d) / (2.0 * m), (-c - d) / (2.0 * m));
    let peak = (0..200_000)
        .map(|i| {
            let t = i as f64 * 1e-6;
            let v = -((r1 * t).exp() - (r2 * t).exp()) / (m * (r1 - r2));
            let a = -(r1 * (r1 * t).exp() - r2 * (r2 * t).exp()) / (m * (r1 - r2));
            (k * v + (c - b) * a).abs()
        })
        .fold(0.0, f64::max);
    let g = force_rate_per_newton(m, b, k, c);
    // the closed form is sampled every 1 µs (ωn = 63 rad/s): its peak to about 1e-6
    assert!((g - peak).abs() < 1e-5 * peak, "{g} vs {peak}");
    // at t = 0+ the rate is (B - b)/M per newton, a lower bound of the peak
    assert!(g >= (c - b) / m * (1.0 - 1e-12));
    // (L4) at rest by hand, the largest force step is rate/g
    let bench = bench("abry16_realistic");
    let l = static_limits(&bench, &[0.0]).unwrap();
    let [(fill, _), (_, exhaust)] = l.max_flow_kg_s;
    let v = 2e-5 + 7.238e-3 * 0.025;
    let want = 1.2 * 287.0 * 293.0 * 7.238e-3 * (fill + exhaust) / v;
    assert!((l.max_force_rate_n_s[0] - want).abs() < 1e-9 * want);
    // the valves limit fill to the 25 g/s controller limit and exhaust to the MPYE's own
    assert!(fill <= 0.025 && exhaust > 0.0 && exhaust < fill);
    let step = l.max_force_step_n(k, c);
    assert!((step - l.max_force_rate_n_s[0].min(l.max_force_rate_n_s[1]) / g).abs() < 1e-9 * step);
}

/// On its own model with exact sensors and a fast sample, the law's linearised loop has the
/// poles it is designed for: the position block `s² + (C1+C2)s + C1C2 + 1` ((36), (39)), the
/// stiffness loop `-C4`, the force loop `s² + C3 s + Ki` (a double root at -100 1/s for the
/// defaults) and the motor's `-1/τ`.
#[test]
fn linearisation_recovers_the_designed_poles() {
    let mut b = bench("abry16_ideal");
    b.plant_step_s = PlantStep::Seconds(1e-6);
    let s = backstepping(&mut b);
    s.sample_period_s = 1e-5;
    s.model.dry_friction_n = Some(0.0);
    let (kcl, bcl, m) = (5e5, 3e4, 125.0);
    let l = linearise(&b, &[(kcl, Some(bcl))], &LinearOptions::default()).unwrap();
    let ts = 1e-5;
    let poles: Vec<(f64, f64)> = l[0]
        .modes
        .iter()
        .filter(|x| x.magnitude > 1e-6)
        .map(|x| (x.magnitude.ln() / ts, x.im.atan2(x.re) / ts))
        .collect();
    let real = |want: f64, tol: f64| {
        assert!(
            poles.iter().any(|p| p.1.abs() < 1e-9 && ((p.0 - want) / want).abs() < tol),
            "no pole at {want}: {poles:?}"
        )
    };
    let (sum, prod) = (bcl / m, kcl / m);
    let d = (sum * sum - 4.0 * prod).sqrt();
    // O(Ts) discretisation and the weak coupling through the stiffness loop: 1 %
    real(-(sum - d) / 2.0, 1e-2);
    real(-(sum + d) / 2.0, 1e-2);
    real(-30.0, 1e-2);
    real(-125.0, 1e-6);
    // the force loop's double root splits (a double root moves by the square root of any
    // perturbation); its sum and product stay within 2 %
    let pair: Vec<&(f64, f64)> = poles.iter().filter(|p| p.1 > 0.0).collect();
    assert_eq!(pair.len(), 1, "{poles:?}");
    let (re, im) = *pair[0];
    assert!(((2.0 * re) + 200.0).abs() < 0.02 * 200.0, "{re}");
    assert!(((re * re + im * im) - 1e4).abs() < 0.02 * 1e4, "{re} {im}");
    assert!(l[0].stable() && l[0].fixed_point_residual < 1e-6);
}

fn boundary(b: &pneu_sim::bench::Bench, factors: &[f64]) -> Vec<Boundary> {
    let opt = MapOptions { bcl_factors: factors.to_vec(), ..MapOptions::default() };
    design_map(b, &opt).unwrap().boundaries
}

/// Without dry friction the two linear readings coincide; on the ideal plant with a 2 ms
/// valve lag the nonlinear loop then loses stability where the linear one does.
#[test]
fn linear_and_simulated_boundaries_agree_on_the_lagged_ideal_plant() {
    let mut b = bench("abry16_ideal");
    b.valves = ValveSpec::Ideal(pneu_sim::plant::valves::IdealSpec { time_constant_s: 2e-3 });
    backstepping(&mut b).model.dry_friction_n = Some(0.0);
    for r in boundary(&b, &[1.0, 2.0]) {
        let (lo, hi, sim) =
            (r.linear_without_dry_friction_kcl.unwrap(), r.linear_small_signal_kcl.unwrap(), r.simulated_kcl.unwrap());
        assert!((lo - hi).abs() < 1e-9 * lo, "{r:?}");
        // the probe's growth must pass the 5 µm floor within its 3 s: a loop just past ρ = 1
        // grows too slowly for that, so the simulated end sits up to 2 % higher (measured:
        // 0.5 % at Bcl min, 1.3 % at 2x)
        assert!(sim >= lo * 0.995 && sim <= lo * 1.03, "{r:?}");
    }
}

/// On the realistic bench with the force-gain budget off and no spool overlap, the nonlinear
/// boundary lies inside the linear bracket; with the overlap it lies above it, since the dead
/// band lowers the valve gain for small oscillations.
#[test]
fn linear_bracket_holds_the_realistic_boundary() {
    let mut b = bench("abry16_realistic");
    backstepping(&mut b).force_gain_budget_per_s = None;
    let mut flat = b.clone();
    if let ValveSpec::Servovalves(v) = &mut flat.valves {
        v.overlap = 0.0;
    }
    let with_overlap = boundary(&b, &[1.0, 1.5]);
    for (r, o) in boundary(&flat, &[1.0, 1.5]).iter().zip(&with_overlap) {
        let (lo, hi) = (r.linear_without_dry_friction_kcl.unwrap(), r.linear_small_signal_kcl.unwrap());
        let sim = r.simulated_kcl.unwrap();
        // measured at Bcl min: 1.24e6 <= 1.41e6 <= 1.47e6; 1 % for the bisection's resolution
        assert!(sim >= lo * 0.99 && sim <= hi * 1.01, "{r:?}");
        let s = o.simulated_kcl.unwrap();
        assert!(s > hi && s < 2.0 * hi, "{o:?}");
    }
    // the README's figure: the law without the budget limit-cycles from about 1.7e6 N/m
    let s = with_overlap[0].simulated_kcl.unwrap();
    assert!((1.5e6..1.95e6).contains(&s), "{s}");
}

fn probe(b: &pneu_sim::bench::Bench, kcl: f64) -> Verdict {
    let sc = Scenario::from_toml(
        "name = \"probe\"\nduration_s = 3.5\nforce = [{ time_s = 0.0, force_n = 0.0 }, { time_s = 0.5, force_n = 200.0 }]\n",
        std::path::Path::new("probe.toml"),
    )
    .unwrap();
    let r = run(b, &sc, &RunOptions { allow_infeasible: true, tuning: Some((kcl, None)), ..RunOptions::default() })
        .unwrap();
    oscillation(&r.trace, b).unwrap().unwrap().verdict
}

#[test]
fn verdict_names_settled_limit_cycle_and_diverged() {
    let b = bench("abry16_realistic");
    assert_eq!(probe(&b, 5e5), Verdict::Settled);
    // the paper's law with C3 = 400 1/s on the 100 Hz valves at 500 Hz
    let mut c3 = b.clone();
    let s = backstepping(&mut c3);
    s.c3_per_s = 400.0;
    s.force_gain_budget_per_s = None;
    assert_eq!(probe(&c3, 5e5), Verdict::LimitCycle);
    // deliberately unstable: Kcl = 2e7 N/m without the budget swings over a fifth of the stroke
    let mut wild = b.clone();
    backstepping(&mut wild).force_gain_budget_per_s = None;
    assert_eq!(probe(&wild, 2e7), Verdict::Diverged);
    // a run whose reference moves to the end gets no verdict
    let sine = Scenario::from_toml(
        "name = \"sine\"\nduration_s = 2.0\nposition = { kind = \"sine\", amplitude_m = 0.005, frequency_hz = 1.0, start_s = 0.0 }\n",
        std::path::Path::new("sine.toml"),
    )
    .unwrap();
    let r = run(&b, &sine, &RunOptions::default()).unwrap();
    assert!(oscillation(&r.trace, &b).unwrap().is_none());
}

#[test]
fn bad_design_requests_are_refused() {
    let b = bench("abry16_realistic");
    let bad = MapOptions { bcl_factors: vec![0.5], ..MapOptions::default() };
    assert!(design_map(&b, &bad).is_err());
    let short = MapOptions { probe_s: 1.0, ..MapOptions::default() };
    assert!(design_map(&b, &short).is_err());
    // a switching controller has no linearisation
    let z = bench("zheng16_onoff");
    assert!(matches!(z.controller, ControllerSpec::Predictive(_)));
    let e = linearise(
        &z,
        &[(1e5, None)],
        &LinearOptions { dry_friction: DryFriction::Removed, ..LinearOptions::default() },
    );
    assert!(e.unwrap_err().to_string().contains("no linearisation"));
}

fn abry16_spec() -> pneu_sim::design::sizing::Spec {
    // what the paper's bench does: 125 kg, holds 1500 N (test 2), answers 500 N steps at
    // Kcl up to 1.5e6 N/m (test 1), minimal Bcl, 7 bar
    pneu_sim::design::sizing::Spec {
        mass_kg: 125.0,
        max_force_n: 1500.0,
        force_step_n: Some(500.0),
        kcl_n_per_m: (1e5, 1.5e6),
        bcl_factor: 1.0,
        supply_pa: 7e5,
        stroke_m: None,
        tube_bore_m: None,
    }
}

#[test]
fn sizing_finds_the_papers_cylinder_and_valve_for_the_papers_specification() {
    use pneu_sim::design::sizing::{Catalogue, Limit, size};
    let cat = Catalogue::shipped().unwrap();
    let c = size(&abry16_spec(), &cat, None).unwrap();
    assert_eq!(c.len(), cat.cylinder.len() * cat.valve.len());
    let hit = c.iter().find(|x| x.bore_m == 0.1 && x.valve.contains("MPYE-5-1/8-HF")).unwrap();
    assert!(hit.meets, "{hit:?}");
    // the stroke holds 1.25 times the 15 mm deflection at Kcl 1e5 in each half
    assert!((hit.stroke_m - 0.04).abs() < 1e-12);
    // capacity 7 bar less 1 atm on the 100/25 mm annulus against 1500 N
    let area = std::f64::consts::FRAC_PI_4 * (0.1_f64 * 0.1 - 0.025 * 0.025);
    assert!((hit.force_margin - ((7e5 - 101_325.0) * area / 1500.0 - 1.0)).abs() < 1e-9);
    // ranked by the smallest margin, which names the binding limit
    assert!(c.windows(2).all(|w| w[0].margin >= w[1].margin));
    for x in &c {
        let m = [(x.force_margin, Limit::Force), (x.flow_margin, Limit::Flow), (x.dynamics_margin, Limit::Dynamics)];
        if x.binding != Limit::Stroke {
            let min = m.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
            assert_eq!(x.margin, min);
            assert_eq!(m.iter().find(|p| p.0 == min).unwrap().1, x.binding);
        }
    }
    // the small bores cannot hold 1500 N: force binds
    let small = c.iter().find(|x| x.bore_m == 0.032 && x.valve.contains("HF")).unwrap();
    assert_eq!(small.binding, Limit::Force);
    // the slow 3/8 valve (50 Hz) cannot hold 1.5e6 N/m on the 100 mm bore
    let slow = c.iter().find(|x| x.bore_m == 0.1 && x.valve.contains("3/8")).unwrap();
    assert_eq!(slow.binding, Limit::Dynamics);
    assert!(!slow.meets);
}

#[test]
fn sizing_names_the_limit_when_nothing_meets_the_specification() {
    use pneu_sim::design::sizing::{Catalogue, Limit, Spec, size};
    let cat = Catalogue::shipped().unwrap();
    // the example: 20 kg, 800 N, Kcl up to 5e5 N/m, 6 bar. At 5e5 N/m a 20 kg mass
    // asks for a 25 Hz loop whose force loop the 400 1/s budget cannot keep faster.
    let spec = Spec {
        mass_kg: 20.0,
        max_force_n: 800.0,
        force_step_n: None,
        kcl_n_per_m: (1e4, 5e5),
        bcl_factor: 1.0,
        supply_pa: 6e5,
        stroke_m: None,
        tube_bore_m: None,
    };
    let c = size(&spec, &cat, None).unwrap();
    assert!(c.iter().all(|x| !x.meets));
    assert!(matches!(c[0].binding, Limit::Dynamics | Limit::Flow), "{:?}", c[0]);
    // a stroke beyond every catalogue stroke binds as stroke
    let long = Spec { stroke_m: Some(5.0), ..spec };
    let c = size(&long, &cat, None).unwrap();
    assert!(c.iter().all(|x| x.binding == Limit::Stroke && x.stroke_m.is_nan()));
    // an impossible specification is refused before any search
    assert!(size(&Spec { kcl_n_per_m: (1e5, 1e4), ..spec }, &cat, None).is_err());
    assert!(size(&Spec { bcl_factor: 0.5, ..spec }, &cat, None).is_err());
}

#[test]
fn sizing_catalogue_extends_from_a_file() {
    use pneu_sim::design::sizing::{Catalogue, size};
    let extra = "[[cylinder]]\nstandard = \"my shop\"\nbore_m = 0.11\nrod_m = 0.025\nstrokes_m = [0.045]\n";
    let cat =
        Catalogue::shipped().unwrap().extended(Catalogue::from_toml(extra, std::path::Path::new("x.toml")).unwrap());
    let c = size(&abry16_spec(), &cat, None).unwrap();
    let mine = c.iter().find(|x| x.standard == "my shop" && x.valve.contains("HF")).unwrap();
    assert!(mine.meets && (mine.stroke_m - 0.045).abs() < 1e-12, "{mine:?}");
    // a misspelled field is refused, naming it
    let bad = Catalogue::from_toml("[[valve]]\nnam = \"x\"\n", std::path::Path::new("bad.toml")).unwrap_err();
    assert!(bad.to_string().contains("nam"), "{bad}");
}

#[test]
fn spring_region_matches_hand_calculations_and_the_inverse() {
    use pneu_core::spring::{Spring, StiffnessAt};
    use pneu_sim::design::spring::spring_region;
    let b = bench("zheng16_onoff");
    let r = spring_region(&b, 5).unwrap();
    let g = b.cylinder.geometry().unwrap();
    let s = Spring::new(b.spring_model(&g)).unwrap();
    let p = *s.params();
    let (aa, ab) = (p.area_a_m2, p.area_b_m2);
    let (ps, pa0) = (p.supply_pressure_pa, p.atmospheric_pressure_pa);
    // by hand: pb = (pa*Aa - Patm*(Aa - Ab))/Ab; pa from Patm up to where pb reaches Ps
    let pb = |pa: f64| (pa * aa - pa0 * (aa - ab)) / ab;
    let pa_hi = (ps * ab + pa0 * (aa - ab)) / aa;
    for row in &r.reach {
        let (la, lb) = s.lengths(row.equilibrium_m);
        let k = |pa: f64| pa * aa / la + pb(pa) * ab / lb;
        assert!((row.min_n_per_m - k(pa0)).abs() < 1e-9 * k(pa0), "{row:?}");
        assert!((row.max_n_per_m - k(pa_hi)).abs() < 1e-9 * k(pa_hi), "{row:?}");
        // the bound's masses have that stiffness (11) and equilibrium (15)
        let m = pneu_core::spring::AirMasses { mass_a_kg: row.max_masses_kg.0, mass_b_kg: row.max_masses_kg.1 };
        assert!((s.stiffness(m, row.equilibrium_m) - row.max_n_per_m).abs() < 1e-9 * row.max_n_per_m);
        assert!((s.equilibrium(m).unwrap() - row.equilibrium_m).abs() < 1e-9);
        // and the region is where the inverse (16)-(19) is feasible: 1 % inside, 1 % outside
        let inv = |k: f64| s.masses_for(k, row.equilibrium_m, row.equilibrium_m, StiffnessAt::Equilibrium);
        assert!(inv(0.99 * row.max_n_per_m).is_ok() && inv(1.01 * row.max_n_per_m).is_err(), "{row:?}");
        assert!(inv(1.01 * row.min_n_per_m).is_ok() && inv(0.99 * row.min_n_per_m).is_err(), "{row:?}");
    }
    // [Zheng16] exp. 1 asks for 15 N/mm about 5 mm: inside the region
    let near = r
        .reach
        .iter()
        .min_by(|a, b| (a.equilibrium_m - 5e-3).abs().total_cmp(&(b.equilibrium_m - 5e-3).abs()))
        .unwrap();
    assert!(near.min_n_per_m < 15e3 && 15e3 < near.max_n_per_m, "{near:?}");
    // one shortest pulse: delay + opening time at the full-open flow, dK = R*T*dm/l²
    let ValveSpec::OnOff(v) = b.valves else { panic!() };
    let tc = v.delay_s + v.opening_time_s;
    assert_eq!(r.min_pulse_s, Some(tc));
    let pulse = r.pulse.unwrap();
    // the full-open flow by the exact nozzle law; the plant's valve evaluates it through its
    // flow-function table (5e-6 of the choked flux), so 5e-5 of this subsonic flow
    let nozzle = pneu_core::flow::Nozzle::new(b.supply().nozzle(v.discharge_coefficient, v.critical_ratio)).unwrap();
    let q = nozzle.mass_flow(v.area_m2, b.supply.pressure_pa, r.at_pressure_pa[0]);
    assert!((pulse[0].fill_kg - q * tc).abs() < 5e-5 * q * tc, "{} vs {}", pulse[0].fill_kg, q * tc);
    let (la, _) = s.lengths(0.0);
    assert!((pulse[0].fill_dk_n_per_m - s.rt() * pulse[0].fill_kg / (la * la)).abs() < 1e-9 * pulse[0].fill_dk_n_per_m);
    assert!(pulse[0].fill_dk_n_per_m > 0.0 && pulse[0].exhaust_dk_n_per_m < 0.0);
}

#[test]
fn sizing_gives_the_longest_tube_that_keeps_the_specification() {
    use pneu_sim::design::sizing::{Catalogue, Spec, candidate_bench, keeps_dynamics, size};
    use pneu_sim::plant::tube::TubeSpec;
    let mut cat = Catalogue::shipped().unwrap();
    cat.cylinder.retain(|c| c.bore_m == 0.1);
    cat.valve.retain(|v| v.name.contains("MPYE-5-1/8-HF"));
    let longest = |hi: f64| {
        let spec = Spec { tube_bore_m: Some(6e-3), kcl_n_per_m: (1e5, hi), ..abry16_spec() };
        let c = size(&spec, &cat, None).unwrap().remove(0);
        assert!(c.meets, "{c:?}");
        (spec, c.stroke_m, c.longest_tube_m.unwrap())
    };
    let (spec, stroke, l_soft) = longest(2e5);
    let (_, _, l_stiff) = longest(1.5e6);
    // the stiffer the range, the faster the force loop, the shorter the tube it tolerates; both
    // shorter than abry16_tube's 2 m, whose design map settles only below 6.1e4 N/m
    assert!(0.0 < l_stiff && l_stiff < l_soft && l_soft < 2.0, "{l_stiff} m, {l_soft} m");
    // the bisection's contract, checked from outside: the length found keeps the loop, and 25 %
    // more (beyond its 5 % resolution) does not
    let b = candidate_bench(&spec, &cat.cylinder[0], stroke, &cat.valve[0]).unwrap();
    let lim = pneu_sim::design::limits::static_limits(&b, &[0.0]).unwrap();
    let bcl = |k: f64| lim.min_bcl_n_s_per_m(k);
    let with = |l: f64| {
        let mut t = b.clone();
        t.tubes = Some(TubeSpec::new(l, 6e-3));
        t.plant_step_s = pneu_sim::bench::stability::PlantStep::Auto;
        t
    };
    assert!(keeps_dynamics(&spec, &with(l_soft), &bcl).unwrap());
    assert!(!keeps_dynamics(&spec, &with(1.25 * l_soft), &bcl).unwrap());
    // without a bore asked, no tube is searched
    let plain = size(&abry16_spec(), &cat, None).unwrap().remove(0);
    assert_eq!(plain.longest_tube_m, None);
}

#[test]
fn the_default_grid_grows_below_a_small_cylinders_boundary_and_stays_put_on_the_papers() {
    use pneu_sim::design::map::{GRID_REACH, design_map_for_bench, probe_force_for, softest_kcl};
    // issue 33, part 4: "the grid grows by itself when a boundary lies outside it". On the
    // 125 kg [Abry16] bench the default grid (3e4 .. 8e6 N/m) holds its boundary well above
    // its floor, so the map is the default one, point for point.
    let b = bench("abry16_realistic");
    let one_row = Some(vec![1.0]);
    let m = design_map_for_bench(&b, None, one_row.clone(), None, None, &|_, _| {}).unwrap();
    let d = MapOptions::default();
    assert_eq!(m.points.iter().map(|p| p.kcl_n_per_m).collect::<Vec<_>>(), d.kcl_n_per_m);
    assert_eq!(m.probe_force_n, 200.0);
    // a 25 mm, 1 kg cylinder from `bench new`: its boundary lies near 5e4 N/m, under twice the
    // default floor, so the grid grows downward at its own spacing to the softest Kcl the probe
    // can push (4 F / half stroke), and the probe is a quarter of its force capacity
    let nb = pneu_sim::bench::new::NewBench {
        bore_m: 0.025,
        rod_m: 0.01,
        stroke_m: 0.1,
        mass_kg: 1.0,
        supply_pa: 7e5,
        valve: pneu_sim::bench::new::ValveChoice::Servovalves,
        through_rod: false,
        datasheet: None,
        tubes: None,
        regulator: None,
    };
    // commissioned, as `bench new` writes it (the uncommissioned bench keeps the [Abry16]
    // tuning, which limit-cycles on this cylinder and leaves no rest point to linearise)
    let mut small = nb.bench().unwrap();
    pneu_sim::design::commission::commission(&mut small, None).unwrap();
    let f = probe_force_for(&small).unwrap();
    assert!(f < 0.26 * 288.2 && f > 0.24 * 247.5, "{f}"); // a quarter of the N side's capacity
    let m = design_map_for_bench(&small, None, one_row, None, None, &|_, _| {}).unwrap();
    let ks: Vec<f64> = m.points.iter().map(|p| p.kcl_n_per_m).collect();
    let floor = softest_kcl(&small, f).unwrap();
    assert!(ks[0] < 3e4 && ks[0] >= floor, "{ks:?}");
    // the original 25 points are kept, with the same spacing below them
    assert_eq!(&ks[ks.len() - 25..], &d.kcl_n_per_m[..]);
    let r = ks[1] / ks[0];
    assert!((r / (d.kcl_n_per_m[1] / d.kcl_n_per_m[0]) - 1.0).abs() < 1e-9);
    // and now the grid reaches a factor GRID_REACH below the lowest boundary, where the
    // commissioned tuning lies, and settles there
    let b0 = &m.boundaries[0];
    let lowest = [b0.linear_without_dry_friction_kcl, b0.linear_small_signal_kcl, b0.simulated_kcl]
        .into_iter()
        .flatten()
        .fold(f64::INFINITY, f64::min);
    // the linear boundary within 25 % of the simulated one (issue 33's acceptance)
    let (l, sim) = (b0.linear_small_signal_kcl.unwrap(), b0.simulated_kcl.unwrap());
    assert!((l / sim - 1.0).abs() <= 0.25, "{l} against {sim}");
    assert!(ks[0] <= lowest / GRID_REACH, "{} against {lowest}", ks[0]);
    assert!(m.points.iter().any(|p| p.kcl_n_per_m < lowest / GRID_REACH && p.verdict == Verdict::Settled));
}
