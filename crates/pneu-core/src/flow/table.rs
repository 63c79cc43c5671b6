//! The servovalve flow table and its inverse, \[Abry16\] Sec. III-C and Fig. 4.
//!
//! A measured map of mass flow into the chamber (kg/s) over a grid of chamber pressure (Pa
//! absolute) × control voltage (V). The forward map interpolates bilinearly; the inverse finds
//! the voltage that gives a desired flow at a measured pressure: interpolate the flow curve in
//! pressure, then invert it in voltage on its monotonic branch.
//!
//! Storage is one buffer `S: AsRef<[T]>` laid out as `[pressures (np) | voltages (nu) |
//! flows (np*nu, row-major: flows[i*nu + j] at pressures[i], voltages[j])]`, so a table can
//! live in a `static` array (no_std), an owned array ([`crate::flow::default_table`]) or a
//! `Vec` (CSV loading, feature `std`).

use crate::Real;
use crate::error::{ParamError, finite, less, positive};

/// How the inverse met the request.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum InverseStatus {
    /// The flow is achievable; the voltage gives it exactly (on the interpolated table).
    #[default]
    Exact,
    /// The flow is below the least achievable at this pressure: lowest voltage returned.
    SaturatedLow,
    /// The flow is above the largest achievable at this pressure: highest voltage returned.
    SaturatedHigh,
    /// The pressure or the flow is not finite: the neutral voltage returned.
    InvalidInput,
}

/// A voltage command computed by [`FlowTable::voltage`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VoltageCommand<T> {
    /// Control voltage (V).
    pub voltage_v: T,
    /// Whether the request was met or clamped.
    pub status: InverseStatus,
}

/// A chamber pressure bracketed on a [`FlowTable`]'s pressure axis ([`FlowTable::at`]): the
/// row index `i`, the weight `w` toward row `i + 1`, and the pressure itself (Pa absolute).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PressureRow<T> {
    p_pa: T,
    i: usize,
    w: T,
}

/// A validated servovalve flow table.
///
/// ```
/// use pneu_core::flow::{FlowTable, InverseStatus};
/// // 2 pressures × 3 voltages: [p | u | q]
/// let data = [1e5_f64, 7e5,  0.0, 5.0, 10.0,  -0.001, 0.0, 0.02,  -0.015, 0.0, 0.001];
/// let t = FlowTable::new(2, 3, data, 5.0).unwrap();
/// let cmd = t.voltage(4e5, 0.005);
/// assert_eq!(cmd.status, InverseStatus::Exact);
/// assert!((t.flow(4e5, cmd.voltage_v) - 0.005).abs() < 1e-15);
/// assert_eq!(t.voltage(4e5, 0.5).status, InverseStatus::SaturatedHigh);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct FlowTable<T, S> {
    np: usize,
    nu: usize,
    data: S,
    neutral: T,
}

/// `s[k]`, or 0 past its end: a valid table never reads past an end, and the fallback keeps
/// the inverse free of panic paths (a firmware image then links no panic formatting).
#[inline(always)]
fn get<T: Real>(s: &[T], k: usize) -> T {
    // a select of the address, then one load (cheaper on a Cortex-M than a select of the value)
    let zero = T::ZERO;
    *s.get(k).unwrap_or(&zero)
}

/// The largest table pressure (Pa absolute): 1000 bar.
pub const MAX_PRESSURE_PA: f64 = 1e8;
/// The largest table voltage magnitude (V).
pub const MAX_VOLTAGE_V: f64 = 1e4;
/// The largest table flow magnitude (kg/s).
pub const MAX_FLOW_KG_S: f64 = 1e3;

