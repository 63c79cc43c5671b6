//! What `pneu bench check` prints: a bench validated and what follows from it (areas,
//! volumes, force capacity at its supply, the reachable `Kpneu` range at mid-stroke and at
//! the stroke ends, the controller's derived model).

use serde::Serialize;

use crate::bench::{Bench, Geometry};
use crate::error::SimError;

/// The reachable stiffness at one position.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct KpneuAt {
    /// Position (m).
    pub position_m: f64,
    /// Lowest `Kpneu` (both chambers at the atmosphere) (N/m).
    pub min_n_per_m: f64,
    /// Highest `Kpneu` (both chambers at the supply) (N/m).
    pub max_n_per_m: f64,
}

/// A datasheet valve's flow as the bench derives it (I1)-(I4).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DatasheetFlow {
    /// The rating's field name (`sonic_conductance_m3_s_pa`, `cv`, `kv`, `nominal_flow_l_min`).
    pub rating: &'static str,
    /// Its value, in the rating's units.
    pub rating_value: f64,
    /// Sonic conductance `C` supply to port (m³/(s·Pa)).
    pub sonic_conductance_m3_s_pa: f64,
    /// Critical ratio `b`.
    pub critical_ratio: f64,
    /// Choked flow from the supply at full opening, `C*ρ0*ps*sqrt(T0/Ts)` (kg/s).
    pub choked_flow_kg_s: f64,
}

/// A bench's tubes as the plant builds them ([`crate::plant::tube`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TubeSummary {
    /// Length of each tube (m).
    pub length_m: f64,
    /// Inner diameter (m).
    pub inner_diameter_m: f64,
    /// Segments of each line (1: lumped).
    pub segments: usize,
    /// Volume of each tube (m³).
    pub volume_m3: f64,
    /// Transport delay `L/c` (s) at the supply temperature.
    pub transport_delay_s: f64,
    /// First quarter-wave frequency `c/(4L)` of a line closed at its far end (Hz).
    pub quarter_wave_hz: f64,
}

/// A bench's supply regulator as the plant builds it ([`crate::plant::regulator`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RegulatorSummary {
    /// Set pressure (Pa absolute): the bench's `supply.pressure_pa`.
    pub set_pressure_pa: f64,
    /// Droop at the rated flow (Pa).
    pub droop_pa: f64,
    /// Rated flow (l/min ANR).
    pub rated_flow_l_min: f64,
    /// Reservoir volume (m³).
    pub reservoir_volume_m3: f64,
    /// The reservoir's time constant `V/(G*r*T)` (s).
    pub time_constant_s: f64,
    /// The steady supply pressure (Pa) with every valve fully open to the supply into chambers
    /// at the atmosphere: the valves' largest draw. Choked, the draw is proportional to the
    /// supply, `q(p) = q(p_set)*p/p_set`, so `p = p_set/(1 + q(p_set)/(G*p_set))`.
    pub pressure_at_full_draw_pa: f64,
}

/// A validated bench's derived quantities (SI).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Bench name.
    pub name: String,
    /// Areas, stroke, dead volumes and lengths.
    pub geometry: Geometry,
    /// Chamber volumes `[P, N]` at mid-stroke (m³).
    pub volumes_mid_m3: [f64; 2],
    /// Force capacity toward `+y` (resisting a positive external force) (N).
    pub force_capacity_plus_n: f64,
    /// Force capacity toward `-y` (N).
    pub force_capacity_minus_n: f64,
    /// Polytropic index used for `Kpneu` (from the thermal law or the controller's model).
    pub polytropic_index: f64,
    /// `Kpneu` range at `-stroke/2 + 5 %`, mid-stroke and `+stroke/2 - 5 %`.
    pub kpneu: [KpneuAt; 3],
    /// The default `Kpneu` reference of a scenario without one (N/m), at mid-stroke.
    pub natural_kpneu_n_per_m: f64,
    /// Whether that default follows the reference position, and its value (N/m) at the two
    /// ends the `kpneu` ranges are given at (`None`: a constant).
    pub default_kpneu_at_ends_n_per_m: Option<[f64; 2]>,
    /// Valves and the command kind they take.
    pub valves: String,
    /// For valves given by their datasheet: the sonic conductance `C` its rating gives
    /// (m³/(s·Pa)), its `b`, and the choked flow (kg/s) from the supply at full opening.
    pub valve_datasheet: Option<DatasheetFlow>,
    /// The tube from each valve port to its chamber, if any.
    pub tubes: Option<TubeSummary>,
    /// The supply's regulator and reservoir, if any.
    pub regulator: Option<RegulatorSummary>,
    /// Controller and the command kind it produces.
    pub controller: String,
    /// What the controller can do on these valves.
    pub capabilities: crate::bench::controller::Capabilities,
    /// The controller's model of the cylinder (position controllers).
    pub controller_model: Option<pneu_core::CylinderParams<f64>>,
    /// The plant's stiffest mode, against which the plant step is checked.
    pub stiffest_mode: Option<crate::bench::stability::Mode>,
    /// The plant step (s), as given or as `"auto"` chose it.
    pub plant_step_s: f64,
    /// `true` when the bench asks for `plant_step_s = "auto"`.
    pub plant_step_auto: bool,
}

