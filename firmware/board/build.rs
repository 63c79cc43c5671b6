//! Picks the board's memory map and generates `data.rs`: the flow table, the \[Zheng16\]
//! measurement sequence (pneu-sim, experiment 1 around the charge) and the digests the host
//! computes for both workloads in f32.

use std::fmt::Write as _;
use std::path::PathBuf;

use pneu_core::control::BacksteppingParams;
use pneu_fw_common::{abry16_closed_loop, abry16_single_valve_loop, capi_workload, single_rod_params, zheng16_replay};
use pneu_sim::{RunOptions, catalogue, run};

fn main() {
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    let board = ["MPS2_AN386", "LM3S6965", "MICROBIT"]
        .into_iter()
        .find(|b| std::env::var(format!("CARGO_FEATURE_BOARD_{b}")).is_ok());
    if let Some(b) = board {
        let src = format!("memory-{}.x", b.to_lowercase().replace('_', "-"));
        std::fs::copy(&src, out.join("memory.x")).expect("memory map");
        println!("cargo:rerun-if-changed={src}");
    }
    println!("cargo:rustc-link-search={}", out.display());

    // the default flow table, generated on the host in f32
    let t = pneu_core::flow::default_table::<f32>();
    let (np, nu) = (t.pressures_pa().len(), t.voltages_v().len());
    let mut table: Vec<f32> = Vec::new();
    table.extend_from_slice(t.pressures_pa());
    table.extend_from_slice(t.voltages_v());
    table.extend_from_slice(t.flows_kg_s());

    // [Zheng16] experiment 1 on the realistic bench: 1.5 s from 1.9 s (the charge at 2 s)
    let sc = catalogue::scenario("zheng16_exp1").expect("shipped scenario");
    let bench = catalogue::bench("zheng16_onoff").expect("shipped bench");
    let tr = run(&bench, &sc, &RunOptions::default()).expect("pneu-sim run").trace;
    let (t0, t1) = (1.9, 3.4);
    let mut seq: Vec<f32> = Vec::new();
    let mut command_at = 0;
    for (i, &tt) in tr.time_s.iter().enumerate() {
        if tt >= t0 && tt < t1 {
            if tt < 2.0 {
                command_at += 1;
            }
            for c in ["position_m", "velocity_m_s", "pressure_p_pa", "pressure_n_pa"] {
                seq.push(tr.col(c).expect("recorded")[i] as f32);
            }
        }
    }

    // the host run of the same code in the same precision
    let host_table = pneu_core::flow::FlowTable::new(np, nu, table.as_slice(), 5.0).expect("valid table");
    let d_abry = abry16_closed_loop(BacksteppingParams::default(), host_table.clone(), |s, m, r| s.step(m, r));
    let d_single = abry16_single_valve_loop(host_table.clone(), |s, m, r| s.step(m, r));
    let d_rod = abry16_closed_loop(single_rod_params(), host_table, |s, m, r| s.step(m, r));
    let d_zheng = zheng16_replay(&seq, command_at);

    let mut src = String::new();
    let arr = |name: &str, v: &[f32], src: &mut String| {
        let _ = write!(src, "pub static {name}: [f32; {}] = [", v.len());
        for x in v {
            let _ = write!(src, "f32::from_bits(0x{:08x}),", x.to_bits());
        }
        src.push_str("];\n");
    };
    let _ = writeln!(src, "pub const NP: usize = {np};\npub const NU: usize = {nu};");
    arr("TABLE", &table, &mut src);
    src.push_str("pub use self::TABLE as TABLE_F32;\n");
    let t64 = pneu_core::flow::default_table::<f64>();
    let table64: Vec<f64> = [t64.pressures_pa(), t64.voltages_v(), t64.flows_kg_s()].concat();
    let _ = write!(src, "pub static TABLE_F64: [f64; {}] = [", table64.len());
    for x in &table64 {
        let _ = write!(src, "f64::from_bits(0x{:016x}),", x.to_bits());
    }
    src.push_str("];\n");
    arr("SEQ", &seq, &mut src);
    let _ = writeln!(src, "pub const COMMAND_AT: usize = {command_at};");
    let _ = writeln!(src, "pub const EXPECTED_ABRY16: u64 = 0x{:016x};", d_abry.0);
    let _ = writeln!(src, "pub const EXPECTED_ZHENG16: u64 = 0x{:016x};", d_zheng.0);
    let _ = writeln!(src, "pub const EXPECTED_SINGLE_VALVE: u64 = 0x{:016x};", d_single.0);
    let _ = writeln!(src, "pub const EXPECTED_SINGLE_ROD: u64 = 0x{:016x};", d_rod.0);
    let c = capi_workload();
    let _ =
        writeln!(src, "pub const EXPECTED_CAPI: [u64; 3] = [0x{:016x}, 0x{:016x}, 0x{:016x}];", c[0].0, c[1].0, c[2].0);
    std::fs::write(out.join("data.rs"), src).expect("data.rs");
    println!("cargo:rerun-if-changed=build.rs");
}