impl<T: Real, S: AsRef<[T]>> FlowTable<T, S> {
    /// Validates and wraps a table of `np` pressures × `nu` voltages (both >= 2) in the buffer
    /// layout above. Rejects: a wrong length, non-finite values, non-positive or unsorted
    /// pressures, unsorted voltages, a row that decreases in voltage, and a neutral voltage
    /// outside the voltage range.
    pub fn new(np: usize, nu: usize, data: S, neutral_voltage_v: T) -> Result<Self, ParamError> {
        if np < 2 {
            return Err(ParamError::Shape { field: "pressures_pa", expected: 2, found: np });
        }
        if nu < 2 {
            return Err(ParamError::Shape { field: "voltages_v", expected: 2, found: nu });
        }
        let d = data.as_ref();
        let need = np + nu + np * nu;
        if d.len() != need {
            return Err(ParamError::Shape { field: "flow_table", expected: need, found: d.len() });
        }
        // the lengths are checked above; `split_at_checked` and `get` keep every panic path
        // (and core's formatting, which a panic links) out of a firmware's image
        let Some((p, rest)) = d.split_at_checked(np) else {
            return Err(ParamError::Shape { field: "flow_table", expected: need, found: d.len() });
        };
        let Some((u, q)) = rest.split_at_checked(nu) else {
            return Err(ParamError::Shape { field: "flow_table", expected: need, found: d.len() });
        };
        // plausible ranges, so that interpolation and the inverse stay finite: 1000 bar,
        // ±10 kV, ±1000 kg/s (a table of ±1e308 V commanded an infinite voltage)
        for &x in p {
            positive("pressures_pa", x)?;
            less("pressures_pa", x, T::from_f64(MAX_PRESSURE_PA), "a plausible absolute pressure")?;
        }
        for &x in u {
            less("voltages_v", x.abs(), T::from_f64(MAX_VOLTAGE_V), "|voltage| plausible for a valve input")?;
        }
        for &x in q {
            less("mass_flows_kg_s", x.abs(), T::from_f64(MAX_FLOW_KG_S), "|mass flow| plausible for a valve")?;
        }
        if let Some(i) = p.windows(2).position(|w| matches!(w, [a, b] if !(b > a))) {
            return Err(ParamError::NotSorted { field: "pressures_pa", index: i + 1 });
        }
        if let Some(j) = u.windows(2).position(|w| matches!(w, [a, b] if !(b > a))) {
            return Err(ParamError::NotSorted { field: "voltages_v", index: j + 1 });
        }
        for (row, r) in q.chunks_exact(nu).enumerate() {
            if let Some(j) = r.windows(2).position(|w| matches!(w, [a, b] if b < a)) {
                return Err(ParamError::NotMonotonic { field: "mass_flows_kg_s", row, index: j + 1 });
            }
        }
        finite("neutral_voltage_v", neutral_voltage_v)?;
        let (u_lo, u_hi) = (get(u, 0), get(u, nu - 1));
        if neutral_voltage_v < u_lo || neutral_voltage_v > u_hi {
            return Err(ParamError::TooLarge {
                field: "neutral_voltage_v",
                value: neutral_voltage_v.to_f64(),
                bound: u_hi.to_f64(),
                inclusive: true,
                rule: "inside the table's voltage range",
            });
        }
        Ok(FlowTable { np, nu, data, neutral: neutral_voltage_v })
    }

    /// Wraps a table known to be valid (the crate's own generated tables).
    pub(crate) fn from_valid(np: usize, nu: usize, data: S, neutral_voltage_v: T) -> Self {
        FlowTable { np, nu, data, neutral: neutral_voltage_v }
    }

    /// Pressure axis (Pa absolute), strictly increasing.
    #[inline]
    pub fn pressures_pa(&self) -> &[T] {
        self.data.as_ref().get(..self.np).unwrap_or(&[])
    }
    /// Voltage axis (V), strictly increasing.
    #[inline]
    pub fn voltages_v(&self) -> &[T] {
        self.data.as_ref().get(self.np..self.np + self.nu).unwrap_or(&[])
    }
    /// Mass flows (kg/s, positive into the chamber), row-major `[pressure][voltage]`.
    #[inline]
    pub fn flows_kg_s(&self) -> &[T] {
        self.data.as_ref().get(self.np + self.nu..).unwrap_or(&[])
    }
    /// The voltage that closes the valve (V), returned on invalid input and preferred inside a
    /// zero-flow dead zone.
    #[inline]
    pub fn neutral_voltage_v(&self) -> T {
        self.neutral
    }
    /// Number of entries `np*nu`.
    #[inline]
    pub fn len(&self) -> usize {
        self.np * self.nu
    }
    /// Always `false` (a valid table has at least 2×2 entries).
    #[inline]
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Bracketing index `i` (`p[i] <= p <= p[i+1]`) and weight `w ∈ [0, 1]`, `p` clamped.
    #[inline]
    fn bracket(axis: &[T], x: T) -> (usize, T) {
        // an axis has at least two points (checked at construction); the slice pattern and
        // `get` only keep panic paths out of the image
        let [first, .., last] = *axis else { return (0, T::ZERO) };
        let x = x.clamp_to(first, last);
        let i = axis.partition_point(|&a| a <= x).clamp(1, axis.len() - 1) - 1;
        let (lo, hi) = (get(axis, i), get(axis, i + 1));
        let w = ((x - lo) / (hi - lo)).clamp_to(T::ZERO, T::ONE);
        (i, w)
    }

