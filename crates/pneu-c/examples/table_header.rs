//! Prints pneu-core's default flow table (f32) as a C header, `TABLE` with `TABLE_NP`
//! pressures, `TABLE_NU` voltages and the flows row by pressure: the table a C firmware
//! would keep in flash (`firmware/run` measures the C interface's flash with it).
//!
//! `cargo run -p pneu-c --example table_header > pneu_table.h`

fn main() {
    let t = pneu_core::flow::default_table::<f32>();
    let all: Vec<f32> = [t.pressures_pa(), t.voltages_v(), t.flows_kg_s()].concat();
    println!("/* pneu-core's default flow table (f32): pressures (Pa abs), voltages (V), flows (kg/s) */");
    println!("#define TABLE_NP {}", t.pressures_pa().len());
    println!("#define TABLE_NU {}", t.voltages_v().len());
    // `{:e}` prints the shortest digits that read back as the same f32
    let vals: Vec<String> = all.iter().map(|x| format!("{x:e}f")).collect();
    println!("static const float TABLE[{}] = {{{}}};", all.len(), vals.join(", "));
}
