//! The default tuning of a new bench, from its own design map: what `pneu bench new` writes
//! for a servovalve bench instead of another bench's constants.
//!
//! The rule, in order:
//! 1. **`Kpneu` reference.** The mid-stroke constant ([`crate::bench::kpneu`]) if (14)
//!    reaches it at every position within 95 % of the half stroke; otherwise a reference
//!    that follows the position, reachable everywhere by construction.
//! 2. **The map.** [`super::map`] at `Bcl` = its (43) minimum, over a `Kcl` grid scaled to the
//!    mass: `Kcl = M (2π f)²` for 25 closed-loop frequencies `f` log-spaced over
//!    [`GRID_HZ`] (3e4 to 8e6 N/m on the 125 kg \[Abry16\] bench is 2.5 to 40 Hz), and no
//!    lower than the `Kcl` whose probe deflection is a quarter of the half stroke. The probe
//!    force is a quarter of the smaller force capacity, at most 200 N, so that a small
//!    cylinder is probed inside its force range. When the whole grid holds, it grows upward
//!    by its own span until a boundary shows (twice at most).
//! 3. **The boundary** is the lowest of the three first-unstable `Kcl` the map finds: the
//!    linear one without dry friction, the linear one with its small-signal slope, and the
//!    simulated one. The lowest, because each reading misses something the others see.
//! 4. **The choice**: the largest grid `Kcl` at most [`GAIN_MARGIN`] below that boundary
//!    whose probe settled with `|ΔKcl|` (53) within [`DKCL_PCT`] %, or was still creeping
//!    against stick-slip friction when it ended, `Bcl` minimal (the paper's choice, and the
//!    row of every map with the widest settled band).
//! 5. **Verification**: a [`VERIFY_S`] probe at the choice must settle within the same
//!    `|ΔKcl|`; if it does not, the next candidate down is tried ([`MAX_CANDIDATES`] at
//!    most). 12 s is long enough for the noise-triggered cycles that 3.5 s map probes miss
//!    (they appeared in 12 s runs), and for a small cylinder's stick-slip creep to end.
//!
//! A bench on which nothing passes keeps the lowest settled point, or the \[Abry16\] default,
//! and its [`Commissioning::verified`] is `false`; the file says so in words.

use serde::Serialize;

use super::map::{DesignMap, MapOptions, design_map};
use crate::bench::kpneu::DefaultKpneu;
use crate::bench::{Bench, ControllerSpec};
use crate::error::SimError;
use crate::verdict::Verdict;

/// The closed-loop frequency span (Hz) of the commissioning grid.
pub const GRID_HZ: (f64, f64) = (1.0, 40.0);
/// The factor the chosen `Kcl` keeps below the lowest stability boundary (6 dB in gain): the
/// factor the design map's default grid reaches below its boundary.
pub const GAIN_MARGIN: f64 = super::map::GRID_REACH;
/// The stiffness error (53) the chosen tuning must hold (%): the acceptance of the paper's
/// Fig. 16 sweep, halved.
pub const DKCL_PCT: f64 = 5.0;
/// The candidates verified at most, from the largest down: the overshoot under a force step
/// falls as `Kcl` falls, so a loop that overshoots at the cap may hold a few grid steps lower.
pub const MAX_CANDIDATES: usize = 10;
/// The verification run's duration (s).
pub const VERIFY_S: f64 = 12.0;
/// The largest overshoot (%) of the deflection under the verification's force step: the
/// (43) minimum is designed critically damped, so a larger one says the real loop (valves,
/// sampling) is too slow for this `Kcl`.
pub const OVERSHOOT_PCT: f64 = 25.0;

