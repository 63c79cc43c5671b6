//! The plant step a bench may use: fixed-step RK4 is stable for a linear mode `λ` while
//! `h*|λ| < 2.78` on the real axis (2.83 on the imaginary one). A bench whose step puts one of
//! its stiffest modes beyond [`RK4_BOUND`] is refused when it is built, naming the mode, so
//! that a bench that validates does not go non-finite in the middle of a run. The modes are
//! linearisations (each about the point where it is stiffest):
//! - a servovalve or proportional spool: its natural frequency `wn = 2*pi*f`;
//! - an on/off valve's opening: `1/tau`;
//! - the motor's force lag: `1/tau`;
//! - the end-stop contact: `max(sqrt(k/M), c/M)`;
//! - the friction through zero velocity: `(b + Fs/v_eps)/M` (Stribeck, regularised by
//!   `tanh`), or `(b + Fs/vL)/M` (the model (5)), or for LuGre its pre-sliding mode
//!   `max(sqrt(σ0/M), (σ1 + σ2)/M)`;
//! - LuGre's bristles in sliding: `dz/dt = v - σ0*|v|*z/g(v)` relaxes at `σ0*|v|/g(v)`, which
//!   grows with the speed; it is taken at the bench's top speed (below), with `g = min(Fc, Fs)`;
//! - the wall heat exchange of the smallest charge (dead volume at the atmosphere):
//!   `hA*(γ - 1)/(r*m)`;
//! - a tube's highest segment mode `2*c/dx` and its friction at the sound speed
//!   ([`Tube::modes`](crate::plant::tube::Tube::modes));
//! - a regulator's reservoir: `G*r*T/V` ([`Regulator::rate_per_s`](crate::plant::regulator::Regulator::rate_per_s)).
//!
//! The top speed is the fastest steady stroke the valves allow from the rest pressures: per
//! direction, the smaller of the filling chamber's and the exhausting chamber's volume flows
//! `q*r*T/(p*A)` at the valves' fully open flows ([`top_speed_m_s`]).
//!
//! A bench gives its step in seconds or as `plant_step_s = "auto"` ([`PlantStep`]): then
//! [`choose_step`] picks it from these modes each time the bench is built, so a study that
//! varies the mass, the friction or the valves' bandwidth keeps every sampled bench stable.

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::bench::{Bench, Geometry, PlantModel};
use crate::error::SimError;
use crate::plant::chamber::Thermal;
use crate::plant::friction::Friction;
use crate::plant::load::LoadKind;

/// The largest `h*|λ|` a bench may have: RK4's real-axis bound 2.785, less a small margin.
pub const RK4_BOUND: f64 = 2.7;

/// One stiff mode of a plant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Mode {
    /// What it is.
    pub name: &'static str,
    /// Its rate `|λ|` (1/s).
    pub rate_per_s: f64,
}

/// The stiffest linear modes of the bench's plant, stiffest first.
pub fn modes(b: &Bench, g: &Geometry) -> Vec<Mode> {
    let mut m = Vec::new();
    // the valves' own modes (on the controller-model plant: an ideal source's lag)
    m.extend(b.valves.unit().modes().into_iter().map(|v| Mode { name: v.name, rate_per_s: v.rate_per_s }));
    if b.plant_model == PlantModel::ControllerModel {
        if let LoadKind::Motor { time_constant_s, .. } = b.load {
            m.push(Mode { name: "motor force lag", rate_per_s: 1.0 / time_constant_s });
        }
        m.sort_by(|a, b| b.rate_per_s.total_cmp(&a.rate_per_s));
        return m;
    }
    let mass = b.cylinder.moving_mass_kg;
    if let LoadKind::Motor { time_constant_s, .. } = b.load {
        m.push(Mode { name: "motor force lag", rate_per_s: 1.0 / time_constant_s });
        let (k, c) = (b.cylinder.end_stop_stiffness_n_per_m, b.cylinder.end_stop_damping_n_s_per_m);
        m.push(Mode { name: "end-stop contact", rate_per_s: (k / mass).sqrt().max(c / mass) });
        let rate = b.friction.slope_at_zero_n_s_per_m() / mass;
        m.push(Mode { name: "friction through zero velocity", rate_per_s: rate });
        // an invalid law (a zero level, a NaN) is refused by its own check when the plant is
        // built, naming the field; its modes would only be infinite here
        if let (Friction::LuGre(f), Ok(())) = (b.friction, b.friction.check()) {
            let spring = (f.bristle_stiffness_n_per_m / mass).sqrt();
            m.push(Mode { name: "seal pre-sliding spring (LuGre)", rate_per_s: spring });
            let v = top_speed_m_s(b, g);
            m.push(Mode {
                name: "seal bristles sliding at the top speed (LuGre)",
                rate_per_s: f.bristle_stiffness_n_per_m * v / f.coulomb_n.min(f.static_n),
            });
        }
    }
    // an invalid tube is refused by its own check when the plant is built
    if let Ok(Some(tube)) = b.tube() {
        let t = b.supply.temperature_k.max(b.gas.wall_temperature_k);
        m.extend(tube.modes(t).into_iter().map(|(name, rate_per_s)| Mode { name, rate_per_s }));
    }
    // an invalid regulator is refused by its own check when the plant is built
    if let Some(Ok(r)) = b.supply.regulator.map(|r| r.build(b.gas.gas_constant_j_kg_k, b.supply.temperature_k)) {
        m.push(Mode { name: "supply reservoir behind its regulator", rate_per_s: r.rate_per_s() });
    }
    if let Thermal::Convective { heat_transfer_w_k } = b.thermal {
        let r = b.gas.gas_constant_j_kg_k;
        let v = g.dead_volume_p_m3.min(g.dead_volume_n_m3);
        let m_min = b.supply.atmosphere_pa * v / (r * b.gas.wall_temperature_k);
        m.push(Mode {
            name: "wall heat exchange of the smallest charge",
            rate_per_s: heat_transfer_w_k * (b.gas.heat_capacity_ratio - 1.0) / (r * m_min),
        });
    }
    m.sort_by(|a, b| b.rate_per_s.total_cmp(&a.rate_per_s));
    m
}

