//! Mass flow through valves: the nozzle law of \[Zheng16\] (21)-(26), the ISO 6358 law of valve
//! datasheets with its conversions, the servovalve flow table
//! of \[Abry16\] Sec. III-C with its inverse, and the valve model behind the default table.

#[cfg(feature = "std")]
mod csv;
mod flux_table;
mod iso6358;
mod nozzle;
mod servovalve;
mod table;

#[cfg(feature = "std")]
pub use csv::{CSV_HEADER, CsvError};
pub use flux_table::{FLUX_TABLE_POINTS, FluxTable};
pub use iso6358::{
    ISO6358_DENSITY_KG_M3, ISO6358_TEMPERATURE_K, Iso6358, Iso6358Params, NOMINAL_DOWNSTREAM_PA, NOMINAL_UPSTREAM_PA,
    SONIC_CONDUCTANCE_PER_CV, conductance_from_cv, conductance_from_kv, kv_per_cv,
};
pub use nozzle::{Nozzle, NozzleParams};
pub use servovalve::{
    DEFAULT_TABLE_LEN, DEFAULT_TABLE_PRESSURES, DEFAULT_TABLE_VOLTAGES, ServovalveModel, ServovalveParams,
    default_table, tabulate,
};
pub use table::{FlowTable, InverseStatus, PressureRow, VoltageCommand};
