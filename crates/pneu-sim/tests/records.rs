//! Bench files (TOML) and logs (MCAP, CSV) round-trip.
#![allow(clippy::unwrap_used, clippy::panic)]

use std::path::Path;

mod common;

use common::{bench, scenario};
use pneu_sim::SimError;
use pneu_sim::bench::Bench;
use pneu_sim::record::csv::Csv;
use pneu_sim::record::mcap::{Mcap, McapCdr, to_mcap};
use pneu_sim::record::{cdr, save_trace};

#[test]
fn benches_round_trip_through_toml() {
    for name in ["abry16_realistic", "zheng16_proportional", "abry16_ideal"] {
        let a = bench(name);
        assert_eq!(Bench::from_toml(&a.to_toml(), Path::new("a.toml")).unwrap(), a);
    }
}

#[test]
fn malformed_bench_reports_file_line_and_field() {
    let text = bench("abry16_realistic").to_toml().replacen("plant_step_s", "plant_stepp_s", 1);
    let line = text.lines().position(|l| l.starts_with("plant_stepp_s")).unwrap() + 1;
    match Bench::from_toml(&text, Path::new("bench.toml")) {
        Err(SimError::Parse { line: Some(l), message, .. }) => {
            assert_eq!(l, line);
            assert!(message.contains("plant_stepp_s"), "{message}");
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
}

#[test]
fn unknown_signal_is_an_error_that_lists_the_known_ones() {
    let mut sc = scenario("abry16_test2");
    sc.duration_s = 0.1;
    let tr = common::run(&bench("abry16_ideal"), &sc);
    let e = tr.col("positon_m").unwrap_err().to_string();
    assert!(e.contains("positon_m") && e.contains("position_m") && e.contains("z3_n"), "{e}");
}

#[test]
fn mcap_and_csv_logs_read_back() {
    let mut sc = scenario("abry16_test2");
    sc.duration_s = 0.5;
    let tr = common::run(&bench("abry16_ideal"), &sc);
    let bytes = to_mcap(&tr).unwrap();
    let mut n = 0;
    let mut states = 0;
    let mut topics = std::collections::BTreeSet::new();
    let y = tr.col("position_m").unwrap();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        topics.insert(m.channel.topic.clone());
        assert_eq!(m.channel.message_encoding, "json");
        let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
        if m.channel.topic == "/state" {
            // every state message holds its sample's position, bit for bit, at its time
            let k = m.sequence as usize;
            assert_eq!(v["position_m"].as_f64().unwrap(), y[k], "sample {k}");
            assert_eq!(m.log_time, (tr.time_s[k] * 1e9).round() as u64, "sample {k}");
            states += 1;
        }
        n += 1;
    }
    assert!(topics.contains("/state") && topics.contains("/controller"));
    assert_eq!(states, tr.len());
    assert_eq!(n, tr.len() * topics.len());
    let dir = std::env::temp_dir().join(format!("pneu-rec-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    save_trace(&Mcap, &tr, &dir.join("run.mcap")).unwrap();
    save_trace(&Csv, &tr, &dir.join("run.csv")).unwrap();
    let csv = std::fs::read_to_string(dir.join("run.csv")).unwrap();
    assert_eq!(csv.lines().count(), tr.len() + 1);
    assert!(csv.starts_with("time_s,position_m,"));
    // the CSV reads back bit for bit (shortest round-trip decimals)
    for (k, line) in csv.lines().skip(1).enumerate() {
        let mut f = line.split(',');
        assert_eq!(f.next().unwrap().parse::<f64>().unwrap(), tr.time_s[k], "row {k}");
        assert_eq!(f.next().unwrap().parse::<f64>().unwrap(), y[k], "row {k}");
    }
    // no temporary file left behind
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 2);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn an_mcap_cdr_log_holds_every_value_bit_for_bit_under_a_ros2_schema() {
    let mut sc = scenario("abry16_test2");
    sc.duration_s = 0.5;
    let mut tr = common::run(&bench("abry16_ideal"), &sc);
    // a value that is not finite stays what it was (JSON would write null)
    let k = tr.signals().iter().position(|s| s.name == "position_m").unwrap();
    tr.push(tr.time_s[tr.len() - 1] + 1e-3, &{
        let mut row: Vec<f64> = tr.columns().iter().map(|c| c[c.len() - 1]).collect();
        row[k] = f64::NAN;
        row
    });
    let dir = std::env::temp_dir().join(format!("pneu-cdr-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("run.mcap");
    save_trace(&McapCdr, &tr, &path).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let json = to_mcap(&tr).unwrap();
    let (mut n, mut checked) = (0, 0);
    let cols = tr.columns();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        assert_eq!(m.channel.message_encoding, "cdr");
        let schema = m.channel.schema.as_ref().unwrap();
        assert_eq!(schema.encoding, "ros2msg");
        let group = &m.channel.topic[1..];
        assert_eq!(schema.name, cdr::schema_name(group));
        let names = cdr::fields(std::str::from_utf8(&schema.data).unwrap()).unwrap();
        let s = m.sequence as usize;
        assert_eq!(m.log_time, (tr.time_s[s] * 1e9).round() as u64, "sample {s}");
        for (name, v) in names.iter().zip(cdr::decode(&m.data, names.len()).unwrap()) {
            let i = tr.signals().iter().position(|x| x.name == name).unwrap();
            assert_eq!(tr.signals()[i].group, group, "{name}");
            assert_eq!(v.to_bits(), cols[i][s].to_bits(), "{name} at sample {s}");
            checked += 1;
        }
        n += 1;
    }
    // every signal of every row, once
    assert_eq!(checked, tr.len() * tr.signals().len());
    // the same messages as the JSON log, a fraction of its bytes
    assert_eq!(n, mcap::MessageStream::new(&json).unwrap().count());
    assert!(bytes.len() < json.len(), "{} bytes against {} in JSON", bytes.len(), json.len());
    std::fs::remove_dir_all(dir).unwrap();
}
