//! The valves of the plant, one kind a file: the servovalve pair ([`servo`]), the on/off
//! valve pair ([`onoff`]), the single 5/3 proportional valve ([`proportional`]) and the ideal
//! flow source ([`ideal`]). Each file holds the kind's bench-file spec, which implements
//! [`ValveUnit`] (build, command kind, modes, fit parameters, excitation pulse), and its
//! validated model, which implements [`ValveModel`] (flows, state rates, dead time, idle
//! command, supply, largest flows); its state is up to four numbers.
//!
//! **Adding a valve kind** is its file and one entry in the registration list (`valves!`
//! below), which declares the module, the spec, its bench-file name and the model. The plant,
//! the plant-step check, identification and linearisation ask the traits, never a name
//! (`docs/extending.md` walks through the test-only `example` kind).

use pneu_core::ParamError;
use pneu_core::control::{Command, CommandKind};
use pneu_core::flow::NozzleParams;
use serde::{Deserialize, Serialize};

pub mod datasheet;

pub use datasheet::{Iso6358Orifices, Iso6358Valve, ValveDatasheet};
pub use onoff::OnOffValveParams;
pub use servo::ServovalvePlantParams;

use crate::fit::FitParameter;

/// The air supply, the atmosphere and the gas, as every valve of a bench sees them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Supply {
    /// Supply pressure (Pa absolute).
    pub pressure_pa: f64,
    /// Atmospheric (exhaust) pressure (Pa absolute).
    pub atmosphere_pa: f64,
    /// Supply air temperature (K).
    pub temperature_k: f64,
    /// Specific gas constant `r` (J/(kg·K)).
    pub gas_constant_j_kg_k: f64,
    /// Ratio of specific heats `γ`.
    pub heat_capacity_ratio: f64,
}

impl Supply {
    /// The nozzle law (\[Zheng16\] (21)-(26)) of an orifice with discharge coefficient `cf`
    /// and critical ratio `cr` on this gas, upstream temperature the supply's.
    pub fn nozzle(&self, cf: f64, cr: f64) -> NozzleParams<f64> {
        NozzleParams {
            discharge_coefficient: cf,
            critical_ratio: cr,
            heat_capacity_ratio: self.heat_capacity_ratio,
            gas_constant_j_kg_k: self.gas_constant_j_kg_k,
            temperature_k: self.temperature_k,
        }
    }
}

/// Flows of one valve into one chamber.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ValveFlows {
    /// Net mass flow into the chamber (kg/s).
    pub net_kg_s: f64,
    /// Part drawn from the supply (kg/s, >= 0 unless the chamber is above supply).
    pub from_supply_kg_s: f64,
}

/// A linear mode of a valve (its spool, opening or lag), for the plant-step check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ValveMode {
    /// What it is.
    pub name: &'static str,
    /// Its rate `|λ|` (1/s).
    pub rate_per_s: f64,
}

/// A valve kind of a bench file: the spec of its `[valves]` table, implemented once per kind in
/// the kind's file.
pub trait ValveUnit {
    /// Validates the valves at the bench's supply.
    fn build(&self, supply: &Supply) -> Result<Valves, ParamError>;
    /// The command kind these valves take.
    fn kind(&self) -> CommandKind;
    /// The valves' own linear modes, for the plant-step check.
    fn modes(&self) -> Vec<ValveMode> {
        Vec::new()
    }
    /// The valve parameters of identification group `group` (`valve`, `leakage`,
    /// `switching`, `nozzle`) with their bounds, for a plant step `plant_step_s`; an error
    /// says why the group is not this kind's.
    fn fit_parameters(&self, group: &str, plant_step_s: f64) -> Result<Vec<FitParameter>, String>;
    /// The command values (as the valves take them) of a pulse that fills P and exhausts N
    /// at a fraction `u` of full opening (negative: the reverse), and of the closed or
    /// centred valves; `None` for valves an identification plan cannot excite.
    fn pulse(&self, u: f64) -> Option<(Vec<f64>, Vec<f64>)>;
    /// Removes what the linearisation leaves out (D6 of the design map: a spool's overlap).
    fn linearisable(&mut self) {}
    /// The datasheet the valves are given by, if any ([`datasheet`]).
    fn datasheet(&self) -> Option<&ValveDatasheet> {
        None
    }
}

