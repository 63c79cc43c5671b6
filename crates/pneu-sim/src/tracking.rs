//! The verdict of a run whose position reference moves until the end (a sine, a waveform),
//! which leaves no window after the inputs stop for [`crate::verdict`]. What would be a limit
//! cycle at rest is here an oscillation superposed on the tracking: energy in the position
//! error or the valve command at frequencies the reference does not contain.
//!
//! The window is the run's last [`WINDOW_S`] (its second half if shorter). With a Hann window
//! of `N` samples, the discrete Fourier transforms of the reference `yd`, the error
//! `e = y - yd` and the first valve command `u` are taken; a line of amplitude `A` shows as
//! `|X_k| = A N/4`. The reference's own frequencies are its lines (local maxima of `|Yd_k|`
//! at least [`REFERENCE_LEVEL`] of the largest), with their harmonics up to the 10th (friction
//! and flow saturation distort the tracking at the reference's harmonics: that is tracking
//! error, not an oscillation of the loop), each with its two neighbours (the Hann main
//! lobe), and the DC bin with its neighbours (a static offset: the designed compliance under
//! a load). Outside those bins, the largest line gives the superposed amplitude and its
//! frequency. Verdict, in this order:
//! - **diverged**: the piston reaches 95 % of the half stroke in the window;
//! - **limit cycle**: a superposed position line above both the noise floor
//!   ([`crate::verdict::noise_floor_m`]) and [`SUPERPOSED_FRACTION`] of the reference's
//!   amplitude;
//! - **chatter**: a superposed valve-command line above [`CHATTER_FRACTION`] of the
//!   command's span from neutral (the valve works at a frequency the motion does not need);
//! - **saturated**: more than [`SATURATED_FRACTION`] of the window's samples at a valve's
//!   flow limit;
//! - **healthy** otherwise.

use serde::{Deserialize, Serialize};

use crate::bench::Bench;
use crate::error::SimError;
use crate::plant::load::LoadKind;
use crate::record::Trace;
use crate::run::signals as sig;

/// The window (s): the run's last two seconds.
pub const WINDOW_S: f64 = 2.0;
/// A bin is the reference's when its line is at least this fraction of the largest.
pub const REFERENCE_LEVEL: f64 = 1e-3;
/// A superposed position line above this fraction of the reference's amplitude (and above
/// the noise floor) is a limit cycle. Measured on \[Abry16\] test 5 (5 mm sine): 1.8 µm at the
/// paper's tuning, 10-42 µm for the unstable loops below (a valve dead time of one sample,
/// `Kcl` of 2e6 to 1.65e7 N/m), so 0.2 % (10 µm there).
pub const SUPERPOSED_FRACTION: f64 = 0.002;
/// A superposed valve-command line above this fraction of the span from neutral is chatter.
/// Measured on test 5: 5.6-5.7 % at the paper's tuning (on two servovalves and on one 5/3
/// valve: the force loop's 57 Hz mode, rung by sensor noise), 28-62 % for the unstable loops.
pub const CHATTER_FRACTION: f64 = 0.15;
/// More than this fraction of the window's samples at a flow limit is a saturated valve.
pub const SATURATED_FRACTION: f64 = 0.05;

/// What the tracking does at the end of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrackingVerdict {
    /// No oscillation beyond the reference's frequencies, no saturation.
    Healthy,
    /// An oscillation of the position at a frequency the reference does not contain.
    LimitCycle,
    /// The valve command oscillates at a frequency the reference does not contain.
    Chatter,
    /// The valves are at their flow limit for much of the window.
    Saturated,
    /// The piston reached its end stops.
    Diverged,
}

impl TrackingVerdict {
    /// The name used in reports and tables.
    pub fn name(self) -> &'static str {
        match self {
            TrackingVerdict::Healthy => "healthy",
            TrackingVerdict::LimitCycle => "limit cycle",
            TrackingVerdict::Chatter => "chatter",
            TrackingVerdict::Saturated => "saturated",
            TrackingVerdict::Diverged => "diverged",
        }
    }
}

/// The tracking metrics of a run's last window.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Tracking {
    /// Window start (s).
    pub from_s: f64,
    /// Window end (s).
    pub to_s: f64,
    /// The reference's amplitude in the window: half its range (m).
    pub reference_amplitude_m: f64,
    /// The largest line of the position error outside the reference's frequencies (m).
    pub superposed_amplitude_m: f64,
    /// Its frequency (Hz).
    pub superposed_frequency_hz: f64,
    /// The largest line of the first valve command outside the reference's frequencies, as a
    /// fraction of the command's span from neutral.
    pub command_superposed_fraction: f64,
    /// Its frequency (Hz).
    pub command_superposed_frequency_hz: f64,
    /// Fraction of the window's samples at a flow limit, in [0, 1].
    pub flow_limit_fraction: f64,
    /// The verdict.
    pub verdict: TrackingVerdict,
}

