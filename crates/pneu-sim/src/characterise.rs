//! Valve characterisation: measure a simulated servovalve at steady state on a grid of
//! chamber pressures × voltages and build a core flow table, as [Abry16] Sec. III-C did on its
//! bench. The controller then inverts a table, with a table's interpolation error, while the
//! plant passes the valve's true flow.

use pneu_core::ParamError;
use pneu_core::flow::FlowTable;

use crate::plant::valves::Servovalve;

/// Measures `valve` on 1-7 bar (0.5 bar steps) × 0-10 V (0.5 V steps): 273 entries, each the
/// steady flow with the spool settled at the voltage's position.
pub fn characterise(valve: &Servovalve) -> Result<FlowTable<f64, Vec<f64>>, ParamError> {
    let pressures: Vec<f64> = (0..13).map(|i| 1e5 + 0.5e5 * i as f64).collect();
    let voltages: Vec<f64> = (0..21).map(|j| 0.5 * j as f64).collect();
    let mut flows = Vec::with_capacity(pressures.len() * voltages.len());
    for &p in &pressures {
        for &u in &voltages {
            flows.push(valve.steady_flow(p, u));
        }
    }
    FlowTable::from_axes(&pressures, &voltages, &flows, valve.model().params().neutral_voltage_v)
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
        assert!((t.flow(4e5, 7.5) - v.steady_flow(4e5, 7.5)).abs() < 1e-15);
        // between nodes the table interpolates: near the dead zone it differs from the valve
        let (tab, real) = (t.flow(4.25e5, 5.25), v.steady_flow(4.25e5, 5.25));
        assert!((tab - real).abs() > 1e-5, "table {tab} valve {real}");
    }
}
