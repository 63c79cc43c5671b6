//! The parameter groups an identification can free, each as bench paths
//! ([`Bench::value`](crate::bench::Bench::value)) with a start value and physical bounds.
//!
//! | group | parameters |
//! | --- | --- |
//! | `friction` | viscous, Coulomb, static, Stribeck velocity (or the model law's three) |
//! | `dead_volumes` | the chambers' dead volumes (one shared value on a symmetric cylinder, which the fit keeps symmetric; one each on a single-rod cylinder) |
//! | `thermal` | the heat-transfer coefficient `hA`, or the polytropic index |
//! | `valve` | servovalve: supply and exhaust areas (its gain), overlap, spool bandwidth; on/off: area |
//! | `leakage` | the valve's leakage area |
//! | `switching` | on/off valve: dead time and opening time |
//! | `nozzle` | the valves' discharge coefficient |
//! | `tube` | the tubes' length and inner diameter (a bench with `[tubes]` and a fixed `segments` count) |

use crate::bench::Bench;
use crate::error::SimError;
use crate::plant::chamber::Thermal;
use crate::plant::friction::Friction;

/// The group names, in the order of the table above.
pub const SUBSETS: [&str; 8] =
    ["friction", "dead_volumes", "thermal", "valve", "leakage", "switching", "nozzle", "tube"];

pub use crate::fit::FitParameter;

fn par(paths: &[&str], start: f64, lower: f64, upper: f64) -> FitParameter {
    FitParameter::new(paths, start, lower, upper)
}

fn refuse(group: &str, why: String) -> SimError {
    SimError::Mismatch(format!("fit group {group}: {why}"))
}

/// The parameters of `group` on `bench`; a group the bench has no such parameters for is an
/// error saying why.
pub fn subset(bench: &Bench, group: &str) -> Result<Vec<FitParameter>, SimError> {
    let inf = f64::INFINITY;
    Ok(match group {
        "friction" => match bench.friction {
            Friction::Stribeck(f) => vec![
                par(&["friction.viscous_n_s_per_m"], f.viscous_n_s_per_m, 0.0, inf),
                par(&["friction.coulomb_n"], f.coulomb_n, 0.0, inf),
                par(&["friction.static_n"], f.static_n, 0.0, inf),
                par(&["friction.stribeck_velocity_m_s"], f.stribeck_velocity_m_s, 1e-5, 1.0),
            ],
            // the steady sliding curve; the bristles (σ0, σ1) act only below breakaway, where a
            // log's force balance cannot separate them from the sensors' noise
            Friction::LuGre(f) => vec![
                par(&["friction.viscous_n_s_per_m"], f.viscous_n_s_per_m, 0.0, inf),
                par(&["friction.coulomb_n"], f.coulomb_n, 1e-6, inf),
                par(&["friction.static_n"], f.static_n, 1e-6, inf),
                par(&["friction.stribeck_velocity_m_s"], f.stribeck_velocity_m_s, 1e-5, 1.0),
            ],
            Friction::Model { viscous_n_s_per_m, dry_friction_n, friction_velocity_m_s } => vec![
                par(&["friction.viscous_n_s_per_m"], viscous_n_s_per_m, 0.0, inf),
                par(&["friction.dry_friction_n"], dry_friction_n, 0.0, inf),
                par(&["friction.friction_velocity_m_s"], friction_velocity_m_s, 1e-6, 1.0),
            ],
        },
        "dead_volumes" => {
            let c = &bench.cylinder;
            let g = c.geometry()?;
            let symmetric = g.area_p_m2 == g.area_n_m2 && g.dead_volume_p_m3 == g.dead_volume_n_m3;
            let (kp, kn, sp, sn) = match (c.dead_volume_p_m3, c.dead_length_p_m) {
                (Some(_), _) | (None, None) => {
                    ("cylinder.dead_volume_p_m3", "cylinder.dead_volume_n_m3", g.dead_volume_p_m3, g.dead_volume_n_m3)
                }
                (None, Some(_)) => {
                    ("cylinder.dead_length_p_m", "cylinder.dead_length_n_m", g.dead_length_p_m, g.dead_length_n_m)
                }
            };
            if bench.value(kp).is_err() || bench.value(kn).is_err() {
                return Err(refuse(group, format!("the bench file must state {kp} and {kn} to fit them")));
            }
            if symmetric {
                vec![par(&[kp, kn], sp, 1e-9, inf)]
            } else {
                vec![par(&[kp], sp, 1e-9, inf), par(&[kn], sn, 1e-9, inf)]
            }
        }
        "thermal" => match bench.thermal {
            Thermal::Convective { heat_transfer_w_k } => {
                vec![par(&["thermal.heat_transfer_w_k"], heat_transfer_w_k, 0.0, inf)]
            }
            Thermal::Polytropic { index } => {
                vec![par(&["thermal.index"], index, 1.0, bench.gas.heat_capacity_ratio)]
            }
            _ => {
                return Err(refuse(
                    group,
                    "the bench's thermal law has no parameter; set [thermal] kind = \"convective\" or \"polytropic\""
                        .into(),
                ));
            }
        },
        "tube" => {
            let Some(t) = bench.tubes.filter(|t| t.present()) else {
                return Err(refuse(
                    group,
                    "the bench has no tube: add a [tubes] table with its length and bore".into(),
                ));
            };
            // "auto" would change the segment count as the length moves, a jump in the replay
            // error that the fit's finite differences would read as a gradient
            if t.segments == crate::plant::tube::Segments::Auto {
                let n = bench.tube()?.map_or(1, |t| t.segments());
                return Err(refuse(
                    group,
                    format!(
                        "the fit needs a fixed segment count: set [tubes] segments = {n} (what \"auto\" gives here)"
                    ),
                ));
            }
            vec![
                par(&["tubes.length_m"], t.length_m, 1e-3, 100.0),
                par(&["tubes.inner_diameter_m"], t.inner_diameter_m, 2e-4, 0.1),
            ]
        }
        "valve" | "leakage" | "switching" | "nozzle" => {
            bench.valves.unit().fit_parameters(group, bench.plant_step()?).map_err(|why| refuse(group, why))?
        }
        other => {
            return Err(SimError::Unknown {
                kind: "fit group",
                name: other.to_string(),
                known: SUBSETS.iter().map(|s| s.to_string()).collect(),
            });
        }
    })
}

/// The parameters of several groups, in order, each once.
pub fn subsets(bench: &Bench, groups: &[&str]) -> Result<Vec<FitParameter>, SimError> {
    let mut out: Vec<FitParameter> = Vec::new();
    for g in groups {
        for p in subset(bench, g)? {
            if !out.iter().any(|o| o.name == p.name) {
                out.push(p);
            }
        }
    }
    Ok(out)
}
