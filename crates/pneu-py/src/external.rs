//! A Python object as the controller of a run (`pneu.simulate(..., controller=obj)`): the
//! glue between the protocol documented in `pneu.loop` and `pneu_sim::run::external`.

use pneu_core::control::{CommandKind, Measurement, References};
use pneu_sim::run::external::ExternalController;
use pyo3::prelude::*;

/// What a Python controller's `step` is given: the measurement of this sample (SI, pressures
/// in Pa absolute).
#[pyclass(name = "LoopMeasurement", frozen, get_all, module = "pneu._pneu")]
pub struct LoopMeasurement {
    position_m: f64,
    velocity_m_s: f64,
    pressure_p_pa: f64,
    pressure_n_pa: f64,
}

/// What a Python controller's `step` is given: the references of this sample (SI). The spring
/// command's fields are NaN when the scenario gives none.
#[pyclass(name = "LoopReferences", frozen, get_all, module = "pneu._pneu")]
pub struct LoopReferences {
    position_m: f64,
    velocity_m_s: f64,
    acceleration_m_s2: f64,
    jerk_m_s3: f64,
    stiffness_n_per_m: f64,
    stiffness_rate_n_per_m_s: f64,
    spring_stiffness_n_per_m: f64,
    spring_equilibrium_m: f64,
}

/// A Python controller in the loop; keeps the last Python exception for the caller.
pub struct PyController<'py> {
    obj: Bound<'py, PyAny>,
    kind: CommandKind,
    period_s: f64,
    terms: Vec<String>,
    tunable: bool,
    pub error: Option<PyErr>,
}

fn describe(e: &PyErr, py: Python<'_>) -> String {
    let name = e.get_type(py).name().map(|n| n.to_string()).unwrap_or_else(|_| "Exception".into());
    format!("{name}: {}", e.value(py))
}

impl<'py> PyController<'py> {
    /// Reads the protocol's attributes: `command`, `sample_period_s`, optional `term_names`
    /// and `set_tuning`.
    pub fn new(obj: Bound<'py, PyAny>) -> PyResult<Self> {
        let bad = |m: String| pyo3::exceptions::PyValueError::new_err(m);
        let name: String = obj.getattr("command").and_then(|c| c.extract()).map_err(|_| {
            bad("the controller needs a `command` attribute: \"servo\", \"on_off\", \"proportional\" or \"flows\""
                .into())
        })?;
        let kind = CommandKind::named(&name).ok_or_else(|| {
            bad(format!("the controller's command {name:?} is not one of servo, on_off, proportional, flows"))
        })?;
        let period_s: f64 = obj
            .getattr("sample_period_s")
            .and_then(|c| c.extract())
            .map_err(|_| bad("the controller needs a `sample_period_s` attribute (s)".into()))?;
        let terms: Vec<String> = match obj.getattr_opt("term_names")? {
            Some(t) => t.extract().map_err(|_| bad("the controller's term_names must be a sequence of str".into()))?,
            None => Vec::new(),
        };
        let tunable = obj.hasattr("set_tuning")?;
        Ok(PyController { obj, kind, period_s, terms, tunable, error: None })
    }

    fn fail(&mut self, e: PyErr) -> String {
        let d = describe(&e, self.obj.py());
        self.error = Some(e);
        d
    }
}

impl ExternalController for PyController<'_> {
    fn command_kind(&self) -> CommandKind {
        self.kind
    }
    fn sample_period_s(&self) -> f64 {
        self.period_s
    }
    fn term_names(&self) -> Vec<String> {
        self.terms.clone()
    }
    fn reset(&mut self) -> Result<(), String> {
        match self.obj.call_method0("reset") {
            Ok(_) => Ok(()),
            Err(e) => Err(self.fail(e)),
        }
    }
    fn set_tuning(&mut self, kcl_n_per_m: f64, bcl_n_s_per_m: Option<f64>) -> Result<bool, String> {
        if !self.tunable {
            return Ok(false);
        }
        match self.obj.call_method1("set_tuning", (kcl_n_per_m, bcl_n_s_per_m)) {
            Ok(_) => Ok(true),
            Err(e) => Err(self.fail(e)),
        }
    }
    fn step(
        &mut self,
        t_s: f64,
        m: &Measurement<f64>,
        r: &References<f64>,
        terms: &mut [f64],
    ) -> Result<[f64; 2], String> {
        let mo = &r.motion;
        let (ks, xe) = r.spring.map_or((f64::NAN, f64::NAN), |s| (s.stiffness_n_per_m, s.equilibrium_m));
        let args = (
            t_s,
            LoopMeasurement {
                position_m: m.position_m,
                velocity_m_s: m.velocity_m_s,
                pressure_p_pa: m.pressure_p_pa,
                pressure_n_pa: m.pressure_n_pa,
            },
            LoopReferences {
                position_m: mo.position_m,
                velocity_m_s: mo.velocity_m_s,
                acceleration_m_s2: mo.acceleration_m_s2,
                jerk_m_s3: mo.jerk_m_s3,
                stiffness_n_per_m: mo.stiffness_n_per_m,
                stiffness_rate_n_per_m_s: mo.stiffness_rate_n_per_m_s,
                spring_stiffness_n_per_m: ks,
                spring_equilibrium_m: xe,
            },
        );
        let out = match self.obj.call_method1("step", args) {
            Ok(o) => o,
            Err(e) => return Err(self.fail(e)),
        };
        let n = self.kind.column_names().len();
        let shape = || {
            format!(
                "step returned {}; it must return {n} number(s) ({}), or a pair (command, terms) with {} term(s)",
                out.repr().map(|r| r.to_string()).unwrap_or_else(|_| "?".into()),
                self.kind.column_names().join(", "),
                terms.len()
            )
        };
        let (cmd, tv): (Vec<f64>, Option<Vec<f64>>) = match out.extract::<Vec<f64>>() {
            Ok(c) => (c, None),
            Err(_) => match out.extract::<(Vec<f64>, Vec<f64>)>() {
                Ok((c, t)) => (c, Some(t)),
                Err(_) => return Err(shape()),
            },
        };
        if cmd.len() != n || tv.as_ref().is_some_and(|t| t.len() != terms.len()) {
            return Err(shape());
        }
        if let Some(t) = tv {
            terms.copy_from_slice(&t);
        }
        Ok([cmd[0], cmd.get(1).copied().unwrap_or(0.0)])
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<LoopMeasurement>()?;
    m.add_class::<LoopReferences>()?;
    Ok(())
}
