//! `Tuning`: wraps `pneu_core::control::Tuning<f64>`.

use pyo3::prelude::*;

use pneu_core::control::Tuning;

use crate::error;

#[pyclass(name = "Tuning", frozen, module = "pneu._pneu")]
#[derive(Clone, Copy)]
pub struct PyTuning(Tuning<f64>);

#[pymethods]
impl PyTuning {
    #[new]
    #[pyo3(signature = (mass_kg, kcl_n_per_m, bcl_n_s_per_m=None))]
    fn new(mass_kg: f64, kcl_n_per_m: f64, bcl_n_s_per_m: Option<f64>) -> PyResult<Self> {
        match bcl_n_s_per_m {
            Some(b) => Tuning::new(mass_kg, kcl_n_per_m, b),
            None => Tuning::with_min_damping(mass_kg, kcl_n_per_m),
        }
        .map(PyTuning)
        .map_err(error::param)
    }

    #[getter]
    fn kcl_n_per_m(&self) -> f64 {
        self.0.kcl_n_per_m()
    }
    #[getter]
    fn bcl_n_s_per_m(&self) -> f64 {
        self.0.bcl_n_s_per_m()
    }
    #[getter]
    fn c1_per_s(&self) -> f64 {
        self.0.c1()
    }
    #[getter]
    fn c2_per_s(&self) -> f64 {
        self.0.c2()
    }
    #[getter]
    fn natural_frequency_rad_s(&self) -> f64 {
        self.0.response().natural_frequency_rad_s
    }
    #[getter]
    fn damping_ratio(&self) -> f64 {
        self.0.response().damping_ratio
    }
    #[getter]
    fn static_gain_m_per_n(&self) -> f64 {
        self.0.response().static_gain_m_per_n
    }
    fn __repr__(&self) -> String {
        format!(
            "Tuning(kcl_n_per_m={}, bcl_n_s_per_m={}, c1_per_s={}, c2_per_s={})",
            self.0.kcl_n_per_m(),
            self.0.bcl_n_s_per_m(),
            self.0.c1(),
            self.0.c2()
        )
    }
}

#[pyfunction(name = "min_damping")]
fn min_damping_py(mass_kg: f64, kcl_n_per_m: f64) -> PyResult<f64> {
    // core validates (M > 0, Kcl > M, both finite) and computes (43)
    Tuning::with_min_damping(mass_kg, kcl_n_per_m).map(|t| t.bcl_n_s_per_m()).map_err(error::param)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyTuning>()?;
    m.add_function(wrap_pyfunction!(min_damping_py, m)?)?;
    Ok(())
}
