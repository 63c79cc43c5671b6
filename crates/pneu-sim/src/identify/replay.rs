//! Replay: a bench's realistic plant driven open loop by a log's recorded valve commands and
//! its recorded load, compared with the log.
//!
//! Two drives:
//! - [`Drive::Force`] (motor benches, or a free piston): the piston moves under the recorded
//!   external force (0 without one); position and both pressures are compared;
//! - [`Drive::Motion`] (imposed-motion benches, or when the force is unknown): the piston
//!   follows the recorded position; the pressures are compared.
//!
//! An open-loop cylinder integrates its flows twice into position, so a whole log replayed
//! from one initial state drifts to an end stop on the smallest model error. The replay is
//! therefore *segmented* (multiple shooting): every `segment_s`, and after invalid samples,
//! the measured states (position, velocity, both pressures, the load force) are set from the
//! log, while the unmeasured ones (chamber temperatures, spool positions, the valves' dead-time
//! line) carry on from the simulation. Within a segment the plant runs free, so the error it
//! accumulates there is the model's. The velocity a reset needs is the slope of a local
//! least-squares line through the recorded position over ±`velocity_window_s` (no lag).

use pneu_core::control::{Command, CommandKind};

use super::log::{Log, Samples};
use crate::bench::Bench;
use crate::bench::BuiltPlant;
use crate::error::SimError;
use crate::plant::load::{ForceSource, LoadDrive, MotionSource};
use crate::plant::sampled::SampledPlant;
use crate::plant::sensors::SensorParams;
use crate::plant::{Plant, SimPlant, ix};

/// What moves the piston in a replay.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Drive {
    /// The recorded external force (0 without one); position is simulated and compared.
    Force,
    /// The recorded position is imposed; only the pressures are compared.
    Motion,
}

/// How a log is replayed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReplayOptions {
    /// Length of a free-running segment (s). Default 0.5: long against the pressure
    /// response (about 0.1 s) and the valve dynamics, short against the drift of an
    /// open-loop position.
    pub segment_s: f64,
    /// The drive; `None`: `Force` on a motor bench, `Motion` on an imposed-motion bench.
    pub drive: Option<Drive>,
    /// Half-width (s) of the line fit that gives the velocity at resets, and of the means
    /// that give position and pressures there. Default 0.004: two samples either side at
    /// 500 Hz. Wider windows average more noise away but bend fast transients; on the
    /// \[Abry16\] bench's excitation plan the replay error at the true parameters is lowest
    /// at 2-4 ms.
    pub velocity_window_s: f64,
}

impl Default for ReplayOptions {
    fn default() -> Self {
        ReplayOptions { segment_s: 0.5, drive: None, velocity_window_s: 0.004 }
    }
}

/// RMS and peak error of one compared signal.
#[derive(Debug, Clone, PartialEq)]
pub struct SignalError {
    /// The signal (`position_m`, `pressure_p_pa`, `pressure_n_pa`).
    pub signal: &'static str,
    /// RMS of simulated minus recorded over the valid samples (SI).
    pub rms: f64,
    /// Largest magnitude (SI).
    pub peak: f64,
}

/// A finished replay.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplayRun {
    /// Sample times (s).
    pub time_s: Vec<f64>,
    /// The compared signals.
    pub signals: Vec<&'static str>,
    /// Recorded values, one column per signal.
    pub recorded: Vec<Vec<f64>>,
    /// Simulated values, one column per signal.
    pub simulated: Vec<Vec<f64>>,
    /// Valid samples (the others do not count).
    pub valid: Vec<bool>,
    /// Per-signal errors.
    pub errors: Vec<SignalError>,
}

/// A log ready to be replayed on variants of one bench: resampled once, with its velocity
/// and drive fixed. [`Replayer::residuals`] is what a least-squares fit evaluates.
#[derive(Debug, Clone)]
pub struct Replayer {
    bench: Bench,
    samples: Samples,
    opt: ReplayOptions,
    drive: Drive,
    kind: CommandKind,
    velocity: Vec<f64>,
    acceleration: Vec<f64>,
    resets: Vec<bool>,
    force: Option<Vec<f64>>,
    commands: Vec<Option<Command<f64>>>,
    signals: Vec<&'static str>,
    scales: Vec<f64>,
}