/// The top piston speed (m/s) the valves allow: per direction, the smaller of the filling
/// chamber's and the exhausting chamber's volume flow `q*r*T/(p*A)` at the valves' fully open
/// flows at the rest pressures, the larger of the two directions. Infinite for valves without
/// a flow limit; 0 if the valves cannot be built (the build reports that).
pub fn top_speed_m_s(b: &Bench, g: &Geometry) -> f64 {
    let s = b.supply();
    let Ok(valves) = b.valves.build(&s) else { return 0.0 };
    let p = b.initial_pressures();
    let [(fill_p, exhaust_p), (fill_n, exhaust_n)] = valves.max_flows(p, s.temperature_k);
    let rt = s.gas_constant_j_kg_k * s.temperature_k;
    let speed = |q: f64, p: f64, a: f64| q * rt / (p * a);
    let extend = speed(fill_p, p[0], g.area_p_m2).min(speed(exhaust_n, p[1], g.area_n_m2));
    let retract = speed(fill_n, p[1], g.area_n_m2).min(speed(exhaust_p, p[0], g.area_p_m2));
    extend.max(retract)
}

/// A bench's plant step: seconds, or `"auto"` for [`choose_step`]'s on each build.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlantStep {
    /// A fixed step (s); the controller period must be a whole number of them.
    Seconds(f64),
    /// The largest step inside RK4's stability for this bench's stiffest mode that divides
    /// the controller period ([`choose_step`]), chosen again whenever the bench changes.
    Auto,
}

impl Serialize for PlantStep {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            PlantStep::Seconds(h) => s.serialize_f64(*h),
            PlantStep::Auto => s.serialize_str("auto"),
        }
    }
}

impl<'de> Deserialize<'de> for PlantStep {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = PlantStep;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a plant step in seconds or \"auto\"")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<PlantStep, E> {
                Ok(PlantStep::Seconds(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<PlantStep, E> {
                Ok(PlantStep::Seconds(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<PlantStep, E> {
                Ok(PlantStep::Seconds(v as f64))
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<PlantStep, E> {
                if v == "auto" {
                    Ok(PlantStep::Auto)
                } else {
                    Err(E::invalid_value(serde::de::Unexpected::Str(v), &self))
                }
            }
        }
        d.deserialize_any(V)
    }
}

impl Bench {
    /// The plant step (s) this bench integrates with under its own controller: its
    /// `plant_step_s`, or for `"auto"` [`choose_step`]'s for its modes and controller period.
    pub fn plant_step(&self) -> Result<f64, SimError> {
        self.plant_step_for(self.controller.sample_period_s())
    }

    /// [`Bench::plant_step`] under a controller sampled every `period_s` (s) (a controller of
    /// the caller's own in place of the bench's).
    pub fn plant_step_for(&self, period_s: f64) -> Result<f64, SimError> {
        match self.plant_step_s {
            PlantStep::Seconds(h) => Ok(h),
            PlantStep::Auto => Ok(choose_step(self, &self.cylinder.geometry()?, period_s)),
        }
    }
}

/// Refuses a plant step `h` (s) beyond [`RK4_BOUND`] for any mode.
pub fn check(b: &Bench, g: &Geometry, h: f64) -> Result<(), SimError> {
    for mode in modes(b, g) {
        if !(h * mode.rate_per_s <= RK4_BOUND) {
            let bound = RK4_BOUND / mode.rate_per_s;
            return Err(SimError::Mismatch(format!(
                "plant_step_s = {h} s is beyond RK4's stability for the {} ({:.4e} 1/s): h*|λ| = {:.2} > {RK4_BOUND}; \
                 take plant_step_s <= {bound:.3e} s (a divisor of the controller period), or plant_step_s = \"auto\"",
                mode.name,
                mode.rate_per_s,
                h * mode.rate_per_s
            )));
        }
    }
    Ok(())
}

/// The largest step of `1e-3, 5e-4, 2.5e-4, 1e-4, 5e-5, 2.5e-5, 1e-5` s that divides
/// `period_s` and keeps every mode within [`RK4_BOUND`]; when none does (a mode faster than
/// 2.7e5 1/s, or a period none of them divides), `period_s/n` with the smallest whole `n`
/// that does.
pub fn choose_step(b: &Bench, g: &Geometry, period_s: f64) -> f64 {
    let worst = modes(b, g).first().map_or(0.0, |m| m.rate_per_s);
    for h in [1e-3, 5e-4, 2.5e-4, 1e-4, 5e-5, 2.5e-5, 1e-5] {
        let n = period_s / h;
        if h * worst <= RK4_BOUND && (n - n.round()).abs() < 1e-9 * n.max(1.0) {
            return h;
        }
    }
    // finite and at most MAX_SUBSTEPS for any valid bench; a larger n is refused by the loop
    let n = (period_s * worst / RK4_BOUND).ceil().clamp(1.0, 1e9);
    period_s / n
}
