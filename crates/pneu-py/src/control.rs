//! Controllers with per-sample `step` and a vectorised `step_many`. Wrappers only.

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1, PyReadwriteArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use pneu_core::control::{
    Backstepping, BacksteppingOutput, BacksteppingParams, Measurement, PidSpring, PidSpringParams,
    PredictiveController, PredictiveParams, Reference, ServoController, SingleValveController, SpringCommand,
};

use crate::error;
use crate::flow::PyFlowTable;
use crate::params::parse;

/// One \[Abry16\] sample's output.
#[pyclass(name = "BacksteppingOutput", frozen, get_all, module = "pneu._pneu")]
pub struct PyBacksteppingOutput {
    qm_p_kg_s: f64,
    qm_n_kg_s: f64,
    qm_a_kg_s: f64,
    qm_t_kg_s: f64,
    z1_m: f64,
    z2_m_s: f64,
    z3_n: f64,
    z3i_n_s: f64,
    z4_n_per_m: f64,
    fd_n: f64,
    fpneu_n: f64,
    kpneu_n_per_m: f64,
    fext_hat_n: f64,
    saturated: bool,
    fault_bits: u8,
    voltage_p_v: f64,
    voltage_n_v: f64,
}

impl PyBacksteppingOutput {
    fn new(o: &BacksteppingOutput<f64>, voltages: (f64, f64)) -> Self {
        PyBacksteppingOutput {
            qm_p_kg_s: o.flows.qm_p_kg_s,
            qm_n_kg_s: o.flows.qm_n_kg_s,
            qm_a_kg_s: o.at.qm_a_kg_s,
            qm_t_kg_s: o.at.qm_t_kg_s,
            z1_m: o.errors.z1_m,
            z2_m_s: o.errors.z2_m_s,
            z3_n: o.errors.z3_n,
            z3i_n_s: o.z3i_n_s,
            z4_n_per_m: o.errors.z4_n_per_m,
            fd_n: o.errors.fd_n,
            fpneu_n: o.errors.fpneu_n,
            kpneu_n_per_m: o.errors.kpneu_n_per_m,
            fext_hat_n: o.external_force_n,
            saturated: o.saturated,
            fault_bits: o.fault.bits(),
            voltage_p_v: voltages.0,
            voltage_n_v: voltages.1,
        }
    }
}

/// A float as Python prints it (`nan`, `inf`, shortest round-trip digits).
fn py_float(x: f64) -> String {
    match x {
        x if x.is_nan() => "nan".into(),
        x if x.is_infinite() => (if x > 0.0 { "inf" } else { "-inf" }).into(),
        x => format!("{x:?}"),
    }
}

#[pymethods]
impl PyBacksteppingOutput {
    fn __repr__(&self) -> String {
        let f = |x: f64| py_float(x);
        format!(
            "BacksteppingOutput(qm_p_kg_s={}, qm_n_kg_s={}, qm_a_kg_s={}, qm_t_kg_s={}, z1_m={}, z3_n={}, \
             kpneu_n_per_m={}, voltage_p_v={}, voltage_n_v={}, saturated={}, fault={:?})",
            f(self.qm_p_kg_s),
            f(self.qm_n_kg_s),
            f(self.qm_a_kg_s),
            f(self.qm_t_kg_s),
            f(self.z1_m),
            f(self.z3_n),
            f(self.kpneu_n_per_m),
            f(self.voltage_p_v),
            f(self.voltage_n_v),
            if self.saturated { "True" } else { "False" },
            pneu_core::control::Fault::from_bits(self.fault_bits)
        )
    }
}

/// `[(name, bit), ...]`: every fault flag of pneu-core, in bit order.
#[pyfunction]
fn fault_flags() -> Vec<(&'static str, u8)> {
    pneu_core::control::Fault::FLAGS.iter().map(|(n, f)| (*n, f.bits())).collect()
}

enum Law {
    Flows(Backstepping<f64>),
    Servo(ServoController<f64, Vec<f64>>),
    SingleValve(SingleValveController<f64, Vec<f64>>),
}

/// The \[Abry16\] controller; with a flow table it also returns the valve voltages.
#[pyclass(name = "Backstepping", subclass, module = "pneu._pneu")]
pub struct PyBackstepping(Law);

