//! Sensors sampled at the controller rate: position (resolution + noise), pressures (noise +
//! offset), velocity (exact or a filtered difference), an optional one-sample delay. Noise is
//! seeded and reproducible (PCG64 with Box-Muller).

use pneu_core::control::Measurement;
use rand_core::Rng;
use rand_pcg::Pcg64Mcg;
use serde::{Deserialize, Serialize};

/// One set of readings: core's [`Measurement`].
pub type Readings = Measurement<f64>;

/// How the controller gets its velocity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", deny_unknown_fields, rename_all = "snake_case")]
pub enum VelocityEstimator {
    /// The true velocity (a sanity-check bench).
    Exact,
    /// Backward difference of the measured position, first-order low-pass filtered.
    FilteredDifference {
        /// Filter cut-off (Hz).
        cutoff_hz: f64,
    },
}

/// Sensor parameters (SI).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorParams {
    /// Position quantisation step (m); 0 for none.
    pub position_resolution_m: f64,
    /// Position noise standard deviation (m).
    pub position_noise_m: f64,
    /// Pressure noise standard deviation (Pa).
    pub pressure_noise_pa: f64,
    /// Offsets of the two pressure sensors (Pa), `[P (or a), N (or b)]`.
    pub pressure_offset_pa: [f64; 2],
    /// Velocity source.
    pub velocity: VelocityEstimator,
    /// Deliver the previous sample's readings (a one-sample computation delay).
    pub one_sample_delay: bool,
    /// Seed of the noise generator.
    pub seed: u64,
}

impl SensorParams {
    /// Validates: resolution and noises finite and `>= 0`, offsets finite, a filter cut-off
    /// `> 0` (a NaN noise made every measurement NaN).
    pub fn check(&self) -> Result<(), pneu_core::ParamError> {
        use pneu_core::check::{non_negative, positive};
        non_negative("position_resolution_m", self.position_resolution_m)?;
        non_negative("position_noise_m", self.position_noise_m)?;
        non_negative("pressure_noise_pa", self.pressure_noise_pa)?;
        for o in self.pressure_offset_pa {
            if !o.is_finite() {
                return Err(pneu_core::ParamError::NotFinite { field: "pressure_offset_pa" });
            }
        }
        if let VelocityEstimator::FilteredDifference { cutoff_hz } = self.velocity {
            positive("cutoff_hz", cutoff_hz)?;
        }
        Ok(())
    }

    /// Perfect sensors.
    pub fn exact() -> Self {
        SensorParams {
            position_resolution_m: 0.0,
            position_noise_m: 0.0,
            pressure_noise_pa: 0.0,
            pressure_offset_pa: [0.0, 0.0],
            velocity: VelocityEstimator::Exact,
            one_sample_delay: false,
            seed: 0,
        }
    }
}

/// The sensor chain with its state (noise generator, filter, delay).
#[derive(Debug, Clone)]
pub struct Sensors {
    p: SensorParams,
    rng: Pcg64Mcg,
    last_position: Option<f64>,
    velocity_state: f64,
    delayed: Option<Readings>,
}

impl Sensors {
    /// A new sensor chain.
    pub fn new(p: SensorParams) -> Self {
        Sensors {
            p,
            rng: Pcg64Mcg::new(0xcafe_f00d_d15e_a5e5 ^ (p.seed as u128) << 1 | 1),
            last_position: None,
            velocity_state: 0.0,
            delayed: None,
        }
    }

