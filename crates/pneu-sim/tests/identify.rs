//! Identification (issue 14): logs, replay, plans, the friction force balance, measured flow
//! tables. The fits themselves (SciPy) are tested in `tests/test_identify.py`.
#![allow(clippy::unwrap_used)]

mod common;

use common::{bench, measure, scenario};
use pneu_sim::bench::{Bench, ControllerSpec, TableSource};
use pneu_sim::identify::flow_fit::fit_flow_table;
use pneu_sim::identify::log::{ColumnMap, Log};
use pneu_sim::identify::plan::plan;
use pneu_sim::identify::replay::{ReplayOptions, Replayer};
use pneu_sim::plant::valves::Valves;
use pneu_sim::{RunOptions, run};

fn perturbed(b: &Bench, paths: &[&str], factor: f64) -> Bench {
    let v: Vec<f64> = paths.iter().map(|p| b.value(p).unwrap() * factor).collect();
    b.with_values(paths, &v).unwrap()
}

#[test]
fn replay_on_the_true_bench_is_exact_without_noise_and_a_wrong_bench_is_worse() {
    let mut b = bench("abry16_realistic");
    b.sensors.position_noise_m = 0.0;
    b.sensors.position_resolution_m = 0.0;
    b.sensors.pressure_noise_pa = 0.0;
    // (offsets too: the replay takes them off again, which is exact only for 0)
    b.sensors.pressure_offset_pa = [0.0, 0.0];
    let sc = scenario("abry16_test1");
    let r = run(&b, &sc, &RunOptions::default()).unwrap();
    // one segment: the replay repeats the run (same plant and commands); what is left is
    // the recorded motor force taken as linear between samples, where the motor's lag bends
    // it (measured peaks: 2.7 µm, a few hundred Pa)
    let mut log = Log::from_trace(&r.trace);
    let one = ReplayOptions { segment_s: 1e6, ..ReplayOptions::default() };
    let rp = Replayer::new(&b, &mut log, one).unwrap();
    let same = rp.run(&b).unwrap();
    println!("{:?}", same.errors);
    assert!(same.errors[0].peak < 5e-6, "{:?}", same.errors);
    assert!(same.errors[1].peak < 1e3 && same.errors[2].peak < 1e3, "{:?}", same.errors);
    // segments restart from the measured states: still close to exact without noise
    let rp = Replayer::new(&b, &mut Log::from_trace(&r.trace), ReplayOptions::default()).unwrap();
    let seg = rp.run(&b).unwrap();
    assert!(seg.errors[0].rms < 2e-6 && seg.errors[1].rms < 100.0, "{:?}", seg.errors);
    // 30 % more friction and dead volume: the replay says so
    let wrong = perturbed(&b, &["friction.coulomb_n", "cylinder.dead_volume_p_m3", "cylinder.dead_volume_n_m3"], 1.3);
    let off = rp.run(&wrong).unwrap();
    for (a, o) in seg.errors.iter().zip(&off.errors) {
        assert!(o.rms > 3.0 * a.rms, "{}: {} against {}", a.signal, o.rms, a.rms);
    }
}

#[test]
fn a_pneu_mcap_log_reads_as_its_measured_signals_in_either_encoding() {
    let b = bench("abry16_realistic");
    let sc = scenario("abry16_test2");
    let r = run(&b, &sc, &RunOptions::default()).unwrap();
    let dir = tempdir();
    for format in ["mcap", "mcap-cdr"] {
        let path = dir.join(format!("run-{format}.mcap"));
        pneu_sim::record::save_trace(pneu_sim::record::writer(format).unwrap(), &r.trace, &path).unwrap();
        let log = Log::read(&path, &ColumnMap::identity(), 1e5).unwrap();
        assert!(log.issues.is_empty(), "{format}: {:?}", log.issues);
        // the measured position, not the true one, and the times, to the nanosecond of MCAP
        for (sig, col) in [
            ("position_m", "meas_position_m"),
            ("external_force_n", "external_force_n"),
            ("pressure_p_pa", "meas_pressure_p_pa"),
        ] {
            let (got, want) = (&log.signals[sig], r.trace.col(col).unwrap());
            assert_eq!(got.values.len(), want.len(), "{format} {sig}");
            let bad = got.values.iter().zip(want).position(|(a, b)| a != b);
            assert!(
                bad.is_none(),
                "{format} {sig} differs at row {bad:?}: {:?} against {:?}",
                bad.map(|k| got.values[k]),
                bad.map(|k| want[k])
            );
            assert!(got.time_s.iter().zip(&r.trace.time_s).all(|(a, b)| (a - b).abs() < 1e-9));
        }
        assert!(log.signals.contains_key("voltage_p_v"));
    }
}

