//! The bench's cylinder as its data sheet gives it: bore, rod, stroke and dead volumes (or the
//! effective areas and dead lengths, where a paper gives those), and what follows from it:
//! areas, volumes, the force capacity at a supply and the reachable pneumatic stiffness.

use serde::{Deserialize, Serialize};

use crate::error::SimError;

fn default_stop_stiffness() -> f64 {
    1e8
}
fn default_stop_damping() -> f64 {
    2e4
}

/// A cylinder as a bench file describes it (SI). Give either `bore_m` (with `rod_m` and
/// `through_rod`) or both effective areas; give either dead volumes or dead lengths.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CylinderSpec {
    /// Bore diameter (m). With `rod_m` it sets the areas.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bore_m: Option<f64>,
    /// Rod diameter (m); 0 or absent for a rodless piston.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rod_m: Option<f64>,
    /// The rod goes through both chambers (a symmetric cylinder, as \[Abry16\]'s). Default
    /// `false`: a single-rod cylinder whose rod is in chamber N.
    #[serde(default)]
    pub through_rod: bool,
    /// Effective area on the P side (m²), instead of `bore_m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub area_p_m2: Option<f64>,
    /// Effective area on the N side (m²), instead of `bore_m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub area_n_m2: Option<f64>,
    /// Stroke (m); the position runs over `[-stroke/2, stroke/2]`, 0 at mid-stroke.
    pub stroke_m: f64,
    /// Dead volume of chamber P (m³): ports, tubes, the volume left at the end stop.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dead_volume_p_m3: Option<f64>,
    /// Dead volume of chamber N (m³).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dead_volume_n_m3: Option<f64>,
    /// Dead length of chamber P (m): dead volume over the P area, instead of the volume.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dead_length_p_m: Option<f64>,
    /// Dead length of chamber N (m), instead of the volume.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dead_length_n_m: Option<f64>,
    /// Moving mass (kg): piston, rod and load.
    pub moving_mass_kg: f64,
    /// End-stop contact stiffness (N/m). Default 1e8.
    #[serde(default = "default_stop_stiffness")]
    pub end_stop_stiffness_n_per_m: f64,
    /// End-stop contact damping (N·s/m). Default 2e4.
    #[serde(default = "default_stop_damping")]
    pub end_stop_damping_n_s_per_m: f64,
    /// Leakage area between the chambers (m²). Default 0.
    #[serde(default)]
    pub leak_between_m2: f64,
    /// Leakage area from P to the atmosphere (m²). Default 0.
    #[serde(default)]
    pub leak_p_to_atmosphere_m2: f64,
    /// Leakage area from N to the atmosphere (m²). Default 0.
    #[serde(default)]
    pub leak_n_to_atmosphere_m2: f64,
}

/// What a cylinder description gives: areas, stroke, dead volumes and lengths (SI).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Geometry {
    /// Area on the P side (m²).
    pub area_p_m2: f64,
    /// Area on the N side (m²).
    pub area_n_m2: f64,
    /// Half stroke (m).
    pub half_stroke_m: f64,
    /// Dead volume of P (m³).
    pub dead_volume_p_m3: f64,
    /// Dead volume of N (m³).
    pub dead_volume_n_m3: f64,
    /// Dead length of P (m).
    pub dead_length_p_m: f64,
    /// Dead length of N (m).
    pub dead_length_n_m: f64,
}

fn positive(field: &'static str, v: f64) -> Result<f64, SimError> {
    pneu_core::check::positive(field, v).map_err(crate::error::within("cylinder"))
}

fn mismatch(m: &str) -> SimError {
    SimError::Mismatch(format!("[cylinder]: {m}"))
}

/// `v` (m, or m² when `square`) checked against the largest a cylinder has, `max`: beyond it,
/// an error naming the field that says which unit the number was probably given in.
fn plausible(field: &str, v: f64, max: f64, square: bool) -> Result<f64, SimError> {
    if v <= max {
        return Ok(v);
    }
    let (unit, scale, mm) = if square { ("m²", 1e6, "mm²") } else { ("m", 1e3, "mm") };
    let hint =
        if v / scale <= max { format!(": did you mean {v} {mm} = {} {unit}?", v / scale) } else { String::new() };
    Err(mismatch(&format!("{field} = {v} {unit} is beyond any cylinder's (at most {max} {unit}){hint}")))
}