    /// Flow curve value at column `j` for the pressure bracket `(i, w)`.
    #[inline]
    fn row(&self, i: usize, w: T, j: usize) -> T {
        let q = self.flows_kg_s();
        let (a, b) = (get(q, i * self.nu + j), get(q, (i + 1) * self.nu + j));
        a + w * (b - a)
    }

    /// Forward map: mass flow (kg/s) at chamber pressure `p_pa` and voltage `u_v`, bilinear
    /// interpolation; inputs outside the grid are clamped to its edges. NaN input gives 0.
    pub fn flow(&self, p_pa: T, u_v: T) -> T {
        if !(p_pa.is_finite() && u_v.is_finite()) {
            return T::ZERO;
        }
        let (i, w) = Self::bracket(self.pressures_pa(), p_pa);
        let (j, s) = Self::bracket(self.voltages_v(), u_v);
        let (a, b) = (self.row(i, w, j), self.row(i, w, j + 1));
        a + s * (b - a)
    }

    /// Least and largest achievable flow `(qmin, qmax)` (kg/s) at pressure `p_pa` (clamped to
    /// the grid; NaN gives `(0, 0)`).
    pub fn flow_range(&self, p_pa: T) -> (T, T) {
        self.flow_range_at(&self.at(p_pa))
    }

    /// The pressure row at `p_pa` (absolute Pa), bracketed once for [`FlowTable::flow_range_at`]
    /// and [`FlowTable::voltage_at`]: a controller sample brackets each chamber's pressure once
    /// and reuses it for its limits and its inverse. `p_pa` is clamped to the grid.
    #[inline]
    pub fn at(&self, p_pa: T) -> PressureRow<T> {
        if !p_pa.is_finite() {
            return PressureRow { p_pa, i: 0, w: T::ZERO };
        }
        let (i, w) = Self::bracket(self.pressures_pa(), p_pa);
        PressureRow { p_pa, i, w }
    }

    /// The flow (kg/s) of column `j` on a bracketed row (0 for a non-finite pressure).
    #[inline]
    pub(crate) fn row_at(&self, r: &PressureRow<T>, j: usize) -> T {
        if r.p_pa.is_finite() { self.row(r.i, r.w, j) } else { T::ZERO }
    }

    /// [`FlowTable::flow_range`] on a bracketed row.
    #[inline]
    pub fn flow_range_at(&self, r: &PressureRow<T>) -> (T, T) {
        if !r.p_pa.is_finite() {
            return (T::ZERO, T::ZERO);
        }
        (self.row(r.i, r.w, 0), self.row(r.i, r.w, self.nu - 1))
    }

    /// Inverse map: the voltage that gives `q_kg_s` at chamber pressure `p_pa`.
    ///
    /// The flow curve at `p` is non-decreasing in voltage. Where it equals `q` on an interval
    /// (a dead zone), the point of that interval closest to the neutral voltage is returned.
    /// Flows beyond the achievable range give the end voltage and a saturation status. Never
    /// panics; O(log nu).
    pub fn voltage(&self, p_pa: T, q_kg_s: T) -> VoltageCommand<T> {
        self.voltage_at(&self.at(p_pa), q_kg_s)
    }

    /// The two flow rows (kg/s over the voltages) that bracket pressure row `i`, each `nu`
    /// long; empty past the table's end (never for a bracket of a valid table).
    #[inline]
    fn rows(&self, i: usize) -> (&[T], &[T]) {
        let q = self.flows_kg_s();
        let nu = self.nu;
        let pair = q.get(i * nu..).and_then(|r| r.get(..2 * nu)).unwrap_or(&[]);
        pair.split_at_checked(nu).unwrap_or((&[], &[]))
    }

