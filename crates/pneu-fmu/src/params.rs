//! A bench's values as FMU parameters: every number and switch of its complete description
//! (the JSON form of the bench file), named by its path (`cylinder.stroke_m`,
//! `initial_pressure_pa[1]`). Setting one changes the description; the FMU rebuilds and
//! validates the bench from it when it leaves initialisation, so a value the bench refuses
//! is refused there with the bench's own error (which names the field and the bound).

use pneu_sim::SimError;
use pneu_sim::bench::Bench;
use serde_json::{Number, Value};

/// Longest list of numbers exposed element by element (the bench's lists are pairs; a flow
/// table's rows are not parameters).
pub const MAX_LIST: usize = 8;

/// A parameter's value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LeafValue {
    /// A real number (SI units, per the name's suffix).
    Real(f64),
    /// A whole number that fits an `fmi2Integer` (a seed, a count).
    Integer(i32),
    /// A switch.
    Boolean(bool),
}

/// One parameter: its name, where it sits in the description, and its value there.
#[derive(Debug, Clone, PartialEq)]
pub struct Leaf {
    /// The path, dotted, with `[i]` for a list element.
    pub name: String,
    /// Its JSON pointer in the description.
    pub pointer: String,
    /// Its value in the bench as given.
    pub value: LeafValue,
}

/// A bench's description with its parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Params {
    doc: Value,
    /// The parameters, in document order.
    pub leaves: Vec<Leaf>,
}

impl Params {
    /// The parameters of `bench`.
    pub fn of(bench: &Bench) -> Result<Self, SimError> {
        let doc = serde_json::to_value(bench).map_err(|e| SimError::Mismatch(format!("the bench as JSON: {e}")))?;
        let mut leaves = Vec::new();
        walk(&doc, "", "", &mut leaves);
        Ok(Params { doc, leaves })
    }

    /// Sets parameter `i` (an index into [`Params::leaves`]) in the description. A value of
    /// the wrong type, or a non-finite real, is refused with the parameter's name.
    pub fn set(&mut self, i: usize, value: LeafValue) -> Result<(), String> {
        let leaf = self.leaves.get(i).ok_or_else(|| format!("no parameter {i}"))?;
        let json = match (leaf.value, value) {
            (LeafValue::Real(_), LeafValue::Real(v)) => {
                Value::Number(Number::from_f64(v).ok_or_else(|| format!("{} = {v} is not finite", leaf.name))?)
            }
            (LeafValue::Integer(_), LeafValue::Integer(v)) => Value::from(v),
            (LeafValue::Boolean(_), LeafValue::Boolean(v)) => Value::Bool(v),
            (want, _) => return Err(format!("{} is {}", leaf.name, type_name(want))),
        };
        let slot = self.doc.pointer_mut(&leaf.pointer).ok_or_else(|| format!("{} is not in the bench", leaf.name))?;
        *slot = json;
        Ok(())
    }

    /// The current value of parameter `i`.
    pub fn get(&self, i: usize) -> Option<LeafValue> {
        let leaf = self.leaves.get(i)?;
        let v = self.doc.pointer(&leaf.pointer)?;
        Some(match leaf.value {
            LeafValue::Real(_) => LeafValue::Real(v.as_f64()?),
            LeafValue::Integer(_) => LeafValue::Integer(i32::try_from(v.as_i64()?).ok()?),
            LeafValue::Boolean(_) => LeafValue::Boolean(v.as_bool()?),
        })
    }

    /// The bench the description now gives (not yet validated: [`Bench::instantiate`] does
    /// that).
    pub fn bench(&self) -> Result<Bench, SimError> {
        Bench::from_json(&self.doc.to_string())
    }
}

fn type_name(v: LeafValue) -> &'static str {
    match v {
        LeafValue::Real(_) => "a Real",
        LeafValue::Integer(_) => "an Integer",
        LeafValue::Boolean(_) => "a Boolean",
    }
}

