//! Valve characterisation: measure a simulated servovalve at steady state on a grid of
//! chamber pressures × voltages and build a core flow table, as \[Abry16\] Sec. III-C did on its
//! bench. The controller then inverts a table, with a table's interpolation error, while the
//! plant passes the valve's true flow.

use pneu_core::ParamError;
use pneu_core::flow::FlowTable;

use crate::error::SimError;
use crate::plant::valves::Servovalve;

/// Pressure rows of a characterisation: atmosphere to supply in 12 equal steps.
pub const PRESSURE_ROWS: usize = 13;
/// Voltage columns: the valve's full range in 20 equal steps.
pub const VOLTAGE_COLUMNS: usize = 21;

/// Measures `valve` from its exhaust (atmospheric) to its supply pressure in 13 rows × its
/// voltage range `neutral ± half_span` in 21 columns (1-7 bar × 0-10 V in 0.5 steps on the
/// \[Abry16\] bench: 273 entries), each the steady flow with the spool settled. Works for any
/// supply; a valve model whose flow decreases in voltage gives [`SimError::Table`] naming
/// the pressure and the voltage.
pub fn characterise(valve: &Servovalve) -> Result<FlowTable<f64, Vec<f64>>, SimError> {
    let m = valve.model().params();
    let (pe, ps) = (m.exhaust_pressure_pa, m.supply_pressure_pa);
    let (u0, u1) = (m.neutral_voltage_v - m.half_span_v, m.neutral_voltage_v + m.half_span_v);
    let rows = (PRESSURE_ROWS - 1) as f64;
    let cols = (VOLTAGE_COLUMNS - 1) as f64;
    let pressures: Vec<f64> = (0..PRESSURE_ROWS).map(|i| pe + (ps - pe) * i as f64 / rows).collect();
    let voltages: Vec<f64> = (0..VOLTAGE_COLUMNS).map(|j| u0 + (u1 - u0) * j as f64 / cols).collect();
    let mut flows = Vec::with_capacity(pressures.len() * voltages.len());
    for &p in &pressures {
        for &u in &voltages {
            flows.push(valve.steady_flow(p, u));
        }
    }
    FlowTable::from_axes(&pressures, &voltages, &flows, m.neutral_voltage_v).map_err(|e| match e {
        ParamError::NotMonotonic { row, index, .. } => SimError::Table {
            valve: "servovalve",
            supply_pa: ps,
            pressure_pa: pressures.get(row).copied().unwrap_or(f64::NAN),
            voltage_v: voltages.get(index).copied().unwrap_or(f64::NAN),
        },
        e => SimError::In { part: "valves", source: e },
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::valves::ServovalvePlantParams;

    #[test]
    fn characterised_table_reproduces_the_valve_at_the_grid_and_differs_between() {
        let v = Servovalve::new(ServovalvePlantParams::default()).unwrap();
        let t = characterise(&v).unwrap();
        assert_eq!(t.len(), 273);
        assert_eq!(t.pressures_pa()[1], 1.5e5);
        assert!((t.flow(4e5, 7.5) - v.steady_flow(4e5, 7.5)).abs() < 1e-15);
        // between nodes the table interpolates: near the dead zone it differs from the valve
        let (tab, real) = (t.flow(4.25e5, 5.25), v.steady_flow(4.25e5, 5.25));
        assert!((tab - real).abs() > 1e-5, "table {tab} valve {real}");
    }

    #[test]
    fn any_supply_from_3_to_10_bar_gives_a_valid_table_spanning_it() {
        for ps in [3e5, 4e5, 5e5, 6e5, 6.53e5, 8e5, 10e5] {
            let mut p = ServovalvePlantParams::default();
            p.model.supply_pressure_pa = ps;
            let t = characterise(&Servovalve::new(p).unwrap()).unwrap();
            let (pr, _, _) = (t.pressures_pa(), 0, 0);
            assert_eq!((pr[0], pr[pr.len() - 1]), (1e5, ps));
            // at the supply the valve can only vent; at the exhaust only fill
            assert!(t.flow(ps, 10.0).abs() < 1e-4 && t.flow(1e5, 0.0).abs() < 1e-4);
        }
    }
}
