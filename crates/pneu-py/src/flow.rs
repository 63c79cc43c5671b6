//! Flow tables, the nozzle law, the pressure predictor, the spring model, the A-T transform.
//! Wrappers only.

use numpy::PyArray1;
use pyo3::prelude::*;

use pneu_core::flow::{FlowTable, Nozzle, NozzleParams, default_table};
use pneu_core::predictor::{Predictor, PredictorParams, ValvePosition};
use pneu_core::spring::{AirMasses, Spring, SpringParams, StiffnessAt};
use pneu_core::transform::{AtFlows, ChamberFlows, from_at, to_at};

use crate::error;
use crate::params::parse;

/// The text of a CSV given as text, a path or an open file, and its path when it has one.
fn csv_source(source: &Bound<'_, PyAny>) -> PyResult<(String, Option<std::path::PathBuf>)> {
    let max = pneu_sim::files::MAX_TEXT_BYTES;
    let read = |p: std::path::PathBuf| {
        pneu_sim::files::read_text_at_most(&p, max, "a flow table").map(|t| (t, Some(p))).map_err(error::sim)
    };
    if source.is_instance_of::<pyo3::types::PyString>() {
        let s: String = source.extract()?;
        return if s.contains('\n') || s.contains(',') { Ok((s, None)) } else { read(std::path::PathBuf::from(s)) };
    }
    if source.hasattr("read")? {
        let data = source.call_method1("read", (max + 1,))?;
        let text = match data.extract::<String>() {
            Ok(t) => t,
            Err(_) => String::from_utf8(data.extract::<Vec<u8>>()?).map_err(|e| {
                error::invalid(format!("the flow table is not UTF-8 text (byte {})", e.utf8_error().valid_up_to()))
            })?,
        };
        if text.len() as u64 > max {
            return Err(error::invalid(format!("the flow table is more than {max} bytes")));
        }
        return Ok((text, None));
    }
    read(source.extract::<std::path::PathBuf>()?)
}

type Arrays3<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// A validated servovalve flow table (mass flow over pressure × voltage).
/// Flows given flat (row-major) or as rows per pressure.
#[derive(FromPyObject)]
enum Flows {
    Flat(Vec<f64>),
    Grid(Vec<Vec<f64>>),
}

#[pyclass(name = "FlowTable", frozen, module = "pneu._pneu")]
pub struct PyFlowTable(pub FlowTable<f64, Vec<f64>>);

