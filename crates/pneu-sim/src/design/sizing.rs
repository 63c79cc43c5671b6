//! Sizing from a specification: which catalogue cylinders and valves give a moving mass the
//! largest external force and the `Kcl` range asked for, and which limit binds (\[Abry16\]
//! Sec. VIII: force, flow, dynamics).
//!
//! For each cylinder bore and valve of the catalogue ([`CATALOGUE`], extensible by a file of
//! the same shape):
//! - **stroke**: the shortest standard stroke (at least the one asked for) whose half stroke
//!   holds 1.25 times the static deflection `Fmax/Kcl_lo` of the softest tuning;
//! - the bench: `pneu bench new` for that cylinder (through-rod, the \[Abry16\] law with its
//!   force-gain budget), with the valve given by its ISO 6358 data (S1) and the controller's
//!   flow limit set to the valve's choked flow;
//! - three margins, each `achieved/required - 1` (negative: not met):
//!   - **force**: the capacity (L1) in the weaker direction against `Fmax`;
//!   - **flow**: the largest external-force step (L5) the loop answers within the valves' force
//!     rate, at the worse end of the `Kcl` range, against the step asked for (default `Fmax`);
//!   - **dynamics**: the first unstable `Kcl` of the linearised loop against `Kcl_hi`, with dry
//!     friction at its small-signal slope: the reading a small disturbance at rest sees, and
//!     the one the nonlinear bench matched or exceeded on the design maps (the reading without
//!     dry friction flags a mode on the \[Abry16\] bench that grows by 0.03 % per sample and that
//!     any seal friction damps). Probe runs at both ends of the range (a quarter of `Fmax` as
//!     a step) must then not oscillate or diverge ([`crate::verdict`]), or the margin is
//!     negative.
//!
//! Candidates are ranked by their smallest margin; that margin's limit is the one that binds.
//!
//! **The longest tube** (with [`Spec::tube_bore_m`]): for each candidate that meets the
//! specification, the longest tube of that bore between each valve and its chamber
//! ([`crate::plant::tube`], segments `"auto"`, no fittings) that still keeps it
//! ([`longest_tube_m`]). The tube changes only the dynamics: the force capacity is static, and
//! the flow margin (L5) takes the valves' flow at the chamber, which the tube's pressure drop
//! lowers only at flows it does not limit (a stated limit). A tube keeps the dynamics when the
//! linearised loop (small-signal dry friction) is stable at `Kcl_lo`, their geometric mean and
//! `Kcl_hi`, and both probe runs neither oscillate nor diverge; a loop without a rest point to
//! linearise about does not keep it. The length is bisected between 0 and
//! [`TUBE_SEARCH_M`] to 2 cm or 5 %, whichever is larger, which takes that the longer the tube,
//! the worse the loop.
//!
//! (S1) A catalogue valve is a datasheet valve ([`crate::plant::valves::datasheet`]): its `C`,
//! `b` and exhaust ratio through the ISO 6358 law (core's `flow::Iso6358`), with the default
//! leak (1e-3 of `C`). The controller's flow limit is its choked flow from the supply,
//! `qm = C*ρ0*ps*sqrt(T0/Ts)`, the same law at `r = 0`. (Until issue 30 the valve became
//! nozzle-law orifices of the same choked flow, `Cf*A = C*ρ0*sqrt(T0)/Ψ*` with `Cr = b`: the
//! sizing and a bench built from the same datasheet then disagreed below choking.)

use serde::{Deserialize, Serialize};

use super::limits::static_limits;
use super::linear::{DryFriction, LinearOptions, Linearisation, linearise};
use super::probe::Probe;
use crate::bench::Bench;
use crate::bench::controller::ControllerSpec;
use crate::bench::new::{NewBench, ValveChoice};
use crate::error::SimError;
use crate::files::parse;
use crate::plant::tube::TubeSpec;
use crate::plant::valves::{ServovalveSpec, ValveDatasheet, ValveSpec};
use crate::verdict::Verdict;