fn meas(y: f64, v: f64, pp: f64, pn: f64) -> Measurement<f64> {
    Measurement { position_m: y, velocity_m_s: v, pressure_p_pa: pp, pressure_n_pa: pn }
}

impl PyBackstepping {
    fn law(&self) -> &Backstepping<f64> {
        match &self.0 {
            Law::Flows(l) => l,
            Law::Servo(s) => s.law(),
            Law::SingleValve(s) => s.law(),
        }
    }
    fn law_mut(&mut self) -> &mut Backstepping<f64> {
        match &mut self.0 {
            Law::Flows(l) => l,
            Law::Servo(s) => s.law_mut(),
            Law::SingleValve(s) => s.law_mut(),
        }
    }
    /// `n` samples of the log `inputs` (the ten columns of `step_many`, each `n` long or one
    /// value) into `columns` (the outputs, each `n` long), the GIL released.
    fn run_log(&mut self, py: Python<'_>, inputs: &[&[f64]], n: usize, columns: &mut [&mut [f64]]) {
        let stride: Vec<usize> = inputs.iter().map(|s| usize::from(s.len() == n)).collect();
        py.detach(|| {
            for i in 0..n {
                let s = |k: usize| inputs[k][i * stride[k]];
                let r = Reference {
                    position_m: s(4),
                    velocity_m_s: s(5),
                    acceleration_m_s2: s(6),
                    jerk_m_s3: s(7),
                    stiffness_n_per_m: s(8),
                    stiffness_rate_n_per_m_s: s(9),
                };
                let (o, u) = self.step_raw(&meas(s(0), s(1), s(2), s(3)), &r);
                let terms = o.terms();
                let row = terms.iter().copied().chain([u.0, u.1]);
                for (c, v) in columns.iter_mut().zip(row) {
                    c[i] = v;
                }
            }
        });
    }

    fn step_raw(&mut self, m: &Measurement<f64>, r: &Reference<f64>) -> (BacksteppingOutput<f64>, (f64, f64)) {
        match &mut self.0 {
            Law::Flows(l) => (l.step(m, r), (f64::NAN, f64::NAN)),
            Law::Servo(s) => {
                let o = s.step(m, r);
                (o.law, (o.voltage_p_v, o.voltage_n_v))
            }
            // one valve: its voltage, and no second one
            Law::SingleValve(s) => {
                let o = s.step(m, r);
                (o.law, (o.voltage_v, f64::NAN))
            }
        }
    }
}

#[pymethods]
impl PyBackstepping {
    #[new]
    #[pyo3(signature = (params_json, table=None, single_valve=false))]
    fn new(params_json: &str, table: Option<&PyFlowTable>, single_valve: bool) -> PyResult<Self> {
        let p: BacksteppingParams<f64> = parse(params_json, "BacksteppingParams")?;
        let law = Backstepping::new(p).map_err(error::param)?;
        Ok(PyBackstepping(match (table, single_valve) {
            (None, false) => Law::Flows(law),
            (None, true) => return Err(error::invalid("single_valve needs the valve's flow table (table=...)")),
            (Some(t), false) => Law::Servo(ServoController::new(law, t.0.clone())),
            (Some(t), true) => Law::SingleValve(SingleValveController::new(law, t.0.clone()).map_err(error::param)?),
        }))
    }

    /// One sample (SI, absolute Pa). Never raises on bad measurements: see `fault_bits`.
    #[pyo3(signature = (position_m, velocity_m_s, pressure_p_pa, pressure_n_pa, ref_position_m=0.0, ref_velocity_m_s=0.0, ref_acceleration_m_s2=0.0, ref_jerk_m_s3=0.0, ref_stiffness_n_per_m=3e5, ref_stiffness_rate_n_per_m_s=0.0))]
    #[allow(clippy::too_many_arguments)]
    fn step(
        &mut self,
        position_m: f64,
        velocity_m_s: f64,
        pressure_p_pa: f64,
        pressure_n_pa: f64,
        ref_position_m: f64,
        ref_velocity_m_s: f64,
        ref_acceleration_m_s2: f64,
        ref_jerk_m_s3: f64,
        ref_stiffness_n_per_m: f64,
        ref_stiffness_rate_n_per_m_s: f64,
    ) -> PyBacksteppingOutput {
        let r = Reference {
            position_m: ref_position_m,
            velocity_m_s: ref_velocity_m_s,
            acceleration_m_s2: ref_acceleration_m_s2,
            jerk_m_s3: ref_jerk_m_s3,
            stiffness_n_per_m: ref_stiffness_n_per_m,
            stiffness_rate_n_per_m_s: ref_stiffness_rate_n_per_m_s,
        };
        let (o, u) = self.step_raw(&meas(position_m, velocity_m_s, pressure_p_pa, pressure_n_pa), &r);
        PyBacksteppingOutput::new(&o, u)
    }

