//! Valves from their datasheets (issue 30, part 2): a servovalve whose orifices follow the
//! ISO 6358 law with the conductance its catalogue rating gives, checked through the plant
//! against hand computations, refused when it is given twice, and run under the \[Abry16\]
//! law with the flow table characterised on it.
#![allow(clippy::unwrap_used, clippy::panic)]

mod common;

use common::{bench, measure, scenario};
use pneu_sim::bench::Bench;
use pneu_sim::plant::valves::{ValveDatasheet, ValveSpec, Valves};

fn servovalve(b: &Bench) -> pneu_sim::plant::valves::Servovalve {
    let Valves::Servo(v) = b.valves.build(&b.supply()).unwrap() else { panic!("servovalves") };
    v
}

fn datasheet(b: &mut Bench) -> &mut ValveDatasheet {
    let ValveSpec::Servovalves(s) = &mut b.valves else { panic!("servovalves") };
    s.datasheet.as_mut().unwrap()
}

#[test]
fn the_plant_passes_the_iso_6358_flow_of_the_rating() {
    let b = bench("abry16_datasheet");
    let v = servovalve(&b);
    let (rho0, t0, ts) = (1.185, 293.15, b.supply.temperature_k);
    // (I4): 700 l/min from 701.3 to 601.3 kPa at b = 0.3, m = 0.5
    let r: f64 = 601.3 / 701.3;
    let s = (r - 0.3) / 0.7;
    let c = 700.0 / 60_000.0 / (701.3e3 * (1.0 - s * s).sqrt());
    // full opening into a chamber at 1 bar: choked through C plus the leak (1e-3 C), minus
    // the leak's subsonic exhaust to the 1 bar atmosphere (zero: equal pressures)
    let choked = |cc: f64, p: f64, t: f64| cc * rho0 * p * (t0 / t).sqrt();
    let q = v.steady_flow(1e5, 10.0);
    let hand = choked(1.001 * c, 7e5, ts);
    assert!((q - hand).abs() <= 1e-12 * hand, "{q} {hand}");
    // fully reversed from a chamber at 7 bar, 330 K: the exhaust (0.6 C + leak) choked at the
    // chamber's temperature, the leak from the supply at equal pressure passing nothing
    let f = v.flows(7e5, 330.0, -1.0);
    let hand = -choked(0.601 * c, 7e5, 330.0);
    assert!((f.net_kg_s - hand).abs() <= 1e-12 * hand.abs(), "{f:?} {hand}");
    // subsonic: the spool at +0.53 (0.5 open past the 6 % overlap) into 5 bar (r = 5/7)
    let open = (0.53 - 0.06) / 0.94;
    let rr: f64 = 5.0 / 7.0;
    let ss = (rr - 0.3) / 0.7;
    let into = choked(c * open + 1e-3 * c, 7e5, ts) * (1.0 - ss * ss).sqrt();
    let out_r: f64 = 1.0 / 5.0; // the leak to the exhaust, choked
    assert!(out_r < 0.3);
    let hand = into - choked(1e-3 * c, 5e5, 300.0);
    let f = v.flows(5e5, 300.0, 0.53);
    assert!((f.net_kg_s - hand).abs() <= 1e-12 * hand, "{f:?} {hand}");
    // 22.8 g/s choked from 7 bar, where Fig. 3 (the nozzle-law bench) reads 25 g/s
    assert!((choked(c, 7e5, t0) - 0.0228).abs() < 1e-4);
}

#[test]
fn every_rating_of_the_same_conductance_gives_the_same_flows() {
    let mut b = bench("abry16_datasheet");
    let c = datasheet(&mut b).sonic_conductance_m3_s_pa().unwrap();
    let reference = servovalve(&b).steady_flow(3e5, 8.0);
    for set in [
        |d: &mut ValveDatasheet, c: f64| d.sonic_conductance_m3_s_pa = Some(c),
        |d: &mut ValveDatasheet, c: f64| d.cv = Some(c / 4.0e-8),
        |d: &mut ValveDatasheet, c: f64| d.kv = Some(c / 4.0e-8 * pneu_core::flow::kv_per_cv()),
    ] {
        let mut other = b.clone();
        let d = datasheet(&mut other);
        d.nominal_flow_l_min = None;
        set(d, c);
        let q = servovalve(&other).steady_flow(3e5, 8.0);
        assert!((q - reference).abs() <= 1e-12 * reference, "{q} {reference}");
    }
}

