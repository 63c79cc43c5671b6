//! The units of the FMUs' variables, from the unit suffixes of pneu's names (`_m`, `_pa`,
//! `_n_per_m`, ...; the convention of the trace columns and bench fields): the FMI unit name
//! and its SI base-unit exponents for the model description's `UnitDefinitions`.

/// SI base-unit exponents `[kg, m, s, A, K, rad]`.
pub type Exponents = [i32; 6];

/// Suffix, FMI unit name, base-unit exponents; a suffix that ends another comes first
/// (`_n_per_m` before `_m`).
const UNITS: [(&str, &str, Exponents); 26] = [
    ("_n_per_m_s", "N/(m.s)", [1, 0, -3, 0, 0, 0]),
    ("_n_s_per_m", "N.s/m", [1, 0, -1, 0, 0, 0]),
    ("_n_per_m", "N/m", [1, 0, -2, 0, 0, 0]),
    ("_j_kg_k", "J/(kg.K)", [0, 2, -2, 0, -1, 0]),
    ("_w_k", "W/K", [1, 2, -3, 0, -1, 0]),
    ("_rad_s", "rad/s", [0, 0, -1, 0, 0, 1]),
    ("_per_s2", "1/s2", [0, 0, -2, 0, 0, 0]),
    ("_per_s", "1/s", [0, 0, -1, 0, 0, 0]),
    ("_hz", "Hz", [0, 0, -1, 0, 0, 0]),
    ("_m_s2", "m/s2", [0, 1, -2, 0, 0, 0]),
    ("_m_s3", "m/s3", [0, 1, -3, 0, 0, 0]),
    ("_kg_s", "kg/s", [1, 0, -1, 0, 0, 0]),
    ("_m_s", "m/s", [0, 1, -1, 0, 0, 0]),
    ("_n_s", "N.s", [1, 1, -1, 0, 0, 0]),
    ("_m2", "m2", [0, 2, 0, 0, 0, 0]),
    ("_m3", "m3", [0, 3, 0, 0, 0, 0]),
    ("_kg", "kg", [1, 0, 0, 0, 0, 0]),
    ("_pa", "Pa", [1, -1, -2, 0, 0, 0]),
    ("_k", "K", [0, 0, 0, 0, 1, 0]),
    ("_n", "N", [1, 1, -2, 0, 0, 0]),
    ("_m", "m", [0, 1, 0, 0, 0, 0]),
    ("_v", "V", [1, 2, -3, -1, 0, 0]),
    ("_s", "s", [0, 0, 1, 0, 0, 0]),
    // codes and ratios: no unit
    ("_code", "", [0; 6]),
    ("_ratio", "", [0; 6]),
    ("_index", "", [0; 6]),
];

/// Names that end like a unit but are codes: the on/off valve positions.
const ONOFF_CODES: [&str; 2] = ["valve_p", "valve_n"];

/// The FMI unit of a name (`"m"` for `position_m`, `"N/m"` for `kcl_n_per_m`), with its
/// base-unit exponents; `None` for a code, a count or a ratio (`valve_p`, `overlap`).
pub fn unit_of(name: &str) -> Option<(&'static str, Exponents)> {
    // a list element (`initial_pressure_pa[1]`) has the list's unit
    let base = name.split('[').next().unwrap_or(name);
    // the on/off valve codes end in the chamber's letter, not in a unit
    if ONOFF_CODES.contains(&base) {
        return None;
    }
    UNITS.iter().find(|(s, _, _)| base.ends_with(s)).filter(|(_, u, _)| !u.is_empty()).map(|&(_, u, e)| (u, e))
}

#[cfg(test)]
mod tests {
    use super::unit_of;

    #[test]
    fn suffixes_give_units_longest_first() {
        assert_eq!(unit_of("position_m").map(|u| u.0), Some("m"));
        assert_eq!(unit_of("kcl_n_per_m").map(|u| u.0), Some("N/m"));
        assert_eq!(unit_of("bcl_n_s_per_m").map(|u| u.0), Some("N.s/m"));
        assert_eq!(unit_of("ref_stiffness_rate_n_per_m_s").map(|u| u.0), Some("N/(m.s)"));
        assert_eq!(unit_of("cylinder.dead_volume_p_m3").map(|u| u.0), Some("m3"));
        assert_eq!(unit_of("initial_pressure_pa[1]"), Some(("Pa", [1, -1, -2, 0, 0, 0])));
        assert_eq!(unit_of("valves.natural_frequency_hz").map(|u| u.0), Some("Hz"));
        assert_eq!(unit_of("voltage_p_v"), Some(("V", [1, 2, -3, -1, 0, 0])));
        for none in ["valve_p", "valve_n", "valves.overlap", "gas.heat_capacity_ratio", "fault"] {
            assert_eq!(unit_of(none), None, "{none}");
        }
    }
}