/// How the default tuning of a bench was found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Commissioning {
    /// The `Kpneu` reference the bench tracks when a scenario sets none.
    pub default_kpneu: DefaultKpneu,
    /// The mid-stroke constant (N/m) and the band `[lo, hi]` (N/m) every position within 95 %
    /// of the half stroke reaches (`lo > hi`: no constant is reachable everywhere).
    pub kpneu_mid_n_per_m: f64,
    /// The band over the stroke (N/m).
    pub kpneu_band_n_per_m: (f64, f64),
    /// The probe's force step (N).
    pub probe_force_n: f64,
    /// The grid's `Kcl` span (N/m).
    pub grid_kcl_n_per_m: (f64, f64),
    /// First unstable `Kcl` (N/m) at minimal `Bcl`, linear without dry friction.
    pub linear_without_dry_friction_kcl: Option<f64>,
    /// The same, linear with small-signal dry friction.
    pub linear_small_signal_kcl: Option<f64>,
    /// The same, simulated.
    pub simulated_kcl: Option<f64>,
    /// Grid points whose linearisation found no rest point, without dry friction and with
    /// it ([`super::map::REST_TOLERANCE`]), out of `grid_points`.
    pub linear_without_rest_point: [usize; 2],
    /// Points on the grid.
    pub grid_points: usize,
    /// The lowest of the three (N/m), and which it is.
    pub boundary_kcl: Option<f64>,
    /// Which reading gave `boundary_kcl`.
    pub boundary_from: String,
    /// The largest grid `Kcl` settled with `|ΔKcl| <=` [`DKCL_PCT`] (N/m).
    pub largest_within_kcl: Option<f64>,
    /// The chosen `Kcl` (N/m).
    pub kcl_n_per_m: f64,
    /// Its `Bcl` (N·s/m), the (43) minimum.
    pub bcl_n_s_per_m: f64,
    /// `boundary_kcl / kcl_n_per_m`.
    pub margin: Option<f64>,
    /// The verification probe's verdict and `ΔKcl` (%).
    pub verify_verdict: Option<Verdict>,
    /// Its `ΔKcl` (%).
    pub verify_dkcl_pct: f64,
    /// Its overshoot (%) of the deflection under the force step.
    pub verify_overshoot_pct: f64,
    /// Whether the chosen tuning passed the rule (margin, settled, `ΔKcl`).
    pub verified: bool,
    /// The design map at minimal `Bcl` the choice came from.
    #[serde(skip)]
    pub map: Option<DesignMap>,
}