#[test]
fn a_datasheet_beside_an_orifice_area_or_without_a_rating_is_refused_by_name() {
    let mut b = bench("abry16_datasheet");
    let ValveSpec::Servovalves(s) = &mut b.valves else { panic!() };
    s.supply_area_m2 = 2e-5;
    let e = b.instantiate().err().unwrap().to_string();
    assert!(e.contains("supply_area_m2") && e.contains("[valves.datasheet]"), "{e}");
    let mut b = bench("abry16_datasheet");
    datasheet(&mut b).cv = Some(0.7);
    let e = b.instantiate().err().unwrap().to_string();
    assert!(e.contains("exactly one of"), "{e}");
    let text = "extends = \"abry16_datasheet\"\n[valves.datasheet]\ncritical_ratio = 1.2\n";
    let e = Bench::from_toml(text, std::path::Path::new("b.toml")).and_then(|b| b.instantiate().map(|_| ()));
    assert!(e.unwrap_err().to_string().contains("critical_ratio"));
}

#[test]
fn the_abry16_law_runs_on_the_table_characterised_on_a_datasheet_valve() {
    // test 1 at four Kcl: the law inverts the table measured on this valve, as on the
    // nozzle-law bench (-0.28, -0.08, -0.03, -0.03 %); here -0.28, -0.07, -0.05, -0.02 %. The
    // bound, 0.5 %, holds the valve's 9 % lower flow and other subsonic shape to what the
    // nozzle-law bench's rows spread over
    let rows = measure(&bench("abry16_datasheet"), &scenario("abry16_test1"));
    assert_eq!(rows.len(), 4);
    for r in &rows {
        assert!(r.dkcl_pct.abs() < 0.5, "{:?}", rows.iter().map(|r| r.dkcl_pct).collect::<Vec<_>>());
    }
}

#[test]
fn bench_new_puts_a_datasheet_on_spool_and_on_off_valves() {
    use pneu_sim::bench::new::{NewBench, ValveChoice};
    let sheet =
        ValveDatasheet { sonic_conductance_m3_s_pa: Some(1.2e-8), critical_ratio: 0.35, ..ValveDatasheet::default() };
    let new = |valve| NewBench {
        bore_m: 0.05,
        rod_m: 0.02,
        stroke_m: 0.2,
        mass_kg: 10.0,
        supply_pa: 6e5,
        valve,
        through_rod: false,
        datasheet: Some(sheet),
        tubes: None,
        regulator: None,
    };
    let b = new(ValveChoice::Proportional).bench().unwrap();
    let Valves::Proportional(v) = b.valves.build(&b.supply()).unwrap() else { panic!("5/3 valve") };
    // fully open into a chamber at the 101.3 kPa atmosphere: choked through C (1 + 1e-3 leak)
    let q = v.valve().steady_flow(101_325.0, 10.0);
    let hand = 1.001 * 1.2e-8 * 1.185 * 6e5 * (293.15_f64 / 293.0).sqrt();
    assert!((q - hand).abs() <= 1e-12 * hand, "{q} {hand}");
    assert!(!b.to_toml().contains("supply_area_m2") && b.to_toml().contains("[valves.datasheet]"));
    let b = new(ValveChoice::OnOff).bench().unwrap();
    let ValveSpec::OnOff(o) = &b.valves else { panic!("on/off valves") };
    assert_eq!(o.datasheet, Some(sheet));
    assert!(!b.to_toml().contains("area_m2 =") && b.instantiate().is_ok());
}

