//! Limit-cycle detection: does a run settle once its inputs stop changing, or does it keep
//! oscillating? A run that "completes" can hide a bounded oscillation with a fifth of its
//! samples at the valves' flow limit; this metric names it.
//!
//! The analysis window starts [`SETTLE_S`] after the last change of any input the loop is
//! given (position reference, `Kcl`, `Bcl`, external force) and runs to the end, over at most
//! its last [`MAX_WINDOW_S`]; runs whose window is shorter than [`MIN_WINDOW_S`] (a reference
//! that moves to the end) get no verdict. In the two halves `A`, `B` of the window:
//! - the oscillation amplitude of the position error `y - yd` and of the pneumatic force is
//!   half their range;
//! - a sample is at a flow limit when a chamber's valve flow reaches 95 % of the largest flow
//!   its valve (or the controller's limit) can pass at that chamber's pressure.
//!
//! Verdict, in this order:
//! - **diverged**: the piston reaches 95 % of the half stroke in the window, the error
//!   amplitude exceeds 20 % of the half stroke (a loss of control, not an oscillation one
//!   tunes around), or it triples from `A` to `B` and exceeds 5 % of the half stroke;
//! - **settled**: in `B` the error amplitude is below the noise floor [`noise_floor_m`] and
//!   under 1 % of the samples are at a flow limit;
//! - **settling**: above the floor but not swinging across its mean at least four times in
//!   `B` (a slow creep: run longer);
//! - **limit cycle**: anything else: an oscillation above the floor a second after the last
//!   input change. Any loop mode damped enough to matter has decayed by then (a 60 Hz mode
//!   with a damping ratio of 0.05 loses a factor e every 50 ms), so what still swings is a
//!   bounded oscillation, however irregular.

use serde::{Deserialize, Serialize};

use crate::bench::Bench;
use crate::error::SimError;
use crate::plant::load::LoadKind;
use crate::record::Trace;
use crate::run::signals as sig;

/// Time (s) after the last input change before the window starts.
pub const SETTLE_S: f64 = 0.5;
/// Shortest window (s) that gets a verdict.
pub const MIN_WINDOW_S: f64 = 0.2;
/// Longest window (s): the verdict says how a run ends, and a run streamed to its logs
/// ([`crate::run::logged`]) keeps only this much of its end in memory, whatever its length.
/// Longer than any shipped scenario (30 s), so no published verdict depends on it.
pub const MAX_WINDOW_S: f64 = 30.0;

/// What the end of a run does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// At rest within the noise floor.
    Settled,
    /// Still decaying at the end of the run.
    Settling,
    /// A bounded oscillation that does not decay.
    LimitCycle,
    /// Reached the end stops or grew without bound.
    Diverged,
}

impl Verdict {
    /// The name used in reports and tables.
    pub fn name(self) -> &'static str {
        match self {
            Verdict::Settled => "settled",
            Verdict::Settling => "settling",
            Verdict::LimitCycle => "limit cycle",
            Verdict::Diverged => "diverged",
        }
    }
}

/// The oscillation metrics of a run's final window.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Oscillation {
    /// Window start (s).
    pub from_s: f64,
    /// Window end (s).
    pub to_s: f64,
    /// Half the range of `y - yd` in the second half of the window (m).
    pub position_amplitude_m: f64,
    /// The same in the first half (m).
    pub position_amplitude_first_m: f64,
    /// Half the range of the pneumatic force in the second half (N).
    pub force_amplitude_n: f64,
    /// Fraction of the window's samples at a flow limit, in [0, 1].
    pub flow_limit_fraction: f64,
    /// The verdict.
    pub verdict: Verdict,
}

fn half_range(x: &[f64]) -> f64 {
    let (lo, hi) = x.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
    if x.is_empty() { 0.0 } else { 0.5 * (hi - lo) }
}

