//! `fmi-import FMU SAMPLES VOLTS`: instantiates the bench FMU with rust-fmi, opens the
//! chamber-P valve to VOLTS, steps SAMPLES sample periods and prints, per sample after its
//! step, `time pressure_p_pa meas_pressure_p_pa position_m` in Rust's round-trip form.

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common};
use fmi::traits::FmiImport;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let [_, path, samples, volts] = args.as_slice() else {
        return Err("usage: fmi-import FMU SAMPLES VOLTS".into());
    };
    let (n, volts): (usize, f64) = (samples.parse()?, volts.parse()?);
    let import: Fmi2Import = fmi::import::from_path(path)?;
    let md = import.model_description();
    let ts = md.default_experiment.as_ref().and_then(|d| d.step_size).ok_or("no default step")?;
    let vr = |name: &str| md.model_variable_by_name(name).map(|v| v.value_reference);
    let (u, p, pm, y) = (vr("voltage_p_v")?, vr("pressure_p_pa")?, vr("meas_pressure_p_pa")?, vr("position_m")?);
    let mut inst = import.instantiate_cs("pneu", false, true)?;
    inst.setup_experiment(None, 0.0, None)?;
    Common::enter_initialization_mode(&mut inst)?;
    Common::exit_initialization_mode(&mut inst)?;
    inst.set_real(&[u], &[volts])?;
    let mut out = [0.0; 3];
    for k in 0..n {
        inst.do_step(k as f64 * ts, ts, true)?;
        inst.get_real(&[p, pm, y], &mut out)?;
        println!("{:?} {:?} {:?} {:?}", (k + 1) as f64 * ts, out[0], out[1], out[2]);
    }
    let _ = Common::terminate(&mut inst);
    Ok(())
}
