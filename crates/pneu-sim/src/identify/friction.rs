//! Friction from the force balance along the recorded motion (an equation-error fit).
//!
//! On the piston, `M*a = Fp - Fext - Ff(v)` (end stops apart), with the pneumatic force `Fp`
//! from the recorded pressures (corrected by the bench's sensor offsets, as the replay does) and the recorded
//! external force `Fext`. The velocity `v` and acceleration `a` come from a Savitzky-Golay
//! cubic fit through the recorded position over ±`half_window_s` (default
//! [`HALF_WINDOW_S`]); `Fp - Fext` is smoothed
//! by the same filter, so both sides of the balance see the same delay-free smoothing. The
//! friction law of the bench ([`Friction::force`](crate::plant::friction::Friction::force)) is then fitted to
//! `Ff = Fp - Fext - M*a` at every valid sample whose whole filter window moves one way
//! faster than the larger of 1 mm/s and five times the velocity estimate's noise: near rest
//! the regularised law is a steep function of a velocity the log cannot resolve, and a
//! window reaching into it would smear that step into the moving samples.
//!
//! Why not the replay for friction: an open-loop piston amplifies the noise of the measured
//! states each replay segment starts from through its stick-slip dynamics, and the resulting
//! error depends on the friction parameters themselves. On the \[Abry16\] bench's excitation
//! with sensor noise, replay fits of the viscous coefficient and the Stribeck velocity were
//! 4-20 % off (the segment length moving them), the force balance within 3 %.

use nalgebra::DMatrix;

use super::log::Samples;
use crate::bench::Bench;
use crate::error::SimError;

/// Default half-width (s) of the Savitzky-Golay window: 10 ms, eleven samples at 500 Hz.
pub const HALF_WINDOW_S: f64 = 0.010;

/// Samples per residual block of the cluster-robust covariance (0.2 s at 500 Hz).
const BLOCK_S: f64 = 0.2;

/// Savitzky-Golay coefficients of a cubic through `2m + 1` samples of period `ts`: the
/// value, first and second derivative at the centre.
fn savgol(m: usize, ts: f64) -> [Vec<f64>; 3] {
    let n = 2 * m + 1;
    let v = DMatrix::from_fn(n, 4, |i, j| (i as f64 - m as f64).powi(j as i32));
    let pinv =
        (v.transpose() * &v).try_inverse().map(|inv| inv * v.transpose()).unwrap_or_else(|| DMatrix::zeros(4, n));
    let row = |d: usize, k: f64| (0..n).map(|i| pinv[(d, i)] * k).collect::<Vec<f64>>();
    [row(0, 1.0), row(1, 1.0 / ts), row(2, 2.0 / (ts * ts))]
}

fn filter(x: &[f64], c: &[f64]) -> Vec<f64> {
    let m = c.len() / 2;
    let n = x.len();
    (0..n)
        .map(
            |k| {
                if k < m || k + m >= n { f64::NAN } else { c.iter().enumerate().map(|(j, cj)| cj * x[k + j - m]).sum() }
            },
        )
        .collect()
}

/// The force balance of a log: velocities and friction forces where the fit uses them.
#[derive(Debug, Clone)]
pub struct ForceBalance {
    bench: Bench,
    /// Velocity (m/s) of each used sample.
    pub velocity_m_s: Vec<f64>,
    /// Friction force (N) of each used sample.
    pub friction_n: Vec<f64>,
    /// The block of each used sample (for the cluster-robust covariance).
    pub blocks: Vec<u32>,
    /// The smallest speed (m/s) a used sample has.
    pub min_speed_m_s: f64,
}