#[pymethods]
impl PyFlowTable {
    /// From axes and the flows (kg/s): a row-major flat array (`len(p) * len(u)`) or a grid
    /// of `len(p)` rows of `len(u)` voltages; validated.
    #[new]
    #[pyo3(signature = (pressures_pa, voltages_v, flows_kg_s, neutral_voltage_v=5.0))]
    fn new(pressures_pa: Vec<f64>, voltages_v: Vec<f64>, flows_kg_s: Flows, neutral_voltage_v: f64) -> PyResult<Self> {
        let flat = match flows_kg_s {
            Flows::Flat(f) => f,
            Flows::Grid(rows) => {
                if let Some(bad) = rows.iter().position(|r| r.len() != voltages_v.len()) {
                    return Err(error::invalid(format!(
                        "flows_kg_s row {bad} has {} values; each row needs one per voltage ({})",
                        rows[bad].len(),
                        voltages_v.len()
                    )));
                }
                rows.concat()
            }
        };
        FlowTable::from_axes(&pressures_pa, &voltages_v, &flat, neutral_voltage_v)
            .map(PyFlowTable)
            .map_err(error::param)
    }
    /// The default MPYE-like table (273 entries).
    #[staticmethod]
    fn default() -> Self {
        PyFlowTable(default_table::<f64>().to_owned_table())
    }
    /// Parses the CSV format (`pressure_pa,voltage_v,mass_flow_kg_s`, absolute Pa, V, kg/s)
    /// from its text, a path (`str` or `os.PathLike`) or an open file; errors give the line. A
    /// `str` with a newline or a comma is the text, any other `str` a path. Files are read up
    /// to `MAX_TEXT_BYTES`. `pneu.read_table` reads tables in any column order and units.
    #[staticmethod]
    #[pyo3(signature = (source, neutral_voltage_v=5.0))]
    fn from_csv(source: &Bound<'_, PyAny>, neutral_voltage_v: f64) -> PyResult<Self> {
        let (text, path) = csv_source(source)?;
        FlowTable::from_csv(&text, neutral_voltage_v).map(PyFlowTable).map_err(|e| match path {
            Some(p) => error::invalid(format!("{}: {e}", p.display())),
            None => error::invalid(e),
        })
    }
    fn to_csv(&self) -> String {
        self.0.to_csv()
    }
    /// Mass flow (kg/s) at `p_pa`, `u_v` (bilinear).
    fn flow(&self, p_pa: f64, u_v: f64) -> f64 {
        self.0.flow(p_pa, u_v)
    }
    /// `(voltage_v, status)` giving `q_kg_s` at `p_pa`; status `exact`, `saturated_low`,
    /// `saturated_high` or `invalid_input`.
    fn voltage(&self, p_pa: f64, q_kg_s: f64) -> (f64, &'static str) {
        let c = self.0.voltage(p_pa, q_kg_s);
        let s = match c.status {
            pneu_core::flow::InverseStatus::Exact => "exact",
            pneu_core::flow::InverseStatus::SaturatedLow => "saturated_low",
            pneu_core::flow::InverseStatus::SaturatedHigh => "saturated_high",
            pneu_core::flow::InverseStatus::InvalidInput => "invalid_input",
        };
        (c.voltage_v, s)
    }
    /// `(pressures_pa, voltages_v, flows_kg_s)` as arrays (flows row-major).
    fn arrays<'py>(&self, py: Python<'py>) -> Arrays3<'py> {
        (
            PyArray1::from_slice(py, self.0.pressures_pa()),
            PyArray1::from_slice(py, self.0.voltages_v()),
            PyArray1::from_slice(py, self.0.flows_kg_s()),
        )
    }
}

/// Signed nozzle mass flow (kg/s) from `p1_pa` to `p2_pa` through `area_m2`, \[Zheng16\] (21)-(26).
#[pyfunction]
#[pyo3(signature = (area_m2, p1_pa, p2_pa, params_json=None))]
fn nozzle_mass_flow(area_m2: f64, p1_pa: f64, p2_pa: f64, params_json: Option<&str>) -> PyResult<f64> {
    let p: NozzleParams<f64> = match params_json {
        Some(j) => parse(j, "NozzleParams")?,
        None => NozzleParams::default(),
    };
    Ok(Nozzle::new(p).map_err(error::param)?.mass_flow(area_m2, p1_pa, p2_pa))
}

fn valve(name: &str) -> PyResult<ValvePosition> {
    match name {
        "closed" => Ok(ValvePosition::Closed),
        "supply" => Ok(ValvePosition::Supply),
        "exhaust" => Ok(ValvePosition::Exhaust),
        _ => Err(error::invalid(format!("valve must be 'closed', 'supply' or 'exhaust', not {name:?}"))),
    }
}

/// The chamber pressure predictor, \[Zheng16\] (20), (27)-(32).
#[pyclass(name = "Predictor", frozen, subclass, module = "pneu._pneu")]
pub struct PyPredictor(Predictor<f64>);

#[pymethods]
impl PyPredictor {
    #[new]
    fn new(params_json: &str) -> PyResult<Self> {
        let p: PredictorParams<f64> = parse(params_json, "PredictorParams")?;
        Predictor::new(p).map(PyPredictor).map_err(error::param)
    }
    /// Pressure (Pa) after `horizon_s` with the valve at `valve`.
    fn predict(&self, p0_pa: f64, volume_m3: f64, volume_rate_m3_s: f64, valve: &str, horizon_s: f64) -> PyResult<f64> {
        Ok(self.0.predict(p0_pa, volume_m3, volume_rate_m3_s, self::valve(valve)?, horizon_s))
    }
}