/// The recorded position as an imposed motion (linear between samples).
struct Recorded<'a> {
    t0: f64,
    ts: f64,
    y: &'a [f64],
    v: &'a [f64],
    a: &'a [f64],
}

impl Recorded<'_> {
    /// The sample index at or before `t_s`, the next one, and the fraction between them.
    fn at(&self, t_s: f64) -> (usize, usize, f64) {
        let u = ((t_s - self.t0) / self.ts).max(0.0);
        let k = (u.floor() as usize).min(self.y.len() - 1);
        (k, (k + 1).min(self.y.len() - 1), (u - k as f64).clamp(0.0, 1.0))
    }
}

impl ForceSource for Recorded<'_> {
    /// The recorded force, linear between samples, and its slope.
    fn force_at(&self, t_s: f64) -> (f64, f64) {
        let (k, k1, f) = self.at(t_s);
        (self.y[k] + (self.y[k1] - self.y[k]) * f, (self.y[k1] - self.y[k]) / self.ts)
    }
}

impl MotionSource for Recorded<'_> {
    fn motion_at(&self, t_s: f64) -> (f64, f64, f64) {
        let (k, k1, f) = self.at(t_s);
        let lerp = |s: &[f64]| s[k] + (s[k1] - s[k]) * f;
        (lerp(self.y), lerp(self.v), self.a[k])
    }
}

/// Slope of the least-squares line through `y` over `±w` samples of period `ts` (shorter
/// at the ends).
fn local_slope(y: &[f64], ts: f64, w: usize) -> Vec<f64> {
    let n = y.len();
    (0..n)
        .map(|k| {
            let h = w.min(k).min(n - 1 - k);
            if h == 0 {
                let (a, b) = if k + 1 < n { (k, k + 1) } else { (k.saturating_sub(1), k) };
                return if a == b { 0.0 } else { (y[b] - y[a]) / ts };
            }
            let (mut num, mut den) = (0.0, 0.0);
            for j in 1..=h {
                let jf = j as f64;
                num += jf * (y[k + j] - y[k - j]);
                den += 2.0 * jf * jf;
            }
            num / (den * ts)
        })
        .collect()
}

/// Mean of `y` over `±w` samples around `k` (shorter at the ends): on a line, its value at
/// `k`.
fn centred_mean(y: &[f64], k: usize, w: usize) -> f64 {
    let h = w.min(k).min(y.len() - 1 - k);
    y[k - h..=k + h].iter().sum::<f64>() / (2 * h + 1) as f64
}

/// The reset samples: one per segment of `seg` samples, each at the quietest sample of the
/// middle half of its stretch (smallest acceleration and pressure rates, each relative to its
/// largest), where the measured states are best estimated.
fn quiet_resets(s: &Samples, acceleration: &[f64], seg: usize) -> Vec<bool> {
    let n = s.time_s.len();
    let mut out = vec![false; n];
    let rate = |name: &str| -> Vec<f64> {
        let p = s.get(name).unwrap_or(&[]);
        (0..n).map(|k| if k > 0 && k + 1 < n { (p[k + 1] - p[k - 1]).abs() } else { 0.0 }).collect()
    };
    let (rp, rn) = (rate("pressure_p_pa"), rate("pressure_n_pa"));
    let norm = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-300);
    let (na, np, nn) = (norm(acceleration), norm(&rp), norm(&rn));
    let score = |k: usize| acceleration[k].abs() / na + rp[k] / np + rn[k] / nn;
    let mut k0 = 0;
    while k0 < n {
        let (lo, hi) = ((k0 + seg / 4).min(n - 1), (k0 + 3 * seg / 4).min(n - 1));
        let best = (lo..=hi).min_by(|&a, &b| score(a).total_cmp(&score(b))).unwrap_or(lo);
        out[best] = true;
        k0 += seg;
    }
    out
}

