//! A run streamed to its logs (`run::logged`, issue 34 part 7) gives the report of the run in
//! memory bit for bit, writes the logs `record::save` writes from the whole trace byte for
//! byte, and keeps only a bounded number of rows whatever the run's length.
#![allow(clippy::unwrap_used)]

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use common::{bench, scenario};
use pneu_sim::RunOptions;
use pneu_sim::bench::Bench;
use pneu_sim::record::{self, Columns};
use pneu_sim::report::RunReport;
use pneu_sim::run::logged::{Every, Log, PREVIEW_ROWS, every_for, logged};
use pneu_sim::scenario::fault::SensorNan;
use pneu_sim::scenario::{FaultEvent, FaultKind, ForceStep, Scenario, SensorSignal};

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("pneu-logged-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The run in memory and streamed: the same report JSON, the same log bytes (MCAP every row,
/// CSV at about 71 rows a second: every 7th row at 500 Hz), and the preview equal to the trace when the run is short.
fn same_both_ways(b: &Bench, sc: &Scenario, opt: &RunOptions, tag: &str) -> (RunReport, usize, usize) {
    let d = dir(tag);
    let meta = BTreeMap::from([("scenario".to_string(), format!("name = {:?}", sc.name))]);
    let (mcap, csv) = (d.join("s.mcap"), d.join("s.csv"));
    let logs = [
        Log { format: record::writer("mcap").unwrap(), path: &mcap, every: Every::Rows(1) },
        Log { format: record::writer("csv").unwrap(), path: &csv, every: Every::RateHz(500.0 / 7.0) },
    ];
    let streamed = logged(b, sc, opt, &logs, &meta).unwrap();

    let run = pneu_sim::run(b, sc, opt).unwrap();
    let whole = RunReport::of(&sc.name, "", b, sc, &run.trace, run.notes.clone()).unwrap();
    assert_eq!(serde_json::to_string(&streamed.report).unwrap(), serde_json::to_string(&whole).unwrap(), "{tag}");
    let tr = &run.trace;
    let cols = tr.columns();
    let (m2, c2) = (d.join("whole.mcap"), d.join("whole.csv"));
    let all = Columns { time_s: &tr.time_s, signals: tr.signals(), columns: &cols, metadata: &meta };
    record::save(record::writer("mcap").unwrap(), &all, &m2).unwrap();
    let n = every_for(tr.time_s[1] - tr.time_s[0], 500.0 / 7.0);
    let t7: Vec<f64> = tr.time_s.iter().step_by(n).copied().collect();
    let c7: Vec<Vec<f64>> = cols.iter().map(|c| c.iter().step_by(n).copied().collect()).collect();
    let c7r: Vec<&[f64]> = c7.iter().map(Vec::as_slice).collect();
    let every7 = Columns { time_s: &t7, signals: tr.signals(), columns: &c7r, metadata: &meta };
    record::save(record::writer("csv").unwrap(), &every7, &c2).unwrap();
    let read = |p: &Path| std::fs::read(p).unwrap();
    assert!(read(&mcap) == read(&m2), "{tag}: the streamed MCAP differs from the whole trace's");
    assert!(read(&csv) == read(&c2), "{tag}: the streamed CSV differs from the whole trace's");
    assert_eq!(streamed.rows, tr.len());
    if tr.len() <= PREVIEW_ROWS {
        // bit for bit (NaN columns such as an untuned Bcl compare equal)
        let bits = |t: &pneu_sim::record::Trace| {
            let mut v: Vec<u64> = t.time_s.iter().map(|x| x.to_bits()).collect();
            v.extend(t.columns().iter().flat_map(|c| c.iter().map(|x| x.to_bits())));
            v
        };
        assert!(streamed.preview.signals() == tr.signals(), "{tag}");
        assert!(bits(&streamed.preview) == bits(tr), "{tag}: a short run's preview is its trace");
    } else {
        assert!(streamed.preview.len() <= PREVIEW_ROWS + 1, "{tag}");
    }
    // nothing but the two logs in the folder: no temporary file left
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 4);
    std::fs::remove_dir_all(&d).unwrap();
    (streamed.report, streamed.rows, streamed.kept_rows)
}

#[test]
fn the_papers_runs_give_the_same_report_and_logs_streamed() {
    // test 1 and test 2: measure windows and an end-of-run verdict; test 5: a sine to the end,
    // judged by its tracking; exp. 1: the spring metrics of on/off valves
    for (b, s) in [
        ("abry16_realistic", "abry16_test1"),
        ("abry16_realistic", "abry16_test2"),
        ("abry16_realistic", "abry16_test5"),
        ("zheng16_onoff", "zheng16_exp1"),
        ("zheng16_proportional", "zheng16_exp2"),
    ] {
        let (r, rows, kept) = same_both_ways(&bench(b), &scenario(s), &RunOptions::default(), s);
        assert!(kept <= rows, "{s}");
        if s == "abry16_test2" {
            assert_eq!(r.stiffness.len(), 3);
        }
    }
}

