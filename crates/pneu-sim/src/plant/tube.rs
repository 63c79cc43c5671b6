//! A tube (hose) between each valve port and its chamber: the `[tubes]` table of a bench.
//!
//! The line is cut into `n` segments of length `dx = L/n` on a staggered grid:
//! - `n` gas nodes, each a small chamber with its mass and temperature, the energy balance of
//!   [`chamber_rates`] and a wall exchange. Node 0 sits at the valve port and holds half a
//!   segment's volume. Nodes 1 to `n-1` hold a whole segment's. The last half segment is
//!   added to the chamber's dead volume.
//! - `n` links, each carrying a mass flow `q` from node `j` to node `j+1` (the last link ends
//!   in the chamber), with the one-dimensional momentum balance
//!   `dq/dt = (A/dx)*(p_j - p_j+1 - dp_f(q))`. The convective term `ρ*u*du/dx` is left out,
//!   which holds while the tube's Mach number stays well below 1 (see the docs).
//!
//! The friction `dp_f` over a segment is the Darcy-Weisbach loss
//! `f*(dx/D)*ρ*u*|u|/2` with Churchill's friction factor (Churchill 1977, Chem. Eng. 84(24)):
//! one smooth expression through the laminar (`f = 64/Re`, Hagen-Poiseuille), transition and
//! rough turbulent (Colebrook) regimes, with the wall roughness `ε`. The fittings add
//! `K*ρ*u*|u|/2` on the last link. The viscosity follows Sutherland's law. The wall exchange of
//! a node is fully developed laminar flow at constant wall temperature, `Nu = 3.66`, so
//! `hA = Nu*k*π*dx`.
//!
//! The transport delay is the line's own: a wave takes `L/c` to cross it, `c = sqrt(γ*r*T)`.
//! With one segment (the lumped model: the tube's volume, its friction and its inertance), the
//! delay is the low-frequency phase lag `ω*L/c` of the inertance-capacitance pair. With more
//! segments the line carries its standing waves (the quarter-wave `c/(4L)` and above). The
//! choice ([`Segments::Auto`]): at least 8 segments a wavelength at the fastest frequency that
//! drives the line, the valves' bandwidth, `n = ceil(8*L*f/c)`, from 1 (lumped) to
//! [`MAX_SEGMENTS`].

use pneu_core::ParamError;
use pneu_core::check;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::chamber::{ChamberFlow, GasParams, Thermal, chamber_rates};

/// Most segments a line has.
pub const MAX_SEGMENTS: usize = 8;
/// Numbers a line adds to the plant state: `MAX_SEGMENTS` node masses, node temperatures and
/// link flows.
pub const LINE_STATE_LEN: usize = 3 * MAX_SEGMENTS;
/// Nusselt number of fully developed laminar pipe flow at constant wall temperature.
pub const NUSSELT_LAMINAR: f64 = 3.66;
/// Thermal conductivity of air at 293 K (W/(m·K)).
pub const AIR_CONDUCTIVITY_W_M_K: f64 = 0.0257;
/// Sutherland's law for air: `μ = μ0*(T/T0)^1.5*(T0 + S)/(T + S)`, `μ0` (Pa·s).
pub const SUTHERLAND_MU0_PA_S: f64 = 1.716e-5;
/// Sutherland's reference temperature `T0` (K).
pub const SUTHERLAND_T0_K: f64 = 273.15;
/// Sutherland's constant `S` of air (K).
pub const SUTHERLAND_S_K: f64 = 110.4;
/// The default wall roughness (m): drawn polymer (PU, PA) tubing, 1.5 µm.
pub const DEFAULT_ROUGHNESS_M: f64 = 1.5e-6;

/// How many segments a line is cut into.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Segments {
    /// At least 8 segments a wavelength at the valves' bandwidth (module docs), 1 to
    /// [`MAX_SEGMENTS`].
    #[default]
    Auto,
    /// A fixed count, 1 (the lumped model) to [`MAX_SEGMENTS`].
    Count(usize),
}

impl Segments {
    fn is_auto(&self) -> bool {
        *self == Segments::Auto
    }
}

impl Serialize for Segments {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Segments::Auto => s.serialize_str("auto"),
            Segments::Count(n) => s.serialize_u64(*n as u64),
        }
    }
}

