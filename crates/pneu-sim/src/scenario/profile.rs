//! Position profiles: the position reference of a position controller, or the imposed motion
//! of a spring experiment. Each gives `(y, v, a, j)` at any time (SI), continuous where the
//! profile is.

use serde::{Deserialize, Serialize};

use crate::plant::load::MotionSource;

/// One minimum-jerk move: from wherever the previous move ended to `to_m`, starting at
/// `start_s` and lasting `duration_s`. `y = y0 + (y1 - y0)*(10 s³ - 15 s⁴ + 6 s⁵)`,
/// `s = (t - start)/duration`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Move {
    /// Start time (s).
    pub start_s: f64,
    /// Duration (s), > 0.
    pub duration_s: f64,
    /// Target position (m).
    pub to_m: f64,
}

/// A position profile (`kind = "hold"`, `"sine"`, `"reciprocate"`, `"min_jerk"`, `"waveform"`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum PositionProfile {
    /// Hold a position (m).
    Hold {
        /// Position (m).
        position_m: f64,
    },
    /// `y = A*sin(2π f (t - start))` from `start_s`, 0 before; after `cycles` periods (if
    /// given) the reference holds where the sine ended (2.75 cycles end at rest at `-A`).
    Sine {
        /// Amplitude (m).
        amplitude_m: f64,
        /// Frequency (Hz).
        frequency_hz: f64,
        /// Start time (s).
        start_s: f64,
        /// Periods before the reference holds (> 0); absent: until the end of the run.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        cycles: Option<f64>,
    },
    /// `y = centre - A*cos(2π f (t - start))` from `start_s`, resting at `centre - A` before
    /// (a hand moving the piston back and forth from rest, \[Zheng16\] Sec. 4).
    Reciprocate {
        /// Centre (m).
        centre_m: f64,
        /// Amplitude (m).
        amplitude_m: f64,
        /// Frequency (Hz).
        frequency_hz: f64,
        /// Start time (s).
        start_s: f64,
    },
    /// A sequence of minimum-jerk moves from `start_m`.
    MinJerk {
        /// Position before the first move (m).
        #[serde(default)]
        start_m: f64,
        /// The moves, in time order.
        moves: Vec<Move>,
    },
    /// A recorded or designed waveform: `(time_s, position_m)` samples, linearly
    /// interpolated; the velocity is the slope of the segment, acceleration and jerk 0. From
    /// TOML as `points = [[t, y], ...]` or `csv = "file.csv"` (columns `time_s`,
    /// `position_m`, any order, relative to the scenario file).
    Waveform {
        /// A CSV file to read the points from (resolved when the scenario is loaded).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        csv: Option<String>,
        /// The samples `[time_s, position_m]`, times strictly increasing.
        #[serde(default)]
        points: Vec<[f64; 2]>,
    },
}

impl Default for PositionProfile {
    fn default() -> Self {
        PositionProfile::Hold { position_m: 0.0 }
    }
}

fn min_jerk(y0: f64, y1: f64, t0: f64, d: f64, t: f64) -> (f64, f64, f64, f64) {
    if t <= t0 {
        return (y0, 0.0, 0.0, 0.0);
    }
    if t >= t0 + d {
        return (y1, 0.0, 0.0, 0.0);
    }
    let s = (t - t0) / d;
    let dy = y1 - y0;
    let (s2, s3) = (s * s, s * s * s);
    (
        y0 + dy * (10.0 * s3 - 15.0 * s2 * s2 + 6.0 * s3 * s2),
        dy / d * (30.0 * s2 - 60.0 * s3 + 30.0 * s2 * s2),
        dy / (d * d) * (60.0 * s - 180.0 * s2 + 120.0 * s3),
        dy / (d * d * d) * (60.0 - 360.0 * s + 360.0 * s2),
    )
}

impl PositionProfile {
    /// `(y, v, a, j)` at `t_s` (m, m/s, m/s², m/s³).
    pub fn at(&self, t_s: f64) -> (f64, f64, f64, f64) {
        use std::f64::consts::PI;
        match self {
            PositionProfile::Hold { position_m } => (*position_m, 0.0, 0.0, 0.0),
            PositionProfile::Sine { amplitude_m: a, frequency_hz, start_s, cycles } => {
                if t_s < *start_s {
                    return (0.0, 0.0, 0.0, 0.0);
                }
                let w = 2.0 * PI * frequency_hz;
                if let Some(n) = cycles.filter(|&n| t_s - start_s >= n / frequency_hz) {
                    return (a * (2.0 * PI * n).sin(), 0.0, 0.0, 0.0);
                }
                let th = w * (t_s - start_s);
                (a * th.sin(), a * w * th.cos(), -a * w * w * th.sin(), -a * w * w * w * th.cos())
            }
            PositionProfile::Reciprocate { centre_m, amplitude_m: a, frequency_hz, start_s } => {
                if t_s < *start_s {
                    return (centre_m - a, 0.0, 0.0, 0.0);
                }
                let w = 2.0 * PI * frequency_hz;
                let th = w * (t_s - start_s);
                (centre_m - a * th.cos(), a * w * th.sin(), a * w * w * th.cos(), -a * w * w * w * th.sin())
            }
            PositionProfile::MinJerk { start_m, moves } => {
                let mut y0 = *start_m;
                for (i, m) in moves.iter().enumerate() {
                    let next = moves.get(i + 1).map_or(f64::INFINITY, |n| n.start_s);
                    if t_s < m.start_s {
                        return (y0, 0.0, 0.0, 0.0);
                    }
                    if t_s < next {
                        return min_jerk(y0, m.to_m, m.start_s, m.duration_s, t_s);
                    }
                    y0 = m.to_m;
                }
                (y0, 0.0, 0.0, 0.0)
            }
            PositionProfile::Waveform { points, .. } => {
                let Some(first) = points.first() else { return (0.0, 0.0, 0.0, 0.0) };
                let i = points.partition_point(|p| p[0] <= t_s);
                if i == 0 {
                    return (first[1], 0.0, 0.0, 0.0);
                }
                if i >= points.len() {
                    return (points[points.len() - 1][1], 0.0, 0.0, 0.0);
                }
                let ([t0, y0], [t1, y1]) = (points[i - 1], points[i]);
                let v = (y1 - y0) / (t1 - t0);
                (y0 + v * (t_s - t0), v, 0.0, 0.0)
            }
        }
    }

