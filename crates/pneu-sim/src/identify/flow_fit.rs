//! A measured valve characterisation (chamber pressure, voltage, mass flow), as \[Abry16\]
//! Sec. III-C measured its servovalves, projected onto the nearest valid flow table.
//!
//! The file: a header row and one measurement per row, the columns in any order, separated by
//! commas, semicolons or tabs; `pressure_pa`, `voltage_v` and `mass_flow_kg_s` by name, or the
//! user's names mapped to them with units (`"P [bar]" -> "pressure_pa:bar"`, `"q" ->
//! "mass_flow_kg_s:g_s"`). Repeated measurements of one (pressure, voltage) cell are averaged.
//!
//! The projection: a flow table must not decrease with the voltage along a pressure row
//! (the servo inverse needs it). Each row is replaced by its isotonic regression in voltage
//! (pool-adjacent-violators, weighted by the measurements per cell): the non-decreasing
//! sequence nearest to the measured one in least squares. How far each point moved is
//! reported. A row with fewer than [`MIN_VOLTAGES`] voltages, a missing cell, or a row that
//! had to move a point by more than [`MAX_MOVE_FRACTION`] of the row's flow span (the data
//! contradict a valve, they are not its noise) is refused, naming the rows.

use std::collections::BTreeMap;
use std::path::Path;

use pneu_core::flow::FlowTable;

use crate::error::SimError;

/// Fewest voltages a pressure row needs.
pub const MIN_VOLTAGES: usize = 4;
/// Largest move of a point, as a fraction of its row's flow span, that the projection takes
/// for noise.
pub const MAX_MOVE_FRACTION: f64 = 0.25;

/// The columns a characterisation has.
const COLUMNS: [&str; 3] = ["pressure_pa", "voltage_v", "mass_flow_kg_s"];

/// How the projection changed a table.
#[derive(Debug, Clone, PartialEq)]
pub struct Projection {
    /// The valid table.
    pub table: FlowTable<f64, Vec<f64>>,
    /// Measurements read (rows of the file).
    pub measurements: usize,
    /// Per cell `(pressure_pa, voltage_v, measured, projected)` mass flows (kg/s), row-major.
    pub moves: Vec<(f64, f64, f64, f64)>,
    /// Largest move (kg/s).
    pub max_move_kg_s: f64,
    /// RMS move over the cells (kg/s).
    pub rms_move_kg_s: f64,
    /// Cells that moved at all.
    pub moved_cells: usize,
}

fn perr(path: &Path, line: usize, message: String) -> SimError {
    SimError::Parse { path: path.into(), line: Some(line), message }
}

/// Pool-adjacent-violators: the non-decreasing least-squares fit of `y` with weights `w`.
pub fn isotonic(y: &[f64], w: &[f64]) -> Vec<f64> {
    // blocks of (mean, weight, count)
    let mut blocks: Vec<(f64, f64, usize)> = Vec::with_capacity(y.len());
    for (&v, &wt) in y.iter().zip(w) {
        blocks.push((v, wt, 1));
        while blocks.len() > 1 {
            let (m1, w1, n1) = blocks[blocks.len() - 1];
            let (m0, w0, n0) = blocks[blocks.len() - 2];
            if m0 <= m1 {
                break;
            }
            blocks.pop();
            let last = blocks.len() - 1;
            blocks[last] = ((m0 * w0 + m1 * w1) / (w0 + w1), w0 + w1, n0 + n1);
        }
    }
    blocks.iter().flat_map(|&(m, _, n)| std::iter::repeat_n(m, n)).collect()
}

/// A characterisation as read: the grid, each cell's mean flow and measurement count.
#[derive(Debug, Clone, PartialEq)]
pub struct Measured {
    /// Pressures (Pa absolute), increasing.
    pub pressures_pa: Vec<f64>,
    /// Voltages (V), increasing.
    pub voltages_v: Vec<f64>,
    /// Mean mass flow (kg/s) of each cell, row-major `[pressure][voltage]`.
    pub flows_kg_s: Vec<f64>,
    /// Measurements per cell, row-major.
    pub counts: Vec<f64>,
    /// The file line of each cell's first measurement, row-major.
    pub lines: Vec<usize>,
    /// Measurements read (rows of the file).
    pub measurements: usize,
    /// Which of the file's columns became which quantity, in the order pressure, voltage,
    /// mass flow.
    pub matched: [String; 3],
}