/// `|X_k|` for `k` in `0..=N/2` of the Hann-windowed `x` (mean removed), by a real FFT
/// (`realfft`, any `N`).
fn spectrum(x: &[f64]) -> Vec<f64> {
    let n = x.len();
    if n < 2 {
        return vec![0.0; n / 2 + 1];
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let mut w: Vec<f64> = (0..n)
        .map(|i| (x[i] - mean) * 0.5 * (1.0 - (2.0 * std::f64::consts::PI * i as f64 / n as f64).cos()))
        .collect();
    let fft = realfft::RealFftPlanner::<f64>::new().plan_fft_forward(n);
    let mut out = fft.make_output_vec();
    // the lengths are the plan's own, so the transform cannot fail; zeros if it ever did
    if fft.process(&mut w, &mut out).is_err() {
        return vec![0.0; n / 2 + 1];
    }
    out.iter().map(|c| c.norm()).collect()
}

/// The bins of `yd`'s spectrum that are the reference's (see the module).
fn reference_bins(yd: &[f64]) -> Vec<bool> {
    let spec = spectrum(yd);
    let top = spec.iter().skip(1).fold(0.0_f64, |m, v| m.max(*v));
    let n = spec.len();
    let mut mask = vec![false; n];
    let mut mark = |k: usize| {
        for j in k.saturating_sub(2)..=(k + 2).min(n - 1) {
            mask[j] = true;
        }
    };
    mark(0);
    // the reference's lines: local maxima above the level, each with its harmonics
    for k in 1..n {
        let peak = spec[k] >= spec[k - 1] && (k + 1 == n || spec[k] >= spec[k + 1]);
        if top > 0.0 && peak && spec[k] >= REFERENCE_LEVEL * top {
            for h in 1..=10 {
                if k * h < n {
                    mark(k * h);
                }
            }
        }
    }
    mask
}

/// The largest line outside `mask`: `(amplitude, bin)`, with `|X_k| = A N/4`.
fn largest_outside(x: &[f64], mask: &[bool]) -> (f64, usize) {
    let spec = spectrum(x);
    let (k, v) = spec
        .iter()
        .enumerate()
        .filter(|(k, _)| !mask[*k])
        .fold((0, 0.0_f64), |(bk, bv), (k, v)| if *v > bv { (k, *v) } else { (bk, bv) });
    (4.0 * v / x.len().max(1) as f64, k)
}

/// The tracking verdict of `trace` on `bench`, for a position-controlled run whose inputs
/// change until the end (where [`crate::verdict::oscillation`] gives none); `None` otherwise,
/// or when the window holds fewer than 64 samples.
pub fn tracking(trace: &Trace, bench: &Bench) -> Result<Option<Tracking>, SimError> {
    let Some(&t0) = trace.time_s.first() else { return Ok(None) };
    tracking_in(trace, t0, crate::verdict::end_window(trace, bench).is_some(), bench)
}

/// [`tracking`] of a run that starts at `t0` (s), with `has_end_window` when
/// [`crate::verdict::end_window`] gives one: `trace` needs to hold every row of the window,
/// and may leave out rows before it.
pub fn tracking_in(trace: &Trace, t0: f64, has_end_window: bool, bench: &Bench) -> Result<Option<Tracking>, SimError> {
    if matches!(bench.load, LoadKind::Imposed) || has_end_window {
        return Ok(None);
    }
    let t = &trace.time_s;
    let Some(&end) = t.last() else { return Ok(None) };
    let from = (end - WINDOW_S).max(0.5 * (t0 + end));
    let a = t.partition_point(|&x| x < from);
    if t.len() - a < 64 {
        return Ok(None);
    }
    let (y, yd) = (trace.col(sig::POSITION)?, trace.col(sig::REF_POSITION)?);
    let (y, yd) = (&y[a..], &yd[a..]);
    let e: Vec<f64> = y.iter().zip(yd).map(|(p, r)| p - r).collect();
    let mask = reference_bins(yd);
    let dt = (end - from) / (t.len() - a - 1).max(1) as f64;
    let hz = |k: usize| k as f64 / (e.len() as f64 * dt);
    let (amp, k) = largest_outside(&e, &mask);
    let kind = bench.valves.kind();
    let u = &trace.col(kind.column_names()[0])?[a..];
    let (uamp, uk) = largest_outside(u, &mask);
    // the span of the first command from its idle value to full opening (valves an
    // identification pulse cannot describe are not judged for chatter)
    let span = bench.valves.unit().pulse(1.0).map_or(0.0, |(full, idle)| (full[0] - idle[0]).abs());
    let fraction = crate::verdict::flow_limit_fraction(trace, bench, a)?;
    let half = bench.cylinder.geometry()?.half_stroke_m;
    let peak = y.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let ref_amp =
        0.5 * (yd.iter().fold(f64::NEG_INFINITY, |m, v| m.max(*v)) - yd.iter().fold(f64::INFINITY, |m, v| m.min(*v)));
    let floor = crate::verdict::noise_floor_m(bench);
    let ufrac = if span > 0.0 { uamp / span } else { 0.0 };
    let verdict = if !(peak < 0.95 * half) {
        TrackingVerdict::Diverged
    } else if amp > floor && amp > SUPERPOSED_FRACTION * ref_amp {
        TrackingVerdict::LimitCycle
    } else if ufrac > CHATTER_FRACTION {
        TrackingVerdict::Chatter
    } else if fraction > SATURATED_FRACTION {
        TrackingVerdict::Saturated
    } else {
        TrackingVerdict::Healthy
    };
    Ok(Some(Tracking {
        from_s: from,
        to_s: end,
        reference_amplitude_m: ref_amp,
        superposed_amplitude_m: amp,
        superposed_frequency_hz: hz(k),
        command_superposed_fraction: ufrac,
        command_superposed_frequency_hz: hz(uk),
        flow_limit_fraction: fraction,
        verdict,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_of_amplitude_a_reads_a_and_the_reference_harmonics_are_masked() {
        let n = 1000;
        let dt = 2e-3;
        let sine = |f: f64, a: f64| (0..n).map(move |i| a * (2.0 * std::f64::consts::PI * f * i as f64 * dt).sin());
        // 3 Hz reference; a 37 Hz line of 0.1 mm superposed on a 0.3 mm third harmonic
        let yd: Vec<f64> = sine(3.0, 5e-3).collect();
        let e: Vec<f64> = sine(9.0, 3e-4).zip(sine(37.0, 1e-4)).map(|(a, b)| a + b).collect();
        let mask = reference_bins(&yd);
        // the reference's 3 Hz and its harmonics to 30 Hz are its own, 37 Hz is not
        assert!(mask[6] && mask[18] && mask[60] && !mask[74]);
        let (amp, k) = largest_outside(&e, &mask);
        assert!((k as f64 / (n as f64 * dt) - 37.0).abs() < 0.6, "{k}");
        // a whole number of periods in the window: the Hann estimate is exact to 1 %
        assert!((amp - 1e-4).abs() < 1e-6, "{amp}");
        // without the 37 Hz line nothing stands out above 1 % of it
        let e9: Vec<f64> = sine(9.0, 3e-4).collect();
        assert!(largest_outside(&e9, &mask).0 < 1e-6);
    }

    #[test]
    fn the_fft_spectrum_is_the_direct_dft_of_the_windowed_signal() {
        // lengths of every kind (prime, even, odd composite, tiny); an irregular signal
        for n in [0, 1, 2, 3, 64, 997, 1000, 1155] {
            let x: Vec<f64> = (0..n).map(|i| ((i * i) % 17) as f64 * 1e-3 + (0.37 * i as f64).sin()).collect();
            let got = spectrum(&x);
            assert_eq!(got.len(), n / 2 + 1);
            if n < 2 {
                continue;
            }
            let mean = x.iter().sum::<f64>() / n as f64;
            let tau = 2.0 * std::f64::consts::PI;
            let w: Vec<f64> = (0..n).map(|i| (x[i] - mean) * 0.5 * (1.0 - (tau * i as f64 / n as f64).cos())).collect();
            let top = got.iter().fold(0.0_f64, |m, v| m.max(*v));
            for (k, g) in got.iter().enumerate() {
                let (re, im) = w.iter().enumerate().fold((0.0, 0.0), |(re, im), (i, v)| {
                    let a = tau * (k * i % n) as f64 / n as f64;
                    (re + v * a.cos(), im - v * a.sin())
                });
                // summation order differs: equal to 1e-12 of the largest line
                assert!((g - (re * re + im * im).sqrt()).abs() <= 1e-12 * top, "n = {n}, k = {k}");
            }
        }
    }
}