    /// Runs a whole log through the controller: arrays of equal length in, a dict of arrays
    /// out (`qm_p_kg_s`, `qm_n_kg_s`, `qm_a_kg_s`, `qm_t_kg_s`, `z1_m` ... `voltage_n_v`,
    /// `fault_bits`). With `out` (such a dict, for example a previous call's, of float64
    /// arrays of the log's length) the columns are written into its arrays and `out` is
    /// returned: no new memory per call. Releases the GIL.
    #[pyo3(signature = (position_m, velocity_m_s, pressure_p_pa, pressure_n_pa, ref_position_m, ref_velocity_m_s, ref_acceleration_m_s2, ref_jerk_m_s3, ref_stiffness_n_per_m, ref_stiffness_rate_n_per_m_s, out=None))]
    #[allow(clippy::too_many_arguments)]
    fn step_many<'py>(
        &mut self,
        py: Python<'py>,
        position_m: PyReadonlyArray1<'py, f64>,
        velocity_m_s: PyReadonlyArray1<'py, f64>,
        pressure_p_pa: PyReadonlyArray1<'py, f64>,
        pressure_n_pa: PyReadonlyArray1<'py, f64>,
        ref_position_m: PyReadonlyArray1<'py, f64>,
        ref_velocity_m_s: PyReadonlyArray1<'py, f64>,
        ref_acceleration_m_s2: PyReadonlyArray1<'py, f64>,
        ref_jerk_m_s3: PyReadonlyArray1<'py, f64>,
        ref_stiffness_n_per_m: PyReadonlyArray1<'py, f64>,
        ref_stiffness_rate_n_per_m_s: PyReadonlyArray1<'py, f64>,
        out: Option<Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let cols = [
            &position_m,
            &velocity_m_s,
            &pressure_p_pa,
            &pressure_n_pa,
            &ref_position_m,
            &ref_velocity_m_s,
            &ref_acceleration_m_s2,
            &ref_jerk_m_s3,
            &ref_stiffness_n_per_m,
            &ref_stiffness_rate_n_per_m_s,
        ];
        let slices: Vec<&[f64]> = cols
            .iter()
            .map(|a| a.as_slice())
            .collect::<Result<_, _>>()
            .map_err(|e| error::invalid(format!("arrays must be contiguous float64: {e}")))?;
        let n = slices[0].len();
        const ARGS: [&str; 10] = [
            "position_m",
            "velocity_m_s",
            "pressure_p_pa",
            "pressure_n_pa",
            "ref_position_m",
            "ref_velocity_m_s",
            "ref_acceleration_m_s2",
            "ref_jerk_m_s3",
            "ref_stiffness_n_per_m",
            "ref_stiffness_rate_n_per_m_s",
        ];
        // an array of one value stands for that value at every sample (a scalar argument)
        if let Some(bad) = slices.iter().position(|s| s.len() != n && s.len() != 1) {
            return Err(error::invalid(format!(
                "all arrays must have the length of position_m ({n}) or 1; {} has {}",
                ARGS[bad],
                slices[bad].len()
            )));
        }
        let names: Vec<&str> =
            BacksteppingOutput::<f64>::TERM_NAMES.iter().copied().chain(["voltage_p_v", "voltage_n_v"]).collect();
        let Some(d) = out else {
            let mut fresh = vec![vec![0.0; n]; names.len()];
            let mut columns: Vec<&mut [f64]> = fresh.iter_mut().map(|c| c.as_mut_slice()).collect();
            self.run_log(py, &slices, n, &mut columns);
            let d = PyDict::new(py);
            for (name, col) in names.iter().zip(fresh) {
                d.set_item(name, PyArray1::from_vec(py, col))?;
            }
            return Ok(d);
        };
        // the caller's arrays, each borrowed for writing: numpy's borrow checking refuses one
        // array given twice, or an input array given as an output
        if let Some(extra) = d.keys().iter().find(|k| k.extract::<&str>().map_or(true, |k| !names.contains(&k))) {
            return Err(error::invalid(format!("out has {extra}, which is not an output of step_many")));
        }
        let mut held: Vec<PyReadwriteArray1<'py, f64>> = Vec::with_capacity(names.len());
        for name in &names {
            let a = d.get_item(name)?.ok_or_else(|| error::invalid(format!("out has no array {name:?}")))?;
            let a = a
                .cast_into::<PyArray1<f64>>()
                .map_err(|_| error::invalid(format!("out[{name:?}] must be a one-dimensional float64 array")))?;
            let w = a.try_readwrite().map_err(|e| {
                error::invalid(format!(
                    "out[{name:?}] cannot be written: {e} (an array given twice, or also as an input, is refused)"
                ))
            })?;
            let len = w.as_array().len();
            if len != n {
                return Err(error::invalid(format!("out[{name:?}] has {len} values, the log {n}")));
            }
            held.push(w);
        }
        let mut columns: Vec<&mut [f64]> = held
            .iter_mut()
            .map(|w| w.as_slice_mut())
            .collect::<Result<_, _>>()
            .map_err(|e| error::invalid(format!("out's arrays must be contiguous: {e}")))?;
        self.run_log(py, &slices, n, &mut columns);
        Ok(d)
    }

    /// Changes `(Kcl, Bcl)` for the next sample; `bcl_n_s_per_m=None` selects the (43) minimum.
    #[pyo3(signature = (kcl_n_per_m, bcl_n_s_per_m=None))]
    fn set_tuning(&mut self, kcl_n_per_m: f64, bcl_n_s_per_m: Option<f64>) -> PyResult<()> {
        let law = self.law_mut();
        match bcl_n_s_per_m {
            Some(b) => law.set_tuning(kcl_n_per_m, b),
            None => law.set_tuning_min_damping(kcl_n_per_m),
        }
        .map_err(error::param)
    }

    /// Clears the integrator.
    fn reset(&mut self) {
        self.law_mut().reset();
    }

    #[getter]
    fn kcl_n_per_m(&self) -> f64 {
        self.law().tuning().kcl_n_per_m()
    }
    #[getter]
    fn bcl_n_s_per_m(&self) -> f64 {
        self.law().tuning().bcl_n_s_per_m()
    }
    #[getter]
    fn z3i_n_s(&self) -> f64 {
        self.law().z3i_n_s()
    }
    /// `(C3, Ki)` in use (1/s, 1/s²): the parameters' values, or the force-gain budget's at the
    /// current tuning ((27)-(29), `BacksteppingParams::force_gain_budget_per_s`).
    #[getter]
    fn force_gains(&self) -> (f64, f64) {
        self.law().force_gains()
    }
}