fn tempdir() -> std::path::PathBuf {
    let d =
        std::env::temp_dir().join(format!("pneu-identify-{}-{:?}", std::process::id(), std::thread::current().id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn plans_run_on_their_benches_within_the_stroke() {
    for (b, groups) in [
        ("abry16_realistic", &["friction", "dead_volumes", "thermal", "valve"][..]),
        ("zheng16_onoff", &["switching", "dead_volumes"][..]),
    ] {
        let bench = bench(b);
        let sc = plan(&bench, groups).unwrap();
        let back = pneu_sim::scenario::Scenario::from_toml(&sc.to_toml(), std::path::Path::new("plan.toml")).unwrap();
        assert_eq!(back, sc);
        let r = run(&bench, &sc, &RunOptions::default()).unwrap();
        let h = bench.cylinder.stroke_m / 2.0;
        assert!(r.trace.col("position_m").unwrap().iter().all(|y| y.abs() < 0.9 * h), "{b}: near an end stop");
        // the open-loop windows did reach the valves: recorded commands equal the windows'
        let t = &r.trace.time_s;
        let c0 = r.trace.col(bench.valves.kind().column_names()[0]).unwrap();
        for w in &sc.open_loop {
            let k = t.iter().position(|x| *x >= w.start_s + 1e-9).unwrap();
            assert_eq!(c0[k], w.command[0], "{b}: window at {}", w.start_s);
        }
    }
    // a group the bench has no parameter for is refused, saying why
    let e = plan(&bench("abry16_realistic"), &["switching"]).unwrap_err().to_string();
    assert!(e.contains("on/off"), "{e}");
}

#[test]
fn the_force_balance_recovers_friction_from_a_noisy_log() {
    // The friction stage alone, on the [Abry16] bench's plan with its sensor noise: the
    // Stribeck law's four numbers +30 % in the plant. The fit runs in Python, and its 5 %
    // tolerance is asserted there (tests/test_identify.py); here the force balance it fits:
    // the true law's cost is 0.091x the bench's (the rest is sensor noise), bound 0.15x.
    let b0 = bench("abry16_realistic");
    let fr =
        ["friction.viscous_n_s_per_m", "friction.coulomb_n", "friction.static_n", "friction.stribeck_velocity_m_s"];
    let truth = perturbed(&b0, &fr, 1.3);
    let sc = plan(&b0, &["friction"]).unwrap();
    let r = run(&truth, &sc, &RunOptions::default()).unwrap();
    let rp = Replayer::new(&b0, &mut Log::from_trace(&r.trace), ReplayOptions::default()).unwrap();
    let fb = rp.force_balance(pneu_sim::identify::friction::HALF_WINDOW_S).unwrap();
    let true_v: Vec<f64> = fr.iter().map(|p| truth.value(p).unwrap()).collect();
    let cost = |v: &[f64]| fb.residuals(&fr, v).unwrap().iter().map(|x| x * x).sum::<f64>();
    // the true law explains the balance better than the bench's
    let start: Vec<f64> = fr.iter().map(|p| b0.value(p).unwrap()).collect();
    assert!(cost(&true_v) < 0.15 * cost(&start), "{} vs {}", cost(&true_v), cost(&start));
    assert!(fb.velocity_m_s.len() > 2000 && fb.min_speed_m_s >= 1e-3);
}

#[test]
fn a_log_of_nan_positions_is_named_invalid_not_too_little_motion() {
    // issue 35: a log whose positions are all NaN moved plenty; the error must say that its
    // samples are invalid, not that the log moves too little
    let b0 = bench("abry16_realistic");
    let r = run(&b0, &plan(&b0, &["friction"]).unwrap(), &RunOptions::default()).unwrap();
    let mut log = Log::from_trace(&r.trace);
    for v in &mut log.signals.get_mut("position_m").unwrap().values {
        *v = f64::NAN;
    }
    let e = match Replayer::new(&b0, &mut log, ReplayOptions::default()) {
        Ok(rp) => rp.force_balance(pneu_sim::identify::friction::HALF_WINDOW_S).err().unwrap().to_string(),
        Err(e) => e.to_string(),
    };
    assert!(e.contains("invalid") && !e.contains("too little motion"), "{e}");
}

#[test]
fn a_noisy_measured_table_projects_to_one_that_keeps_table_iii() {
    // the clean table: the realistic bench's servovalve characterised as the controller sees
    // it; the measured one: each flow times (1 + e), e uniform in ±3 %, three repeats per
    // cell, columns shuffled, semicolons, g/s and bar
    let b = bench("abry16_realistic");
    let Valves::Servo(v) = b.valves.build(&b.supply()).unwrap() else { panic!("servovalves") };
    let clean = pneu_sim::characterise::characterise(&v).unwrap();
    let (ps, us, qs) = (clean.pressures_pa(), clean.voltages_v(), clean.flows_kg_s());
    let mut state = 12345u64;
    let mut uniform = || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut text = String::from("u [V];q [g/s];p [bar]\n");
    let mut violations = 0;
    for (i, p) in ps.iter().enumerate() {
        for (j, u) in us.iter().enumerate() {
            for _ in 0..3 {
                let q = qs[i * us.len() + j] * (1.0 + 0.03 * uniform());
                text.push_str(&format!("{u};{};{}\n", q * 1e3, p / 1e5));
            }
        }
    }
    let cols = [("u [V]", "voltage_v"), ("q [g/s]", "mass_flow_kg_s:g_s"), ("p [bar]", "pressure_pa:bar")];
    let dir = tempdir();
    let pr = fit_flow_table(&text, &dir.join("measured.csv"), &cols, 5.0, 1e5).unwrap();
    assert_eq!(pr.measurements, 3 * ps.len() * us.len());
    // the noise made some rows decrease (that is what the projection is for), and the
    // projection moved points by at most the noise's size
    for w in pr.moves.chunks(us.len()) {
        violations += w.windows(2).filter(|x| x[1].2 < x[0].2).count();
    }
    assert!(violations > 0 && pr.moved_cells > 0);
    let qmax = qs.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    assert!(pr.max_move_kg_s < 0.03 * qmax, "{} kg/s", pr.max_move_kg_s);
    std::fs::write(dir.join("fitted.csv"), pr.table.to_csv()).unwrap();
    std::fs::write(dir.join("clean.csv"), clean.to_csv()).unwrap();
    let with = |file: &str| {
        let mut x = b.clone();
        let ControllerSpec::Backstepping(s) = &mut x.controller else { panic!("backstepping") };
        s.table = Some(TableSource::Csv(dir.join(file).to_string_lossy().into_owned()));
        x
    };
    let sc = scenario("abry16_test1");
    let (a, c) = (measure(&with("clean.csv"), &sc), measure(&with("fitted.csv"), &sc));
    for (x, y) in a.iter().zip(&c) {
        // Table III's measured Kclm within 1 % of the clean table's (the issue's bound)
        let rel = (y.kclm_n_per_m / x.kclm_n_per_m - 1.0).abs();
        assert!(
            rel < 0.01,
            "Kcl {}: {} against {} N/m ({:.2} %)",
            x.kcl_n_per_m,
            y.kclm_n_per_m,
            x.kclm_n_per_m,
            100.0 * rel
        );
    }
}

#[test]
fn a_bench_names_its_table_file_relative_to_itself() {
    let dir = tempdir();
    std::fs::write(dir.join("t.csv"), pneu_core::flow::default_table::<f64>().to_owned_table().to_csv()).unwrap();
    let text = "extends = \"abry16_realistic\"\n[controller]\nkind = \"backstepping\"\ntable = { csv = \"t.csv\" }\n";
    std::fs::write(dir.join("mine.toml"), text).unwrap();
    let b = Bench::load(&dir.join("mine.toml")).unwrap();
    let ControllerSpec::Backstepping(s) = &b.controller else { panic!("backstepping") };
    assert_eq!(s.table, Some(TableSource::Csv(dir.join("t.csv").to_string_lossy().into_owned())));
    std::fs::write(dir.join("bad.toml"), text.replace("t.csv", "none.csv")).unwrap();
    let e = Bench::load(&dir.join("bad.toml")).unwrap_err().to_string();
    assert!(e.contains("none.csv"), "{e}");
}

/// The byte offset of the first chunk record (opcode 0x06) of an MCAP file.
fn find_chunk(b: &[u8]) -> Option<usize> {
    find_record(b, 0x06)
}

/// The byte offset of the first top-level record of opcode `op` of an MCAP file.
fn find_record(b: &[u8], op: u8) -> Option<usize> {
    let mut i = 8;
    while i + 9 <= b.len() {
        if b[i] == op {
            return Some(i);
        }
        let len = u64::from_le_bytes(b[i + 1..i + 9].try_into().ok()?) as usize;
        i += 9 + len;
    }
    None
}

#[test]
fn a_corrupt_mcap_is_an_error_not_a_panic() {
    // a record claiming u64::MAX bytes overflowed the mcap crate's reader (fuzz target
    // identify_logs); truncations and a missing magic are errors too
    let mut bytes = b"\x89MCAP0\r\n".to_vec();
    bytes.push(0x01);
    bytes.extend_from_slice(&u64::MAX.to_le_bytes());
    bytes.extend_from_slice(b"xx");
    let p = std::path::Path::new("bad.mcap");
    let e = Log::from_mcap_bytes(&bytes, p, &ColumnMap::identity(), 1e5).unwrap_err().to_string();
    assert!(e.contains("bad.mcap") && e.contains("claims"), "{e}");
    for bad in [&bytes[..5], &b"not an mcap file"[..]] {
        assert!(Log::from_mcap_bytes(bad, p, &ColumnMap::identity(), 1e5).is_err());
    }
    // a good file cut anywhere never panics
    let r = run(&bench("abry16_realistic"), &scenario("abry16_test2"), &RunOptions::default()).unwrap();
    let good = pneu_sim::record::mcap::to_mcap(&r.trace).unwrap();
    // its first zstd chunk made to claim 64 GiB uncompressed: the reader allocated that and
    // aborted the process (issue 35); now refused before, with the claim and the bound
    let chunk = find_chunk(&good).expect("a chunk");
    let mut huge = good.clone();
    huge[chunk + 9 + 16..chunk + 9 + 24].copy_from_slice(&(64u64 << 30).to_le_bytes());
    let e = Log::from_mcap_bytes(&huge, p, &ColumnMap::identity(), 1e5).unwrap_err().to_string();
    assert!(e.contains("claims 68719476736 bytes uncompressed; at most 268435456"), "{e}");
    // a claim that is not what the chunk holds is refused too, and a corrupt zstd stream
    let mut off = good.clone();
    let size = u64::from_le_bytes(off[chunk + 9 + 16..chunk + 9 + 24].try_into().unwrap());
    off[chunk + 9 + 16..chunk + 9 + 24].copy_from_slice(&(size - 1).to_le_bytes());
    assert!(Log::from_mcap_bytes(&off, p, &ColumnMap::identity(), 1e5).is_err());
    let mut garbled = good.clone();
    let mid = chunk + 9 + 60;
    for b in &mut garbled[mid..mid + 32] {
        *b ^= 0x5a;
    }
    assert!(Log::from_mcap_bytes(&garbled, p, &ColumnMap::identity(), 1e5).is_err());
    // a chunk index whose (channel, offset) map is not a whole number of its 10-byte entries:
    // the reader reads whole entries past the map's end, so every later field shifts, and a
    // shifted string prefix asked for 4 GiB (fuzz target mcap_log,
    // fuzz/seeds/mcap_log/oom-4b787e41); refused before the reader sees it
    let index = find_record(&good, 0x08).expect("a chunk index in the summary");
    let map_len = u32::from_le_bytes(good[index + 9 + 32..index + 9 + 36].try_into().unwrap());
    assert_eq!(map_len % 10, 0, "a pneu log's chunk index holds whole entries");
    let mut shifted = good.clone();
    shifted[index + 9 + 32..index + 9 + 36].copy_from_slice(&(map_len + 2).to_le_bytes());
    let e = Log::from_mcap_bytes(&shifted, p, &ColumnMap::identity(), 1e5).unwrap_err().to_string();
    assert!(e.contains("an array of 10-byte entries claims"), "{e}");
    // the fuzz input itself is refused with the same reason
    let found = include_bytes!("../../../fuzz/seeds/mcap_log/oom-4b787e41");
    let e = Log::from_mcap_bytes(found, p, &ColumnMap::identity(), 1e5).unwrap_err().to_string();
    assert!(e.contains("10-byte entries"), "{e}");
    // the good file itself still reads
    assert!(Log::from_mcap_bytes(&good, p, &ColumnMap::identity(), 1e5).is_ok());
    for cut in (0..good.len()).step_by(good.len() / 97 + 1) {
        let _ = Log::from_mcap_bytes(&good[..cut], p, &ColumnMap::identity(), 1e5);
    }
}

/// An MCAP file of one channel `/t` with `schema` (`ros2msg`), encoded as `encoding`, holding
/// one message of `data`.
fn one_channel_mcap(schema: &[u8], encoding: &str, data: &[u8]) -> Vec<u8> {
    let mut out = std::io::Cursor::new(Vec::new());
    let mut w = mcap::Writer::new(&mut out).unwrap();
    let sid = w.add_schema("pneu/msg/T", "ros2msg", schema).unwrap();
    let cid = w.add_channel(sid, "/t", encoding, &std::collections::BTreeMap::new()).unwrap();
    let h = mcap::records::MessageHeader { channel_id: cid, sequence: 0, log_time: 1_000_000, publish_time: 1_000_000 };
    w.write_to_known_channel(&h, data).unwrap();
    w.finish().unwrap();
    drop(w);
    out.into_inner()
}

#[test]
fn cdr_channels_of_other_types_or_sizes_are_refused_by_name_and_nan_is_flagged() {
    let p = std::path::Path::new("cdr.mcap");
    let read = |b: &[u8]| Log::from_mcap_bytes(b, p, &ColumnMap::identity(), 1e5);
    let one = |v: f64| [&[0u8, 1, 0, 0][..], &v.to_le_bytes()].concat();
    // a float64 field reads, at its log time
    let log = read(&one_channel_mcap(b"float64 position_m  # m\n", "cdr", &one(0.01))).unwrap();
    assert_eq!(log.signals["position_m"].values, [0.01]);
    assert_eq!(log.signals["position_m"].time_s, [1e-3]);
    // a NaN is a flagged bad value, as JSON's null is
    let log = read(&one_channel_mcap(b"float64 position_m\n", "cdr", &one(f64::NAN))).unwrap();
    assert!(log.signals["position_m"].values[0].is_nan());
    assert!(format!("{:?}", log.issues).contains("NaN"), "{:?}", log.issues);
    // another field type, a message of the wrong size, an unknown encoding: errors that say which
    let e = read(&one_channel_mcap(b"int32 count\n", "cdr", &[0, 1, 0, 0, 1, 0, 0, 0])).unwrap_err().to_string();
    assert!(e.contains("/t") && e.contains("count is int32"), "{e}");
    let e = read(&one_channel_mcap(b"float64 a\nfloat64 b\n", "cdr", &one(1.0))).unwrap_err().to_string();
    assert!(e.contains("/t message 0") && e.contains("16 expected"), "{e}");
    let e = read(&one_channel_mcap(b"float64 a\n", "protobuf", &one(1.0))).unwrap_err().to_string();
    assert!(e.contains("/t") && e.contains("\"protobuf\""), "{e}");
}
