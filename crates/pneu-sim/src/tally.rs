//! [`Tally`]: the sums over a whole run that its report needs, taken a row at a time as the
//! run records. With them, the report of a run streamed to its logs
//! ([`crate::run::logged`]) needs only the rows of its windows, not the whole trace; a run in
//! memory is tallied from its trace, so both give the same report, bit for bit.
//!
//! Each sum is its metric's: the input changes of [`crate::verdict`], the \[Zheng16\] spring
//! metrics of [`crate::metrics`], and the report's tracking error, supply air and fault flags.

use pneu_core::control::Fault;

use crate::error::SimError;
use crate::metrics::SpringTally;
use crate::record::{Signal, Trace};
use crate::run::signals as sig;
use crate::scenario::Scenario;
use crate::verdict::{INPUTS, InputWatch};

/// How often, and from when to when, a fault flag was raised.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlagCount {
    /// Samples with the flag raised.
    pub count: usize,
    /// The first and last of them (s).
    pub first_s: f64,
    /// See [`FlagCount::first_s`].
    pub last_s: f64,
}

/// The whole-run sums of a run's report.
#[derive(Debug, Clone)]
pub struct Tally {
    inputs_at: [Option<usize>; 4],
    /// The last change of the loop's inputs ([`crate::verdict::INPUTS`]).
    pub inputs: InputWatch,
    error_at: Option<(usize, usize)>,
    error_sq: f64,
    error_max: f64,
    air_at: Option<usize>,
    air: Option<(f64, f64)>,
    faults_at: Option<usize>,
    flags: [Option<FlagCount>; 6],
    spring: Option<SpringTally>,
    /// Rows recorded.
    pub rows: usize,
    times: [f64; 2],
    /// The last row's time (s).
    pub last_s: f64,
}

/// The note of a \[Zheng16\] spring run whose controller recorded none of the terms its
/// metrics need.
pub const SPRING_LEFT_OUT: &str = "the [Zheng16] spring metrics that would judge this run are left out, so it has no \
     verdict: the controller recorded neither the \
     on/off valves' events and target masses nor a proportional valve's command (an external controller, or one \
     on a processor in the loop)";

impl Tally {
    /// The tally of a run of `sc` recording `signals`; a plant signal the spring metrics need
    /// and the run does not record is an error naming it. A run whose controller records none
    /// of the on/off controller's terms (an external controller: Python's, or one on a
    /// processor in the loop) has no spring metrics ([`Tally::spring`] is `None`), and its
    /// report says why ([`SPRING_LEFT_OUT`]).
    pub fn new(signals: &[Signal], sc: &Scenario) -> Result<Self, SimError> {
        let at = |name: &str| signals.iter().position(|s| s.name == name);
        let terms = [sig::terms::EVENT_P, sig::terms::VALVE_COMMAND];
        let spring = if sc.spring.is_empty() || terms.iter().all(|t| at(t).is_none()) {
            None
        } else {
            Some(SpringTally::new(signals, sc)?)
        };
        Ok(Tally {
            inputs_at: INPUTS.map(|(name, _, _)| at(name)),
            inputs: InputWatch::default(),
            error_at: at(sig::POSITION).zip(at(sig::REF_POSITION)),
            error_sq: 0.0,
            error_max: 0.0,
            air_at: at(sig::SUPPLY_AIR),
            air: None,
            faults_at: at("fault_bits"),
            flags: [None; 6],
            spring,
            rows: 0,
            times: [0.0; 2],
            last_s: 0.0,
        })
    }

    /// The tally of a whole trace.
    pub fn of_trace(trace: &Trace, sc: &Scenario) -> Result<Self, SimError> {
        let mut tally = Tally::new(trace.signals(), sc)?;
        trace.for_each_row(|t, row| tally.push(t, row));
        Ok(tally)
    }

    /// One row at `t` (s), in the order of the signals.
    pub fn push(&mut self, t: f64, row: &[f64]) {
        if self.rows < 2 {
            self.times[self.rows] = t;
        }
        self.rows += 1;
        self.last_s = t;
        self.inputs.push(t, self.inputs_at.map(|i| i.map_or(f64::NAN, |i| row[i])));
        if let Some((y, yd)) = self.error_at {
            let e = row[y] - row[yd];
            self.error_sq += e * e;
            self.error_max = self.error_max.max(e.abs());
        }
        if let Some(a) = self.air_at {
            let first = self.air.map_or(row[a], |(f, _)| f);
            self.air = Some((first, row[a]));
        }
        if let Some(b) = self.faults_at {
            let bits = Fault::from_bits(row[b] as u8);
            for ((_, flag), slot) in Fault::FLAGS.iter().zip(self.flags.iter_mut()) {
                if bits.contains(*flag) {
                    let c = slot.get_or_insert(FlagCount { count: 0, first_s: t, last_s: t });
                    c.count += 1;
                    c.last_s = t;
                }
            }
        }
        if let Some(s) = &mut self.spring {
            s.push(t, row);
        }
    }

    /// The first row's time (s), if any.
    pub fn first_s(&self) -> Option<f64> {
        (self.rows > 0).then_some(self.times[0])
    }

    /// The last row's time (s), if any.
    pub fn end_s(&self) -> Option<f64> {
        (self.rows > 0).then_some(self.last_s)
    }

    /// The time between the first two rows (s): the recording period; 0 with fewer rows.
    pub fn period_s(&self) -> f64 {
        if self.rows > 1 { self.times[1] - self.times[0] } else { 0.0 }
    }

    /// RMS and largest `|y - yd|` over the run (m), when it records both.
    pub fn tracking_error_m(&self) -> Option<(f64, f64)> {
        (self.error_at.is_some() && self.rows > 0).then(|| ((self.error_sq / self.rows as f64).sqrt(), self.error_max))
    }

    /// Air drawn from the supply over the run (kg): the last row's count less the first's.
    pub fn supply_air_kg(&self) -> f64 {
        self.air.map_or(0.0, |(first, last)| last - first)
    }

    /// Each fault flag the controller raised, in the order of `Fault::FLAGS`.
    pub fn flags(&self) -> impl Iterator<Item = (&'static str, Fault, FlagCount)> + '_ {
        Fault::FLAGS.iter().zip(&self.flags).filter_map(|((name, flag), c)| c.map(|c| (*name, *flag, c)))
    }

    /// The spring metrics, for a scenario with spring commands.
    pub fn spring(&self) -> Option<crate::metrics::SpringMetrics> {
        self.spring.as_ref().map(SpringTally::metrics)
    }
}
