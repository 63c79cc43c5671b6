//! Batched benches for learning controllers: `n` independent copies of one bench's plant,
//! sensors and valve dead time, stepped in lock-step by one controller period from arrays of
//! valve commands, with no controller of their own (the caller, a policy, is the controller).
//!
//! Each lane is the sampled-data loop of [`run`](mod@crate::run) without its controller, faults and
//! recording: per step, the command enters the valves' dead-time line, the plant integrates
//! one controller period in the bench's RK4 sub-steps under the held command and the motor
//! force, and the sensors sample the new state. Lanes share nothing, so the results do not
//! depend on how the lanes are spread over threads. Lane `i`'s sensor noise is seeded with
//! `seed + i` at [`BatchBench::reset`].
//!
//! A step never panics. A non-finite command is replaced by the valves' idle command
//! ([`Status::BadCommand`]); a lane whose state goes non-finite stops where it was
//! ([`Status::Diverged`]) until the next reset.

use pneu_core::control::CommandKind;
use rayon::prelude::*;

use crate::bench::cylinder::Geometry;
use crate::bench::{Bench, BuiltPlant};
use crate::error::SimError;
use crate::plant::SimPlant;
use crate::plant::load::LoadDrive;
use crate::plant::sampled::SampledPlant;
use crate::plant::sensors::SensorParams;
use crate::run::signals as sig;

/// Names (with units) of the observation columns, one row per lane.
pub const OBSERVATION_NAMES: [&str; OBSERVATION_LEN] = [
    sig::MEAS_POSITION,
    sig::MEAS_VELOCITY,
    sig::MEAS_PRESSURE_P,
    sig::MEAS_PRESSURE_N,
    sig::POSITION,
    sig::VELOCITY,
    sig::PRESSURE_P,
    sig::PRESSURE_N,
    sig::PNEUMATIC_FORCE,
    // the plant's Kpneu (14) at the true state: not a column of a run
    "kpneu_n_per_m",
    sig::SUPPLY_AIR,
];
/// Number of observation columns.
pub const OBSERVATION_LEN: usize = 11;
/// Most lanes one batch may have (a lane holds its plant state, sensors and dead-time line,
/// a few hundred bytes): a larger batch is refused before anything is allocated.
pub const MAX_LANES: usize = 1_000_000;
/// Fewest lanes a worker thread takes (below it, threads cost more than they save).
pub const MIN_LANES_PER_THREAD: usize = 32;

/// What happened to a lane in a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Status {
    /// Stepped.
    Ok = 0,
    /// The command was not finite: the valves' idle command was applied instead.
    BadCommand = 1,
    /// The state went non-finite: the lane holds its last finite state until reset.
    Diverged = 2,
}

#[derive(Clone)]
struct Lane<const N: usize> {
    sampled: SampledPlant<N>,
    diverged: bool,
}

#[derive(Clone)]
struct Lanes<P, const N: usize> {
    plant: P,
    lanes: Vec<Lane<N>>,
}

#[derive(Clone)]
enum Plants {
    Realistic(Lanes<crate::plant::Plant, { crate::plant::STATE_LEN }>),
    Model(Lanes<crate::plant::model_plant::ModelPlant, { crate::plant::model_plant::MODEL_STATE_LEN }>),
    Tubed(Lanes<crate::plant::tubed::TubedPlant, { crate::plant::tubed::TUBED_STATE_LEN }>),
}

/// `n` copies of a bench stepped together (see the module).
#[derive(Clone)]
pub struct BatchBench {
    plants: Plants,
    kind: CommandKind,
    sample_period_s: f64,
    substeps: usize,
    sensors: SensorParams,
    geometry: Geometry,
    polytropic_index: f64,
    p0: [f64; 2],
    threads: usize,
}

/// How a lane is put at rest: its chamber pressures, sensors and sampling.
struct Rest {
    p0: [f64; 2],
    sensors: SensorParams,
    ts: f64,
    substeps: usize,
}