impl<'de> Deserialize<'de> for Segments {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = Segments;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                write!(f, "a segment count from 1 to {MAX_SEGMENTS} or \"auto\"")
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Segments, E> {
                if (1..=MAX_SEGMENTS as u64).contains(&v) {
                    Ok(Segments::Count(v as usize))
                } else {
                    Err(E::invalid_value(serde::de::Unexpected::Unsigned(v), &self))
                }
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Segments, E> {
                if v < 1 {
                    return Err(E::invalid_value(serde::de::Unexpected::Signed(v), &self));
                }
                self.visit_u64(v as u64)
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Segments, E> {
                if v == "auto" {
                    Ok(Segments::Auto)
                } else {
                    Err(E::invalid_value(serde::de::Unexpected::Str(v), &self))
                }
            }
        }
        d.deserialize_any(V)
    }
}

fn default_roughness() -> f64 {
    DEFAULT_ROUGHNESS_M
}

/// The tubes of a bench, as its `[tubes]` table gives them: one tube of this kind from each
/// valve port to its chamber (the same on both sides). A length of 0 is no tube.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TubeSpec {
    /// Length `L` of each tube (m), from the valve port to the cylinder port; 0 for none.
    pub length_m: f64,
    /// Inner diameter `D` (m): 4 mm for 6 mm tubing, 6 mm for 8 mm tubing.
    pub inner_diameter_m: f64,
    /// Wall roughness `ε` (m). Default 1.5e-6 (drawn polymer tubing).
    #[serde(default = "default_roughness")]
    pub roughness_m: f64,
    /// Sum of the fittings' loss coefficients `K` (push-in fittings 0.5 to 1.5 each). Default 0.
    #[serde(default)]
    pub fittings_loss_coefficient: f64,
    /// Segments a line is cut into: `"auto"` (default) or 1 (lumped) to 8.
    #[serde(default, skip_serializing_if = "Segments::is_auto")]
    pub segments: Segments,
}

impl TubeSpec {
    /// A tube of `length_m` (m) and `inner_diameter_m` (m) with the file's defaults: drawn
    /// tubing's roughness, no fittings, `segments = "auto"`.
    pub fn new(length_m: f64, inner_diameter_m: f64) -> Self {
        TubeSpec {
            length_m,
            inner_diameter_m,
            roughness_m: DEFAULT_ROUGHNESS_M,
            fittings_loss_coefficient: 0.0,
            segments: Segments::Auto,
        }
    }

    /// A `[tubes]` table from its JSON form (as `pneu.Bench.new(tubes=...)` gives it), not yet
    /// validated.
    pub fn from_json(text: &str) -> Result<Self, crate::error::SimError> {
        crate::files::parse_json(text, "tubes")
    }

    /// Whether the tube is there (a positive length).
    pub fn present(&self) -> bool {
        self.length_m != 0.0
    }

    /// The segment count for a line driven up to `drive_hz` (Hz) with sound speed `c_m_s`
    /// (m/s): the fixed count, or `ceil(8*L*f/c)` within 1 to [`MAX_SEGMENTS`].
    pub fn segment_count(&self, drive_hz: f64, c_m_s: f64) -> usize {
        match self.segments {
            Segments::Count(n) => n,
            Segments::Auto => {
                let n = (8.0 * self.length_m * drive_hz / c_m_s).ceil();
                if n.is_finite() { (n as usize).clamp(1, MAX_SEGMENTS) } else { MAX_SEGMENTS }
            }
        }
    }

    /// Validates the tube for `n` segments on `gas`.
    pub fn build(&self, n: usize, gas: &GasParams) -> Result<Tube, ParamError> {
        check::positive("length_m", self.length_m)?;
        check::positive("inner_diameter_m", self.inner_diameter_m)?;
        check::non_negative("roughness_m", self.roughness_m)?;
        if !(self.roughness_m < 0.5 * self.inner_diameter_m) {
            return Err(ParamError::TooLarge {
                field: "roughness_m",
                value: self.roughness_m,
                bound: 0.5 * self.inner_diameter_m,
                inclusive: false,
                rule: "half the inner diameter",
            });
        }
        check::non_negative("fittings_loss_coefficient", self.fittings_loss_coefficient)?;
        if !(1..=MAX_SEGMENTS).contains(&n) {
            return Err(ParamError::TooLarge {
                field: "segments",
                value: n as f64,
                bound: MAX_SEGMENTS as f64,
                inclusive: true,
                rule: "1 to MAX_SEGMENTS",
            });
        }
        let d = self.inner_diameter_m;
        let area = core::f64::consts::PI * d * d / 4.0;
        let dx = self.length_m / n as f64;
        Ok(Tube {
            n,
            diameter_m: d,
            area_m2: area,
            segment_m: dx,
            relative_roughness: self.roughness_m / d,
            fittings: self.fittings_loss_coefficient,
            node_exchange_w_k: NUSSELT_LAMINAR * AIR_CONDUCTIVITY_W_M_K * core::f64::consts::PI * dx,
            gas: *gas,
        })
    }
}

