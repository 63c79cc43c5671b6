//! The papers' results do not move: every `pneu reproduce` entry's whole report (each run,
//! each stiffness row, the spring metrics, the limit-cycle verdict, the paper's values)
//! against the pin in `tests/data/reproduce_pin.json`.
//!
//! - The entries, the runs of each and the rows of each run must be the pin's, no more and no
//!   fewer, and every number in the pin is compared: nothing passes by being absent.
//! - Left out of the pin: content hashes and notes (text that changes when a file's comments
//!   or a message's wording do) and the labels (log file names).
//! - The tolerance is 1e-12 relative: same parameters, same operations. The pin of main
//!   48b785d held to 2e-16 (rounding in reordered sums) through the redesigns since.
//! - `PNEU_BLESS=1` rewrites the pin from the code, for a change that moves results on
//!   purpose. Say why in its commit.
#![allow(clippy::unwrap_used)]

use serde_json::{Map, Value};

const PIN: &str = "tests/data/reproduce_pin.json";

/// One entry's report as pinned: hashes, notes and labels dropped (see the module doc).
fn pinned(report: &pneu_sim::report::Report) -> Value {
    let mut v = serde_json::to_value(report).unwrap();
    fn strip(v: &mut Value) {
        match v {
            Value::Object(m) => {
                for k in ["hash", "notes", "label"] {
                    m.remove(k);
                }
                m.values_mut().for_each(strip);
            }
            Value::Array(a) => a.iter_mut().for_each(strip),
            _ => {}
        }
    }
    strip(&mut v);
    // the version is not a result
    v.as_object_mut().unwrap().remove("pneu_version");
    v
}

/// Every difference between `pin` and `now` at `path`: keys present on one side only, arrays
/// of other lengths, numbers beyond 1e-12 relative, anything else unequal.
fn differences(path: &str, pin: &Value, now: &Value, out: &mut Vec<String>) {
    match (pin, now) {
        (Value::Object(a), Value::Object(b)) => {
            for k in a.keys().filter(|k| !b.contains_key(*k)) {
                out.push(format!("{path}.{k}: pinned, now missing"));
            }
            for k in b.keys().filter(|k| !a.contains_key(*k)) {
                out.push(format!("{path}.{k}: new, not pinned"));
            }
            for (k, x) in a {
                if let Some(y) = b.get(k) {
                    differences(&format!("{path}.{k}"), x, y, out);
                }
            }
        }
        (Value::Array(a), Value::Array(b)) => {
            if a.len() != b.len() {
                out.push(format!("{path}: {} pinned rows, {} now", a.len(), b.len()));
            }
            for (i, (x, y)) in a.iter().zip(b).enumerate() {
                differences(&format!("{path}[{i}]"), x, y, out);
            }
        }
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            if !((x - y).abs() <= 1e-12 * x.abs().max(1e-9)) {
                out.push(format!("{path}: {x} pinned, {y} now"));
            }
        }
        (x, y) if x == y => {}
        (x, y) => out.push(format!("{path}: {x} pinned, {y} now")),
    }
}

#[test]
fn reproduce_matches_the_pin_entry_for_entry_and_field_for_field() {
    let names = pneu_sim::reproduce::names();
    assert!(names.len() >= 9, "the reproduce catalogue lost its entries: {names:?}");
    let mut now = Map::new();
    for name in &names {
        let (r, _) = pneu_sim::reproduce::reproduce(name).unwrap();
        now.insert(name.clone(), pinned(&r));
    }
    let now = Value::Object(now);
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(PIN);
    if std::env::var_os("PNEU_BLESS").is_some() {
        std::fs::write(&path, serde_json::to_string_pretty(&now).unwrap() + "\n").unwrap();
    }
    let pin: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let pinned_names: Vec<&String> = pin.as_object().unwrap().keys().collect();
    let mut sorted: Vec<&String> = names.iter().collect();
    sorted.sort();
    assert_eq!(pinned_names, sorted, "the entries are not the pin's");
    let mut out = Vec::new();
    differences("", &pin, &now, &mut out);
    assert!(out.is_empty(), "{} differences from the pin:\n{}", out.len(), out.join("\n"));
}

/// The comparison itself fails on each way a pin can be missed: a value moved, a field or a
/// row lost, one added.
#[test]
fn the_comparison_catches_moved_missing_and_extra_values() {
    let pin = serde_json::json!({"a": {"rows": [{"x": 1.0}, {"x": 2.0}], "y": null, "s": "ok"}});
    let cases = [
        (serde_json::json!({"a": {"rows": [{"x": 1.0}, {"x": 2.0}], "y": null, "s": "ok"}}), 0),
        (serde_json::json!({"a": {"rows": [{"x": 1.0}, {"x": 2.000001}], "y": null, "s": "ok"}}), 1),
        (serde_json::json!({"a": {"rows": [{"x": 1.0}], "y": null, "s": "ok"}}), 1),
        (serde_json::json!({"a": {"rows": [{"x": 1.0}, {"x": 2.0, "z": 3.0}], "y": null, "s": "ok"}}), 1),
        (serde_json::json!({"a": {"rows": [{"x": 1.0}, {"x": 2.0}], "y": 0.0, "s": "ok"}}), 1),
        (serde_json::json!({"a": {"rows": [{"x": 1.0}, {"x": 2.0}], "s": "ok"}}), 1),
        (serde_json::json!({"a": {"rows": [{"x": 1.0}, {"x": 2.0 + 1e-13}], "y": null, "s": "ok"}}), 0),
    ];
    for (now, n) in cases {
        let mut out = Vec::new();
        differences("", &pin, &now, &mut out);
        assert_eq!(out.len(), n, "{now}: {out:?}");
    }
}