impl CylinderSpec {
    /// Derives the areas and volumes, refusing an ambiguous or incomplete description.
    pub fn geometry(&self) -> Result<Geometry, SimError> {
        let (ap, an) = match (self.bore_m, self.area_p_m2, self.area_n_m2) {
            (Some(d), None, None) => {
                let d = plausible("bore_m", positive("bore_m", d)?, 1.0, false)?;
                let r = self.rod_m.unwrap_or(0.0);
                pneu_core::check::non_negative("rod_m", r).map_err(crate::error::within("cylinder"))?;
                let r = plausible("rod_m", r, 1.0, false)?;
                if r >= d {
                    return Err(mismatch(&format!("rod_m = {r} must be smaller than bore_m = {d}")));
                }
                let q = std::f64::consts::FRAC_PI_4;
                let annulus = q * (d * d - r * r);
                if self.through_rod { (annulus, annulus) } else { (q * d * d, annulus) }
            }
            (None, Some(a), Some(b)) => {
                if self.rod_m.is_some() || self.through_rod {
                    return Err(mismatch("give the rod with bore_m, not with effective areas"));
                }
                let a = plausible("area_p_m2", positive("area_p_m2", a)?, 1.0, true)?;
                (a, plausible("area_n_m2", positive("area_n_m2", b)?, 1.0, true)?)
            }
            _ => return Err(mismatch("give either bore_m (and rod_m) or both area_p_m2 and area_n_m2")),
        };
        let half = plausible("stroke_m", positive("stroke_m", self.stroke_m)?, 10.0, false)? / 2.0;
        let dead = |vol: Option<f64>, len: Option<f64>, area: f64, side: &str| -> Result<(f64, f64), SimError> {
            match (vol, len) {
                (Some(v), None) => {
                    let v = positive(if side == "p" { "dead_volume_p_m3" } else { "dead_volume_n_m3" }, v)?;
                    Ok((v, v / area))
                }
                (None, Some(l)) => {
                    let l = positive(if side == "p" { "dead_length_p_m" } else { "dead_length_n_m" }, l)?;
                    Ok((area * l, l))
                }
                _ => Err(mismatch(&format!("give either dead_volume_{side}_m3 or dead_length_{side}_m"))),
            }
        };
        let (vp, lp) = dead(self.dead_volume_p_m3, self.dead_length_p_m, ap, "p")?;
        let (vn, ln) = dead(self.dead_volume_n_m3, self.dead_length_n_m, an, "n")?;
        Ok(Geometry {
            area_p_m2: ap,
            area_n_m2: an,
            half_stroke_m: half,
            dead_volume_p_m3: vp,
            dead_volume_n_m3: vn,
            dead_length_p_m: lp,
            dead_length_n_m: ln,
        })
    }
}

impl Geometry {
    /// Chamber volumes `(VP, VN)` (m³) at position `y_m`.
    pub fn volumes(&self, y_m: f64) -> (f64, f64) {
        (
            self.dead_volume_p_m3 + self.area_p_m2 * (self.half_stroke_m + y_m),
            self.dead_volume_n_m3 + self.area_n_m2 * (self.half_stroke_m - y_m),
        )
    }

    /// The largest pneumatic force (N) toward `+y` (P at supply, N at atmosphere) and toward
    /// `-y` (as a positive number): `(Ps - Patm)*AP` and `(Ps - Patm)*AN`, from
    /// `F = pP*AP - pN*AN - Patm*(AP - AN)`.
    pub fn force_capacity_n(&self, supply_pa: f64, atmosphere_pa: f64) -> (f64, f64) {
        let dp = supply_pa - atmosphere_pa;
        (dp * self.area_p_m2, dp * self.area_n_m2)
    }

    /// The pneumatic stiffness (N/m) at `y_m` with chamber pressures `p_p_pa`, `p_n_pa`
    /// (absolute): \[Abry16\] (14) generalised to unequal areas,
    /// `Kpneu = k*(AP²*pP/VP + AN²*pN/VN)`, with polytropic index `k`.
    pub fn kpneu_n_per_m(&self, y_m: f64, p_p_pa: f64, p_n_pa: f64, k: f64) -> f64 {
        let (vp, vn) = self.volumes(y_m);
        k * (self.area_p_m2 * self.area_p_m2 * p_p_pa / vp + self.area_n_m2 * self.area_n_m2 * p_n_pa / vn)
    }