/// Viscosity of air (Pa·s) at `t_k` (K), Sutherland's law.
#[inline]
pub fn viscosity_pa_s(t_k: f64) -> f64 {
    SUTHERLAND_MU0_PA_S * (t_k / SUTHERLAND_T0_K).powf(1.5) * (SUTHERLAND_T0_K + SUTHERLAND_S_K)
        / (t_k + SUTHERLAND_S_K)
}

/// `f*Re` of Churchill's friction factor (Darcy `f`) at Reynolds number `re` >= 0 and relative
/// roughness `eps_d`: 64 in laminar flow, finite at `re = 0`.
#[inline]
pub fn churchill_f_re(re: f64, eps_d: f64) -> f64 {
    let a = (2.457 * (1.0 / ((7.0 / re).powf(0.9) + 0.27 * eps_d)).ln()).powi(16);
    let b = (37_530.0 / re).powi(16);
    8.0 * (8f64.powi(12) + re.powi(12) * (a + b).powf(-1.5)).powf(1.0 / 12.0)
}

/// A validated tube line of `n` segments.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tube {
    n: usize,
    diameter_m: f64,
    area_m2: f64,
    segment_m: f64,
    relative_roughness: f64,
    fittings: f64,
    node_exchange_w_k: f64,
    gas: GasParams,
}

/// Where a line ends: the chamber (or a closed end) it feeds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineEnd {
    /// Pressure at the end (Pa).
    pub pressure_pa: f64,
    /// Temperature at the end (K).
    pub temperature_k: f64,
}

impl Tube {
    /// Segments.
    pub fn segments(&self) -> usize {
        self.n
    }

    /// The same line with no wall exchange in its nodes: the adiabatic line of the published
    /// transmission-line solutions (the plant keeps the exchange).
    pub fn adiabatic(self) -> Tube {
        Tube { node_exchange_w_k: 0.0, ..self }
    }

    /// Bore area `A` (m²).
    pub fn area_m2(&self) -> f64 {
        self.area_m2
    }

    /// Segment length `dx` (m).
    pub fn segment_m(&self) -> f64 {
        self.segment_m
    }

    /// The tube's whole volume `A*L` (m³).
    pub fn volume_m3(&self) -> f64 {
        self.area_m2 * self.segment_m * self.n as f64
    }

    /// The volume the chamber takes over: the last half segment (m³).
    pub fn chamber_share_m3(&self) -> f64 {
        0.5 * self.area_m2 * self.segment_m
    }

    /// Volume of node `j` (m³): half a segment at the port, whole ones after.
    #[inline]
    pub fn node_volume_m3(&self, j: usize) -> f64 {
        if j == 0 { 0.5 * self.area_m2 * self.segment_m } else { self.area_m2 * self.segment_m }
    }

    /// The isentropic sound speed `sqrt(γ*r*T)` (m/s) at `t_k` (K) of the tube's gas.
    pub fn sound_speed_m_s(&self, t_k: f64) -> f64 {
        self.gas.sound_speed_m_s(t_k)
    }

    /// The transport delay `L/c` (s) at `t_k` (K).
    pub fn transport_delay_s(&self, t_k: f64) -> f64 {
        self.segment_m * self.n as f64 / self.sound_speed_m_s(t_k)
    }

    /// Pressure drop (Pa) over link `j` for a mass flow `q` (kg/s) at density `rho` (kg/m³)
    /// and viscosity `mu` (Pa·s): Churchill's friction over a segment, plus the fittings on the
    /// last link. Its sign is `q`'s.
    #[inline]
    pub fn link_drop_pa(&self, j: usize, q: f64, rho: f64, mu: f64) -> f64 {
        let a = self.area_m2;
        let d = self.diameter_m;
        let re = q.abs() * d / (a * mu);
        let u = q / (rho * a);
        // f*(dx/D)*ρ*u*|u|/2 = (f*Re)*dx*μ*u/(2*D²)
        let friction = churchill_f_re(re, self.relative_roughness) * self.segment_m * mu * u / (2.0 * d * d);
        let fittings = if j + 1 == self.n { self.fittings * 0.5 * rho * u * u.abs() } else { 0.0 };
        friction + fittings
    }

