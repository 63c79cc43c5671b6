//! Controllers, one law per file: the [Abry16] backstepping law, its tuning, and the servo
//! wrapper that turns flows into valve voltages.

mod backstepping;
mod fault;
mod servo;
mod tuning;

pub use backstepping::{
    Backstepping, BacksteppingOutput, BacksteppingParams, Errors, FlowLimits, Measurement, Reference,
};
pub use fault::Fault;
pub use servo::{ServoController, ServoOutput};
pub use tuning::{ClosedLoopResponse, Tuning, min_damping};