/// Chooses the default `Kpneu` reference and, for a `(Kcl, Bcl)`-tuned controller, the
/// default tuning of `bench`, writes them into it, and says how (rule above). Other
/// controllers keep their tuning; only the `Kpneu` choice applies.
pub fn commission(bench: &mut Bench, threads: Option<usize>) -> Result<Commissioning, SimError> {
    let g = bench.cylinder.geometry()?;
    let (ps, pa, k) = (bench.supply.pressure_pa, bench.supply.atmosphere_pa, bench.polytropic_index());
    let h = 0.95 * g.half_stroke_m;
    let band = (0..=40)
        .map(|i| g.kpneu_range_n_per_m(h * (i as f64 / 20.0 - 1.0), ps, pa, k))
        .fold((0.0_f64, f64::INFINITY), |(lo, hi), (l, u)| (lo.max(l), hi.min(u)));
    bench.default_kpneu = DefaultKpneu::MidStroke;
    let mid = bench.natural_stiffness(&g);
    if bench.controller.tracks_stiffness(&bench.valves) && !(mid >= band.0 && mid <= band.1) {
        bench.default_kpneu = DefaultKpneu::FollowsPosition;
    }
    let probe_force_n = super::map::probe_force_for(bench)?;
    let mass = bench.cylinder.moving_mass_kg;
    let mut c = Commissioning {
        default_kpneu: bench.default_kpneu,
        kpneu_mid_n_per_m: mid,
        kpneu_band_n_per_m: band,
        probe_force_n,
        grid_kcl_n_per_m: (0.0, 0.0),
        linear_without_dry_friction_kcl: None,
        linear_small_signal_kcl: None,
        simulated_kcl: None,
        linear_without_rest_point: [0, 0],
        grid_points: 0,
        boundary_kcl: None,
        boundary_from: String::new(),
        largest_within_kcl: None,
        kcl_n_per_m: 0.0,
        bcl_n_s_per_m: 0.0,
        margin: None,
        verify_verdict: None,
        verify_dkcl_pct: f64::NAN,
        verify_overshoot_pct: f64::NAN,
        verified: false,
        map: None,
    };
    if !bench.controller.capabilities(&bench.valves).tuning {
        return Ok(c);
    }
    let w = |f: f64| mass * (2.0 * std::f64::consts::PI * f).powi(2);
    // and no lower than the Kcl whose probe deflection Fext/Kcl is a quarter of the half
    // stroke: a softer loop is pushed into its end stop, which says nothing of stability
    let floor = super::map::softest_kcl(bench, probe_force_n)?;
    let (lo, mut hi) = (w(GRID_HZ.0).max(floor), w(GRID_HZ.1).max(2.0 * floor));
    // the linear readings settle the loop at the bench's own tuning before they look for its
    // rest point at each Kcl; the tuning a new bench starts from may limit-cycle on this
    // cylinder (it is what commissioning replaces), so settle at the grid's softest point
    if let ControllerSpec::Backstepping(s) = &mut bench.controller {
        s.kcl_n_per_m = lo;
        s.bcl_n_s_per_m = None;
    }
    let n = 25;
    let map_over = |lo: f64, hi: f64| {
        let opt = MapOptions {
            kcl_n_per_m: (0..n).map(|i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64)).collect(),
            bcl_factors: vec![1.0],
            probe_force_n,
            threads,
            ..MapOptions::default()
        };
        design_map(bench, &opt)
    };
    let mut map = map_over(lo, hi)?;
    for _ in 0..2 {
        let b = map.boundaries[0];
        if b.linear_without_dry_friction_kcl.or(b.linear_small_signal_kcl).or(b.simulated_kcl).is_some() {
            break;
        }
        hi *= hi / lo; // the same bottom, twice the span (in log), 25 points over it
        map = map_over(lo, hi)?;
    }
    let b = map.boundaries[0];
    c.grid_kcl_n_per_m = (map.points[0].kcl_n_per_m, map.points[map.points.len() - 1].kcl_n_per_m);
    c.linear_without_dry_friction_kcl = b.linear_without_dry_friction_kcl;
    c.linear_small_signal_kcl = b.linear_small_signal_kcl;
    c.simulated_kcl = b.simulated_kcl;
    c.linear_without_rest_point = b.linear_without_rest_point;
    c.grid_points = map.points.len();
    // a linear reading unstable from the grid's first point while probes settle above it
    // found no stable rest point at all: it is reported, not used
    let floor_kcl = map.points[0].kcl_n_per_m;
    let used = |k: Option<f64>| k.filter(|&k| k > floor_kcl);
    let readings = [
        (used(b.linear_without_dry_friction_kcl), "linear, without dry friction"),
        (used(b.linear_small_signal_kcl), "linear, small-signal dry friction"),
        (b.simulated_kcl, "simulated"),
    ];
    if let Some((k, from)) =
        readings.iter().filter_map(|&(k, from)| k.map(|k| (k, from))).min_by(|a, b| a.0.total_cmp(&b.0))
    {
        c.boundary_kcl = Some(k);
        c.boundary_from = from.to_string();
    }
    let within = |p: &&super::map::MapPoint| p.verdict == Verdict::Settled && p.dkcl_pct.abs() <= DKCL_PCT;
    c.largest_within_kcl = map.points.iter().filter(within).map(|p| p.kcl_n_per_m).reduce(f64::max);
    let cap = c.boundary_kcl.map_or(f64::INFINITY, |k| k / GAIN_MARGIN);
    // settled within the error, or still creeping at the end of the 3.5 s probe (which the
    // longer verification decides)
    let candidate = |p: &&super::map::MapPoint| within(p) || p.verdict == Verdict::Settling;
    let candidates: Vec<f64> = map
        .points
        .iter()
        .filter(candidate)
        .map(|p| p.kcl_n_per_m)
        .filter(|&k| k <= cap)
        .rev()
        .take(MAX_CANDIDATES)
        .collect();
    let min_bcl = |k: f64| map.limits.min_bcl_n_s_per_m(k);
    for &k in &candidates {
        let r = verify(bench, probe_force_n, k, min_bcl(k))?;
        c.kcl_n_per_m = k;
        (c.verify_verdict, c.verify_dkcl_pct, c.verify_overshoot_pct) = (Some(r.0), r.1, r.2);
        if r.0 == Verdict::Settled && r.1.abs() <= DKCL_PCT && r.2 <= OVERSHOOT_PCT {
            c.verified = true;
            break;
        }
    }
    if candidates.is_empty() {
        // nothing passes: the lowest settled point, else the grid's softest
        let settled = map.points.iter().find(|p| p.verdict == Verdict::Settled).map(|p| p.kcl_n_per_m);
        c.kcl_n_per_m = settled.unwrap_or(match &bench.controller {
            ControllerSpec::Backstepping(s) => s.kcl_n_per_m,
            _ => map.points[0].kcl_n_per_m,
        });
    }
    // three significant digits: a number a user reads and edits
    c.kcl_n_per_m = round3_down(c.kcl_n_per_m);
    c.bcl_n_s_per_m = min_bcl(c.kcl_n_per_m);
    c.margin = c.boundary_kcl.map(|b| b / c.kcl_n_per_m);
    if let ControllerSpec::Backstepping(s) = &mut bench.controller {
        s.kcl_n_per_m = c.kcl_n_per_m;
        s.bcl_n_s_per_m = None;
    }
    c.map = Some(map);
    Ok(c)
}