    fn gauss(&mut self) -> f64 {
        // Box-Muller on two uniforms in (0, 1]
        let u1 = ((self.rng.next_u64() >> 11) as f64 + 1.0) / (1u64 << 53) as f64;
        let u2 = (self.rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }

    /// Length of [`Sensors::state`].
    pub const STATE_LEN: usize = 6;

    /// The chain's state for linear analysis: `[previous position (m), filtered velocity
    /// (m/s), the delayed readings (y, v, pP, pN)]`; a sample not yet taken reads as 0. The
    /// noise generator is not part of it.
    pub fn state(&self) -> [f64; 6] {
        let d = self.delayed.unwrap_or_default();
        [
            self.last_position.unwrap_or(0.0),
            self.velocity_state,
            d.position_m,
            d.velocity_m_s,
            d.pressure_p_pa,
            d.pressure_n_pa,
        ]
    }

    /// Restores a [`Sensors::state`] (previous samples count as taken).
    pub fn set_state(&mut self, s: &[f64; 6]) {
        self.last_position = Some(s[0]);
        self.velocity_state = s[1];
        self.delayed =
            Some(Readings { position_m: s[2], velocity_m_s: s[3], pressure_p_pa: s[4], pressure_n_pa: s[5] });
    }

    /// Samples the true state `(y, v, pP, pN)` taken every `ts_s` seconds.
    pub fn sample(&mut self, y: f64, v: f64, pp: f64, pn: f64, ts_s: f64) -> Readings {
        let p = self.p;
        let mut ym = y + p.position_noise_m * self.gauss();
        if p.position_resolution_m > 0.0 {
            ym = (ym / p.position_resolution_m).round() * p.position_resolution_m;
        }
        let vm = match p.velocity {
            VelocityEstimator::Exact => v,
            VelocityEstimator::FilteredDifference { cutoff_hz } => {
                let raw = self.last_position.map_or(0.0, |y0| (ym - y0) / ts_s);
                let alpha = 1.0 - (-2.0 * std::f64::consts::PI * cutoff_hz * ts_s).exp();
                self.velocity_state += alpha * (raw - self.velocity_state);
                self.velocity_state
            }
        };
        self.last_position = Some(ym);
        let now = Readings {
            position_m: ym,
            velocity_m_s: vm,
            pressure_p_pa: pp + p.pressure_offset_pa[0] + p.pressure_noise_pa * self.gauss(),
            pressure_n_pa: pn + p.pressure_offset_pa[1] + p.pressure_noise_pa * self.gauss(),
        };
        if p.one_sample_delay { self.delayed.replace(now).unwrap_or(now) } else { now }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_is_seeded_reproducible_and_has_the_stated_spread() {
        let p = SensorParams { pressure_noise_pa: 100.0, seed: 7, ..SensorParams::exact() };
        let mut a = Sensors::new(p);
        let mut b = Sensors::new(p);
        let xs: Vec<f64> = (0..20000).map(|_| a.sample(0.0, 0.0, 3e5, 3e5, 0.002).pressure_p_pa - 3e5).collect();
        let ys: Vec<f64> = (0..20000).map(|_| b.sample(0.0, 0.0, 3e5, 3e5, 0.002).pressure_p_pa - 3e5).collect();
        assert_eq!(xs, ys);
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let sd = (xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64).sqrt();
        // 20 000 samples: the standard error of the sd is 0.5 %; allow 3 %
        assert!((sd - 100.0).abs() < 3.0 && mean.abs() < 3.0, "sd {sd} mean {mean}");
    }

    #[test]
    fn resolution_delay_and_filtered_velocity() {
        let p = SensorParams {
            position_resolution_m: 1e-5,
            velocity: VelocityEstimator::FilteredDifference { cutoff_hz: 50.0 },
            one_sample_delay: true,
            ..SensorParams::exact()
        };
        let mut s = Sensors::new(p);
        let r0 = s.sample(0.123_456, 0.0, 3e5, 3e5, 0.002);
        assert!((r0.position_m - 0.12346).abs() < 1e-12);
        let r1 = s.sample(0.2, 0.0, 3e5, 3e5, 0.002);
        assert_eq!(r1, r0, "one-sample delay");
        // a ramp at 0.1 m/s: the filtered difference converges to it
        let mut last = Readings::default();
        for k in 0..500 {
            last = s.sample(0.2 + 0.1 * 0.002 * k as f64, 0.1, 3e5, 3e5, 0.002);
        }
        assert!((last.velocity_m_s - 0.1).abs() < 0.01);
    }
}