/// One \[Zheng16\] predictive control period's output: each chamber's valve coded 1 = supply,
/// 0 = closed, -1 = exhaust, and the fault flags.
#[pyclass(name = "PredictiveOutput", frozen, get_all, module = "pneu._pneu")]
pub struct PyPredictiveOutput {
    valve_a: i8,
    valve_b: i8,
    fault_bits: u8,
}

#[pymethods]
impl PyPredictiveOutput {
    fn __repr__(&self) -> String {
        format!(
            "PredictiveOutput(valve_a={}, valve_b={}, fault={:?})",
            self.valve_a,
            self.valve_b,
            pneu_core::control::Fault::from_bits(self.fault_bits)
        )
    }
}

/// One \[Zheng16\] PID spring sample's output: the normalised valve command in [-1, 1], its
/// voltage (V), the desired and the measured pneumatic force (N), the fault flags.
#[pyclass(name = "PidSpringOutput", frozen, get_all, module = "pneu._pneu")]
pub struct PyPidSpringOutput {
    command: f64,
    voltage_v: f64,
    desired_force_n: f64,
    force_n: f64,
    fault_bits: u8,
}

#[pymethods]
impl PyPidSpringOutput {
    fn __repr__(&self) -> String {
        format!(
            "PidSpringOutput(command={}, voltage_v={}, desired_force_n={}, force_n={}, fault={:?})",
            py_float(self.command),
            py_float(self.voltage_v),
            py_float(self.desired_force_n),
            py_float(self.force_n),
            pneu_core::control::Fault::from_bits(self.fault_bits)
        )
    }
}

