//! The controller of a bench (`[controller] kind = ...`): each kind is a unit in a file of its
//! own that carries its spec (the bench-file fields and their defaults), its sample period,
//! its capabilities and how it is built on the bench's valves ([`ControllerUnit`]). Its model
//! of the actuator derives from the plant; `[controller.model]` lists only what the controller
//! believes differently.
//!
//! **Adding a controller kind** is its file (a spec implementing [`ControllerUnit`], and its
//! core controller if it is new) and one entry in the registration list (`controllers!`
//! below), which declares the file's module, the spec, its bench-file name and the built
//! controller types it makes. Nothing else names a kind: the loop, the scenario checks, the
//! design map, the trace loader and Python ask the unit (`docs/extending.md` walks through the
//! test-only `example` kind, which the suite compiles and runs).

mod table;

pub use table::TableSource;

use pneu_core::CylinderParams;
use pneu_core::control::{
    Backstepping, CommandKind, Controller, PidSpring, PredictiveController, Pva, ServoController, SingleValveController,
};
use pneu_core::spring::SpringParams;
use serde::{Deserialize, Serialize};

use crate::error::SimError;
use crate::plant::valves::{ValveSpec, Valves};

/// What references a controller follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ReferenceKind {
    /// A position profile (and a `Kpneu` reference where [`Capabilities::tracks_stiffness`]).
    Position,
    /// Spring commands `(K, xe)` of \[Zheng16\].
    Spring,
}

/// What a controller kind can do on a bench's valves: the scenario checks, the design map and
/// Python read these, never the kind's name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Capabilities {
    /// The references it follows.
    pub reference: ReferenceKind,
    /// It takes a real-time `(Kcl, Bcl)` tuning schedule (\[Abry16\] (36), (39)).
    pub tuning: bool,
    /// It tracks the pneumatic-stiffness reference `Kd` (\[Abry16\] (31)) on these valves.
    pub tracks_stiffness: bool,
}

