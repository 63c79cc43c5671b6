//! Where a table-inverting controller's flow table comes from.

use pneu_core::flow::{FlowTable, default_table};
use serde::{Deserialize, Serialize};

use crate::error::SimError;
use crate::plant::valves::Valves;

/// Where a servo controller's flow table comes from: `table = "characterised"`, `"default"`,
/// or `{ csv = "measured.csv" }` (a file in the `pneu table` format, relative to the bench
/// file; `pneu table fit` writes one from a measured characterisation).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum TableSource {
    /// Measured on the bench's simulated servovalve at steady state, from the atmosphere to the
    /// bench's supply (13 pressures) × the valve's voltage range (21 voltages), as \[Abry16\]
    /// Sec. III-C measured its valves. The interpolation error is then realistic.
    #[default]
    Characterised,
    /// Core's generated default table (the \[Abry16\] valve at 7 bar).
    Default,
    /// A table file (`pressure_pa,voltage_v,mass_flow_kg_s`); the controller's neutral
    /// voltage is the valve's.
    Csv(String),
}

/// The flow table `src` names, for the bench's `valves`.
pub(super) fn table(src: &Option<TableSource>, valves: &Valves) -> Result<FlowTable<f64, Vec<f64>>, SimError> {
    // the servovalve model the table describes: each servovalve, or one side of the 5/3 valve
    // (chamber P at +x; N is its mirror image)
    let valve = match valves {
        Valves::Servo(v) => Some(v),
        Valves::Proportional(v) => Some(v.valve()),
        _ => None,
    };
    match (src.clone().unwrap_or_default(), valve) {
        (TableSource::Characterised, Some(v)) => crate::characterise::characterise(v),
        (TableSource::Default, _) => Ok(default_table::<f64>().to_owned_table()),
        (TableSource::Csv(path), Some(v)) => {
            let p = std::path::Path::new(&path);
            let text = crate::files::read_text(p)?;
            let u0 = v.model().params().neutral_voltage_v;
            FlowTable::from_csv(&text, u0).map_err(|e| SimError::Parse {
                path: p.into(),
                line: None,
                message: e.to_string(),
            })
        }
        _ => Err(SimError::Mismatch("a characterised flow table needs servovalves or a proportional valve".into())),
    }
}