/// The common step of every lane: one controller period.
struct Step {
    kind: CommandKind,
    n_cmd: usize,
    geometry: Geometry,
    k: f64,
}

impl<P: SimPlant<N> + Sync, const N: usize> Lanes<P, N> {
    fn reset(&mut self, i: usize, seed: u64, y: f64, at: &Rest) {
        let plant = &self.plant;
        let x = plant.rest_state(y, at.p0, None);
        let sensors = SensorParams { seed, ..at.sensors };
        // the batch's construction checked this plant and period, so this cannot fail; a
        // lane it ever refused would stay diverged rather than panic
        match SampledPlant::new(plant, x, sensors, at.ts, at.substeps) {
            Ok(sampled) => self.lanes[i] = Lane { sampled, diverged: false },
            Err(_) => self.lanes[i].diverged = true,
        }
    }

    fn step(
        &mut self,
        s: &Step,
        cmds: &[f64],
        force: Option<&[f64]>,
        obs: &mut [f64],
        status: &mut [u8],
        threads: usize,
    ) {
        let plant = &self.plant;
        let per = self.lanes.len().div_ceil(threads.max(1)).max(MIN_LANES_PER_THREAD);
        self.lanes
            .par_chunks_mut(per)
            .zip(obs.par_chunks_mut(per * OBSERVATION_LEN))
            .zip(status.par_chunks_mut(per))
            .enumerate()
            .for_each(|(c, ((lanes, obs), status))| {
                for (j, (lane, (o, st))) in
                    lanes.iter_mut().zip(obs.chunks_exact_mut(OBSERVATION_LEN).zip(status.iter_mut())).enumerate()
                {
                    let i = c * per + j;
                    let values = &cmds[i * s.n_cmd..(i + 1) * s.n_cmd];
                    let f = force.map_or(0.0, |f| f[i]);
                    *st = lane_step(plant, lane, s, values, f, o) as u8;
                }
            });
    }

    fn observe(&self, i: usize, s: &Step, o: &mut [f64]) {
        // a copy of the lane: observing does not advance its noise
        let mut sampled = self.lanes[i].sampled.clone();
        write_observation(&self.plant, &mut sampled, s, o);
    }
}

fn write_observation<P: SimPlant<N>, const N: usize>(
    plant: &P,
    sampled: &mut SampledPlant<N>,
    s: &Step,
    o: &mut [f64],
) {
    let m = sampled.measure(plant);
    let x = &sampled.x;
    let [y, v, pp, pn] = plant.sense(x);
    let true_obs = plant.observe(x, &plant.idle_command());
    let kpneu = s.geometry.kpneu_n_per_m(y, pp, pn, s.k);
    o.copy_from_slice(&[
        m.position_m,
        m.velocity_m_s,
        m.pressure_p_pa,
        m.pressure_n_pa,
        y,
        v,
        pp,
        pn,
        true_obs.pneumatic_force_n,
        kpneu,
        true_obs.supply_air_kg,
    ]);
}

fn lane_step<P: SimPlant<N>, const N: usize>(
    plant: &P,
    lane: &mut Lane<N>,
    s: &Step,
    values: &[f64],
    force_n: f64,
    o: &mut [f64],
) -> Status {
    if lane.diverged {
        return Status::Diverged;
    }
    let pair = [values[0], values.get(1).copied().unwrap_or(0.0)];
    let (cmd, mut status) = match s.kind.from_values(pair) {
        Some(c) => (c, Status::Ok),
        None => (plant.idle_command(), Status::BadCommand),
    };
    let force = if force_n.is_finite() {
        force_n
    } else {
        status = Status::BadCommand;
        0.0
    };
    let before = lane.sampled.x;
    // lanes keep no clock: each period integrates from t = 0 (the plant is time-invariant
    // under a force load)
    if lane.sampled.advance(plant, 0.0, cmd, LoadDrive::Force(force)).is_err() {
        lane.sampled.x = before;
        lane.diverged = true;
        status = Status::Diverged;
    }
    write_observation(plant, &mut lane.sampled, s, o);
    status
}

