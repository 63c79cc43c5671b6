//! Controllers, one law per file: the [Abry16] backstepping law, its tuning, and the servo
//! wrapper that turns flows into valve voltages; the [Zheng16] predictive on/off valve
//! controller and its PID force-loop baseline.

mod backstepping;
mod fault;
mod observer;
mod pid;
mod pid_spring;
mod predictive;
mod servo;
mod tuning;

pub use backstepping::{
    Backstepping, BacksteppingOutput, BacksteppingParams, Errors, FlowLimits, Measurement, Reference,
};
pub use fault::Fault;
pub use observer::ForceObserver;
pub use pid::{Pid, PidOutput, PidParams};
pub use pid_spring::{PidSpring, PidSpringOutput, PidSpringParams};
pub use predictive::{
    ChamberOutput, Horizon, PredictiveController, PredictiveOutput, PredictiveParams, SpringCommand, SpringMeasurement,
    SwitchEvent,
};
pub use servo::{ServoController, ServoOutput};
pub use tuning::{ClosedLoopResponse, Tuning, min_damping};