#[test]
fn a_fault_note_and_a_tuning_override_are_the_same_streamed() {
    let mut sc = scenario("abry16_test2");
    sc.duration_s = 4.0;
    sc.windows.truncate(1);
    sc.faults = vec![FaultEvent {
        start_s: 2.0,
        end_s: 2.5,
        kind: FaultKind::SensorNan(SensorNan { signal: SensorSignal::Position }),
    }];
    let opt = RunOptions { tuning: Some((3e5, None)), ..RunOptions::default() };
    let (r, _, _) = same_both_ways(&bench("abry16_realistic"), &sc, &opt, "fault");
    assert!(
        r.notes.iter().any(|n| n.contains("NON_FINITE") || n.contains("non-finite") || n.contains("NaN")),
        "{:?}",
        r.notes
    );
}

#[test]
fn a_long_run_keeps_its_windows_and_its_end_only() {
    // 120 s at 500 Hz: 60 000 rows; one measure window early, a last force step at 100 s.
    // The end-of-run verdict reads the last MAX_WINDOW_S (30 s), so about 15 000 rows are
    // kept, and the report is still the in-memory one's
    let mut sc = scenario("abry16_test2");
    sc.duration_s = 120.0;
    sc.windows.truncate(1);
    sc.force = vec![
        ForceStep { time_s: 0.0, force_n: 0.0, ramp_s: 0.0 },
        ForceStep { time_s: 1.0, force_n: 500.0, ramp_s: 0.0 },
        ForceStep { time_s: 4.0, force_n: 0.0, ramp_s: 0.0 },
        ForceStep { time_s: 60.0, force_n: 300.0, ramp_s: 0.0 },
    ];
    let (r, rows, kept) = same_both_ways(&bench("abry16_realistic"), &sc, &RunOptions::default(), "long");
    assert_eq!(rows, 60_000);
    let window_rows = 2 * 500 + 1500 + 2; // the window's 3.5 s span and its margins
    assert!(kept <= 15_003 + window_rows, "{kept} rows kept");
    // the verdict's window is the last 30 s before the last row (119.998 s), not the 59.5 s
    // since the last change
    let o = r.oscillation.unwrap();
    assert!((o.from_s - 89.998).abs() < 1e-9 && (o.to_s - 119.998).abs() < 1e-9, "{o:?}");
    eprintln!("{kept} of {rows} rows kept");
}

#[test]
fn a_log_rate_rounds_half_to_even_as_python_does() {
    // 2 ms rows at 200 Hz: 2.5, which Python's round() (the CLI's rule before) makes 2
    assert_eq!(every_for(0.002, 200.0), 2);
    assert_eq!(every_for(0.002, 100.0), 5);
    assert_eq!(every_for(0.002, 1e6), 1);
    assert_eq!(every_for(0.002, 0.0), 1);
    assert_eq!(every_for(f64::NAN, 10.0), 1);
}

#[test]
fn a_failed_run_leaves_no_log_and_an_unwritable_path_is_named() {
    let d = dir("fail");
    let path = d.join("s.mcap");
    std::fs::write(&path, b"old").unwrap();
    let mut sc = scenario("abry16_test2");
    sc.force[1].force_n = 1e6; // beyond the cylinder: refused before the run
    let logs = [Log { format: record::writer("mcap").unwrap(), path: &path, every: Every::Rows(1) }];
    let e = logged(&bench("abry16_realistic"), &sc, &RunOptions::default(), &logs, &BTreeMap::new()).unwrap_err();
    assert!(e.to_string().contains("force"), "{e}");
    assert_eq!(std::fs::read(&path).unwrap(), b"old", "the old file is kept");
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1, "no temporary file left");
    let inside = d.join("s.mcap").join("x.mcap");
    let logs = [Log { format: record::writer("mcap").unwrap(), path: &inside, every: Every::Rows(1) }];
    let e =
        logged(&bench("abry16_realistic"), &scenario("abry16_test2"), &RunOptions::default(), &logs, &BTreeMap::new())
            .unwrap_err()
            .to_string();
    assert!(e.contains("s.mcap is a file, not a folder") && e.matches("x.mcap").count() == 1, "{e}");
    std::fs::remove_dir_all(&d).unwrap();
}