/// One controller kind of a bench file: the spec of its `[controller]` table. Implemented once
/// per kind, in the kind's file.
pub trait ControllerUnit {
    /// The controller's sample period (s).
    fn sample_period_s(&self) -> f64;
    /// What it can do on `valves`.
    fn capabilities(&self, valves: &ValveSpec) -> Capabilities;
    /// What its model of the cylinder believes differently from the plant; `None` for a
    /// controller without a cylinder model (the spring controllers use the spring model).
    fn model_overrides(&self) -> Option<&ModelOverrides> {
        None
    }
    /// Its flow-table source, for controllers that invert a table (a relative CSV path is
    /// anchored at the bench file's folder through it).
    fn table_source_mut(&mut self) -> Option<&mut Option<TableSource>> {
        None
    }
    /// Removes the dry friction from what the controller compensates (D5 of the design map's
    /// linearisation, whose plant then has none either); nothing for a controller that
    /// compensates none.
    fn without_dry_friction(&mut self) {}
    /// Its own per-chamber flow limit (kg/s); infinite for controllers without one.
    fn max_flow_kg_s(&self) -> f64 {
        f64::INFINITY
    }
    /// Builds and validates the controller on the bench's valves; a controller that does not
    /// fit them is [`SimError::Mismatch`] naming both.
    fn build(&self, ctx: &Context<'_>) -> Result<Built, SimError>;
}

/// The registration list of controller kinds. Each entry is
/// `module::Spec as Variant = "bench-file name" => { BuiltVariant(Type), ... }`, with its doc
/// comment and an optional `#[cfg(...)]`: it declares the module (the kind's file), re-exports
/// the spec, and adds a [`ControllerSpec`] variant (serde tag `kind = "name"`) and one
/// [`Built`] variant per core controller type the kind builds. The first rules only put a
/// `cfg(all())` on entries without a `cfg`, so that the last one sees one shape.
macro_rules! controllers {
    (@acc [$($done:tt)*]) => { controllers!(@emit $($done)*); };
    (@acc [$($done:tt)*] $(#[doc = $d:literal])* #[cfg($c:meta)]
        $m:ident::$spec:ident as $variant:ident = $name:literal => $built:tt, $($rest:tt)*) => {
        controllers!(@acc [$($done)* {[$($d)*] ($c) $m $spec $variant $name $built}] $($rest)*);
    };
    (@acc [$($done:tt)*] $(#[doc = $d:literal])*
        $m:ident::$spec:ident as $variant:ident = $name:literal => $built:tt, $($rest:tt)*) => {
        controllers!(@acc [$($done)* {[$($d)*] (all()) $m $spec $variant $name $built}] $($rest)*);
    };
    (@emit $({[$($d:literal)*] ($c:meta) $m:ident $spec:ident $variant:ident $name:literal
        { $($bv:ident($bty:ty)),* $(,)? }})*) => {
        $(
            #[cfg($c)]
            mod $m;
            #[cfg($c)]
            pub use $m::$spec;
        )*

        /// The controller of a bench: one variant per registered kind.
        #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
        #[serde(tag = "kind")]
        pub enum ControllerSpec {
            $($(#[doc = $d])* #[cfg($c)] #[serde(rename = $name)] $variant($spec),)*
        }

        impl ControllerSpec {
            /// The name used in bench files.
            pub fn name(&self) -> &'static str {
                match self {
                    $(#[cfg($c)] ControllerSpec::$variant(_) => $name,)*
                }
            }

            /// The kind's unit.
            pub fn unit(&self) -> &dyn ControllerUnit {
                match self {
                    $(#[cfg($c)] ControllerSpec::$variant(s) => s,)*
                }
            }

            /// The kind's unit, to change.
            pub fn unit_mut(&mut self) -> &mut dyn ControllerUnit {
                match self {
                    $(#[cfg($c)] ControllerSpec::$variant(s) => s,)*
                }
            }

            /// Every registered kind with its defaults, in the list's order.
            // pushes, not `vec![]`: an entry's `cfg` applies to a statement, not to an element
            #[allow(clippy::vec_init_then_push)]
            pub fn defaults() -> Vec<ControllerSpec> {
                let mut v = Vec::new();
                $(#[cfg($c)] v.push(ControllerSpec::$variant(<$spec>::default()));)*
                v
            }

            /// Every registered kind's bench-file name, in the list's order.
            // pushes, not `vec![]`: an entry's `cfg` applies to a statement, not to an element
            #[allow(clippy::vec_init_then_push)]
            pub fn names() -> Vec<&'static str> {
                let mut v = Vec::new();
                $(#[cfg($c)] v.push($name);)*
                v
            }
        }

        /// A built, validated controller: one variant per core controller type (in f64, with
        /// owned tables) that a registered kind builds.
        #[derive(Debug, Clone)]
        pub enum Built {
            $($(#[cfg($c)] #[doc = concat!("Built by `", $name, "`.")] $bv($bty),)*)*
        }

        impl Built {
            /// Hands the concrete controller to `v`.
            pub fn accept<V: ControllerVisitor>(self, v: V) -> V::Output {
                match self {
                    $($(#[cfg($c)] Built::$bv(c) => v.visit(c),)*)*
                }
            }

            /// The command kind it produces.
            pub fn kind(&self) -> CommandKind {
                match self {
                    $($(#[cfg($c)] Built::$bv(_) => <$bty as Controller<f64>>::COMMAND,)*)*
                }
            }

            /// The term names of every built controller type, for reading a trace back.
            // pushes, not `vec![]`: an entry's `cfg` applies to a statement, not to an element
            #[allow(clippy::vec_init_then_push)]
            pub fn term_names() -> Vec<&'static [&'static str]> {
                let mut v: Vec<&'static [&'static str]> = Vec::new();
                $($(#[cfg($c)] v.push(<$bty as Controller<f64>>::TERM_NAMES);)*)*
                v
            }
        }
    };
    ($($body:tt)*) => { controllers!(@acc [] $($body)*); };
}

controllers! {
    /// \[Abry16\] backstepping (servovalves: with the table inverse; one 5/3 valve: the
    /// coupled inverse; ideal valves: flows).
    backstepping::BacksteppingSpec as Backstepping = "backstepping" => {
        Servo(ServoController<f64, Vec<f64>>),
        Law(Backstepping<f64>),
        SingleValve(SingleValveController<f64, Vec<f64>>),
    },
    /// Industrial PVA state feedback on servovalves.
    pva::PvaSpec as Pva = "pva" => { Pva(Pva<f64, Vec<f64>>) },
    /// \[Zheng16\] predictive switching of on/off valves.
    predictive::PredictiveSpec as Predictive = "predictive" => { Predictive(PredictiveController<f64>) },
    /// \[Zheng16\] PID spring on a proportional valve.
    pid_spring::PidSpringSpec as PidSpring = "pid_spring" => { PidSpring(PidSpring<f64>) },
    // --8<-- [start:entry]
    /// The worked example of `docs/extending.md`: a chamber-pressure hold on ideal flow
    /// sources (test builds only).
    #[cfg(test)]
    example::ExampleSpec as Example = "example" => { Example(example::ProportionalFlow) },
    // --8<-- [end:entry]
}

/// What building a controller needs from the bench.
pub struct Context<'a> {
    /// The controller's model of the cylinder, symmetric or single-rod, derived from the plant
    /// (before overrides).
    pub model: CylinderParams<f64>,
    /// The spring model of the cylinder (\[Zheng16\] (1)-(19)).
    pub spring: SpringParams<f64>,
    /// The plant's validated valves.
    pub valves: &'a Valves,
}

/// What the controller believes differently from the plant (each field `None`: as the plant).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelOverrides {
    /// Moving mass `M` (kg).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass_kg: Option<f64>,
    /// Viscous friction `b` (N·s/m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub viscous_n_s_per_m: Option<f64>,
    /// Dry friction level `Fs` (N) of (5).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dry_friction_n: Option<f64>,
    /// Velocity `vL` (m/s) of the dry-friction ramp (5).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction_velocity_m_s: Option<f64>,
    /// Polytropic index `k` of (1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub polytropic_index: Option<f64>,
}

impl ModelOverrides {
    /// `c` with these overrides applied.
    pub fn apply(&self, mut c: CylinderParams<f64>) -> CylinderParams<f64> {
        c.mass_kg = self.mass_kg.unwrap_or(c.mass_kg);
        c.viscous_n_s_per_m = self.viscous_n_s_per_m.unwrap_or(c.viscous_n_s_per_m);
        c.dry_friction_n = self.dry_friction_n.unwrap_or(c.dry_friction_n);
        c.friction_velocity_m_s = self.friction_velocity_m_s.unwrap_or(c.friction_velocity_m_s);
        c.polytropic_index = self.polytropic_index.unwrap_or(c.polytropic_index);
        c
    }
}

fn mismatch(controller: &str, wants: &str, valves: &Valves) -> SimError {
    SimError::Mismatch(format!(
        "controller {controller} needs {wants}, but the bench's valves are {} (they take {} commands)",
        valves.name(),
        valves.kind().name()
    ))
}

impl ControllerSpec {
    /// The controller's sample period (s).
    pub fn sample_period_s(&self) -> f64 {
        self.unit().sample_period_s()
    }

    /// What the controller can do on `valves`.
    pub fn capabilities(&self, valves: &ValveSpec) -> Capabilities {
        self.unit().capabilities(valves)
    }

    /// `true` for controllers that track the pneumatic-stiffness reference `Kd` on `valves`.
    pub fn tracks_stiffness(&self, valves: &ValveSpec) -> bool {
        self.capabilities(valves).tracks_stiffness
    }

    /// The controller's model of the cylinder, derived from the plant with the overrides
    /// applied (controllers with a cylinder model only).
    pub fn model(&self, ctx: &Context<'_>) -> Option<CylinderParams<f64>> {
        self.unit().model_overrides().map(|o| o.apply(ctx.model))
    }

    /// Builds the controller for the bench's valves.
    pub fn build(&self, ctx: &Context<'_>) -> Result<Built, SimError> {
        self.unit().build(ctx)
    }
}

/// Something done with a built controller of any type: [`Built::accept`] calls
/// [`ControllerVisitor::visit`] with the concrete controller, so that code generic over
/// [`Controller`] (the simulator's loop) needs no list of controllers of its own.
pub trait ControllerVisitor {
    /// What the visit returns.
    type Output;
    /// Does it with controller `c`.
    fn visit<C: Controller<f64> + Clone + 'static>(self, c: C) -> Self::Output;
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The registration list's names are serde's tags: each default spec writes its name and
    /// reads back as itself.
    #[test]
    fn every_registered_kind_round_trips_under_its_name() {
        let all = ControllerSpec::defaults();
        assert_eq!(all.len(), ControllerSpec::names().len());
        for (spec, name) in all.iter().zip(ControllerSpec::names()) {
            assert_eq!(spec.name(), name);
            let json = serde_json::to_value(spec).expect("serialises");
            assert_eq!(json["kind"], name);
            let back: ControllerSpec = serde_json::from_value(json).expect("reads back");
            assert_eq!(&back, spec);
            assert!(spec.sample_period_s() > 0.0, "{name}");
        }
    }

    /// Each spec's fields, beside its core parameter struct's (the one field list a bench
    /// file cannot take from core): every core field is a spec field with core's default,
    /// unless the bench derives it (`derived`) or the spec states it another way (`restated`,
    /// with the reason). A field added to core fails here until the spec has it too.
    fn mirrors(core: serde_json::Value, spec: serde_json::Value, derived: &[&str], restated: &[&str], added: &[&str]) {
        let (core, spec) = (core.as_object().expect("a struct"), spec.as_object().expect("a struct"));
        for (k, v) in core {
            if derived.contains(&k.as_str()) || restated.contains(&k.as_str()) {
                assert!(!spec.contains_key(k), "{k} is both derived and in the spec");
                continue;
            }
            // an absent optional spec field is core's None (null)
            let got = spec.get(k).cloned().unwrap_or(serde_json::Value::Null);
            assert_eq!(&got, v, "spec field {k}: default {got}, core's {v}");
        }
        for k in spec.keys() {
            assert!(core.contains_key(k) || added.contains(&k.as_str()), "spec field {k} is not core's");
        }
    }

    #[test]
    fn every_spec_mirrors_its_core_parameters() {
        use pneu_core::control::{BacksteppingParams, PidSpringParams, PredictiveParams, PvaParams};
        let json = |v: &dyn erased::Json| v.json();
        // Bcl: absent in a bench file means the (43) minimum at the given Kcl
        mirrors(
            json(&BacksteppingParams::<f64>::default()),
            json(&BacksteppingSpec::default()),
            &["cylinder"],
            &["bcl_n_s_per_m"],
            &["model", "table"],
        );
        // the PVA gains come from pole placement at the bandwidth unless given
        mirrors(
            json(&PvaParams::<f64>::default()),
            json(&PvaSpec::default()),
            &["cylinder"],
            &["kp_n_per_m_s", "kv_n_per_m", "ka_n_s_per_m"],
            &["bandwidth_rad_s", "model", "table"],
        );
        // spring, nozzle, area and delays come from the bench's cylinder and valves; the
        // horizon and thermal model are stated as the optional fixed_horizon_s and
        // heat_transfer_w_k
        mirrors(
            json(&PredictiveParams::<f64>::default()),
            json(&PredictiveSpec::default()),
            &["spring", "nozzle", "valve_area_m2", "open_delay_s", "close_delay_s", "opening_time_s"],
            &["horizon", "thermal"],
            &["fixed_horizon_s", "heat_transfer_w_k"],
        );
        // the voltage map comes from the bench's proportional valve
        mirrors(
            json(&PidSpringParams::<f64>::default()),
            json(&PidSpringSpec::default()),
            &["spring", "neutral_voltage_v", "half_span_v"],
            &[],
            &[],
        );
    }

    mod erased {
        /// A value as JSON, for the field comparison.
        pub trait Json {
            fn json(&self) -> serde_json::Value;
        }
        impl<T: serde::Serialize> Json for T {
            fn json(&self) -> serde_json::Value {
                serde_json::to_value(self).expect("serialises")
            }
        }
    }
}