/// The shipped catalogue (`catalogue/sizing.toml`).
pub const CATALOGUE: &str = include_str!("../../catalogue/sizing.toml");

/// The ISO 6358 reference air (`ρ0` in kg/m³, `T0` in K), from core's ISO 6358 law.
pub use pneu_core::flow::{ISO6358_DENSITY_KG_M3, ISO6358_TEMPERATURE_K};

/// A cylinder family of the catalogue.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CylinderEntry {
    /// The standard it follows (text).
    pub standard: String,
    /// Bore (m).
    pub bore_m: f64,
    /// Rod diameter (m), through both chambers.
    pub rod_m: f64,
    /// Standard strokes (m).
    pub strokes_m: Vec<f64>,
}

/// A valve of the catalogue, by ISO 6358.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ValveEntry {
    /// Name.
    pub name: String,
    /// Sonic conductance `C` (m³/(s·Pa)) from the supply to a port at full opening.
    pub sonic_conductance_m3_s_pa: f64,
    /// Critical pressure ratio `b`.
    pub critical_ratio: f64,
    /// Exhaust conductance over supply conductance.
    pub exhaust_ratio: f64,
    /// Spool natural frequency (Hz).
    pub natural_frequency_hz: f64,
    /// Spool damping ratio.
    pub damping_ratio: f64,
}

/// Cylinders and valves to choose from.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Catalogue {
    /// Cylinder families.
    #[serde(default)]
    pub cylinder: Vec<CylinderEntry>,
    /// Valves.
    #[serde(default)]
    pub valve: Vec<ValveEntry>,
}

impl Catalogue {
    /// The shipped catalogue.
    pub fn shipped() -> Result<Self, SimError> {
        parse(CATALOGUE, std::path::Path::new("<catalogue>/sizing.toml"))
    }

    /// Parses a catalogue file's text (`path` labels errors).
    pub fn from_toml(text: &str, path: &std::path::Path) -> Result<Self, SimError> {
        parse(text, path)
    }

    /// The shipped catalogue extended by the file at `path`, if given.
    pub fn shipped_and(path: Option<&std::path::Path>) -> Result<Self, SimError> {
        let cat = Self::shipped()?;
        Ok(match path {
            Some(p) => cat.extended(Self::from_toml(&crate::files::read_text(p)?, p)?),
            None => cat,
        })
    }

    /// This catalogue with `other`'s entries added.
    pub fn extended(mut self, other: Catalogue) -> Self {
        self.cylinder.extend(other.cylinder);
        self.valve.extend(other.valve);
        self
    }
}

/// What the actuator must do.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    /// Moving mass (kg): piston, rod and load.
    pub mass_kg: f64,
    /// Largest external force it must hold (N).
    pub max_force_n: f64,
    /// The external-force step it must answer without reaching the valves' flow limit (N);
    /// `None`: the largest force.
    pub force_step_n: Option<f64>,
    /// The `Kcl` range to tune over (N/m).
    pub kcl_n_per_m: (f64, f64),
    /// `Bcl` as a multiple of its (43) minimum (1: the minimum).
    pub bcl_factor: f64,
    /// Supply pressure (Pa absolute).
    pub supply_pa: f64,
    /// Shortest stroke (m); `None`: from the deflection at the softest tuning.
    pub stroke_m: Option<f64>,
    /// Inner diameter (m) of the tube between each valve and its chamber: each candidate that
    /// meets the specification is given the longest such tube that keeps it
    /// ([`longest_tube_m`]). `None`: valves at the cylinder, no tube searched.
    #[serde(default)]
    pub tube_bore_m: Option<f64>,
}