    /// The pneumatic stiffness range (N/m) at `y_m` with both chamber pressures in
    /// `[Patm, Ps]`: \[Abry16\] (14) generalised to unequal areas,
    /// `Kpneu = k*(AP²*pP/VP + AN²*pN/VN)`, with polytropic index `k`.
    pub fn kpneu_range_n_per_m(&self, y_m: f64, supply_pa: f64, atmosphere_pa: f64, k: f64) -> (f64, f64) {
        let (vp, vn) = self.volumes(y_m);
        let g = k * (self.area_p_m2 * self.area_p_m2 / vp + self.area_n_m2 * self.area_n_m2 / vn);
        (g * atmosphere_pa, g * supply_pa)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> CylinderSpec {
        CylinderSpec {
            bore_m: Some(0.05),
            rod_m: Some(0.02),
            through_rod: false,
            area_p_m2: None,
            area_n_m2: None,
            stroke_m: 0.1,
            dead_volume_p_m3: Some(1e-5),
            dead_volume_n_m3: Some(1e-5),
            dead_length_p_m: None,
            dead_length_n_m: None,
            moving_mass_kg: 8.0,
            end_stop_stiffness_n_per_m: 1e8,
            end_stop_damping_n_s_per_m: 2e4,
            leak_between_m2: 0.0,
            leak_p_to_atmosphere_m2: 0.0,
            leak_n_to_atmosphere_m2: 0.0,
        }
    }

    #[test]
    fn a_length_in_millimetres_is_named_with_its_si_value() {
        let e = CylinderSpec { bore_m: Some(40.0), ..spec() }.geometry().unwrap_err().to_string();
        assert!(
            e.contains("bore_m = 40 m is beyond any cylinder's (at most 1 m): did you mean 40 mm = 0.04 m?"),
            "{e}"
        );
        let e = CylinderSpec { stroke_m: 200.0, ..spec() }.geometry().unwrap_err().to_string();
        assert!(e.contains("stroke_m = 200 m") && e.contains("did you mean 200 mm = 0.2 m?"), "{e}");
        let areas =
            CylinderSpec { bore_m: None, rod_m: None, area_p_m2: Some(1963.5), area_n_m2: Some(1.6e-3), ..spec() };
        let e = areas.geometry().unwrap_err().to_string();
        assert!(e.contains("area_p_m2 = 1963.5 m²") && e.contains("did you mean 1963.5 mm² = 0.0019635 m²?"), "{e}");
        // no hint when no unit makes the number a cylinder's
        let e = CylinderSpec { bore_m: Some(4e6), ..spec() }.geometry().unwrap_err().to_string();
        assert!(e.ends_with("(at most 1 m)"), "{e}");
    }

    #[test]
    fn single_rod_areas_capacity_and_stiffness_by_hand() {
        let g = spec().geometry().unwrap();
        let ap = std::f64::consts::PI / 4.0 * 0.05 * 0.05;
        let an = std::f64::consts::PI / 4.0 * (0.05 * 0.05 - 0.02 * 0.02);
        assert!((g.area_p_m2 - ap).abs() < 1e-15 && (g.area_n_m2 - an).abs() < 1e-15);
        let (up, down) = g.force_capacity_n(6e5, 1e5);
        // 5 bar on 19.6 cm² = 981.7 N: the "~980 N"
        assert!((up - 5e5 * ap).abs() < 1e-9 && (up - 981.7).abs() < 0.1);
        assert!((down - 5e5 * an).abs() < 1e-9);
        let (lo, hi) = g.kpneu_range_n_per_m(0.0, 6e5, 1e5, 1.2);
        let (vp, vn) = (1e-5 + ap * 0.05, 1e-5 + an * 0.05);
        let gk = 1.2 * (ap * ap / vp + an * an / vn);
        assert!((lo - gk * 1e5).abs() < 1e-9 * lo && (hi - gk * 6e5).abs() < 1e-9 * hi);
    }

    #[test]
    fn ambiguous_or_incomplete_descriptions_are_refused() {
        let mut s = spec();
        s.area_p_m2 = Some(1e-3);
        assert!(s.geometry().unwrap_err().to_string().contains("either bore_m"));
        let mut s = spec();
        s.dead_length_p_m = Some(1e-3);
        assert!(s.geometry().unwrap_err().to_string().contains("dead_volume_p_m3"));
        let mut s = spec();
        s.rod_m = Some(0.06);
        assert!(s.geometry().is_err());
        let mut s = spec();
        s.stroke_m = f64::NAN;
        assert!(s.geometry().unwrap_err().to_string().contains("stroke_m"));
    }
}