/// A validated valve kind of the plant: one per chamber, or one that drives both. Its state
/// is up to four numbers `s` (spools, openings, lags), integrated with the plant's.
pub trait ValveModel {
    /// The command kind it takes.
    fn kind(&self) -> CommandKind;
    /// Dead time (s) between a command and the valve's response.
    fn dead_time_s(&self) -> f64 {
        0.0
    }
    /// The command that keeps the chambers closed (spools centred, valves closed, no flow).
    fn idle_command(&self) -> Command<f64>;
    /// The same valves on another supply pressure (Pa absolute), for a supply fault.
    fn with_supply(&self, pressure_pa: f64) -> Result<Valves, ParamError>;
    /// The largest steady flows (kg/s, both positive) each chamber's valve can pass at the
    /// chamber pressures `[pP, pN]` and gas temperature `t_k`: `[(fill P, exhaust P), (fill
    /// N, exhaust N)]`, fully open, leakage included; infinite for no limit.
    fn max_flows(&self, p_pa: [f64; 2], t_k: f64) -> [(f64, f64); 2];
    /// The supply pressure (Pa absolute) the valves were built for; `None` for valves that do
    /// not see one (flow sources).
    fn supply_pressure_pa(&self) -> Option<f64>;
    /// Flows into P and N at pressures `pp`, `pn` and temperatures `tp`, `tn` with the valve
    /// states `s` under the held command `cmd`, fed from a supply at `supply_pa` (Pa absolute:
    /// [`ValveModel::supply_pressure_pa`], or a regulator's reservoir,
    /// [`regulator`](crate::plant::regulator)).
    #[allow(clippy::too_many_arguments)]
    fn flows(
        &self,
        s: &[f64; 4],
        supply_pa: f64,
        pp: f64,
        tp: f64,
        pn: f64,
        tn: f64,
        cmd: &Command<f64>,
    ) -> (ValveFlows, ValveFlows);
    /// Rates of the valve states under `cmd` into `ds` (zero for a command of another kind,
    /// which the bench refuses when it is built).
    fn rates(&self, s: &[f64; 4], cmd: &Command<f64>, ds: &mut [f64; 4]);
}

