//! One chamber's mass and energy balance (ideal gas, homogeneous, \[Abry16\] Sec. III-A).
//!
//! With mass `m`, temperature `T`, volume `V` and `p = m*r*T/V`:
//! - `dm/dt = Σ q` (flows positive into the chamber);
//! - `m*cv*dT/dt = Σ_in q*(cp*T_in - cv*T) - Σ_out |q|*r*T - p*dV/dt + Qdot`, with the
//!   convective exchange `Qdot = hA*(T_wall - T)`.

use serde::{Deserialize, Serialize};

/// The heat-exchange model of the chambers.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", deny_unknown_fields, rename_all = "snake_case")]
pub enum Thermal {
    /// Temperature held at the wall temperature (infinite exchange).
    Isothermal,
    /// No heat exchange.
    Adiabatic,
    /// The polytropic law (1) of \[Abry16\] with index `k`: the temperature moves so that
    /// `dp/dt = k*r*T_supply/V*Σq - k*p*dV/dt/V`, i.e.
    /// `m*dT/dt = (k*T_supply - T)*Σq - (k - 1)*p*dV/dt/r`.
    Polytropic {
        /// Polytropic index `k` in [1, γ].
        index: f64,
    },
    /// Convective exchange with the wall, `Qdot = hA*(T_wall - T)`.
    Convective {
        /// Heat transfer coefficient times wall area `hA` (W/K).
        heat_transfer_w_k: f64,
    },
}

/// Gas properties (SI).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GasParams {
    /// Specific gas constant `r` (J/(kg·K)). Default 287.
    pub gas_constant_j_kg_k: f64,
    /// Ratio of specific heats `γ`. Default 1.4.
    pub heat_capacity_ratio: f64,
    /// Supply air temperature (K). Default 293.
    pub supply_temperature_k: f64,
    /// Wall (and ambient) temperature (K). Default 293.
    pub wall_temperature_k: f64,
}

impl GasParams {
    /// The isentropic sound speed `sqrt(γ*r*T)` (m/s) of this gas at `t_k` (K).
    pub fn sound_speed_m_s(&self, t_k: f64) -> f64 {
        (self.heat_capacity_ratio * self.gas_constant_j_kg_k * t_k).sqrt()
    }
}

impl Default for GasParams {
    fn default() -> Self {
        GasParams {
            gas_constant_j_kg_k: 287.0,
            heat_capacity_ratio: 1.4,
            supply_temperature_k: 293.0,
            wall_temperature_k: 293.0,
        }
    }
}

/// A flow into (positive) or out of (negative) a chamber, with the temperature of the gas
/// that arrives when it flows in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChamberFlow {
    /// Mass flow into the chamber (kg/s).
    pub mass_flow_kg_s: f64,
    /// Upstream temperature when flowing in (K).
    pub inflow_temperature_k: f64,
}

/// `(dm/dt, dT/dt)` of a chamber (kg/s, K/s) with mass `m_kg`, temperature `t_k`, volume
/// `v_m3` changing at `dv_m3_s`, and the flows `flows`.
pub fn chamber_rates(
    gas: &GasParams,
    thermal: &Thermal,
    m_kg: f64,
    t_k: f64,
    v_m3: f64,
    dv_m3_s: f64,
    flows: &[ChamberFlow],
) -> (f64, f64) {
    let dm: f64 = flows.iter().map(|f| f.mass_flow_kg_s).sum();
    let qdot = match *thermal {
        Thermal::Isothermal => return (dm, 0.0),
        Thermal::Adiabatic => 0.0,
        Thermal::Polytropic { index } => {
            let p = m_kg * gas.gas_constant_j_kg_k * t_k / v_m3;
            let dt = ((index * gas.supply_temperature_k - t_k) * dm
                - (index - 1.0) * p * dv_m3_s / gas.gas_constant_j_kg_k)
                / m_kg;
            return (dm, dt);
        }
        Thermal::Convective { heat_transfer_w_k } => heat_transfer_w_k * (gas.wall_temperature_k - t_k),
    };
    let g = gas.heat_capacity_ratio;
    let r = gas.gas_constant_j_kg_k;
    let cv = r / (g - 1.0);
    let p = m_kg * r * t_k / v_m3;
    let mut enthalpy = 0.0; // in units of cv (K·kg/s)
    for f in flows {
        let q = f.mass_flow_kg_s;
        enthalpy += if q > 0.0 { q * (g * f.inflow_temperature_k - t_k) } else { q * (g - 1.0) * t_k };
    }
    let dt = (enthalpy - (p * dv_m3_s - qdot) / cv) / m_kg;
    (dm, dt)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn adiabatic_compression_follows_the_isentrope() {
        // closed chamber: T V^(γ-1) = const, so dT/dt = -(γ-1) T dV/dt / V
        let gas = GasParams::default();
        let (dm, dt) = chamber_rates(&gas, &Thermal::Adiabatic, 1e-3, 300.0, 2e-4, -1e-3, &[]);
        assert_eq!(dm, 0.0);
        assert!((dt - 0.4 * 300.0 * 1e-3 / 2e-4).abs() < 1e-9);
    }

    #[test]
    fn filling_at_constant_volume_heats_toward_gamma_t_supply() {
        let gas = GasParams::default();
        let f = [ChamberFlow { mass_flow_kg_s: 1e-3, inflow_temperature_k: 293.0 }];
        let (_, dt) = chamber_rates(&gas, &Thermal::Adiabatic, 1e-3, 293.0, 2e-4, 0.0, &f);
        // dT/dt = q*(γ T_in - T)/m = 1 * (0.4*293)
        assert!((dt - 0.4 * 293.0).abs() < 1e-9);
        let (_, dt) = chamber_rates(&gas, &Thermal::Isothermal, 1e-3, 293.0, 2e-4, 0.0, &f);
        assert_eq!(dt, 0.0);
    }
}