/// Reads a measured characterisation (text of `path`) with the user's column names mapped by
/// `columns` (`(user name, "pressure_pa:bar")`, ...; gauge units add `atmosphere_pa`):
/// any column order, `,` `;` or tab. Every pressure row must have every voltage (at least
/// [`MIN_VOLTAGES`]); a sparse row is an error naming it.
pub fn read_characterisation(
    text: &str,
    path: &Path,
    columns: &[(&str, &str)],
    atmosphere_pa: f64,
) -> Result<Measured, SimError> {
    let mut map: BTreeMap<String, (usize, f64, bool)> = BTreeMap::new();
    for (user, target) in columns {
        let (sig, unit) = target.split_once(':').unwrap_or((target, ""));
        let c = COLUMNS.iter().position(|c| *c == sig).ok_or_else(|| SimError::Unknown {
            kind: "flow-table column",
            name: sig.to_string(),
            known: COLUMNS.iter().map(|s| s.to_string()).collect(),
        })?;
        let (f, gauge) = super::log::unit_factor(&unit.to_ascii_lowercase()).ok_or_else(|| {
            SimError::Mismatch(format!("column {user:?}: unknown unit {unit:?} (known: {})", super::log::UNITS))
        })?;
        map.insert(user.to_string(), (c, f, gauge));
    }
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (hl, header) = lines.next().ok_or_else(|| perr(path, 1, "empty file".into()))?;
    let header = header.trim_start_matches('\u{feff}');
    let sep = [';', '\t', ','].into_iter().find(|c| header.contains(*c)).unwrap_or(',');
    let names: Vec<&str> = header.split(sep).map(|h| h.trim().trim_matches('"')).collect();
    let mut idx: [Option<(usize, f64, bool)>; 3] = [None; 3];
    for (j, n) in names.iter().enumerate() {
        let t = map.get(*n).copied().or_else(|| COLUMNS.iter().position(|c| c == n).map(|c| (c, 1.0, false)));
        if let Some((c, f, g)) = t {
            idx[c] = Some((j, f, g));
        }
    }
    for (c, i) in idx.iter().enumerate() {
        if i.is_none() {
            return Err(perr(path, hl + 1, format!("no column {} (or one mapped to it) in {names:?}", COLUMNS[c])));
        }
    }
    // (pressure, voltage) -> (sum of flows, count, first line)
    let mut cells: BTreeMap<(u64, u64), (f64, f64, usize)> = BTreeMap::new();
    let mut n_meas = 0;
    for (i, l) in lines {
        let cells_txt: Vec<&str> = l.split(sep).map(|c| c.trim().trim_matches('"')).collect();
        let mut v = [0.0; 3];
        for (c, slot) in idx.iter().enumerate() {
            let (j, f, gauge) = slot.unwrap_or((0, 1.0, false));
            let txt = cells_txt.get(j).copied().unwrap_or("");
            let x: f64 =
                txt.parse().map_err(|_| perr(path, i + 1, format!("{}: not a number: {txt:?}", COLUMNS[c])))?;
            v[c] = x * f + if gauge { atmosphere_pa } else { 0.0 };
            if !v[c].is_finite() {
                return Err(perr(path, i + 1, format!("{}: not finite", COLUMNS[c])));
            }
        }
        if !(v[0] > 0.0) {
            return Err(perr(path, i + 1, format!("pressure_pa = {} must be > 0 (absolute)", v[0])));
        }
        let e = cells.entry((v[0].to_bits(), v[1].to_bits())).or_insert((0.0, 0.0, i + 1));
        e.0 += v[2];
        e.1 += 1.0;
        n_meas += 1;
    }
    let mut ps: Vec<f64> = cells.keys().map(|k| f64::from_bits(k.0)).collect();
    ps.sort_by(f64::total_cmp);
    ps.dedup();
    let mut us: Vec<f64> = cells.keys().map(|k| f64::from_bits(k.1)).collect();
    us.sort_by(f64::total_cmp);
    us.dedup();
    if ps.len() < 2 {
        return Err(SimError::Mismatch(format!(
            "{}: {} pressure row(s); a table needs at least 2",
            path.display(),
            ps.len()
        )));
    }
    // rows without every voltage: counted in one pass over the cells (sorted by pressure, then
    // voltage), and only the first few described, so that a large sparse file costs linear
    // time and a bounded message
    let mut per_row: BTreeMap<u64, usize> = BTreeMap::new();
    for (pk, _) in cells.keys() {
        *per_row.entry(*pk).or_insert(0) += 1;
    }
    let mut sparse = Vec::new();
    let mut n_sparse = 0;
    for &p in &ps {
        let have = per_row.get(&p.to_bits()).copied().unwrap_or(0);
        if have < MIN_VOLTAGES || have < us.len() {
            n_sparse += 1;
            if sparse.len() < MAX_LISTED_ROWS {
                let missing: Vec<String> = us
                    .iter()
                    .filter(|u| !cells.contains_key(&(p.to_bits(), u.to_bits())))
                    .take(5)
                    .map(|u| format!("{u} V"))
                    .collect();
                sparse.push(format!(
                    "{p} Pa: {have} of {} voltages{}",
                    us.len(),
                    if missing.is_empty() { String::new() } else { format!(" (missing {})", missing.join(", ")) }
                ));
            }
        }
    }
    if n_sparse > 0 {
        let more = if n_sparse > sparse.len() {
            format!("; and {} more rows", n_sparse - sparse.len())
        } else {
            String::new()
        };
        return Err(SimError::Mismatch(format!(
            "{}: too sparse to project (every pressure row needs every voltage, at least {MIN_VOLTAGES}): {}{more}",
            path.display(),
            sparse.join("; ")
        )));
    }
    let (mut flows, mut counts, mut lines_of) = (Vec::new(), Vec::new(), Vec::new());
    for &p in &ps {
        for &u in &us {
            let (s, n, line) = cells[&(p.to_bits(), u.to_bits())];
            flows.push(s / n);
            counts.push(n);
            lines_of.push(line);
        }
    }
    let name_of = |c: usize| idx[c].map_or(String::new(), |(j, ..)| names[j].to_string());
    Ok(Measured {
        pressures_pa: ps,
        voltages_v: us,
        flows_kg_s: flows,
        counts,
        lines: lines_of,
        measurements: n_meas,
        matched: [name_of(0), name_of(1), name_of(2)],
    })
}