    /// Rates of a line's state `x` (node masses, node temperatures, link flows, each
    /// [`MAX_SEGMENTS`] long; entries past `n` stay 0) into `dx`, for the valve's flow
    /// `valve` into node 0 (inflow at the supply temperature) and the chamber at `end`.
    /// Returns the flow into the chamber (kg/s) with the temperature it arrives at (K).
    pub fn rates(
        &self,
        x: &[f64; LINE_STATE_LEN],
        valve: ChamberFlow,
        end: LineEnd,
        dx: &mut [f64; LINE_STATE_LEN],
    ) -> ChamberFlow {
        const M: usize = MAX_SEGMENTS;
        let n = self.n;
        let r = self.gas.gas_constant_j_kg_k;
        let mut p = [0.0; M];
        for j in 0..n {
            p[j] = x[j] * r * x[M + j] / self.node_volume_m3(j);
        }
        for j in 0..n {
            // link j: node j -> node j+1 (the chamber after the last)
            let (p2, t2) = if j + 1 < n { (p[j + 1], x[M + j + 1]) } else { (end.pressure_pa, end.temperature_k) };
            let t1 = x[M + j];
            let rho = 0.5 * (p[j] / (r * t1) + p2 / (r * t2));
            let mu = viscosity_pa_s(0.5 * (t1 + t2));
            let q = x[2 * M + j];
            dx[2 * M + j] = self.area_m2 / self.segment_m * (p[j] - p2 - self.link_drop_pa(j, q, rho, mu));
            // node j: the flow from upstream in, link j out
            let inflow = if j == 0 {
                valve
            } else {
                ChamberFlow { mass_flow_kg_s: x[2 * M + j - 1], inflow_temperature_k: x[M + j - 1] }
            };
            let outflow = ChamberFlow { mass_flow_kg_s: -q, inflow_temperature_k: t2 };
            let thermal =
                Thermal::Convective { heat_transfer_w_k: self.node_exchange_w_k * if j == 0 { 0.5 } else { 1.0 } };
            let (dm, dt) =
                chamber_rates(&self.gas, &thermal, x[j], t1, self.node_volume_m3(j), 0.0, &[inflow, outflow]);
            dx[j] = dm;
            dx[M + j] = dt;
        }
        for j in n..M {
            dx[j] = 0.0;
            dx[M + j] = 0.0;
            dx[2 * M + j] = 0.0;
        }
        ChamberFlow { mass_flow_kg_s: x[2 * M + n - 1], inflow_temperature_k: x[M + n - 1] }
    }

    /// Pressure (Pa) of node 0, the valve port, at the line state `x`.
    #[inline]
    pub fn port_pressure_pa(&self, x: &[f64; LINE_STATE_LEN]) -> f64 {
        x[0] * self.gas.gas_constant_j_kg_k * x[MAX_SEGMENTS] / self.node_volume_m3(0)
    }

    /// A line at rest at pressure `p_pa` and temperature `t_k`.
    pub fn rest(&self, p_pa: f64, t_k: f64) -> [f64; LINE_STATE_LEN] {
        let mut x = [0.0; LINE_STATE_LEN];
        for j in 0..self.n {
            x[j] = p_pa * self.node_volume_m3(j) / (self.gas.gas_constant_j_kg_k * t_k);
            x[MAX_SEGMENTS + j] = t_k;
        }
        x
    }

    /// Air held in the line (kg).
    pub fn mass_kg(&self, x: &[f64; LINE_STATE_LEN]) -> f64 {
        x[..self.n].iter().sum()
    }

