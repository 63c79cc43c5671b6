//! Mass flow through valves: the nozzle law of \[Zheng16\] (21)-(26), the servovalve flow table
//! of \[Abry16\] Sec. III-C with its inverse, and the valve model behind the default table.

#[cfg(feature = "std")]
mod csv;
mod flux_table;
mod nozzle;
mod servovalve;
mod table;

#[cfg(feature = "std")]
pub use csv::{CSV_HEADER, CsvError};
pub use flux_table::{FLUX_TABLE_POINTS, FluxTable};
pub use nozzle::{Nozzle, NozzleParams};
pub use servovalve::{
    DEFAULT_TABLE_LEN, DEFAULT_TABLE_PRESSURES, DEFAULT_TABLE_VOLTAGES, ServovalveModel, ServovalveParams,
    default_table, tabulate,
};
pub use table::{FlowTable, InverseStatus, PressureRow, VoltageCommand};