impl Spec {
    fn check(&self) -> Result<(), SimError> {
        let (lo, hi) = self.kcl_n_per_m;
        let ok = self.mass_kg > 0.0
            && self.max_force_n > 0.0
            && lo > self.mass_kg
            && hi >= lo
            && hi.is_finite()
            && self.bcl_factor >= 1.0
            && self.bcl_factor.is_finite()
            && self.supply_pa > 101_325.0
            && self.supply_pa.is_finite()
            && self.stroke_m.is_none_or(|s| s > 0.0 && s.is_finite())
            && self.force_step_n.is_none_or(|s| s > 0.0 && s.is_finite())
            && self.tube_bore_m.is_none_or(|d| d > 0.0 && d <= 0.1);
        if ok {
            Ok(())
        } else {
            Err(SimError::Mismatch(format!(
                "specification {self:?}: needs mass > 0, force > 0, M < Kcl_lo <= Kcl_hi, Bcl factor >= 1, supply above the atmosphere, a tube bore in (0, 0.1] m"
            )))
        }
    }
}

/// The limit a margin measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Limit {
    /// No standard stroke holds the deflection.
    Stroke,
    /// Force capacity (L1).
    Force,
    /// Force rate of the valves' flow (L5).
    Flow,
    /// Closed-loop stability at `Kcl_hi`.
    Dynamics,
}

/// One cylinder and valve, checked.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Candidate {
    /// Cylinder standard.
    pub standard: String,
    /// Bore (m).
    pub bore_m: f64,
    /// Rod (m).
    pub rod_m: f64,
    /// Stroke chosen (m); NaN if none fits.
    pub stroke_m: f64,
    /// Valve name.
    pub valve: String,
    /// The valve's ISO 6358 sonic conductance `C` (m³/(s·Pa)): its flow class.
    pub valve_sonic_conductance_m3_s_pa: f64,
    /// Force margin.
    pub force_margin: f64,
    /// Flow margin.
    pub flow_margin: f64,
    /// Dynamics margin.
    pub dynamics_margin: f64,
    /// The first unstable `Kcl` (N/m) of the linearised loop, if below 30 `Kcl_hi`.
    pub unstable_from_kcl_n_per_m: Option<f64>,
    /// Probe verdicts at `Kcl_lo` and `Kcl_hi`.
    pub verdicts: Vec<Verdict>,
    /// The smallest margin.
    pub margin: f64,
    /// Its limit.
    pub binding: Limit,
    /// Every margin is met.
    pub meets: bool,
    /// The longest tube (m) of the specification's bore that keeps it ([`longest_tube_m`]);
    /// [`TUBE_SEARCH_M`] means at least that. `None`: no bore asked, or the candidate does not
    /// meet the specification without a tube.
    pub longest_tube_m: Option<f64>,
}

/// The longest tube [`longest_tube_m`] searches (m).
pub const TUBE_SEARCH_M: f64 = 10.0;

/// Whether `b`'s loop keeps the specification's dynamics over its `Kcl` range (see the module
/// doc): linearised stable at `Kcl_lo`, `sqrt(Kcl_lo*Kcl_hi)` and `Kcl_hi`, and neither probe
/// oscillating nor diverging.
pub fn keeps_dynamics(spec: &Spec, b: &Bench, bcl: &dyn Fn(f64) -> f64) -> Result<bool, SimError> {
    let (klo, khi) = spec.kcl_n_per_m;
    let opt = LinearOptions { dry_friction: DryFriction::SmallSignal, ..LinearOptions::default() };
    let ks = [klo, (klo * khi).sqrt(), khi];
    match linearise(b, &ks.map(|k| (k, Some(bcl(k)))), &opt) {
        // no finite rest point: a loop with nothing to settle to does not keep the spec
        Err(SimError::Mismatch(_)) => return Ok(false),
        Err(e) => return Err(e),
        Ok(lin) if !lin.iter().all(Linearisation::stable) => return Ok(false),
        Ok(_) => {}
    }
    let probe = Probe::new(0.25 * spec.max_force_n, 3.5)?;
    for k in [klo, khi] {
        if matches!(probe.run(b, k, bcl(k))?.verdict, Verdict::LimitCycle | Verdict::Diverged) {
            return Ok(false);
        }
    }
    Ok(true)
}