/// The verification run at `(kcl, bcl)`: at rest, a force step of `force_n` at 1 s, measured
/// in one window (52)-(53) and judged at the end: `(verdict, ΔKcl (%), overshoot (%))`; a run
/// driven non-finite has diverged.
pub(crate) fn verify(bench: &Bench, force_n: f64, kcl: f64, bcl: f64) -> Result<(Verdict, f64, f64), SimError> {
    super::probe::Probe::verification(force_n, VERIFY_S)?.measure(bench, kcl, bcl)
}

/// `x` rounded down to three significant digits.
fn round3_down(x: f64) -> f64 {
    if !(x > 0.0 && x.is_finite()) {
        return x;
    }
    let p = 10f64.powi(x.log10().floor() as i32 - 2);
    (x / p).floor() * p
}

impl Commissioning {
    /// The commissioning as TOML comment lines (`# ...`): the `Kpneu` choice, then the tuning.
    pub fn comment(&self) -> String {
        self.kpneu_comment() + &self.tuning_comment()
    }

    /// The `Kpneu` choice as TOML comment lines.
    pub fn kpneu_comment(&self) -> String {
        let mut s = String::new();
        match self.default_kpneu {
            DefaultKpneu::MidStroke => {
                s += &format!(
                    "# Kpneu reference (when a scenario sets none): {:.3e} N/m, (14) at mid-stroke with both chambers at\n\
                 # the mean pressure; reachable over the stroke, whose common band is {:.3e} .. {:.3e} N/m.\n",
                    self.kpneu_mid_n_per_m, self.kpneu_band_n_per_m.0, self.kpneu_band_n_per_m.1
                )
            }
            DefaultKpneu::FollowsPosition => {
                let (lo, hi) = self.kpneu_band_n_per_m;
                let band = if lo <= hi {
                    format!("outside the band {lo:.3e} .. {hi:.3e} N/m that every position reaches")
                } else {
                    format!(
                        "not reachable near the ends, and no constant is reachable everywhere (at least \
                         {lo:.3e} N/m near the ends, at most {hi:.3e} at mid-stroke)"
                    )
                };
                s += &format!(
                    "# Kpneu reference (when a scenario sets none) follows the reference position (default_kpneu):\n\
                     # the mid-stroke value {:.3e} N/m is {band}.\n",
                    self.kpneu_mid_n_per_m
                )
            }
        }
        s
    }