impl ForceBalance {
    /// The force balance of `samples` (a resampled log with position, both pressures with
    /// the sensor offsets already removed, as [`Replayer::samples`](super::replay::Replayer::samples)
    /// holds them, and optionally the external force) on `bench`'s cylinder.
    pub fn new(bench: &Bench, samples: &Samples, half_window_s: f64) -> Result<Self, SimError> {
        pneu_core::check::positive("half_window_s", half_window_s)?;
        let g = bench.cylinder.geometry()?;
        let ts = samples.period_s;
        let m = ((half_window_s / ts).round() as usize).max(2);
        let [c0, c1, c2] = savgol(m, ts);
        let y = samples.get("position_m").unwrap_or(&[]);
        let pp = samples.get("pressure_p_pa").unwrap_or(&[]);
        let pn = samples.get("pressure_n_pa").unwrap_or(&[]);
        let n = y.len();
        let zeros = vec![0.0; n];
        let fe = samples.get("external_force_n").unwrap_or(&zeros);
        let patm = bench.supply.atmosphere_pa;
        let net: Vec<f64> = (0..n)
            .map(|k| pp[k] * g.area_p_m2 - pn[k] * g.area_n_m2 - patm * (g.area_p_m2 - g.area_n_m2) - fe[k])
            .collect();
        let (v, a, f) = (filter(y, &c1), filter(y, &c2), filter(&net, &c0));
        let s = &bench.sensors;
        let noise = s.position_noise_m.max(s.position_resolution_m);
        let sigma_v = noise * c1.iter().map(|c| c * c).sum::<f64>().sqrt();
        let min_speed = (5.0 * sigma_v).max(1e-3);
        let mass = bench.cylinder.moving_mass_kg;
        let block = ((BLOCK_S / ts).round() as usize).max(1);
        let near_stop = 0.98 * g.half_stroke_m;
        let (mut vv, mut ff, mut bb) = (Vec::new(), Vec::new(), Vec::new());
        for k in 0..n {
            let window_valid = k >= m && k + m < n && samples.valid[k - m..=k + m].iter().all(|x| *x);
            // the whole window moving the same way: the filter then never averages the
            // steep law near rest into a moving sample
            let moving = window_valid
                && (k - m..=k + m)
                    .all(|j| v[j].is_finite() && v[j].abs() > min_speed && v[j].signum() == v[k].signum());
            if moving && y[k].abs() < near_stop {
                vv.push(v[k]);
                ff.push(f[k] - mass * a[k]);
                bb.push((k / block) as u32);
            }
        }
        let invalid = samples.valid.iter().filter(|v| !**v).count();
        if vv.len() < 50 && invalid > n / 2 {
            // not too little motion: the log's values are unusable (NaN, out of range or gaps)
            return Err(SimError::Mismatch(format!(
                "{invalid} of {n} resampled samples are invalid (a non-finite or out-of-range value, or a \
                 gap, in position_m, pressure_p_pa, pressure_n_pa or another signal used; the log's issues \
                 name the first rows): too few valid samples to fit friction"
            )));
        }
        if vv.len() < 50 {
            return Err(SimError::Mismatch(format!(
                "the log moves faster than {:.2} mm/s in only {} samples: too little motion to fit friction \
                 (pneu identify plan writes moves that give enough)",
                1e3 * min_speed,
                vv.len()
            )));
        }
        Ok(ForceBalance {
            bench: bench.clone(),
            velocity_m_s: vv,
            friction_n: ff,
            blocks: bb,
            min_speed_m_s: min_speed,
        })
    }

    /// `(law - measured)` friction (N) at the used samples, with the numbers at `paths` set
    /// to `values`.
    pub fn residuals(&self, paths: &[&str], values: &[f64]) -> Result<Vec<f64>, SimError> {
        let b = self.bench.with_values(paths, values)?;
        b.friction.check().map_err(crate::error::within("friction"))?;
        Ok(self.velocity_m_s.iter().zip(&self.friction_n).map(|(v, f)| b.friction.force(*v) - f).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn savgol_cubic_is_exact_on_cubics() {
        let ts = 0.002;
        let [c0, c1, c2] = savgol(5, ts);
        let y: Vec<f64> = (0..11)
            .map(|i| {
                let t = (i as f64 - 5.0) * ts;
                1.0 + 2.0 * t - 3.0 * t * t + 4.0 * t * t * t
            })
            .collect();
        let dot = |c: &[f64]| c.iter().zip(&y).map(|(a, b)| a * b).sum::<f64>();
        assert!((dot(&c0) - 1.0).abs() < 1e-12);
        assert!((dot(&c1) - 2.0).abs() < 1e-9);
        assert!((dot(&c2) + 6.0).abs() < 1e-6);
    }
}
