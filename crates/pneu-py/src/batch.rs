//! Batched benches (`pneu_sim::batch`): the lanes step with the GIL released, into numpy
//! arrays this object owns and hands back without copying.

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;

use pneu_sim::batch::{BatchBench, OBSERVATION_LEN, OBSERVATION_NAMES};

use crate::error;
use crate::sim::bench_of;

/// The observation and status arrays a step returns.
type Arrays<'py> = (Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<u8>>);

#[pyclass(name = "BatchBench", module = "pneu._pneu")]
pub struct PyBatchBench {
    inner: BatchBench,
    obs: Py<PyArray2<f64>>,
    status: Py<PyArray1<u8>>,
}

fn slice_err(e: impl std::fmt::Display) -> PyErr {
    error::invalid(format!("arrays must be C-contiguous float64: {e}"))
}

/// This object's array `a`, or a fresh one of the same shape if the caller made the one it
/// was handed read-only (the caller's array is never written then).
fn writable<'py, T: numpy::Element, D: numpy::ndarray::Dimension>(
    py: Python<'py>,
    a: &mut Py<numpy::PyArray<T, D>>,
) -> Bound<'py, numpy::PyArray<T, D>> {
    let b = a.bind(py);
    if b.try_readwrite().is_ok() {
        return b.clone();
    }
    // a new zeroed array of the same shape, this object's from now on
    let fresh = numpy::PyArray::<T, D>::zeros(py, b.dims(), false);
    *a = fresh.clone().unbind();
    fresh
}

#[pymethods]
impl PyBatchBench {
    #[new]
    #[pyo3(signature = (bench_json, n, threads = None))]
    fn new(py: Python<'_>, bench_json: &str, n: usize, threads: Option<usize>) -> PyResult<Self> {
        // bounded (pneu_sim::batch::MAX_LANES) before the arrays below are allocated
        let inner = BatchBench::new(&bench_of(bench_json)?, n, threads).map_err(error::sim)?;
        let obs = PyArray2::<f64>::zeros(py, [n, OBSERVATION_LEN], false).unbind();
        let status = PyArray1::<u8>::zeros(py, n, false).unbind();
        Ok(PyBatchBench { inner, obs, status })
    }
    #[getter]
    fn n(&self) -> usize {
        self.inner.len()
    }
    #[getter]
    fn sample_period_s(&self) -> f64 {
        self.inner.sample_period_s()
    }
    #[getter]
    fn command_names(&self) -> Vec<&'static str> {
        self.inner.command_kind().column_names().to_vec()
    }
    #[getter]
    fn command_kind(&self) -> &'static str {
        self.inner.command_kind().name()
    }
    #[getter]
    fn observation_names(&self) -> Vec<&'static str> {
        OBSERVATION_NAMES.to_vec()
    }
    fn reset<'py>(&mut self, py: Python<'py>, seed: u64, position_m: Vec<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.inner.reset(seed, &position_m).map_err(error::sim)?;
        let obs = writable(py, &mut self.obs);
        {
            let mut rw = obs.readwrite();
            self.inner.observe(rw.as_slice_mut().map_err(slice_err)?).map_err(error::sim)?;
        }
        writable(py, &mut self.status).readwrite().as_slice_mut().map_err(slice_err)?.fill(0);
        Ok(obs)
    }
    fn reset_lane(&mut self, py: Python<'_>, i: usize, seed: u64, position_m: f64) -> PyResult<()> {
        self.inner.reset_lane(i, seed, position_m).map_err(error::sim)?;
        let obs = writable(py, &mut self.obs);
        let mut rw = obs.readwrite();
        let row = rw.as_slice_mut().map_err(slice_err)?;
        self.inner.observe_lane(i, &mut row[i * OBSERVATION_LEN..(i + 1) * OBSERVATION_LEN]).map_err(error::sim)?;
        writable(py, &mut self.status).readwrite().as_slice_mut().map_err(slice_err)?[i] = 0;
        Ok(())
    }
    #[pyo3(signature = (commands, force_n = None))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        commands: PyReadonlyArray2<'py, f64>,
        force_n: Option<PyReadonlyArray1<'py, f64>>,
    ) -> PyResult<Arrays<'py>> {
        let want = [self.inner.len(), self.inner.command_kind().column_names().len()];
        if commands.shape() != want {
            return Err(error::invalid(format!(
                "commands must have shape (n, {}) = ({}, {}), one row per lane; got {:?}",
                want[1],
                want[0],
                want[1],
                commands.shape()
            )));
        }
        if let Some(f) = &force_n
            && f.shape() != [want[0]]
        {
            return Err(error::invalid(format!("force_n must have shape ({},); got {:?}", want[0], f.shape())));
        }
        let (obs, status) = (writable(py, &mut self.obs), writable(py, &mut self.status));
        {
            let c = commands.as_slice().map_err(slice_err)?;
            let f = force_n.as_ref().map(|f| f.as_slice()).transpose().map_err(slice_err)?;
            let mut o = obs.readwrite();
            let mut s = status.readwrite();
            let (o, s) = (o.as_slice_mut().map_err(slice_err)?, s.as_slice_mut().map_err(slice_err)?);
            let inner = &mut self.inner;
            py.detach(|| inner.step(c, f, o, s)).map_err(error::sim)?;
        }
        Ok((obs, status))
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyBatchBench>()?;
    Ok(())
}