/// The \[Zheng16\] predictive on/off valve controller.
#[pyclass(name = "PredictiveController", subclass, module = "pneu._pneu")]
pub struct PyPredictive(PredictiveController<f64>);

#[pymethods]
impl PyPredictive {
    #[new]
    fn new(params_json: &str) -> PyResult<Self> {
        let p: PredictiveParams<f64> = parse(params_json, "PredictiveParams")?;
        PredictiveController::new(p).map(PyPredictive).map_err(error::param)
    }

    /// One control period: a `PredictiveOutput` (valves coded 1 = supply, 0 = closed,
    /// -1 = exhaust; fault flags).
    fn update(
        &mut self,
        position_m: f64,
        velocity_m_s: f64,
        pressure_p_pa: f64,
        pressure_n_pa: f64,
        spring_stiffness_n_per_m: f64,
        spring_equilibrium_m: f64,
    ) -> PyPredictiveOutput {
        let m = Measurement { position_m, velocity_m_s, pressure_p_pa, pressure_n_pa };
        let o = self.0.update(
            &m,
            &SpringCommand { stiffness_n_per_m: spring_stiffness_n_per_m, equilibrium_m: spring_equilibrium_m },
        );
        PyPredictiveOutput { valve_a: o.a.valve.code(), valve_b: o.b.valve.code(), fault_bits: o.fault.bits() }
    }

    /// Target air masses `(ma, mb)` (kg) of the current command.
    fn target_masses_kg(&self) -> (f64, f64) {
        let t = self.0.target();
        (t.mass_a_kg, t.mass_b_kg)
    }

    /// The energy-balance mass estimates `(ma, mb)` (kg), or `None` (isothermal model, or
    /// before the first sample).
    fn mass_estimates_kg(&self) -> Option<(f64, f64)> {
        self.0.mass_estimates().map(|m| (m.mass_a_kg, m.mass_b_kg))
    }
}

/// The \[Zheng16\] PID force-loop spring.
#[pyclass(name = "PidSpring", subclass, module = "pneu._pneu")]
pub struct PyPidSpring(PidSpring<f64>);

#[pymethods]
impl PyPidSpring {
    #[new]
    fn new(params_json: &str) -> PyResult<Self> {
        let p: PidSpringParams<f64> = parse(params_json, "PidSpringParams")?;
        PidSpring::new(p).map(PyPidSpring).map_err(error::param)
    }

    /// One sample: a `PidSpringOutput`.
    fn step(
        &mut self,
        position_m: f64,
        velocity_m_s: f64,
        pressure_p_pa: f64,
        pressure_n_pa: f64,
        spring_stiffness_n_per_m: f64,
        spring_equilibrium_m: f64,
    ) -> PyPidSpringOutput {
        let m = Measurement { position_m, velocity_m_s, pressure_p_pa, pressure_n_pa };
        let o = self.0.step(
            &m,
            &SpringCommand { stiffness_n_per_m: spring_stiffness_n_per_m, equilibrium_m: spring_equilibrium_m },
        );
        PyPidSpringOutput {
            command: o.command,
            voltage_v: o.voltage_v,
            desired_force_n: o.desired_force_n,
            force_n: o.force_n,
            fault_bits: o.fault.bits(),
        }
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyBacksteppingOutput>()?;
    m.add_class::<PyBackstepping>()?;
    m.add_class::<PyPredictive>()?;
    m.add_class::<PyPredictiveOutput>()?;
    m.add_class::<PyPidSpring>()?;
    m.add_class::<PyPidSpringOutput>()?;
    m.add_function(wrap_pyfunction!(fault_flags, m)?)?;
    Ok(())
}