impl Replayer {
    /// Resamples `log` to `bench`'s controller period and prepares the replay. The log must
    /// have the position, both pressures and the command columns of the bench's valves.
    pub fn new(bench: &Bench, log: &mut Log, opt: ReplayOptions) -> Result<Self, SimError> {
        pneu_core::check::positive("segment_s", opt.segment_s)?;
        pneu_core::check::positive("velocity_window_s", opt.velocity_window_s)?;
        let kind = bench.valves.kind();
        let ts = bench.controller.sample_period_s();
        let cmd_cols = kind.column_names();
        let mut needed = vec!["position_m", "pressure_p_pa", "pressure_n_pa"];
        needed.extend_from_slice(cmd_cols);
        let mut samples = log.resample(ts, &needed, &["external_force_n"], cmd_cols)?;
        // the bench's known sensor offsets come off the recorded pressures
        for (name, off) in [
            ("pressure_p_pa", bench.sensors.pressure_offset_pa[0]),
            ("pressure_n_pa", bench.sensors.pressure_offset_pa[1]),
        ] {
            if let Some(col) = samples.signals.get_mut(name) {
                col.iter_mut().for_each(|p| *p -= off);
            }
        }
        let drive = opt.drive.unwrap_or(match bench.load.motor() {
            Some(_) => Drive::Force,
            None => Drive::Motion,
        });
        if drive == Drive::Force && bench.load.motor().is_none() {
            return Err(SimError::Mismatch(
                "a force-driven replay needs a motor load; this bench imposes the motion (use the motion drive)".into(),
            ));
        }
        let y = samples.get("position_m").unwrap_or(&[]);
        let w = ((opt.velocity_window_s / ts).round() as usize).max(1);
        let velocity = local_slope(y, ts, w);
        let acceleration = local_slope(&velocity, ts, w);
        let force = samples.get("external_force_n").map(<[f64]>::to_vec);
        let seg = ((opt.segment_s / ts).round() as usize).max(1);
        let resets = quiet_resets(&samples, &acceleration, seg);
        let c0 = samples.get(cmd_cols[0]).unwrap_or(&[]);
        let c1 = cmd_cols.get(1).and_then(|c| samples.get(c));
        let commands = (0..samples.time_s.len()).map(|k| kind.from_values([c0[k], c1.map_or(0.0, |c| c[k])])).collect();
        let s = &bench.sensors;
        let sy = s.position_noise_m.max(s.position_resolution_m).max(1e-6);
        let sp = s.pressure_noise_pa.max(100.0);
        let (signals, scales) = match drive {
            Drive::Force => (vec!["position_m", "pressure_p_pa", "pressure_n_pa"], vec![sy, sp, sp]),
            Drive::Motion => (vec!["pressure_p_pa", "pressure_n_pa"], vec![sp, sp]),
        };
        let r = Replayer {
            bench: bench.clone(),
            samples,
            opt,
            drive,
            kind,
            velocity,
            acceleration,
            resets,
            force,
            commands,
            signals,
            scales,
        };
        r.run(bench)?;
        Ok(r)
    }

    /// The resampled log.
    pub fn samples(&self) -> &Samples {
        &self.samples
    }

    /// The free-running segment of each sample (0, 1, ...): a new one starts at each reset
    /// (invalid samples belong to the segment before them). A fit's errors are correlated
    /// within a segment and nearly independent between segments, which is what the
    /// cluster-robust covariance of `pneu.identify` takes them to be.
    pub fn segments(&self) -> Vec<u32> {
        let mut id = 0u32;
        let mut restart = true;
        let mut out = Vec::with_capacity(self.resets.len());
        for (k, &r) in self.resets.iter().enumerate() {
            if !self.samples.valid[k] {
                restart = true;
            } else if restart || r {
                if k > 0 {
                    id += 1;
                }
                restart = false;
            }
            out.push(id);
        }
        out
    }

    /// The force balance of the log for a friction fit ([`super::friction`]), its filter
    /// over ±`half_window_s`.
    pub fn force_balance(&self, half_window_s: f64) -> Result<super::friction::ForceBalance, SimError> {
        if self.drive != Drive::Force {
            return Err(SimError::Mismatch(
                "friction is fitted from the force balance on a motor bench; under an imposed motion the friction force is not in the log".into(),
            ));
        }
        super::friction::ForceBalance::new(&self.bench, &self.samples, half_window_s)
    }