/// The registration list of valve kinds. Each entry is
/// `module::Spec as Variant = "bench-file name" => module::Model as Variant`, with its doc comment and an
/// optional `#[cfg(...)]`: it declares the module (the kind's file), re-exports the spec and
/// the model, and adds a [`ValveSpec`] variant (serde tag `kind = "name"`) and a [`Valves`]
/// variant. The first rules only put a `cfg(all())` on entries without a `cfg`.
macro_rules! valves {
    (@acc [$($done:tt)*]) => { valves!(@emit $($done)*); };
    (@acc [$($done:tt)*] $(#[doc = $d:literal])* #[cfg($c:meta)]
        $m:ident::$spec:ident as $variant:ident = $name:literal => $mm:ident::$model:ident as $mv:ident, $($rest:tt)*) => {
        valves!(@acc [$($done)* {[$($d)*] ($c) $m $spec $variant $name $model $mv}] $($rest)*);
    };
    (@acc [$($done:tt)*] $(#[doc = $d:literal])*
        $m:ident::$spec:ident as $variant:ident = $name:literal => $mm:ident::$model:ident as $mv:ident, $($rest:tt)*) => {
        valves!(@acc [$($done)* {[$($d)*] (all()) $m $spec $variant $name $model $mv}] $($rest)*);
    };
    (@emit $({[$($d:literal)*] ($c:meta) $m:ident $spec:ident $variant:ident $name:literal $model:ident $mv:ident})*) => {
        $(
            #[cfg($c)]
            pub mod $m;
            #[cfg($c)]
            pub use $m::{$spec, $model};
        )*

        /// The valves of a bench, as its file describes them (`kind = "servovalves"`, ...).
        #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
        #[serde(tag = "kind")]
        pub enum ValveSpec {
            $($(#[doc = $d])* #[cfg($c)] #[serde(rename = $name)] $variant($spec),)*
        }

        impl ValveSpec {
            /// The name used in bench files.
            pub fn name(&self) -> &'static str {
                match self {
                    $(#[cfg($c)] ValveSpec::$variant(_) => $name,)*
                }
            }

            /// The kind's unit.
            pub fn unit(&self) -> &dyn ValveUnit {
                match self {
                    $(#[cfg($c)] ValveSpec::$variant(s) => s,)*
                }
            }

            /// The kind's unit, to change.
            pub fn unit_mut(&mut self) -> &mut dyn ValveUnit {
                match self {
                    $(#[cfg($c)] ValveSpec::$variant(s) => s,)*
                }
            }

            /// Every registered kind with its defaults, in the list's order.
            // pushes, not `vec![]`: an entry's `cfg` applies to a statement, not to an element
            #[allow(clippy::vec_init_then_push)]
            pub fn defaults() -> Vec<ValveSpec> {
                let mut v = Vec::new();
                $(#[cfg($c)] v.push(ValveSpec::$variant(<$spec>::default()));)*
                v
            }
        }

        /// Validated valves of a plant: one variant per registered kind.
        #[derive(Debug, Clone, Copy, PartialEq)]
        pub enum Valves {
            $($(#[doc = $d])* #[cfg($c)] $mv($model),)*
        }

        impl Valves {
            /// The name used in bench files (as [`ValveSpec::name`]).
            pub fn name(&self) -> &'static str {
                match self {
                    $(#[cfg($c)] Valves::$mv(_) => $name,)*
                }
            }

            /// The kind's model.
            #[inline]
            pub fn model(&self) -> &dyn ValveModel {
                match self {
                    $(#[cfg($c)] Valves::$mv(v) => v,)*
                }
            }

            /// Flows into P and N ([`ValveModel::flows`]), dispatched without a virtual call:
            /// the plant's derivative calls it at every RK4 stage.
            #[allow(clippy::too_many_arguments)]
            #[inline]
            pub fn flows(
                &self,
                s: &[f64; 4],
                supply_pa: f64,
                pp: f64,
                tp: f64,
                pn: f64,
                tn: f64,
                cmd: &Command<f64>,
            ) -> (ValveFlows, ValveFlows) {
                match self {
                    $(#[cfg($c)] Valves::$mv(v) => ValveModel::flows(v, s, supply_pa, pp, tp, pn, tn, cmd),)*
                }
            }

            /// Rates of the valve states ([`ValveModel::rates`]), dispatched without a virtual
            /// call.
            #[inline]
            pub fn rates(&self, s: &[f64; 4], cmd: &Command<f64>, ds: &mut [f64; 4]) {
                match self {
                    $(#[cfg($c)] Valves::$mv(v) => ValveModel::rates(v, s, cmd, ds),)*
                }
            }
        }
    };
    ($($body:tt)*) => { valves!(@acc [] $($body)*); };
}

valves! {
    /// One proportional servovalve per chamber (\[Abry16\]).
    servo::ServovalveSpec as Servovalves = "servovalves" => servo::Servovalve as Servo,
    /// One three-position on/off valve per chamber (\[Zheng16\]).
    onoff::OnOffSpec as OnOff = "on_off" => onoff::OnOffValve as OnOff,
    /// One 5/3 proportional valve driving both chambers in opposition (\[Zheng16\] PID
    /// baseline): spool `x` feeds P with `x` and N with `-x`.
    proportional::ProportionalSpec as Proportional = "proportional" => proportional::ProportionalValve as Proportional,
    /// Ideal flow sources: the commanded mass flows, exactly (sanity benches), or through a
    /// first-order lag.
    ideal::IdealSpec as Ideal = "ideal" => ideal::IdealSource as Ideal,
    // --8<-- [start:entry]
    /// The worked example of `docs/extending.md`: flow sources limited to a largest flow
    /// (test builds only).
    #[cfg(test)]
    example::LimitedSpec as Limited = "example" => example::LimitedSource as Limited,
    // --8<-- [end:entry]
}

impl ValveSpec {
    /// Validates the valves at the bench's supply.
    pub fn build(&self, supply: &Supply) -> Result<Valves, ParamError> {
        self.unit().build(supply)
    }

    /// The command kind these valves take.
    pub fn kind(&self) -> CommandKind {
        self.unit().kind()
    }
}

impl Valves {
    /// The command kind these valves take.
    pub fn kind(&self) -> CommandKind {
        self.model().kind()
    }

    /// Dead time (s) between a command and the valve's response (the on/off valve's delay).
    pub fn dead_time_s(&self) -> f64 {
        self.model().dead_time_s()
    }

    /// The command that keeps the chambers closed: servo spools and the proportional valve
    /// centred, on/off valves closed, zero ideal flows.
    pub fn idle_command(&self) -> Command<f64> {
        self.model().idle_command()
    }

    /// The same valves on another supply pressure (Pa absolute), for a supply fault.
    pub fn with_supply(&self, pressure_pa: f64) -> Result<Self, ParamError> {
        self.model().with_supply(pressure_pa)
    }

    /// The supply pressure (Pa absolute) the valves were built for; `None` for flow sources
    /// ([`ValveModel::supply_pressure_pa`]).
    pub fn supply_pressure_pa(&self) -> Option<f64> {
        self.model().supply_pressure_pa()
    }

    /// The largest steady flows (kg/s, both positive) each chamber's valve can pass at the
    /// chamber pressures `[pP, pN]` and gas temperature `t_k` ([`ValveModel::max_flows`]).
    pub fn max_flows(&self, p_pa: [f64; 2], t_k: f64) -> [(f64, f64); 2] {
        self.model().max_flows(p_pa, t_k)
    }
}

/// A fixed dead time on the command stream: a ring of `n` past commands, sized once.
#[derive(Debug, Clone)]
pub struct CommandDelay {
    ring: Vec<Command<f64>>,
    next: usize,
}

impl CommandDelay {
    /// A delay of `dead_time_s` rounded to whole periods of `period_s`, filled with `idle`.
    pub fn new(dead_time_s: f64, period_s: f64, idle: Command<f64>) -> Self {
        let n = (dead_time_s / period_s).round().max(0.0) as usize;
        CommandDelay { ring: vec![idle; n], next: 0 }
    }

    /// The commands waiting, oldest (the next to reach the valves) first.
    pub fn pending(&self) -> impl Iterator<Item = &Command<f64>> {
        let (a, b) = self.ring.split_at(self.next.min(self.ring.len()));
        b.iter().chain(a)
    }

    /// Replaces the waiting commands, oldest first (as [`CommandDelay::pending`] lists them).
    pub fn set_pending(&mut self, cmds: impl IntoIterator<Item = Command<f64>>) {
        self.next = 0;
        for (slot, c) in self.ring.iter_mut().zip(cmds) {
            *slot = c;
        }
    }

    /// Pushes this period's command and returns the one that reaches the valves now.
    #[inline]
    pub fn push(&mut self, cmd: Command<f64>) -> Command<f64> {
        match self.ring.get_mut(self.next) {
            None => cmd,
            Some(slot) => {
                let out = std::mem::replace(slot, cmd);
                self.next = (self.next + 1) % self.ring.len();
                out
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn delay_returns_commands_n_periods_late() {
        let idle = Command::Proportional { voltage_v: 5.0 };
        let mut d = CommandDelay::new(5e-3, 1e-3, idle);
        let out: Vec<Command<f64>> = (0..8).map(|k| d.push(Command::Proportional { voltage_v: k as f64 })).collect();
        assert_eq!(out[4], idle);
        assert_eq!(out[5], Command::Proportional { voltage_v: 0.0 });
        assert_eq!(out[7], Command::Proportional { voltage_v: 2.0 });
        let mut none = CommandDelay::new(0.0, 1e-3, idle);
        assert_eq!(none.push(Command::Proportional { voltage_v: 1.0 }), Command::Proportional { voltage_v: 1.0 });
    }
}