/// Sparse rows an error describes; the others are counted.
pub const MAX_LISTED_ROWS: usize = 5;

/// A measured characterisation read as it is ([`read_characterisation`]) and validated as a
/// flow table, without projection: a row that falls with the voltage is an error naming it
/// (`pneu table fit` projects such data).
pub fn read_flow_table(
    text: &str,
    path: &Path,
    columns: &[(&str, &str)],
    neutral_voltage_v: f64,
    atmosphere_pa: f64,
) -> Result<(FlowTable<f64, Vec<f64>>, Measured), SimError> {
    let m = read_characterisation(text, path, columns, atmosphere_pa)?;
    let nu = m.voltages_v.len();
    for (i, row) in m.flows_kg_s.chunks(nu).enumerate() {
        if let Some(j) = (1..nu).find(|&j| row[j] < row[j - 1]) {
            return Err(perr(
                path,
                m.lines[i * nu + j],
                format!(
                    "the flow at {} Pa falls from {} V to {} V; a table must not decrease with the voltage \
                     (pneu table fit projects measured data onto the nearest one that does not)",
                    m.pressures_pa[i],
                    m.voltages_v[j - 1],
                    m.voltages_v[j]
                ),
            ));
        }
    }
    let t = FlowTable::from_axes(&m.pressures_pa, &m.voltages_v, &m.flows_kg_s, neutral_voltage_v)
        .map_err(SimError::Param)?;
    Ok((t, m))
}