    /// `true` when the log has the load force (`external_force_n`); without it a force
    /// drive takes it as 0.
    pub fn has_force(&self) -> bool {
        self.force.is_some()
    }

    /// The drive in use.
    pub fn drive(&self) -> Drive {
        self.drive
    }

    /// The compared signals and the scale (SI) each residual is divided by: the bench's
    /// sensor noise (position at least 1 µm, pressures at least 100 Pa).
    pub fn weights(&self) -> (&[&'static str], &[f64]) {
        (&self.signals, &self.scales)
    }

    /// The bench the replayer was made for.
    pub fn bench(&self) -> &Bench {
        &self.bench
    }

    /// Replays the log on `bench` (its plant and valves; its controller is not used).
    pub fn run(&self, bench: &Bench) -> Result<ReplayRun, SimError> {
        let g = bench.cylinder.geometry()?;
        let valves = bench.valves.build(&bench.supply()).map_err(crate::error::within("valves"))?;
        if valves.kind() != self.kind {
            return Err(SimError::Mismatch(format!(
                "the log was read for {} commands; this bench's valves take {}",
                self.kind.name(),
                valves.kind().name()
            )));
        }
        match bench.realistic_plant(&g, valves)? {
            BuiltPlant::Realistic(p) => self.replay_on(bench, &p, &p, false),
            BuiltPlant::Tubed(p) => self.replay_on(bench, &p, p.plant(), true),
            BuiltPlant::Model(_) => Err(SimError::Mismatch("a replay needs the realistic plant".into())),
        }
    }

    /// The replay on `plant`, whose chambers are `chambers`' (for the volumes a reset puts the
    /// measured pressures in). A tube's lines carry on through a reset, as the spools do. With
    /// `waves` (a tube's standing waves in the chambers) a reset takes the pressures of the
    /// sample itself: a centred mean over the velocity window would cut a wave short.
    fn replay_on<P: SimPlant<N>, const N: usize>(
        &self,
        bench: &Bench,
        plant: &P,
        chambers: &Plant,
        waves: bool,
    ) -> Result<ReplayRun, SimError> {
        let ts = self.samples.period_s;
        let n_sub = (ts / bench.plant_step_for(ts)?).round().max(1.0) as usize;
        let s = &self.samples;
        let n = s.time_s.len();
        let y = s.get("position_m").unwrap_or(&[]);
        let pp = s.get("pressure_p_pa").unwrap_or(&[]);
        let pn = s.get("pressure_n_pa").unwrap_or(&[]);
        let motion = Recorded { t0: s.time_s[0], ts, y, v: &self.velocity, a: &self.acceleration };
        let zeros = vec![0.0; n];
        let applied =
            Recorded { t0: s.time_s[0], ts, y: self.force.as_deref().unwrap_or(&zeros), v: &zeros, a: &zeros };
        let w = ((self.opt.velocity_window_s / ts).round() as usize).max(1);
        let idle = plant.idle_command();
        // the log's readings are the sensors': the replay compares the plant's true signals
        let x0 = plant.rest_state(y[0], [pp[0], pn[0]], None);
        let mut sp = SampledPlant::new(plant, x0, SensorParams::exact(), ts, n_sub)?;
        let width = self.signals.len();
        let mut sim = vec![Vec::with_capacity(n); width];
        let mut rec = vec![Vec::with_capacity(n); width];
        let mut restart = true;
        for k in 0..n {
            let t = s.time_s[k];
            if !s.valid[k] {
                restart = true;
            } else if restart || self.resets[k] {
                // the measured states from the log; temperatures, spools and delay carry on
                // (centred means over the velocity window: the reset does not carry one
                // sample's noise through the segment)
                let wp = if waves { 0 } else { w };
                let (y0, p0, n0) = (centred_mean(y, k, w), centred_mean(pp, k, wp), centred_mean(pn, k, wp));
                let r = bench.gas.gas_constant_j_kg_k;
                let (vp, vn) = chambers.volumes(y0);
                let x = &mut sp.x;
                x[ix::Y] = y0;
                x[ix::V] = self.velocity[k];
                x[ix::M_P] = p0 * vp / (r * x[ix::T_P]);
                x[ix::M_N] = n0 * vn / (r * x[ix::T_N]);
                x[ix::F_MOTOR] = self.force.as_ref().map_or(0.0, |f| f[k]);
                restart = false;
            }
            let cmd = self.commands[k].unwrap_or(idle);
            let held = sp.hold(cmd);
            let [sy, _, spp, spn] = plant.sense(&sp.x);
            let recs = [y[k], pp[k], pn[k]];
            let sims = [sy, spp, spn];
            let off = if self.drive == Drive::Force { 0 } else { 1 };
            for i in 0..width {
                sim[i].push(sims[i + off]);
                rec[i].push(recs[i + off]);
            }
            let load = match self.drive {
                Drive::Motion => LoadDrive::Motion(&motion),
                Drive::Force => LoadDrive::Applied(&applied),
            };
            sp.integrate(plant, t, held, load)?;
        }
        let errors = (0..width)
            .map(|i| {
                let (mut ss, mut peak, mut m) = (0.0, 0.0f64, 0usize);
                for k in (0..n).filter(|&k| s.valid[k]) {
                    let e = sim[i][k] - rec[i][k];
                    ss += e * e;
                    peak = peak.max(e.abs());
                    m += 1;
                }
                SignalError { signal: self.signals[i], rms: (ss / m.max(1) as f64).sqrt(), peak }
            })
            .collect();
        Ok(ReplayRun {
            time_s: s.time_s.clone(),
            signals: self.signals.clone(),
            recorded: rec,
            simulated: sim,
            valid: s.valid.clone(),
            errors,
        })
    }

    /// The weighted residuals `(simulated - recorded)/scale` of the bench with the numbers at
    /// `paths` set to `values` ([`Bench::with_values`]), signal after signal; 0 at invalid
    /// samples. Length `signals × samples`, the same for every call.
    pub fn residuals(&self, paths: &[&str], values: &[f64]) -> Result<Vec<f64>, SimError> {
        let b = self.bench.with_values(paths, values)?;
        let run = self.run(&b)?;
        let mut out = Vec::with_capacity(run.signals.len() * run.time_s.len());
        for (i, sc) in self.scales.iter().enumerate() {
            for k in 0..run.time_s.len() {
                out.push(if run.valid[k] { (run.simulated[i][k] - run.recorded[i][k]) / sc } else { 0.0 });
            }
        }
        Ok(out)
    }

    /// [`Replayer::residuals`] for several value vectors, spread over `threads` threads (a
    /// finite-difference Jacobian's columns); results in the order of `values`.
    pub fn residuals_many(
        &self,
        paths: &[&str],
        values: &[Vec<f64>],
        threads: usize,
    ) -> Vec<Result<Vec<f64>, SimError>> {
        let threads = threads.clamp(1, values.len().max(1));
        let chunk = values.len().div_ceil(threads);
        std::thread::scope(|sc| {
            let handles: Vec<_> = values
                .chunks(chunk.max(1))
                .map(|part| sc.spawn(move || part.iter().map(|v| self.residuals(paths, v)).collect::<Vec<_>>()))
                .collect();
            handles
                .into_iter()
                .flat_map(|h| {
                    h.join().unwrap_or_else(|_| vec![Err(SimError::Mismatch("a replay thread panicked".into()))])
                })
                .collect()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn local_slope_is_exact_on_lines_and_has_no_lag() {
        let y: Vec<f64> = (0..50).map(|k| 0.3 + 0.002 * k as f64).collect();
        let v = local_slope(&y, 0.002, 4);
        assert!(v.iter().all(|v| (v - 1.0).abs() < 1e-9), "{v:?}");
        // on a parabola the centred slope is the exact derivative
        let y: Vec<f64> = (0..50).map(|k| (k as f64 * 0.01).powi(2)).collect();
        let v = local_slope(&y, 0.01, 3);
        assert!((v[20] - 2.0 * 0.2).abs() < 1e-9);
    }
}