/// The longest tube (m) of inner diameter `bore_m` between each valve and its chamber of `b`
/// that keeps `spec`'s dynamics ([`keeps_dynamics`]), bisected between 0 (the bench as it is,
/// which must keep it) and [`TUBE_SEARCH_M`] to 2 cm or 5 %.
pub fn longest_tube_m(spec: &Spec, b: &Bench, bore_m: f64, bcl: &dyn Fn(f64) -> f64) -> Result<f64, SimError> {
    let with = |length_m: f64| {
        let mut t = b.clone();
        t.tubes = Some(TubeSpec::new(length_m, bore_m));
        t.plant_step_s = crate::bench::stability::PlantStep::Auto;
        t
    };
    if keeps_dynamics(spec, &with(TUBE_SEARCH_M), bcl)? {
        return Ok(TUBE_SEARCH_M);
    }
    let (mut lo, mut hi) = (0.0, TUBE_SEARCH_M);
    while hi - lo > 0.02f64.max(0.05 * lo) {
        let mid = 0.5 * (lo + hi);
        if keeps_dynamics(spec, &with(mid), bcl)? { lo = mid } else { hi = mid }
    }
    Ok(lo)
}

/// The cylinder and valve as a bench: `pneu bench new` with the valve's data (S1).
pub fn candidate_bench(spec: &Spec, cyl: &CylinderEntry, stroke_m: f64, valve: &ValveEntry) -> Result<Bench, SimError> {
    let mut b = NewBench {
        bore_m: cyl.bore_m,
        rod_m: cyl.rod_m,
        stroke_m,
        mass_kg: spec.mass_kg,
        supply_pa: spec.supply_pa,
        valve: ValveChoice::Servovalves,
        through_rod: false,
        datasheet: None,
        tubes: None,
        regulator: None,
    }
    .bench()?;
    b.name = format!("size_{:.0}mm_{}", 1e3 * cyl.bore_m, valve.name.split_whitespace().nth(1).unwrap_or("valve"));
    // (S1) the valve as its datasheet: C and b through the ISO 6358 law
    let sheet = ValveDatasheet {
        sonic_conductance_m3_s_pa: Some(valve.sonic_conductance_m3_s_pa),
        critical_ratio: valve.critical_ratio,
        exhaust_ratio: valve.exhaust_ratio,
        ..ValveDatasheet::default()
    };
    let choked =
        sheet.choked_flow_kg_s(spec.supply_pa, b.supply.temperature_k).map_err(crate::error::within("valves"))?;
    b.valves = ValveSpec::Servovalves(ServovalveSpec {
        natural_frequency_hz: valve.natural_frequency_hz,
        damping_ratio: valve.damping_ratio,
        datasheet: Some(sheet),
        ..ServovalveSpec::default()
    });
    // the controller's flow limit: the valve's choked flow from the supply
    if let ControllerSpec::Backstepping(s) = &mut b.controller {
        s.max_flow_kg_s = choked;
        s.kcl_n_per_m = spec.kcl_n_per_m.0;
    }
    b.plant_step_s = crate::bench::stability::PlantStep::Auto;
    Ok(b)
}

/// The stroke for `spec` from `cyl`'s standard strokes.
fn stroke_for(spec: &Spec, cyl: &CylinderEntry) -> Option<f64> {
    let deflection = spec.max_force_n / spec.kcl_n_per_m.0;
    let need = spec.stroke_m.unwrap_or(0.0).max(2.0 * 1.25 * deflection);
    cyl.strokes_m.iter().copied().filter(|s| *s >= need).reduce(f64::min)
}

