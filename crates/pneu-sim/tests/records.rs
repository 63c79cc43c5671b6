//! Bench files (TOML) and logs (MCAP, CSV) round-trip.
#![allow(clippy::unwrap_used)]

use std::path::Path;

use pneu_sim::bench::{Abry16Bench, BenchFileError, Zheng16Bench, from_toml, to_toml};
use pneu_sim::record::csv::save_csv;
use pneu_sim::record::mcap::{save_mcap, to_mcap};
use pneu_sim::run_abry16;
use pneu_sim::scenario::abry16;

#[test]
fn benches_round_trip_through_toml() {
    let a = Abry16Bench::realistic();
    let back: Abry16Bench = from_toml(&to_toml(&a), Path::new("a.toml")).unwrap();
    assert_eq!(back, a);
    let z = Zheng16Bench::pid();
    let back: Zheng16Bench = from_toml(&to_toml(&z), Path::new("z.toml")).unwrap();
    assert_eq!(back, z);
}

#[test]
fn malformed_bench_reports_file_line_and_field() {
    let text = to_toml(&Abry16Bench::realistic()).replacen("plant_step_s", "plant_stepp_s", 1);
    let line = text.lines().position(|l| l.starts_with("plant_stepp_s")).unwrap() + 1;
    match from_toml::<Abry16Bench>(&text, Path::new("bench.toml")) {
        Err(BenchFileError::Parse { line: Some(l), message, .. }) => {
            assert_eq!(l, line);
            assert!(message.contains("plant_stepp_s"), "{message}");
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
}

#[test]
fn mcap_and_csv_logs_read_back() {
    let mut sc = abry16::test2();
    sc.duration_s = 0.5;
    let tr = run_abry16(&Abry16Bench::ideal(), &sc).unwrap();
    let bytes = to_mcap(&tr).unwrap();
    let mut n = 0;
    let mut topics = std::collections::BTreeSet::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        topics.insert(m.channel.topic.clone());
        assert_eq!(m.channel.message_encoding, "json");
        let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
        if m.channel.topic == "/state" && m.sequence == 10 {
            let y = v["position_m"].as_f64().unwrap();
            assert_eq!(y, tr.col("position_m")[10]);
            assert_eq!(m.log_time, (tr.time_s[10] * 1e9).round() as u64);
        }
        n += 1;
    }
    assert!(topics.contains("/state") && topics.contains("/controller"));
    assert_eq!(n, tr.len() * topics.len());
    let dir = std::env::temp_dir().join(format!("pneu-rec-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    save_mcap(&tr, &dir.join("run.mcap")).unwrap();
    save_csv(&tr, &dir.join("run.csv")).unwrap();
    let csv = std::fs::read_to_string(dir.join("run.csv")).unwrap();
    assert_eq!(csv.lines().count(), tr.len() + 1);
    assert!(csv.starts_with("time_s,position_m,"));
    // no temporary file left behind
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 2);
    std::fs::remove_dir_all(dir).unwrap();
}