/// Swings of `x` across its mean: transitions between above `mean + amp/2` and below
/// `mean - amp/2` (`amp` half its range). A slow monotone creep makes one, a limit cycle two
/// per period; noise near the mean makes none.
fn swings(x: &[f64]) -> usize {
    let amp = half_range(x);
    let mean = x.iter().sum::<f64>() / x.len().max(1) as f64;
    let mut side = 0_i8;
    let mut n = 0;
    for v in x {
        let s = if *v > mean + 0.5 * amp {
            1
        } else if *v < mean - 0.5 * amp {
            -1
        } else {
            0
        };
        if s != 0 && s != side {
            if side != 0 {
                n += 1;
            }
            side = s;
        }
    }
    n
}

/// The loop inputs whose change restarts the window, with the change each must exceed:
/// the position reference by more than 1 nm, the tuning by more than 1e-9 of itself, the
/// external force by more than 1 mN (the motor's first-order lag approaches its command for
/// ever). `(signal, absolute, relative)`.
pub const INPUTS: [(&str, f64, f64); 4] =
    [(sig::REF_POSITION, 1e-9, 0.0), (sig::KCL, 0.0, 1e-9), (sig::BCL, 0.0, 1e-9), (sig::EXTERNAL_FORCE, 1e-3, 0.0)];

/// The last time (s) any of the [`INPUTS`] changed, watched a row at a time (a signal the run
/// does not record is NaN throughout, which never changes).
#[derive(Debug, Clone, Copy, Default)]
pub struct InputWatch {
    prev: Option<[f64; 4]>,
    /// The last change so far (s); 0 before any.
    pub last_s: f64,
}

impl InputWatch {
    /// The inputs of the row at `t_s`, in the order of [`INPUTS`].
    pub fn push(&mut self, t_s: f64, x: [f64; 4]) {
        if let Some(p) = self.prev {
            let changed = INPUTS.iter().zip(x.iter().zip(p)).any(|((_, abs, rel), (&a, b))| {
                let same = (a - b).abs() <= abs + rel * a.abs().max(b.abs()) || (a.is_nan() && b.is_nan());
                !same
            });
            if changed {
                self.last_s = t_s;
            }
        }
        self.prev = Some(x);
    }
}

/// The last time (s) any of the [`INPUTS`] changed in `trace`.
fn last_change(trace: &Trace) -> f64 {
    let cols = INPUTS.map(|(name, _, _)| trace.column(name));
    let mut w = InputWatch::default();
    for (i, &t) in trace.time_s.iter().enumerate() {
        w.push(t, cols.map(|c| c.map_or(f64::NAN, |c| c[i])));
    }
    w.last_s
}

/// The position amplitude (m) below which a run counts as at rest: `max(5 µm, position
/// noise + resolution)`. The \[Abry16\] bench's sensors (2 µm noise, 0.8 µm steps) leave the piston
/// jittering by about 1 µm at rest; its first limit cycles are 10 µm.
pub fn noise_floor_m(bench: &Bench) -> f64 {
    let s = &bench.sensors;
    5e-6_f64.max(s.position_noise_m + s.position_resolution_m)
}

/// The end-of-run window `(from, end)` (s) of `trace` on `bench`: [`SETTLE_S`] after its last
/// input change to its end; `None` when that is shorter than [`MIN_WINDOW_S`], the trace is
/// empty, or the piston follows an imposed motion.
pub fn end_window(trace: &Trace, bench: &Bench) -> Option<(f64, f64)> {
    end_window_of(*trace.time_s.last()?, last_change(trace), bench)
}

/// [`end_window`] of a run that ends at `end` (s) with its last input change at `last` (s).
pub fn end_window_of(end: f64, last: f64, bench: &Bench) -> Option<(f64, f64)> {
    if matches!(bench.load, LoadKind::Imposed) {
        return None;
    }
    let from = last + SETTLE_S;
    (end - from >= MIN_WINDOW_S).then_some((from.max(end - MAX_WINDOW_S), end))
}

/// Why `trace`, run on `bench`, has no verdict ([`oscillation`] gives `None`), in words for
/// the report's notes; `None` when it has one.
pub fn no_verdict_reason(trace: &Trace, bench: &Bench) -> Option<String> {
    no_verdict_reason_of(*trace.time_s.last()?, last_change(trace), bench)
}

