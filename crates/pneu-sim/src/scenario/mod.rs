//! The papers' experiments as data: schedules, durations, and the windows their metrics are
//! measured in.

pub mod abry16;
pub mod fault;
pub mod zheng16;

pub use abry16::{Abry16Scenario, ForceStep, MeasureWindow, PositionProfile, TuningStep};
pub use fault::{Chamber, FaultEvent, FaultKind, SensorSignal};
pub use zheng16::{CommandStep, Zheng16Scenario};