impl Bench {
    /// Validates the bench (it must build) and derives its summary.
    pub fn summary(&self) -> Result<Summary, SimError> {
        let inst = self.instantiate()?;
        let g = inst.geometry;
        let model = self.controller_model()?;
        let k = model.map_or(self.polytropic_index(), |m| m.polytropic_index);
        let (ps, pa) = (self.supply.pressure_pa, self.supply.atmosphere_pa);
        let (up, down) = g.force_capacity_n(ps, pa);
        let at = |y: f64| {
            let (lo, hi) = g.kpneu_range_n_per_m(y, ps, pa, k);
            KpneuAt { position_m: y, min_n_per_m: lo, max_n_per_m: hi }
        };
        let h = 0.95 * g.half_stroke_m;
        let (vp, vn) = g.volumes(0.0);
        Ok(Summary {
            name: self.name.clone(),
            geometry: g,
            volumes_mid_m3: [vp, vn],
            force_capacity_plus_n: up,
            force_capacity_minus_n: down,
            polytropic_index: k,
            kpneu: [at(-h), at(0.0), at(h)],
            natural_kpneu_n_per_m: self.natural_stiffness(&g),
            default_kpneu_at_ends_n_per_m: (!self.default_kpneu.is_mid_stroke())
                .then(|| [-h, h].map(|y| self.default_stiffness_at(&g, y, 0.0).0)),
            valves: format!("{} ({} commands)", self.valves.name(), self.valves.kind().name()),
            valve_datasheet: match self.valves.unit().datasheet() {
                None => None,
                Some(d) => {
                    let valves = crate::error::within("valves");
                    let (rating, rating_value) = d.rating();
                    Some(DatasheetFlow {
                        rating,
                        rating_value,
                        sonic_conductance_m3_s_pa: d.sonic_conductance_m3_s_pa().map_err(&valves)?,
                        critical_ratio: d.critical_ratio,
                        choked_flow_kg_s: d.choked_flow_kg_s(ps, self.supply.temperature_k).map_err(&valves)?,
                    })
                }
            },
            tubes: self.tube()?.zip(self.tubes).map(|(t, spec)| {
                let delay = t.transport_delay_s(self.supply.temperature_k);
                TubeSummary {
                    length_m: spec.length_m,
                    inner_diameter_m: spec.inner_diameter_m,
                    segments: t.segments(),
                    volume_m3: t.volume_m3(),
                    transport_delay_s: delay,
                    quarter_wave_hz: 0.25 / delay,
                }
            }),
            regulator: match (self.supply.regulator, &inst.plant) {
                (Some(spec), crate::bench::BuiltPlant::Realistic(p)) => p.regulator().map(|r| (spec, *r, p.valves())),
                (Some(spec), crate::bench::BuiltPlant::Tubed(p)) => {
                    p.plant().regulator().map(|r| (spec, *r, p.plant().valves()))
                }
                _ => None,
            }
            .map(|(spec, r, valves)| {
                let [(qp, _), (qn, _)] = valves.max_flows([pa, pa], self.supply.temperature_k);
                let draw = qp + qn;
                RegulatorSummary {
                    set_pressure_pa: ps,
                    droop_pa: spec.droop_pa,
                    rated_flow_l_min: spec.rated_flow_l_min,
                    reservoir_volume_m3: spec.reservoir_volume_m3,
                    time_constant_s: 1.0 / r.rate_per_s(),
                    pressure_at_full_draw_pa: if draw.is_finite() {
                        ps / (1.0 + r.sag_pa(draw) / ps)
                    } else {
                        f64::NAN
                    },
                }
            }),
            controller: format!("{} ({} commands)", self.controller.name(), inst.controller.kind().name()),
            capabilities: self.controller.capabilities(&self.valves),
            controller_model: model,
            stiffest_mode: crate::bench::stability::modes(self, &g).first().copied(),
            plant_step_s: self.plant_step()?,
            plant_step_auto: self.plant_step_s == crate::bench::stability::PlantStep::Auto,
        })
    }
}

