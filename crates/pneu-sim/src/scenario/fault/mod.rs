//! Fault injection as data: what goes wrong ([`FaultKind`]), from when to when
//! ([`FaultEvent`]). Each kind is a file of its own with a [`FaultAction`]: its validation
//! against the bench and where it acts while active (the motor command, the plant, the
//! measurement, the valve command).
//!
//! **Adding a fault kind** is its file and one entry in the registration list (`faults!`
//! below); the loop and the scenario check ask the action, never the kind
//! (`docs/extending.md` walks through the test-only `pressure_drift` kind).

use pneu_core::control::{Command, Measurement};
use serde::{Deserialize, Serialize};

/// A sensor signal a fault can corrupt.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SensorSignal {
    /// Position.
    Position,
    /// Velocity.
    Velocity,
    /// Chamber P (a) pressure.
    PressureP,
    /// Chamber N (b) pressure.
    PressureN,
}

/// A chamber.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Chamber {
    /// P (a).
    P,
    /// N (b).
    N,
}

/// The faults that are active at one sample, as the plant sees them: a new supply pressure
/// and a leak from P to the atmosphere (the plant is rebuilt when they change).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlantFaults {
    /// Supply pressure (Pa absolute), if a fault sets it.
    pub supply_pa: Option<f64>,
    /// Leak area from P to the atmosphere (m²), if a fault opens one.
    pub leak_m2: Option<f64>,
}

/// A fault kind of a scenario file, implemented once per kind in the kind's file: how it is
/// validated against the bench, and where it acts while active (each hook does nothing by
/// default).
pub trait FaultAction {
    /// Checks the fault's values against `bench` (before the run); an error says why.
    fn check(&self, bench: &crate::bench::Bench) -> Result<(), String>;
    /// The motor force command (N) while the fault is active.
    fn motor(&self, command_n: f64) -> f64 {
        command_n
    }
    /// The plant faults while active.
    fn plant(&self, _faults: &mut PlantFaults) {}
    /// The measurement the controller gets while active.
    fn sensors(&self, _m: &mut Measurement<f64>) {}
    /// The command the valves get while active.
    fn valves(&self, _cmd: &mut Command<f64>) {}
}

/// The registration list of fault kinds: `module::Kind as Variant = "scenario-file name"`,
/// with its doc comment and an optional `#[cfg(...)]`. It declares the module (the kind's
/// file), re-exports the kind and adds a [`FaultKind`] variant (`kind = { name = {...} }` in a
/// scenario file). The first rules only put a `cfg(all())` on entries without a `cfg`.
macro_rules! faults {
    (@acc [$($done:tt)*]) => { faults!(@emit $($done)*); };
    (@acc [$($done:tt)*] $(#[doc = $d:literal])* #[cfg($c:meta)]
        $m:ident::$kind:ident as $variant:ident = $name:literal, $($rest:tt)*) => {
        faults!(@acc [$($done)* {[$($d)*] ($c) $m $kind $variant $name}] $($rest)*);
    };
    (@acc [$($done:tt)*] $(#[doc = $d:literal])*
        $m:ident::$kind:ident as $variant:ident = $name:literal, $($rest:tt)*) => {
        faults!(@acc [$($done)* {[$($d)*] (all()) $m $kind $variant $name}] $($rest)*);
    };
    (@emit $({[$($d:literal)*] ($c:meta) $m:ident $kind:ident $variant:ident $name:literal})*) => {
        $(
            #[cfg($c)]
            mod $m;
            #[cfg($c)]
            pub use $m::$kind;
        )*

        /// What goes wrong: one variant per registered fault kind.
        #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
        pub enum FaultKind {
            $($(#[doc = $d])* #[cfg($c)] #[serde(rename = $name)] $variant($kind),)*
        }

        impl FaultKind {
            /// The name used in scenario files.
            pub fn name(&self) -> &'static str {
                match self {
                    $(#[cfg($c)] FaultKind::$variant(_) => $name,)*
                }
            }

            /// The kind's action.
            pub fn action(&self) -> &dyn FaultAction {
                match self {
                    $(#[cfg($c)] FaultKind::$variant(f) => f,)*
                }
            }
        }
    };
    ($($body:tt)*) => { faults!(@acc [] $($body)*); };
}

faults! {
    /// The sensor reads NaN (a dropout).
    sensor_nan::SensorNan as SensorNan = "sensor_nan",
    /// A servovalve ignores its command and stays at a voltage.
    valve_stuck::ValveStuck as ValveStuck = "valve_stuck",
    /// The supply pressure changes.
    supply_pressure::SupplyPressure as SupplyPressure = "supply_pressure",
    /// The motor is commanded to a force, overriding the scenario.
    motor_force::MotorForce as MotorForce = "motor_force",
    /// Chamber P leaks to the atmosphere.
    leak::Leak as Leak = "leak",
    // --8<-- [start:entry]
    /// The worked example of `docs/extending.md`: a chamber pressure sensor reads with an
    /// offset (test builds only).
    #[cfg(test)]
    example::PressureDrift as PressureDrift = "pressure_drift",
    // --8<-- [end:entry]
}

/// A fault active over `[start_s, end_s)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FaultEvent {
    /// Start (s).
    pub start_s: f64,
    /// End (s).
    pub end_s: f64,
    /// What goes wrong.
    pub kind: FaultKind,
}

impl FaultEvent {
    /// `true` while active at `t_s`.
    pub fn active(&self, t_s: f64) -> bool {
        t_s >= self.start_s && t_s < self.end_s
    }
}