impl BatchBench {
    /// `n` copies of `bench` (`n >= 1`), each at rest at mid-stroke with the bench's initial
    /// pressures and lane `i`'s noise seeded `sensors.seed + i`; `threads` workers (`None`:
    /// one per CPU).
    pub fn new(bench: &Bench, n: usize, threads: Option<usize>) -> Result<Self, SimError> {
        if n == 0 {
            return Err(SimError::Mismatch("a batch needs n >= 1 benches".into()));
        }
        if n > MAX_LANES {
            return Err(SimError::Mismatch(format!("a batch of n = {n} benches; at most {MAX_LANES}")));
        }
        let inst = bench.instantiate()?;
        let ts = bench.controller.sample_period_s();
        let substeps = crate::run::steps_per_sample(ts, bench.plant_step_for(ts)?)?;
        fn lanes<P: SimPlant<N>, const N: usize>(
            plant: P,
            n: usize,
            ts: f64,
            substeps: usize,
            s: SensorParams,
        ) -> Result<Lanes<P, N>, SimError> {
            let lane = Lane { sampled: SampledPlant::new(&plant, [0.0; N], s, ts, substeps)?, diverged: false };
            Ok(Lanes { plant, lanes: vec![lane; n] })
        }
        let plants = match inst.plant {
            BuiltPlant::Realistic(p) => Plants::Realistic(lanes(p, n, ts, substeps, bench.sensors)?),
            BuiltPlant::Model(p) => Plants::Model(lanes(p, n, ts, substeps, bench.sensors)?),
            BuiltPlant::Tubed(p) => Plants::Tubed(lanes(p, n, ts, substeps, bench.sensors)?),
        };
        let mut b = BatchBench {
            plants,
            kind: inst.controller.kind(),
            sample_period_s: ts,
            substeps,
            sensors: bench.sensors,
            geometry: inst.geometry,
            polytropic_index: bench.polytropic_index(),
            p0: inst.initial_pressure_pa,
            threads: threads.unwrap_or_else(rayon::current_num_threads).max(1),
        };
        b.reset(bench.sensors.seed, &[0.0])?;
        Ok(b)
    }

    /// Number of lanes.
    pub fn len(&self) -> usize {
        match &self.plants {
            Plants::Realistic(l) => l.lanes.len(),
            Plants::Model(l) => l.lanes.len(),
            Plants::Tubed(l) => l.lanes.len(),
        }
    }

    /// Always `false`: a batch has at least one lane.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The command kind the valves take.
    pub fn command_kind(&self) -> CommandKind {
        self.kind
    }

    /// Values per lane in a command row ([`CommandKind::column_names`]).
    pub fn command_len(&self) -> usize {
        self.kind.column_names().len()
    }

    /// One step's length: the bench controller's sample period (s).
    pub fn sample_period_s(&self) -> f64 {
        self.sample_period_s
    }

    /// The bench's cylinder geometry.
    pub fn geometry(&self) -> &Geometry {
        &self.geometry
    }

    fn step_spec(&self) -> Step {
        Step { kind: self.kind, n_cmd: self.command_len(), geometry: self.geometry, k: self.polytropic_index }
    }

    /// Puts every lane at rest at `position_m` (one value for all, or one per lane; m from
    /// mid-stroke) with the bench's initial pressures, the dead-time line idle, lane `i`'s
    /// noise seeded `seed + i`.
    pub fn reset(&mut self, seed: u64, position_m: &[f64]) -> Result<(), SimError> {
        if position_m.len() != 1 {
            self.check_len("position_m", position_m.len(), 1)?;
        }
        for i in 0..self.len() {
            let y = position_m.get(i).copied().unwrap_or(position_m[0]);
            self.reset_lane(i, seed.wrapping_add(i as u64), y)?;
        }
        Ok(())
    }