/// Checks one cylinder and valve against `spec`.
pub fn check_candidate(spec: &Spec, cyl: &CylinderEntry, valve: &ValveEntry) -> Result<Candidate, SimError> {
    let mut c = Candidate {
        standard: cyl.standard.clone(),
        bore_m: cyl.bore_m,
        rod_m: cyl.rod_m,
        stroke_m: f64::NAN,
        valve: valve.name.clone(),
        valve_sonic_conductance_m3_s_pa: valve.sonic_conductance_m3_s_pa,
        force_margin: f64::NAN,
        flow_margin: f64::NAN,
        dynamics_margin: f64::NAN,
        unstable_from_kcl_n_per_m: None,
        verdicts: Vec::new(),
        margin: -1.0,
        binding: Limit::Stroke,
        meets: false,
        longest_tube_m: None,
    };
    let Some(stroke) = stroke_for(spec, cyl) else { return Ok(c) };
    c.stroke_m = stroke;
    let b = candidate_bench(spec, cyl, stroke, valve)?;
    let lim = static_limits(&b, &[0.0])?;
    let (klo, khi) = spec.kcl_n_per_m;
    let bcl = |k: f64| spec.bcl_factor * lim.min_bcl_n_s_per_m(k);
    c.force_margin = lim.force_capacity_n[0].min(lim.force_capacity_n[1]) / spec.max_force_n - 1.0;
    let step = spec.force_step_n.unwrap_or(spec.max_force_n);
    c.flow_margin = lim.max_force_step_n(klo, bcl(klo)).min(lim.max_force_step_n(khi, bcl(khi))) / step - 1.0;
    // the first unstable Kcl on a log grid up to 30 Kcl_hi, then bisection to 1 %
    let grid: Vec<f64> = (0..=12).map(|i| klo * (30.0 * khi / klo).powf(f64::from(i) / 12.0)).collect();
    let opt = LinearOptions { dry_friction: DryFriction::SmallSignal, ..LinearOptions::default() };
    let lin = linearise(&b, &grid.iter().map(|&k| (k, Some(bcl(k)))).collect::<Vec<_>>(), &opt)?;
    c.unstable_from_kcl_n_per_m = match lin.iter().position(|l| !l.stable()) {
        None => None,
        Some(0) => Some(klo),
        Some(i) => {
            let (mut lo, mut hi) = (grid[i - 1], grid[i]);
            while hi / lo > 1.01 {
                let mid = (lo * hi).sqrt();
                if linearise(&b, &[(mid, Some(bcl(mid)))], &opt)?[0].stable() { lo = mid } else { hi = mid }
            }
            Some((lo * hi).sqrt())
        }
    };
    c.dynamics_margin = c.unstable_from_kcl_n_per_m.map_or(29.0, |k| k / khi - 1.0);
    let probe = Probe::new(0.25 * spec.max_force_n, 3.5)?;
    c.verdicts = vec![probe.run(&b, klo, bcl(klo))?.verdict, probe.run(&b, khi, bcl(khi))?.verdict];
    if c.verdicts.iter().any(|v| matches!(v, Verdict::LimitCycle | Verdict::Diverged)) {
        c.dynamics_margin = c.dynamics_margin.min(-0.01);
    }
    let margins = [(c.force_margin, Limit::Force), (c.flow_margin, Limit::Flow), (c.dynamics_margin, Limit::Dynamics)];
    let (m, l) = margins.iter().copied().fold((f64::INFINITY, Limit::Force), |a, x| if x.0 < a.0 { x } else { a });
    c.margin = m;
    c.binding = l;
    c.meets = m >= 0.0;
    if let (true, Some(bore)) = (c.meets, spec.tube_bore_m) {
        c.longest_tube_m = Some(longest_tube_m(spec, &b, bore, &bcl)?);
    }
    Ok(c)
}

/// Every cylinder and valve of `cat` checked against `spec`, best margin first.
pub fn size(spec: &Spec, cat: &Catalogue, threads: Option<usize>) -> Result<Vec<Candidate>, SimError> {
    spec.check()?;
    if cat.cylinder.is_empty() || cat.valve.is_empty() {
        return Err(SimError::Mismatch("the sizing catalogue needs at least one cylinder and one valve".into()));
    }
    let pairs: Vec<(&CylinderEntry, &ValveEntry)> =
        cat.cylinder.iter().flat_map(|c| cat.valve.iter().map(move |v| (c, v))).collect();
    let mut out: Vec<Candidate> = crate::sweep::sweep(&pairs, threads, |(c, v)| check_candidate(spec, c, v))
        .into_iter()
        .collect::<Result<_, _>>()?;
    out.sort_by(|a, b| b.margin.total_cmp(&a.margin));
    Ok(out)
}