impl Summary {
    /// The summary as lines of text.
    pub fn render(&self) -> String {
        let g = &self.geometry;
        let mut s = format!("{}: valid bench\n", if self.name.is_empty() { "bench" } else { &self.name });
        s += &format!("  areas P / N            {:.6e} / {:.6e} m²\n", g.area_p_m2, g.area_n_m2);
        s += &format!("  stroke                 {:.6} m (y in ±{:.6} m)\n", 2.0 * g.half_stroke_m, g.half_stroke_m);
        s += &format!("  dead volumes P / N     {:.4e} / {:.4e} m³\n", g.dead_volume_p_m3, g.dead_volume_n_m3);
        s += &format!("  volumes at mid-stroke  {:.4e} / {:.4e} m³\n", self.volumes_mid_m3[0], self.volumes_mid_m3[1]);
        s += &format!(
            "  force capacity         +{:.1} N (P side) / -{:.1} N (N side)\n",
            self.force_capacity_plus_n, self.force_capacity_minus_n
        );
        for k in &self.kpneu {
            s += &format!(
                "  Kpneu at y = {:+.4} m  {:.4e} .. {:.4e} N/m (k = {})\n",
                k.position_m, k.min_n_per_m, k.max_n_per_m, self.polytropic_index
            );
        }
        match self.default_kpneu_at_ends_n_per_m {
            None => s += &format!("  default Kpneu ref      {:.4e} N/m\n", self.natural_kpneu_n_per_m),
            Some([lo, hi]) => {
                s += &format!(
                    "  default Kpneu ref      follows the position: {:.4e} N/m at mid-stroke, {:.4e} / {:.4e} at the ends above\n",
                    self.natural_kpneu_n_per_m, lo, hi
                )
            }
        }
        s += &format!("  valves                 {}\n", self.valves);
        if let Some(d) = &self.valve_datasheet {
            s += &format!(
                "  valve datasheet        {} = {}: C = {:.4e} m³/(s·Pa), b = {}, {:.2} g/s choked from the supply (ISO 6358)\n",
                d.rating,
                d.rating_value,
                d.sonic_conductance_m3_s_pa,
                d.critical_ratio,
                1e3 * d.choked_flow_kg_s
            );
        }
        if let Some(t) = &self.tubes {
            s += &format!(
                "  tubes                  {} m of {} mm bore each side, {} segment{}: {:.3e} m³, L/c = {:.2} ms, quarter wave {:.1} Hz\n",
                t.length_m,
                1e3 * t.inner_diameter_m,
                t.segments,
                if t.segments == 1 { " (lumped)" } else { "s" },
                t.volume_m3,
                1e3 * t.transport_delay_s,
                t.quarter_wave_hz
            );
        }
        if let Some(r) = &self.regulator {
            s += &format!(
                "  supply regulator       set {:.4e} Pa, droop {} Pa at {} l/min ANR, reservoir {:.3e} m³: time constant {:.2} ms, {:.4e} Pa at the valves' full draw\n",
                r.set_pressure_pa,
                r.droop_pa,
                r.rated_flow_l_min,
                r.reservoir_volume_m3,
                1e3 * r.time_constant_s,
                r.pressure_at_full_draw_pa
            );
        }
        s += &format!("  controller             {}\n", self.controller);
        if let Some(m) = self.stiffest_mode {
            s += &format!(
                "  plant step             {} s ({}{}: {:.3e} 1/s, h*|λ| = {:.2})\n",
                self.plant_step_s,
                if self.plant_step_auto { "auto, for the " } else { "" },
                m.name,
                m.rate_per_s,
                self.plant_step_s * m.rate_per_s
            );
        }
        s
    }
}