    /// Checks the profile's own numbers: finite, durations positive, waveform times
    /// increasing with a finite slope between rows.
    pub fn check(&self) -> Result<(), String> {
        match self {
            PositionProfile::MinJerk { moves, .. } => {
                for (i, m) in moves.iter().enumerate() {
                    if !(m.duration_s > 0.0 && m.duration_s.is_finite()) {
                        return Err(format!("moves[{i}].duration_s = {} must be > 0", m.duration_s));
                    }
                    if i > 0 && !(m.start_s >= moves[i - 1].start_s + moves[i - 1].duration_s) {
                        return Err(format!("moves[{i}] starts before moves[{}] ends", i - 1));
                    }
                }
                Ok(())
            }
            PositionProfile::Waveform { points, csv } => {
                if points.is_empty() {
                    return Err(match csv {
                        Some(f) => format!("waveform file {f:?} was not loaded"),
                        None => "a waveform needs points or a csv file".into(),
                    });
                }
                for i in 1..points.len() {
                    let ([t0, y0], [t1, y1]) = (points[i - 1], points[i]);
                    if !(t1 > t0) {
                        return Err(format!("waveform times must increase (row {i})"));
                    }
                    // the reference velocity between two points: finite, or the law is fed inf
                    if !((y1 - y0) / (t1 - t0)).is_finite() {
                        return Err(format!(
                            "waveform rows {} and {i}: {t0} s and {t1} s are too close for a move of {} m",
                            i - 1,
                            y1 - y0
                        ));
                    }
                }
                Ok(())
            }
            PositionProfile::Sine { cycles: Some(n), .. } if !(*n > 0.0 && n.is_finite()) => {
                Err(format!("sine cycles = {n} must be > 0"))
            }
            _ => Ok(()),
        }
    }
}

impl MotionSource for PositionProfile {
    #[inline]
    fn motion_at(&self, t_s: f64) -> (f64, f64, f64) {
        let (y, v, a, _) = self.at(t_s);
        (y, v, a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn min_jerk_moves_are_smooth_and_reach_their_targets() {
        let p = PositionProfile::MinJerk {
            start_m: 0.0,
            moves: vec![
                Move { start_s: 1.0, duration_s: 0.5, to_m: 0.02 },
                Move { start_s: 3.0, duration_s: 0.5, to_m: -0.01 },
            ],
        };
        assert_eq!(p.at(0.5), (0.0, 0.0, 0.0, 0.0));
        let (y, v, _, _) = p.at(1.25);
        assert!((y - 0.01).abs() < 1e-12, "half way at mid-time");
        // peak velocity of a min-jerk move: 1.875*dy/d
        assert!((v - 1.875 * 0.02 / 0.5).abs() < 1e-12);
        assert_eq!(p.at(2.0).0, 0.02);
        assert_eq!(p.at(4.0).0, -0.01);
        // velocity is the derivative of the position
        let h = 1e-6;
        let fd = (p.at(3.2 + h).0 - p.at(3.2 - h).0) / (2.0 * h);
        assert!((fd - p.at(3.2).1).abs() < 1e-6);
        assert!(p.check().is_ok());
    }

    #[test]
    fn waveform_interpolates_and_checks_its_times() {
        let p = PositionProfile::Waveform { csv: None, points: vec![[0.0, 0.0], [1.0, 0.01], [2.0, 0.0]] };
        assert!((p.at(0.5).0 - 0.005).abs() < 1e-15 && (p.at(0.5).1 - 0.01).abs() < 1e-15);
        assert_eq!(p.at(5.0).0, 0.0);
        let bad = PositionProfile::Waveform { csv: None, points: vec![[0.0, 0.0], [0.0, 0.01]] };
        assert!(bad.check().is_err());
        // times that increase but so little that the reference velocity overflows to inf
        let steep = PositionProfile::Waveform { csv: None, points: vec![[0.0, 0.0], [1e-320, 0.01]] };
        assert!(!steep.at(5e-321).1.is_finite());
        let e = steep.check().unwrap_err();
        assert!(e.contains("too close for a move of 0.01 m"), "{e}");
    }
}
