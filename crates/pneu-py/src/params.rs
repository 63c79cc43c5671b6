//! Parameter structs cross the boundary as JSON (serde, unknown fields rejected): the Python
//! dataclasses of `pneu.params` are generated from these defaults, so both sides share one
//! field list and Rust's `Default`s.

use pyo3::prelude::*;
use serde::Serialize;
use serde::de::DeserializeOwned;

use pneu_core::CylinderParams;
use pneu_core::control::{BacksteppingParams, PidSpringParams, PredictiveParams};
use pneu_core::flow::{NozzleParams, ServovalveParams};
use pneu_core::predictor::PredictorParams;
use pneu_core::spring::SpringParams;

use crate::error;

/// Parses `json` into `T`; a malformed, non-finite or unknown field is a `ValueError` naming
/// its path (`cylinder.mass_kg`).
pub fn parse<T: DeserializeOwned>(json: &str, what: &str) -> PyResult<T> {
    let de = &mut serde_json::Deserializer::from_str(json);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        error::invalid(format!("{what}.{path}: {} (NaN and inf are not valid parameters)", e.inner()))
    })
}

fn to_json<T: Serialize>(v: &T) -> String {
    serde_json::to_string(v).unwrap_or_else(|_| "{}".into())
}

/// The default parameters of `kind` as JSON.
#[pyfunction]
pub fn default_params(kind: &str) -> PyResult<String> {
    Ok(match kind {
        "cylinder" => to_json(&CylinderParams::<f64>::default()),
        "backstepping" => to_json(&BacksteppingParams::<f64>::default()),
        "nozzle" => to_json(&NozzleParams::<f64>::default()),
        "servovalve" => to_json(&ServovalveParams::<f64>::default()),
        "spring" => to_json(&SpringParams::<f64>::default()),
        "predictor" => to_json(&PredictorParams::<f64>::default()),
        "predictive" => to_json(&PredictiveParams::<f64>::default()),
        "pid_spring" => to_json(&PidSpringParams::<f64>::default()),
        _ => return Err(error::invalid(format!("unknown parameter set {kind:?}"))),
    })
}