    /// The line's stiff modes `(name, rate 1/s)` for the plant-step check: its highest
    /// acoustic mode `2*c/dx` at temperature `t_k`, and its friction rate at the sound speed,
    /// `(f + K*D/dx)*c/D` with the rough-pipe `f` (an upper bound: the flow stays subsonic).
    pub fn modes(&self, t_k: f64) -> [(&'static str, f64); 2] {
        let c = self.sound_speed_m_s(t_k);
        let mu = viscosity_pa_s(t_k);
        // at a sonic velocity and the supply-side density the Reynolds number is large; take the
        // friction factor of a high Reynolds number
        let re = 1e7f64.max(c * self.diameter_m * 10.0 / mu);
        let f = churchill_f_re(re, self.relative_roughness) / re;
        [
            ("tube acoustics, highest segment mode", 2.0 * c / self.segment_m),
            (
                "tube friction at the sound speed",
                (f + self.fittings * self.diameter_m / self.segment_m) * c / self.diameter_m,
            ),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn churchill_is_hagen_poiseuille_when_laminar_and_colebrook_when_turbulent() {
        // laminar: f*Re = 64 to 1e-9 at Re 0 and 100
        assert!((churchill_f_re(0.0, 1e-3) - 64.0).abs() < 1e-9);
        assert!((churchill_f_re(100.0, 1e-3) / 64.0 - 1.0).abs() < 1e-6);
        // turbulent: Colebrook's f at Re 1e5, ε/D 1e-3 is 0.02218 (iterated by hand below)
        let (re, e) = (1e5, 1e-3);
        let mut f: f64 = 0.02;
        for _ in 0..50 {
            f = (-2.0 * (e / 3.7 + 2.51 / (re * f.sqrt())).log10()).powi(-2);
        }
        let fc = churchill_f_re(re, e) / re;
        // Churchill's fit is within 2 % of Colebrook (his paper's claim) here
        assert!((fc / f - 1.0).abs() < 0.02, "{fc} vs {f}");
    }

    #[test]
    fn sutherland_gives_air_at_20_c() {
        // 1.81e-5 Pa·s at 293 K (handbook), within 0.5 %
        assert!((viscosity_pa_s(293.15) / 1.813e-5 - 1.0).abs() < 5e-3);
    }

    #[test]
    fn bad_tubes_are_refused_by_name() {
        let g = GasParams::default();
        let ok = TubeSpec {
            length_m: 2.0,
            inner_diameter_m: 4e-3,
            roughness_m: 1.5e-6,
            fittings_loss_coefficient: 0.0,
            segments: Segments::Auto,
        };
        assert!(ok.build(4, &g).is_ok());
        let e = TubeSpec { inner_diameter_m: f64::NAN, ..ok }.build(4, &g).unwrap_err();
        assert!(e.to_string().contains("inner_diameter_m"), "{e}");
        let e = TubeSpec { roughness_m: 3e-3, ..ok }.build(4, &g).unwrap_err();
        assert!(e.to_string().contains("roughness_m"), "{e}");
        let e = TubeSpec { fittings_loss_coefficient: -1.0, ..ok }.build(4, &g).unwrap_err();
        assert!(e.to_string().contains("fittings_loss_coefficient"), "{e}");
        assert!(ok.build(9, &g).is_err());
    }

    #[test]
    fn auto_cuts_eight_segments_a_wavelength() {
        let t = TubeSpec {
            length_m: 2.0,
            inner_diameter_m: 4e-3,
            roughness_m: 0.0,
            fittings_loss_coefficient: 0.0,
            segments: Segments::Auto,
        };
        // 8*2*100/343 = 4.66 -> 5; a 0.3 m tube at 100 Hz is lumped
        assert_eq!(t.segment_count(100.0, 343.0), 5);
        assert_eq!(TubeSpec { length_m: 0.3, ..t }.segment_count(100.0, 343.0), 1);
        assert_eq!(t.segment_count(1e4, 343.0), MAX_SEGMENTS);
        assert_eq!(TubeSpec { segments: Segments::Count(3), ..t }.segment_count(1e4, 343.0), 3);
    }

    #[test]
    fn a_line_at_rest_stays_at_rest_and_conserves_its_mass() {
        let g = GasParams::default();
        let spec = TubeSpec {
            length_m: 2.0,
            inner_diameter_m: 4e-3,
            roughness_m: 1.5e-6,
            fittings_loss_coefficient: 1.0,
            segments: Segments::Auto,
        };
        let tube = spec.build(5, &g).unwrap();
        let x = tube.rest(4e5, 293.0);
        let mut dx = [1.0; LINE_STATE_LEN];
        let valve = ChamberFlow { mass_flow_kg_s: 0.0, inflow_temperature_k: 293.0 };
        let q = tube.rates(&x, valve, LineEnd { pressure_pa: 4e5, temperature_k: 293.0 }, &mut dx);
        assert_eq!(q.mass_flow_kg_s, 0.0);
        // at rest to rounding: a pressure off by one ulp of 4e5 Pa accelerates a link by
        // (A/dx)*6e-11 Pa, about 4e-15 kg/s²
        assert!(dx.iter().all(|d| d.abs() < 1e-12), "{dx:?}");
        // with flows in the links, the nodes' masses change by what crosses the ends only
        let mut x = x;
        for j in 0..5 {
            x[2 * MAX_SEGMENTS + j] = 1e-3 * (j as f64 + 1.0);
        }
        let valve = ChamberFlow { mass_flow_kg_s: 2e-3, inflow_temperature_k: 293.0 };
        let q = tube.rates(&x, valve, LineEnd { pressure_pa: 4e5, temperature_k: 293.0 }, &mut dx);
        let dm: f64 = dx[..5].iter().sum();
        assert!((dm - (2e-3 - q.mass_flow_kg_s)).abs() < 1e-18, "{dm}");
        assert!((tube.volume_m3() - 2.0 * core::f64::consts::PI * 4e-6).abs() < 1e-18);
    }
}