/// Reads a measured characterisation ([`read_characterisation`]) and projects it onto the
/// nearest valid table.
pub fn fit_flow_table(
    text: &str,
    path: &Path,
    columns: &[(&str, &str)],
    neutral_voltage_v: f64,
    atmosphere_pa: f64,
) -> Result<Projection, SimError> {
    let m = read_characterisation(text, path, columns, atmosphere_pa)?;
    let (ps, us) = (&m.pressures_pa, &m.voltages_v);
    let nu = us.len();
    let mut flows = Vec::with_capacity(ps.len() * nu);
    let mut moves = Vec::with_capacity(ps.len() * nu);
    let mut contradictions = Vec::new();
    let mut n_contradictions = 0;
    for (i, &p) in ps.iter().enumerate() {
        let y = &m.flows_kg_s[i * nu..(i + 1) * nu];
        let w = &m.counts[i * nu..(i + 1) * nu];
        let first_line = &m.lines[i * nu..(i + 1) * nu];
        let fit = isotonic(y, w);
        let span = y.iter().fold(f64::NEG_INFINITY, |a, b| a.max(*b)) - y.iter().fold(f64::INFINITY, |a, b| a.min(*b));
        let worst = (0..y.len()).max_by(|&a, &b| (fit[a] - y[a]).abs().total_cmp(&(fit[b] - y[b]).abs())).unwrap_or(0);
        if span > 0.0 && (fit[worst] - y[worst]).abs() > MAX_MOVE_FRACTION * span {
            n_contradictions += 1;
            if contradictions.len() == MAX_LISTED_ROWS {
                continue;
            }
            contradictions.push(format!(
                "{p} Pa (line {}: {} V moves by {:.0} % of the row's span)",
                first_line[worst],
                us[worst],
                100.0 * (fit[worst] - y[worst]).abs() / span
            ));
        }
        for (j, &u) in us.iter().enumerate() {
            moves.push((p, u, y[j], fit[j]));
        }
        flows.extend_from_slice(&fit);
    }
    if !contradictions.is_empty() {
        return Err(SimError::Mismatch(
            format!(
                "{}: too contradictory to project (flow falling with voltage by more than {:.0} % of a row's span): {}",
                path.display(),
                100.0 * MAX_MOVE_FRACTION,
                contradictions.join("; ")
            ) + &if n_contradictions > contradictions.len() {
                format!("; and {} more rows", n_contradictions - contradictions.len())
            } else {
                String::new()
            },
        ));
    }
    let table = FlowTable::from_axes(ps, us, &flows, neutral_voltage_v).map_err(SimError::Param)?;
    let d: Vec<f64> = moves.iter().map(|m| (m.3 - m.2).abs()).collect();
    Ok(Projection {
        table,
        measurements: m.measurements,
        max_move_kg_s: d.iter().fold(0.0, |a, b| a.max(*b)),
        rms_move_kg_s: (d.iter().map(|x| x * x).sum::<f64>() / d.len().max(1) as f64).sqrt(),
        moved_cells: d.iter().filter(|x| **x > 0.0).count(),
        moves,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn isotonic_pools_violators_and_keeps_monotone_data() {
        assert_eq!(isotonic(&[1.0, 2.0, 3.0], &[1.0; 3]), vec![1.0, 2.0, 3.0]);
        assert_eq!(isotonic(&[1.0, 3.0, 2.0, 4.0], &[1.0; 4]), vec![1.0, 2.5, 2.5, 4.0]);
        // weights: the heavier point pulls the pool
        let f = isotonic(&[3.0, 1.0], &[3.0, 1.0]);
        assert_eq!(f, vec![2.5, 2.5]);
    }

    #[test]
    fn a_shuffled_semicolon_file_with_units_projects_and_bad_ones_are_named() {
        let mut text = String::from("q [g/s];u;P [bar]\n");
        for p in [1.0, 4.0] {
            for (k, u) in [0.0, 2.5, 5.0, 7.5, 10.0].iter().enumerate() {
                // one small violation at 7.5 V in the 4 bar row
                let q = (k as f64 - 2.0) * 5.0 + if p == 4.0 && k == 3 { -6.0 } else { 0.0 };
                text.push_str(&format!("{q};{u};{p}\n"));
            }
        }
        let cols = [("q [g/s]", "mass_flow_kg_s:g_s"), ("u", "voltage_v"), ("P [bar]", "pressure_pa:bar")];
        let pr = fit_flow_table(&text, Path::new("m.csv"), &cols, 5.0, 1e5).unwrap();
        assert_eq!(pr.measurements, 10);
        assert_eq!(pr.moved_cells, 2);
        // 0 and -1 g/s pool to -0.5: each moves by 0.5 g/s
        assert!((pr.max_move_kg_s - 5e-4).abs() < 1e-12, "{}", pr.max_move_kg_s);
        assert_eq!(pr.table.pressures_pa(), &[1e5, 4e5]);
        // a sparse row is refused by name
        let sparse = text.lines().filter(|l| !l.ends_with(";7.5;4")).collect::<Vec<_>>().join("\n");
        let e = fit_flow_table(&sparse, Path::new("m.csv"), &cols, 5.0, 1e5).unwrap_err().to_string();
        assert!(e.contains("400000 Pa") && e.contains("7.5 V"), "{e}");
        // a contradictory row too
        let bad = text.replace("10;10;4", "-20;10;4");
        let e = fit_flow_table(&bad, Path::new("m.csv"), &cols, 5.0, 1e5).unwrap_err().to_string();
        assert!(e.contains("contradictory") && e.contains("400000 Pa"), "{e}");
    }
}