/// The single-rod cylinder as a spring, \[Zheng16\] (1)-(19).
#[pyclass(name = "Spring", frozen, subclass, module = "pneu._pneu")]
pub struct PySpring(Spring<f64>);

#[pymethods]
impl PySpring {
    #[new]
    fn new(params_json: &str) -> PyResult<Self> {
        let p: SpringParams<f64> = parse(params_json, "SpringParams")?;
        Spring::new(p).map(PySpring).map_err(error::param)
    }
    /// `(ma, mb)` (kg) for stiffness and equilibrium, (16)-(19); `at` is `equilibrium` or
    /// `current_position` (erratum Z7).
    #[pyo3(signature = (k_n_per_m, xe_m, x_now_m=0.0, at="equilibrium"))]
    fn masses_for(&self, k_n_per_m: f64, xe_m: f64, x_now_m: f64, at: &str) -> PyResult<(f64, f64)> {
        let at = match at {
            "equilibrium" => StiffnessAt::Equilibrium,
            "current_position" => StiffnessAt::CurrentPosition,
            _ => {
                return Err(error::invalid(format!("at must be 'equilibrium' or 'current_position', not {at:?}")));
            }
        };
        let m = self.0.masses_for(k_n_per_m, xe_m, x_now_m, at).map_err(error::param)?;
        Ok((m.mass_a_kg, m.mass_b_kg))
    }
    /// Closed-chamber stiffness (N/m) at `x_m`, (11).
    fn stiffness(&self, ma_kg: f64, mb_kg: f64, x_m: f64) -> f64 {
        self.0.stiffness(AirMasses { mass_a_kg: ma_kg, mass_b_kg: mb_kg }, x_m)
    }
    /// Equilibrium (m), (15).
    fn equilibrium(&self, ma_kg: f64, mb_kg: f64) -> PyResult<f64> {
        self.0.equilibrium(AirMasses { mass_a_kg: ma_kg, mass_b_kg: mb_kg }).map_err(error::param)
    }
    /// Force (N) of closed chambers at `x_m`, (1) with (7)-(8).
    fn force(&self, ma_kg: f64, mb_kg: f64, x_m: f64) -> f64 {
        self.0.force_of_masses(AirMasses { mass_a_kg: ma_kg, mass_b_kg: mb_kg }, x_m)
    }
}

/// A-T transform (7)-(8): `(qmA, qmT)` from `(qmP, qmN)`.
#[pyfunction]
fn at_transform(v0_m3: f64, vp_m3: f64, vn_m3: f64, qm_p_kg_s: f64, qm_n_kg_s: f64) -> (f64, f64) {
    let a = to_at(v0_m3, vp_m3, vn_m3, ChamberFlows { qm_p_kg_s, qm_n_kg_s });
    (a.qm_a_kg_s, a.qm_t_kg_s)
}

/// Inverse A-T transform (32): `(qmP, qmN)` from `(qmA, qmT)`.
#[pyfunction]
fn at_inverse(v0_m3: f64, vp_m3: f64, vn_m3: f64, qm_a_kg_s: f64, qm_t_kg_s: f64) -> (f64, f64) {
    let q = from_at(v0_m3, vp_m3, vn_m3, AtFlows { qm_a_kg_s, qm_t_kg_s });
    (q.qm_p_kg_s, q.qm_n_kg_s)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyFlowTable>()?;
    m.add_class::<PyPredictor>()?;
    m.add_class::<PySpring>()?;
    m.add_function(wrap_pyfunction!(nozzle_mass_flow, m)?)?;
    m.add_function(wrap_pyfunction!(at_transform, m)?)?;
    m.add_function(wrap_pyfunction!(at_inverse, m)?)?;
    Ok(())
}