    /// The tuning's choice as TOML comment lines (empty for a controller without one).
    pub fn tuning_comment(&self) -> String {
        let e = |x: Option<f64>| x.map_or("none on the grid".to_string(), |k| format!("{k:.3e} N/m"));
        let lin = |x: Option<f64>, i: usize| match x {
            None if self.linear_without_rest_point[i] == self.grid_points => "no rest point found".to_string(),
            // the points where the loop hunts have no rest point to linearise about, so the
            // reading may miss a boundary among them
            None if self.linear_without_rest_point[i] > 0 => format!(
                "none on the grid ({} of {} points without a rest point)",
                self.linear_without_rest_point[i], self.grid_points
            ),
            Some(k) if k <= self.grid_kcl_n_per_m.0 => format!(
                "unstable from the grid's first point ({} of {} points without a rest point; not used)",
                self.linear_without_rest_point[i], self.grid_points
            ),
            _ => e(x),
        };
        let mut s = String::new();
        if self.grid_kcl_n_per_m.1 == 0.0 {
            return s;
        }
        s += &format!(
            "# Kcl and Bcl chosen by `pneu bench new` from this bench's design map at minimal Bcl (43),\n\
             # Kcl from {:.3e} to {:.3e} N/m, a {:.0} N force-step probe per point:\n\
             #   first unstable Kcl: linear without dry friction {}, linear with small-signal friction {},\n\
             #   simulated {}; largest Kcl settled with |dKcl| <= {DKCL_PCT} %: {}.\n",
            self.grid_kcl_n_per_m.0,
            self.grid_kcl_n_per_m.1,
            self.probe_force_n,
            lin(self.linear_without_dry_friction_kcl, 0),
            lin(self.linear_small_signal_kcl, 1),
            e(self.simulated_kcl),
            e(self.largest_within_kcl),
        );
        let verdict = self.verify_verdict.map_or("not run", Verdict::name);
        if self.verified {
            s += &format!(
                "#   Kcl = {:.3e} N/m, Bcl = {:.4e} N*s/m (the minimum): {} below the lowest boundary ({}),\n\
                 #   verified by a {VERIFY_S} s run with the probe's force step: {verdict}, dKcl = {:+.2} %, \
                 overshoot {:.0} %.\n",
                self.kcl_n_per_m,
                self.bcl_n_s_per_m,
                self.margin.map_or("no boundary on the grid".to_string(), |m| format!("a factor {m:.2}")),
                self.boundary_from,
                self.verify_dkcl_pct,
                self.verify_overshoot_pct
            );
        } else {
            s += &format!(
                "#   NOT VERIFIED: no Kcl on the map settles within {DKCL_PCT} % with at most {OVERSHOOT_PCT} % overshoot a \
                 factor {GAIN_MARGIN}\n\
                 #   below the lowest boundary; Kcl = {:.3e} N/m is a starting point (last run: {verdict}, dKcl = \
                 {:+.2} %, overshoot {:.0} %).\n\
                 #   Run `pneu design` on this file and see what limits it.\n",
                self.kcl_n_per_m, self.verify_dkcl_pct, self.verify_overshoot_pct
            );
        }
        s
    }

    /// The commissioning as lines for the terminal.
    pub fn render(&self) -> String {
        self.comment().lines().map(|l| format!("  {}\n", l.trim_start_matches("# "))).collect()
    }
}

/// The bench as TOML with `c`'s `Kpneu` comment above its first table and its tuning
/// comment above `[controller]`.
pub fn commented_toml(bench: &Bench, c: &Commissioning) -> String {
    let text = bench.to_toml();
    let first = text.find("\n[").map_or(text.len(), |i| i + 1);
    let ctl = text.find("\n[controller]\n").map_or(text.len(), |i| i + 1).max(first);
    format!("{}{}{}{}{}", &text[..first], c.kpneu_comment(), &text[first..ctl], c.tuning_comment(), &text[ctl..])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounding_keeps_three_digits_and_never_rounds_up() {
        assert_eq!(round3_down(193_456.0), 193_000.0);
        assert_eq!(round3_down(0.012_349), 0.012_3);
        assert!(round3_down(1.93e5) <= 1.93e5);
        assert!(round3_down(f64::NAN).is_nan());
    }
}
