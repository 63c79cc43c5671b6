//! The FMU's `modelDescription.xml` (FMI 2.0 co-simulation), written from the variable list
//! of [`crate::variables`]: units in `UnitDefinitions` with their SI base units, every
//! variable with its causality, variability and start value, and the model structure
//! (outputs, and the initial unknowns: outputs and calculated parameters).

use std::collections::BTreeMap;

use quick_xml::Writer;
use quick_xml::events::{BytesDecl, Event};

use crate::slave::Description;
use crate::units::unit_of;
use crate::variables::{Causality, Kind, Value, Variability};

/// The model identifier: the name of the shared library in `binaries/linux64/`.
pub const MODEL_IDENTIFIER: &str = "pneu_fmu";

fn causality(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
    }
}

fn variability(v: Variability) -> &'static str {
    match v {
        Variability::Constant => "constant",
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

/// A real as the XML schema's `xs:double`, exactly (Rust's shortest round-trip form).
fn real(x: f64) -> String {
    format!("{x:?}")
}

/// The model description of `d`, generated at `date` (ISO 8601, UTC).
pub fn model_description(d: &Description, date: &str) -> Result<String, std::io::Error> {
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    let what = match d.kind {
        Kind::Bench => "plant, valves and sensors",
        Kind::Controller => "controller",
    };
    let name = if d.bench.name.is_empty() { "bench" } else { d.bench.name.as_str() };
    let description = format!("pneu: the {what} of bench {name} (hash {})", d.hash);
    let guid = d.guid();
    let model_name = format!("pneu.{name}.{}", d.kind.name());
    let outputs: Vec<usize> =
        (0..d.variables.len()).filter(|&i| d.variables[i].causality == Causality::Output).collect();
    let initial: Vec<usize> = (0..d.variables.len())
        .filter(|&i| matches!(d.variables[i].causality, Causality::Output | Causality::CalculatedParameter))
        .collect();
    let mut units: BTreeMap<&'static str, [i32; 6]> = BTreeMap::new();
    for v in &d.variables {
        if let (Value::Real(_), Some((u, e))) = (&v.start, unit_of(&v.name)) {
            units.insert(u, e);
        }
    }
    let version = env!("CARGO_PKG_VERSION");
    w.create_element("fmiModelDescription")
        .with_attributes([
            ("fmiVersion", "2.0"),
            ("modelName", model_name.as_str()),
            ("guid", guid.as_str()),
            ("description", description.as_str()),
            ("generationTool", &format!("pneu {version}")),
            ("generationDateAndTime", date),
            ("variableNamingConvention", "flat"),
            ("version", version),
            ("license", "MIT OR Apache-2.0"),
        ])
        .write_inner_content(|w| {
            w.create_element("CoSimulation")
                .with_attributes([
                    ("modelIdentifier", MODEL_IDENTIFIER),
                    ("canHandleVariableCommunicationStepSize", "true"),
                    ("canGetAndSetFMUstate", "true"),
                    ("canSerializeFMUstate", "false"),
                    ("canNotUseMemoryManagementFunctions", "true"),
                    ("canInterpolateInputs", "false"),
                    ("maxOutputDerivativeOrder", "0"),
                    ("providesDirectionalDerivative", "false"),
                ])
                .write_empty()?;
            w.create_element("UnitDefinitions").write_inner_content(|w| {
                for (u, e) in &units {
                    w.create_element("Unit").with_attribute(("name", *u)).write_inner_content(|w| {
                        let names = ["kg", "m", "s", "A", "K", "rad"];
                        let exps: Vec<(&str, String)> =
                            names.iter().zip(e).filter(|(_, x)| **x != 0).map(|(n, x)| (*n, x.to_string())).collect();
                        w.create_element("BaseUnit")
                            .with_attributes(exps.iter().map(|(n, x)| (*n, x.as_str())))
                            .write_empty()?;
                        Ok(())
                    })?;
                }
                Ok(())
            })?;
            w.create_element("LogCategories").write_inner_content(|w| {
                w.create_element("Category")
                    .with_attributes([
                        ("name", "logStatusError"),
                        ("description", "errors: the call, the variable and why"),
                    ])
                    .write_empty()?;
                Ok(())
            })?;
            w.create_element("DefaultExperiment")
                .with_attributes(
                    [("startTime", "0.0".to_string()), ("stepSize", real(d.sample_period_s))]
                        .iter()
                        .map(|(k, v)| (*k, v.as_str())),
                )
                .write_empty()?;
            w.create_element("ModelVariables").write_inner_content(|w| {
                for (vr, v) in d.variables.iter().enumerate() {
                    let vr_s = vr.to_string();
                    let mut attrs: Vec<(&str, String)> = vec![
                        ("name", v.name.clone()),
                        ("valueReference", vr_s),
                        ("description", v.description.clone()),
                        ("causality", causality(v.causality).into()),
                        ("variability", variability(v.variability).into()),
                    ];
                    let calculated = matches!(v.causality, Causality::Output | Causality::CalculatedParameter);
                    if calculated {
                        attrs.push(("initial", "calculated".into()));
                    }
                    let (tag, start) = match &v.start {
                        Value::Real(x) => ("Real", real(*x)),
                        Value::Integer(x) => ("Integer", x.to_string()),
                        Value::Boolean(x) => ("Boolean", x.to_string()),
                        Value::String(x) => ("String", x.clone()),
                    };
                    let mut inner: Vec<(&str, String)> = Vec::new();
                    if let (Value::Real(_), Some((u, _))) = (&v.start, unit_of(&v.name)) {
                        inner.push(("unit", u.to_string()));
                    }
                    if let Some((lo, hi)) = v.range {
                        inner.push(("min", real(lo)));
                        inner.push(("max", real(hi)));
                    }
                    if !calculated {
                        inner.push(("start", start));
                    }
                    w.create_element("ScalarVariable")
                        .with_attributes(attrs.iter().map(|(k, x)| (*k, x.as_str())))
                        .write_inner_content(|w| {
                            w.create_element(tag)
                                .with_attributes(inner.iter().map(|(k, x)| (*k, x.as_str())))
                                .write_empty()?;
                            Ok(())
                        })?;
                }
                Ok(())
            })?;
            w.create_element("ModelStructure").write_inner_content(|w| {
                w.create_element("Outputs").write_inner_content(|w| {
                    for i in &outputs {
                        w.create_element("Unknown")
                            .with_attribute(("index", (i + 1).to_string().as_str()))
                            .write_empty()?;
                    }
                    Ok(())
                })?;
                w.create_element("InitialUnknowns").write_inner_content(|w| {
                    for i in &initial {
                        w.create_element("Unknown")
                            .with_attribute(("index", (i + 1).to_string().as_str()))
                            .write_empty()?;
                    }
                    Ok(())
                })?;
                Ok(())
            })?;
            Ok(())
        })?;
    String::from_utf8(w.into_inner()).map_err(std::io::Error::other)
}