/// [`no_verdict_reason`] of a run that ends at `end` (s) with its last input change at `last`
/// (s).
pub fn no_verdict_reason_of(end: f64, last: f64, bench: &Bench) -> Option<String> {
    if matches!(bench.load, LoadKind::Imposed) {
        return Some(
            "the piston follows an imposed motion, so its position is not controlled and has no end-of-run \
             verdict; the spring metrics judge the run"
                .into(),
        );
    }
    (end - (last + SETTLE_S) < MIN_WINDOW_S).then(|| {
        format!(
            "the inputs change until t = {last:.3} s, which leaves less than {SETTLE_S} s + {MIN_WINDOW_S} s \
             before the end at {end:.3} s for an end-of-run verdict"
        )
    })
}

/// The fraction of `trace`'s samples from index `a` on at a flow limit: a chamber's valve
/// flow at 95 % of the largest its valve (or the controller's limit) passes at that
/// chamber's pressure.
pub fn flow_limit_fraction(trace: &Trace, bench: &Bench, a: usize) -> Result<f64, SimError> {
    let t = &trace.time_s;
    let valves = bench.valves.build(&bench.supply()).map_err(crate::error::within("valves"))?;
    let cap = bench.controller.unit().max_flow_kg_s();
    let (pp, pn) = (trace.col(sig::PRESSURE_P)?, trace.col(sig::PRESSURE_N)?);
    let (qp, qn) = (trace.col(sig::VALVE_FLOW_P)?, trace.col(sig::VALVE_FLOW_N)?);
    let tk = bench.supply.temperature_k;
    let at_limit = |i: usize| {
        let lim = valves.max_flows([pp[i], pn[i]], tk);
        [(qp[i], lim[0]), (qn[i], lim[1])].iter().any(|&(q, (fill, exhaust))| {
            let l = if q >= 0.0 { fill.min(cap) } else { exhaust.min(cap) };
            q.abs() >= 0.95 * l
        })
    };
    let n = t.len().saturating_sub(a);
    let limited = (a..t.len()).filter(|&i| at_limit(i)).count();
    Ok(limited as f64 / n.max(1) as f64)
}

/// The oscillation metrics and verdict of `trace`, run on `bench`; `None` when the inputs
/// change too close to the end for a window, or when the piston follows an imposed motion
/// ([`no_verdict_reason`] says which).
pub fn oscillation(trace: &Trace, bench: &Bench) -> Result<Option<Oscillation>, SimError> {
    oscillation_in(trace, end_window(trace, bench), bench)
}

/// [`oscillation`] over `window` (an [`end_window`]): `trace` needs to hold every row of the
/// window, and may leave out rows before it.
pub fn oscillation_in(
    trace: &Trace,
    window: Option<(f64, f64)>,
    bench: &Bench,
) -> Result<Option<Oscillation>, SimError> {
    let t = &trace.time_s;
    let Some((from, end)) = window else { return Ok(None) };
    let a = t.partition_point(|&x| x < from);
    let mid = t.partition_point(|&x| x < 0.5 * (from + end));
    let (y, yd) = (trace.col(sig::POSITION)?, trace.col(sig::REF_POSITION)?);
    let f = trace.col(sig::PNEUMATIC_FORCE)?;
    let e: Vec<f64> = y.iter().zip(yd).map(|(a, b)| a - b).collect();
    let (amp_a, amp_b) = (half_range(&e[a..mid]), half_range(&e[mid..]));
    let geometry = bench.cylinder.geometry()?;
    let half = geometry.half_stroke_m;
    let fraction = flow_limit_fraction(trace, bench, a)?;
    let floor = noise_floor_m(bench);
    let peak = y[a..].iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let verdict = if !(peak < 0.95 * half) || amp_b > 0.2 * half || (amp_b > 3.0 * amp_a && amp_b > 0.05 * half) {
        Verdict::Diverged
    } else if amp_b < floor && fraction < 0.01 {
        Verdict::Settled
    } else if swings(&e[mid..]) < 4 {
        Verdict::Settling
    } else {
        Verdict::LimitCycle
    };
    Ok(Some(Oscillation {
        from_s: from,
        to_s: end,
        position_amplitude_m: amp_b,
        position_amplitude_first_m: amp_a,
        force_amplitude_n: half_range(&f[mid..]),
        flow_limit_fraction: fraction,
        verdict,
    }))
}