    /// [`FlowTable::voltage`] on a bracketed row: the same result, bit for bit.
    pub fn voltage_at(&self, r: &PressureRow<T>, q_kg_s: T) -> VoltageCommand<T> {
        if !(r.p_pa.is_finite() && q_kg_s.is_finite()) {
            return VoltageCommand { voltage_v: self.neutral, status: InverseStatus::InvalidInput };
        }
        let u = self.voltages_v();
        let nu = self.nu;
        // the bracketing rows, found once for the whole search (row caching)
        let (r0, r1) = self.rows(r.i);
        if nu < 2 || r0.len() != nu || r1.len() != nu || u.len() != nu {
            // never for a valid table (checked at construction)
            return VoltageCommand { voltage_v: self.neutral, status: InverseStatus::InvalidInput };
        }
        let w = r.w;
        // `j.min(nu - 1)` is `j` on every call below; it lets the compiler drop the bounds
        // checks of the search (each slice is `nu` long)
        let row = |j: usize| {
            let j = j.min(nu - 1);
            let (a, b) = (get(r0, j), get(r1, j));
            a + w * (b - a)
        };
        if q_kg_s < row(0) {
            return VoltageCommand { voltage_v: get(u, 0), status: InverseStatus::SaturatedLow };
        }
        if q_kg_s > row(nu - 1) {
            return VoltageCommand { voltage_v: get(u, nu - 1), status: InverseStatus::SaturatedHigh };
        }
        let interp = |j: usize, a: T, b: T| {
            let (uj, uj1) = (get(u, j.min(nu - 1)), get(u, (j + 1).min(nu - 1)));
            if b > a { uj + (q_kg_s - a) / (b - a) * (uj1 - uj) } else { uj }
        };
        // The row is non-decreasing in voltage, so both crossings are found by bisection.
        // lowest voltage reaching q: the first column k >= 1 with row(k) >= q
        let (mut a, mut b) = (1, nu - 1);
        while a < b {
            let m = (a + b) / 2;
            if row(m) >= q_kg_s { b = m } else { a = m + 1 }
        }
        let j = a - 1;
        let (rj, rj1) = (row(j), row(j + 1));
        let lo = interp(j, rj, rj1);
        if rj < q_kg_s && q_kg_s < rj1 {
            // q strictly inside a rising segment: the highest crossing is in the same segment
            // and equal to the lowest, so the search below would return `lo` itself
            return VoltageCommand { voltage_v: lo, status: InverseStatus::Exact };
        }
        // highest voltage not exceeding q: the last column j <= nu-2 with row(j) <= q
        let (mut a, mut b) = (0, nu - 2);
        while a < b {
            let m = (a + b).div_ceil(2);
            if row(m) <= q_kg_s { a = m } else { b = m - 1 }
        }
        let (ra, rb) = (row(a), row(a + 1));
        let hi = if rb > ra { interp(a, ra, rb) } else { get(u, a + 1) };
        let hi = hi.max(lo);
        VoltageCommand { voltage_v: self.neutral.clamp_to(lo, hi), status: InverseStatus::Exact }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn implausible_axes_and_flows_are_refused() {
        // issue 19 R9: voltages of ±1e308 were accepted and the inverse commanded inf
        let d = [1e5, 7e5, -1e308, 1e308, -0.01, 0.01, -0.01, 0.01];
        assert_eq!(FlowTable::new(2, 2, d, 0.0).unwrap_err().field(), "voltages_v");
        let d = [1e5, 2e8, 0.0, 10.0, -0.01, 0.01, -0.01, 0.01];
        assert_eq!(FlowTable::new(2, 2, d, 5.0).unwrap_err().field(), "pressures_pa");
        let d = [1e5, 7e5, 0.0, 10.0, -1e4, 0.01, -0.01, 0.01];
        assert_eq!(FlowTable::new(2, 2, d, 5.0).unwrap_err().field(), "mass_flows_kg_s");
    }

    use super::*;

    fn small() -> FlowTable<f64, [f64; 11]> {
        FlowTable::new(2, 3, [1e5, 7e5, 0.0, 5.0, 10.0, -0.001, 0.0, 0.02, -0.015, 0.0, 0.001], 5.0).unwrap()
    }

    #[test]
    fn a_bracketed_row_gives_the_same_limits_and_inverse_bit_for_bit() {
        let t = small();
        for k in 0..400 {
            let p = 0.5e5 + 2e3 * k as f64;
            let r = t.at(p);
            assert_eq!(t.flow_range_at(&r), t.flow_range(p));
            for q in [-0.03, -0.004, 0.0, 1e-4, 0.002, 0.03, f64::NAN] {
                let (a, b) = (t.voltage_at(&r, q), t.voltage(p, q));
                assert_eq!(a.status, b.status);
                assert_eq!(a.voltage_v.to_bits(), b.voltage_v.to_bits());
            }
        }
        let r = t.at(f64::NAN);
        assert_eq!(t.flow_range_at(&r), (0.0, 0.0));
        assert_eq!(t.voltage_at(&r, 0.0).status, InverseStatus::InvalidInput);
    }

    #[test]
    fn bad_tables_are_rejected_by_name() {
        let e = FlowTable::new(2, 3, [1e5, 7e5, 0.0, 5.0, 10.0, -0.001, 0.0, 0.02, -0.015, 0.0], 5.0).unwrap_err();
        assert_eq!(e, ParamError::Shape { field: "flow_table", expected: 11, found: 10 });
        let e =
            FlowTable::new(2, 3, [7e5, 1e5, 0.0, 5.0, 10.0, -0.001, 0.0, 0.02, -0.015, 0.0, 0.001], 5.0).unwrap_err();
        assert_eq!(e, ParamError::NotSorted { field: "pressures_pa", index: 1 });
        let e =
            FlowTable::new(2, 3, [1e5, 7e5, 0.0, 5.0, 10.0, -0.001, 0.0, 0.02, -0.015, 0.002, 0.001], 5.0).unwrap_err();
        assert_eq!(e, ParamError::NotMonotonic { field: "mass_flows_kg_s", row: 1, index: 2 });
        let e = FlowTable::new(2, 3, [1e5, 7e5, 0.0, 5.0, 10.0, -0.001, f64::NAN, 0.02, -0.015, 0.0, 0.001], 5.0)
            .unwrap_err();
        assert_eq!(e, ParamError::NotFinite { field: "mass_flows_kg_s" });
        let e =
            FlowTable::new(2, 3, [1e5, 7e5, 0.0, 5.0, 10.0, -0.001, 0.0, 0.02, -0.015, 0.0, 0.001], 11.0).unwrap_err();
        assert_eq!(e.field(), "neutral_voltage_v");
        assert!(FlowTable::new(1, 3, [1e5, 0.0, 5.0, 10.0, 0.0, 0.0, 0.0], 5.0).is_err());
    }

    #[test]
    fn forward_is_bilinear_and_clamped() {
        let t = small();
        assert_eq!(t.flow(1e5, 10.0), 0.02);
        assert_eq!(t.flow(4e5, 10.0), 0.5 * (0.02 + 0.001));
        assert_eq!(t.flow(0.5e5, 12.0), 0.02); // clamped to the grid
        assert_eq!(t.flow(f64::NAN, 5.0), 0.0);
    }

    #[test]
    fn dead_zone_prefers_neutral_and_saturation_is_flagged() {
        // row with a zero plateau over [0, 5] V
        let t = FlowTable::new(2, 3, [1e5, 7e5, 0.0, 5.0, 10.0, 0.0, 0.0, 0.02, -0.015, 0.0, 0.0], 5.0).unwrap();
        assert_eq!(t.voltage(1e5, 0.0).voltage_v, 5.0);
        assert_eq!(t.voltage(7e5, 0.0).voltage_v, 5.0);
        let c = t.voltage(1e5, -0.001);
        assert_eq!((c.voltage_v, c.status), (0.0, InverseStatus::SaturatedLow));
        let c = t.voltage(7e5, 0.001);
        assert_eq!((c.voltage_v, c.status), (10.0, InverseStatus::SaturatedHigh));
        let c = t.voltage(f64::NAN, 0.001);
        assert_eq!((c.voltage_v, c.status), (5.0, InverseStatus::InvalidInput));
        assert_eq!(t.flow_range(4e5), (-0.0075, 0.01));
    }
}