    /// Puts lane `i` alone at rest at `position_m` (m), its noise seeded `seed`: a
    /// vectorised environment's reset of one finished episode.
    pub fn reset_lane(&mut self, i: usize, seed: u64, position_m: f64) -> Result<(), SimError> {
        self.check_lane(i)?;
        if !(position_m.abs() < self.geometry.half_stroke_m) {
            return Err(SimError::Mismatch(format!(
                "position_m = {position_m} must be inside the stroke, |y| < {} m",
                self.geometry.half_stroke_m
            )));
        }
        let at = Rest { p0: self.p0, sensors: self.sensors, ts: self.sample_period_s, substeps: self.substeps };
        match &mut self.plants {
            Plants::Realistic(l) => l.reset(i, seed, position_m, &at),
            Plants::Model(l) => l.reset(i, seed, position_m, &at),
            Plants::Tubed(l) => l.reset(i, seed, position_m, &at),
        }
        Ok(())
    }

    fn check_lane(&self, i: usize) -> Result<(), SimError> {
        if i >= self.len() {
            return Err(SimError::Mismatch(format!("lane {i}: the batch has {} lanes", self.len())));
        }
        Ok(())
    }

    /// Lane `i`'s observation now (`OBSERVATION_LEN` values) into `obs`, without advancing
    /// its noise.
    pub fn observe_lane(&self, i: usize, obs: &mut [f64]) -> Result<(), SimError> {
        self.check_lane(i)?;
        if obs.len() != OBSERVATION_LEN {
            return Err(SimError::Mismatch(format!("observation: {} values, expected {OBSERVATION_LEN}", obs.len())));
        }
        let s = self.step_spec();
        match &self.plants {
            Plants::Realistic(l) => l.observe(i, &s, obs),
            Plants::Model(l) => l.observe(i, &s, obs),
            Plants::Tubed(l) => l.observe(i, &s, obs),
        }
        Ok(())
    }

    /// The observation of every lane now (`len() * OBSERVATION_LEN`, row per lane), without
    /// advancing the lanes' noise.
    pub fn observe(&self, obs: &mut [f64]) -> Result<(), SimError> {
        self.check_len("observation", obs.len(), OBSERVATION_LEN)?;
        for (i, o) in obs.chunks_exact_mut(OBSERVATION_LEN).enumerate() {
            self.observe_lane(i, o)?;
        }
        Ok(())
    }

    fn check_len(&self, what: &str, got: usize, per: usize) -> Result<(), SimError> {
        if got != self.len() * per {
            return Err(SimError::Mismatch(format!(
                "{what}: {got} values for {} benches of {per} (expected {})",
                self.len(),
                self.len() * per
            )));
        }
        Ok(())
    }