fn leaf_value(v: &Value) -> Option<LeafValue> {
    match v {
        Value::Bool(b) => Some(LeafValue::Boolean(*b)),
        Value::Number(n) if n.is_f64() => n.as_f64().map(LeafValue::Real),
        Value::Number(n) => n.as_i64().and_then(|i| i32::try_from(i).ok()).map(LeafValue::Integer),
        _ => None,
    }
}

/// JSON pointer escaping of one key (RFC 6901).
fn escape(key: &str) -> String {
    key.replace('~', "~0").replace('/', "~1")
}

fn walk(v: &Value, name: &str, pointer: &str, out: &mut Vec<Leaf>) {
    match v {
        Value::Object(map) => {
            for (k, x) in map {
                let n = if name.is_empty() { k.clone() } else { format!("{name}.{k}") };
                walk(x, &n, &format!("{pointer}/{}", escape(k)), out);
            }
        }
        Value::Array(items) if items.len() <= MAX_LIST => {
            for (i, x) in items.iter().enumerate() {
                if let Some(value) = leaf_value(x) {
                    out.push(Leaf { name: format!("{name}[{i}]"), pointer: format!("{pointer}/{i}"), value });
                }
            }
        }
        _ => {
            if let Some(value) = leaf_value(v) {
                out.push(Leaf { name: name.to_string(), pointer: pointer.to_string(), value });
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shipped(name: &str) -> Bench {
        pneu_sim::catalogue::bench(name).expect("shipped bench")
    }

    #[test]
    fn every_number_and_switch_of_a_bench_is_a_parameter_and_round_trips() {
        let b = shipped("abry16_realistic");
        let p = Params::of(&b).unwrap();
        let names: Vec<&str> = p.leaves.iter().map(|l| l.name.as_str()).collect();
        for want in ["cylinder.stroke_m", "supply.pressure_pa", "sensors.seed", "controller.kcl_n_per_m"] {
            assert!(names.contains(&want), "{want} in {names:?}");
        }
        // strings (kinds, names) are not parameters
        assert!(!names.iter().any(|n| n.ends_with(".kind") || *n == "name"));
        let seed = p.leaves.iter().find(|l| l.name == "sensors.seed").unwrap();
        assert!(matches!(seed.value, LeafValue::Integer(_)));
        // unchanged, the description gives the bench back
        assert_eq!(p.bench().unwrap(), b);
    }

    #[test]
    fn every_parameter_of_every_shipped_bench_has_its_fields_doc() {
        for name in pneu_sim::shipped::BENCHES.iter().map(|(n, _)| *n) {
            let p = Params::of(&shipped(name)).unwrap();
            for leaf in &p.leaves {
                let doc = crate::variables::field_doc(&leaf.name);
                assert!(doc.is_some_and(|d| !d.is_empty()), "{name}: {} has no doc", leaf.name);
            }
        }
        assert_eq!(crate::variables::field_doc("cylinder.stroke_m"), Some("Stroke (m)"));
    }

    #[test]
    fn a_set_value_reaches_the_bench_and_a_wrong_one_is_refused_by_name() {
        let b = shipped("abry16_realistic");
        let mut p = Params::of(&b).unwrap();
        let i = p.leaves.iter().position(|l| l.name == "supply.pressure_pa").unwrap();
        p.set(i, LeafValue::Real(6e5)).unwrap();
        assert_eq!(p.get(i), Some(LeafValue::Real(6e5)));
        assert_eq!(p.bench().unwrap().supply.pressure_pa, 6e5);
        let e = p.set(i, LeafValue::Real(f64::NAN)).unwrap_err();
        assert!(e.contains("supply.pressure_pa") && e.contains("not finite"), "{e}");
        let e = p.set(i, LeafValue::Boolean(true)).unwrap_err();
        assert!(e.contains("supply.pressure_pa is a Real"), "{e}");
        // a value the bench refuses is refused when it is built, with the bench's message
        let s = p.leaves.iter().position(|l| l.name == "cylinder.stroke_m").unwrap();
        p.set(s, LeafValue::Real(-1.0)).unwrap();
        let e = p.bench().and_then(|b| b.instantiate().map(|_| ())).unwrap_err().to_string();
        assert!(e.contains("stroke_m"), "{e}");
    }
}