/// `zheng16_onoff` with its valves given by the sonic conductance of the same choked flow and
/// `b` = its `Cr`, and that conductance.
fn onoff_by_datasheet() -> (Bench, Bench, f64) {
    let nozzle = bench("zheng16_onoff");
    let Valves::OnOff(v) = nozzle.valves.build(&nozzle.supply()).unwrap() else { panic!("on/off") };
    let p = *v.params();
    let (ps, ts) = (p.supply_pressure_pa, p.nozzle.temperature_k);
    // into a chamber at atmosphere: choked for Cr = 0.5 from 653 kPa
    let choked = v.flows(p.exhaust_pressure_pa, ts, 1.0, 0.0).net_kg_s;
    let c = choked / (1.185 * ps * (293.15 / ts).sqrt());
    let mut b = nozzle.clone();
    let ValveSpec::OnOff(o) = &mut b.valves else { panic!() };
    let d = pneu_sim::plant::valves::OnOffSpec::default();
    (o.area_m2, o.discharge_coefficient, o.critical_ratio) = (d.area_m2, d.discharge_coefficient, d.critical_ratio);
    o.datasheet = Some(ValveDatasheet {
        sonic_conductance_m3_s_pa: Some(c),
        critical_ratio: p.nozzle.critical_ratio,
        ..ValveDatasheet::default()
    });
    (nozzle, b, c)
}

#[test]
fn an_on_off_valve_from_its_datasheet_flows_by_iso_6358_and_its_controller_keeps_the_choked_flow() {
    let (nozzle, b, c) = onoff_by_datasheet();
    let Valves::OnOff(v) = b.valves.build(&b.supply()).unwrap() else { panic!("on/off") };
    let p = *v.params();
    let (ps, ts) = (p.supply_pressure_pa, p.nozzle.temperature_k);
    // choked filling, no leak (a closed-centre valve): C*ρ0*ps*sqrt(T0/Ts)
    let hand = c * 1.185 * ps * (293.15 / ts).sqrt();
    let q = v.flows(1.2e5, ts, 1.0, 0.0).net_kg_s;
    assert!((q - hand).abs() <= 1e-12 * hand, "{q} {hand}");
    assert_eq!(v.flows(3e5, 300.0, 0.0, 0.0).net_kg_s, 0.0);
    // the predictor's nozzle passes the same choked flow
    let (np, area) = v.controller_nozzle().unwrap();
    let model = area * pneu_core::flow::Nozzle::new(np).unwrap().flux(ps, 0.0);
    assert!((model - hand).abs() <= 1e-12 * hand, "{model} {hand}");
    // [Zheng16] exp. 1 on both valves: the same choked flow, a different subsonic shape. The
    // force RMS error is 36.66 N on the nozzle valve and 36.97 N on this one (+0.9 %): the
    // bound, 5 %, holds the predictor's model error (nozzle law against (I1) below choking)
    // to a small part of the error the paper's own timing leaves
    let rms = |b: &Bench| {
        let sc = scenario("zheng16_exp1");
        pneu_sim::metrics::spring(&common::run(b, &sc), &sc).unwrap().force_rms_error_n
    };
    let (on_nozzle, on_sheet) = (rms(&nozzle), rms(&b));
    assert!((on_sheet / on_nozzle - 1.0).abs() < 0.05, "{on_nozzle} {on_sheet}");
}

#[test]
fn bench_check_prints_what_the_datasheet_rating_gives() {
    let b = bench("abry16_datasheet");
    let s = b.summary().unwrap();
    let d = s.valve_datasheet.unwrap();
    let r: f64 = 601.3 / 701.3;
    let x = (r - 0.3) / 0.7;
    let c = 700.0 / 60_000.0 / (701.3e3 * (1.0 - x * x).sqrt());
    assert!((d.sonic_conductance_m3_s_pa - c).abs() <= 1e-12 * c);
    assert!((d.choked_flow_kg_s - c * 1.185 * 7e5 * (293.15_f64 / 293.0).sqrt()).abs() <= 1e-12 * 0.03);
    let text = s.render();
    assert!(
        text.contains("valve datasheet        nominal_flow_l_min = 700: C = 2.7501e-8 m³/(s·Pa), b = 0.3, 22.82 g/s"),
        "{text}"
    );
    // a bench without a datasheet prints no such line
    assert!(bench("abry16_realistic").summary().unwrap().valve_datasheet.is_none());
}