    /// Advances every lane by one sample period: `commands` is `len() * command_len()`
    /// values (valve voltages in V, positions as -1/0/+1, or flows in kg/s, as the valves
    /// take), `force_n` the motor force on each lane (N, toward `-y`; `None`: 0). Writes the
    /// observations into `obs` and each lane's [`Status`] into `status`. Only wrong lengths are
    /// errors; bad values are flagged per lane.
    pub fn step(
        &mut self,
        commands: &[f64],
        force_n: Option<&[f64]>,
        obs: &mut [f64],
        status: &mut [u8],
    ) -> Result<(), SimError> {
        self.check_len("commands", commands.len(), self.command_len())?;
        if let Some(f) = force_n {
            self.check_len("force_n", f.len(), 1)?;
        }
        self.check_len("observation", obs.len(), OBSERVATION_LEN)?;
        self.check_len("status", status.len(), 1)?;
        let threads = self.threads;
        let s = self.step_spec();
        match &mut self.plants {
            Plants::Realistic(l) => l.step(&s, commands, force_n, obs, status, threads),
            Plants::Model(l) => l.step(&s, commands, force_n, obs, status, threads),
            Plants::Tubed(l) => l.step(&s, commands, force_n, obs, status, threads),
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::catalogue;

    fn bench() -> Bench {
        catalogue::bench_or_file("abry16_realistic").unwrap()
    }

    fn run(b: &mut BatchBench, steps: usize, cmd: &[f64]) -> (Vec<f64>, Vec<u8>) {
        let n = b.len();
        let mut obs = vec![0.0; n * OBSERVATION_LEN];
        let mut st = vec![0u8; n];
        for _ in 0..steps {
            b.step(cmd, None, &mut obs, &mut st).unwrap();
        }
        (obs, st)
    }

    #[test]
    fn lanes_do_not_depend_on_the_thread_count_and_match_one_lane_runs() {
        let n = 100;
        // lane i: chamber P valve at a voltage offset growing with i, N's opposite
        let cmd: Vec<f64> = (0..n).flat_map(|i| [5.0 + 0.01 * i as f64, 5.0 - 0.01 * i as f64]).collect();
        let mut one = BatchBench::new(&bench(), n, Some(1)).unwrap();
        let mut two = BatchBench::new(&bench(), n, Some(2)).unwrap();
        let (a, sa) = run(&mut one, 50, &cmd);
        let (b, _) = run(&mut two, 50, &cmd);
        assert_eq!(a, b);
        assert!(sa.iter().all(|&s| s == Status::Ok as u8));
        // lane 7 alone, seeded as lane 7 was
        let mut single = BatchBench::new(&bench(), 1, None).unwrap();
        single.reset(bench().sensors.seed + 7, &[0.0]).unwrap();
        let (c, _) = run(&mut single, 50, &cmd[14..16]);
        assert_eq!(&a[7 * OBSERVATION_LEN..8 * OBSERVATION_LEN], &c[..]);
        // lanes with more P flow have moved further toward +y
        let y = |i: usize| a[i * OBSERVATION_LEN + 4];
        assert!(y(99) > y(50) && y(50) > y(0), "{} {} {}", y(0), y(50), y(99));
    }

    #[test]
    fn bad_commands_and_lengths_are_flagged_not_panics() {
        let mut b = BatchBench::new(&bench(), 3, None).unwrap();
        let mut obs = vec![0.0; 3 * OBSERVATION_LEN];
        let mut st = vec![0u8; 3];
        let cmd = [5.0, 5.0, f64::NAN, 5.0, 5.0, f64::INFINITY];
        b.step(&cmd, None, &mut obs, &mut st).unwrap();
        assert_eq!(st, [0, 1, 1]);
        assert!(obs.iter().all(|v| v.is_finite()));
        let e = b.step(&cmd[..4], None, &mut obs, &mut st).unwrap_err().to_string();
        assert!(e.contains("commands: 4 values for 3 benches of 2 (expected 6)"), "{e}");
        assert!(BatchBench::new(&bench(), 0, None).is_err());
        let e = b.reset_lane(1, 0, 0.03).unwrap_err().to_string();
        assert!(e.contains("position_m = 0.03 must be inside the stroke, |y| < 0.025 m"), "{e}");
        assert!(b.reset_lane(3, 0, 0.0).unwrap_err().to_string().contains("lane 3: the batch has 3 lanes"));
        assert!(b.reset(0, &[0.0, 0.0]).is_err());
    }

    #[test]
    fn at_rest_the_observation_is_the_bench_at_rest() {
        let b = BatchBench::new(&bench(), 2, None).unwrap();
        let mut obs = vec![0.0; 2 * OBSERVATION_LEN];
        b.observe(&mut obs).unwrap();
        let o = &obs[..OBSERVATION_LEN];
        assert_eq!(o[4], 0.0);
        assert_eq!(o[5], 0.0);
        // equal pressures: no pneumatic force; Kpneu is (14) at mid-stroke, written out from
        // the bench file's numbers: k*S^2*(pP + pN)/V0 with S = 7.238e-3 m2 and
        // V0 = 2e-5 + S*0.025 m3, k = 1.2 (the observation's index)
        assert_eq!(o[6], o[7]);
        assert!(o[8].abs() < 1e-9);
        let (s, v0) = (7.238e-3_f64, 2e-5 + 7.238e-3 * 0.025);
        let expect = 1.2 * s * s * (o[6] + o[7]) / v0;
        assert!((o[9] - expect).abs() <= 1e-12 * expect, "Kpneu {} against {expect}", o[9]);
    }
}
