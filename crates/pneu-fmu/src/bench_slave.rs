//! The bench FMU's engine: the bench's plant, valves and sensors stepped the one way every
//! caller steps them ([`SampledPlant`]), one sample period at a time.
//!
//! Per sample period `Ts`, as in the loop of `pneu run`: the command enters the valves'
//! dead-time line, the plant integrates `Ts` in the bench's RK4 sub-steps under the held
//! command and the load, and the sensors sample the new state. The sensors also sample the
//! initial state when initialisation ends, so the readings at a communication point are the
//! ones a controller would step on there. With the bench's seeds, the readings and states at
//! each sample are those of `pneu run` under the same commands, bit for bit.

use pneu_core::control::{Command, CommandKind};
use pneu_sim::SimError;
use pneu_sim::bench::{Bench, BuiltPlant};
use pneu_sim::plant::load::{LoadDrive, MotionSource};
use pneu_sim::plant::sampled::SampledPlant;
use pneu_sim::plant::sensors::Readings;
use pneu_sim::plant::{Observation, SimPlant};
use pneu_sim::scenario::profile::PositionProfile;

use crate::variables::State;

/// What drives the load over one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Drive {
    /// The motor's force command (N).
    Force(f64),
    /// The imposed motion at the sample's start: position (m), velocity (m/s), acceleration
    /// (m/s²), extrapolated at constant acceleration.
    Motion([f64; 3]),
    /// The FMU's own imposed motion profile.
    Profile,
}

/// An imposed motion from its values at `t0`, at constant acceleration.
struct Extrapolated {
    t0: f64,
    yva: [f64; 3],
}

impl MotionSource for Extrapolated {
    fn motion_at(&self, t_s: f64) -> (f64, f64, f64) {
        let [y, v, a] = self.yva;
        let tau = t_s - self.t0;
        (y + v * tau + 0.5 * a * tau * tau, v + a * tau, a)
    }
}

#[derive(Debug, Clone)]
struct Rig<P, const N: usize> {
    plant: P,
    sp: SampledPlant<N>,
    held: Command<f64>,
}

impl<P: SimPlant<N>, const N: usize> Rig<P, N> {
    fn step(
        &mut self,
        t: f64,
        cmd: Command<f64>,
        drive: Drive,
        profile: Option<&PositionProfile>,
    ) -> Result<(), SimError> {
        let ext;
        let load = match (drive, profile) {
            (Drive::Force(f), _) => LoadDrive::Force(f),
            (Drive::Motion(yva), _) => {
                ext = Extrapolated { t0: t, yva };
                LoadDrive::Motion(&ext)
            }
            (Drive::Profile, Some(p)) => LoadDrive::Motion(p),
            (Drive::Profile, None) => return Err(SimError::Mismatch("the FMU carries no motion profile".into())),
        };
        self.held = self.sp.advance(&self.plant, t, cmd, load)?;
        Ok(())
    }
    fn measure(&mut self) -> Readings {
        self.sp.measure(&self.plant)
    }
    fn observe(&self) -> Observation {
        self.plant.observe(&self.sp.x, &self.held)
    }
}

#[derive(Debug, Clone)]
enum Rigs {
    Realistic(Rig<pneu_sim::plant::Plant, { pneu_sim::plant::STATE_LEN }>),
    Model(Rig<pneu_sim::plant::model_plant::ModelPlant, { pneu_sim::plant::model_plant::MODEL_STATE_LEN }>),
    Tubed(Rig<pneu_sim::plant::tubed::TubedPlant, { pneu_sim::plant::tubed::TUBED_STATE_LEN }>),
}

/// A bench's plant, valves and sensors at one sample.
#[derive(Debug, Clone)]
pub struct BenchEngine {
    rig: Rigs,
    kind: CommandKind,
    profile: Option<PositionProfile>,
    sample: u64,
    ts: f64,
    readings: Readings,
}

fn rig<P: SimPlant<N>, const N: usize>(
    plant: P,
    bench: &Bench,
    y0: f64,
    p0: [f64; 2],
    motion: Option<&dyn MotionSource>,
    ts: f64,
    n_sub: usize,
) -> Result<Rig<P, N>, SimError> {
    let x0 = plant.rest_state(y0, p0, motion);
    let sp = SampledPlant::new(&plant, x0, bench.sensors, ts, n_sub)?;
    let held = plant.idle_command();
    Ok(Rig { plant, sp, held })
}

impl BenchEngine {
    /// The bench at rest at `y0_m` (m) (the imposed motion's start, where there is one),
    /// sampled every `ts` s. An imposed motion at the start is `motion0` (inputs) or
    /// `profile` (carried by the FMU).
    pub fn new(
        bench: &Bench,
        ts: f64,
        y0_m: f64,
        motion0: Option<[f64; 3]>,
        profile: Option<PositionProfile>,
    ) -> Result<Self, SimError> {
        let inst = bench.instantiate()?;
        let n_sub = pneu_sim::run::steps_per_sample(ts, bench.plant_step_for(ts)?)?;
        let ext = motion0.map(|yva| Extrapolated { t0: 0.0, yva });
        let motion: Option<&dyn MotionSource> = match (&profile, &ext) {
            (Some(p), _) => Some(p),
            (None, Some(e)) => Some(e),
            (None, None) => None,
        };
        let kind = inst.controller.kind();
        let p0 = inst.initial_pressure_pa;
        let rig = match inst.plant {
            BuiltPlant::Realistic(p) => Rigs::Realistic(rig(p, bench, y0_m, p0, motion, ts, n_sub)?),
            BuiltPlant::Model(p) => Rigs::Model(rig(p, bench, y0_m, p0, motion, ts, n_sub)?),
            BuiltPlant::Tubed(p) => Rigs::Tubed(rig(p, bench, y0_m, p0, motion, ts, n_sub)?),
        };
        let mut e = BenchEngine { rig, kind, profile, sample: 0, ts, readings: Readings::from_array([0.0; 4]) };
        e.readings = match &mut e.rig {
            Rigs::Realistic(r) => r.measure(),
            Rigs::Model(r) => r.measure(),
            Rigs::Tubed(r) => r.measure(),
        };
        Ok(e)
    }

    /// The valves' command kind.
    pub fn kind(&self) -> CommandKind {
        self.kind
    }

    /// Samples taken since the start.
    pub fn sample(&self) -> u64 {
        self.sample
    }

    /// One sample period from sample `k` (time `k*Ts`) under `command` and `drive`; then the
    /// sensors sample the new state.
    pub fn step(&mut self, command: Command<f64>, drive: Drive) -> Result<(), SimError> {
        let t = self.sample as f64 * self.ts;
        let profile = self.profile.as_ref();
        self.readings = match &mut self.rig {
            Rigs::Realistic(r) => {
                r.step(t, command, drive, profile)?;
                r.measure()
            }
            Rigs::Model(r) => {
                r.step(t, command, drive, profile)?;
                r.measure()
            }
            Rigs::Tubed(r) => {
                r.step(t, command, drive, profile)?;
                r.measure()
            }
        };
        self.sample += 1;
        Ok(())
    }

    /// The sensor readings at the current sample.
    pub fn readings(&self) -> Readings {
        self.readings
    }

    /// A true state at the current sample.
    pub fn state(&self, s: State) -> f64 {
        let o = match &self.rig {
            Rigs::Realistic(r) => r.observe(),
            Rigs::Model(r) => r.observe(),
            Rigs::Tubed(r) => r.observe(),
        };
        match s {
            State::Position => o.position_m,
            State::Velocity => o.velocity_m_s,
            State::PressureP => o.pressure_p_pa,
            State::PressureN => o.pressure_n_pa,
            State::TemperatureP => o.temperature_p_k,
            State::TemperatureN => o.temperature_n_k,
            State::PneumaticForce => o.pneumatic_force_n,
            State::ExternalForce => o.external_force_n,
            State::MassP => o.chamber_mass_p_kg,
            State::MassN => o.chamber_mass_n_kg,
            State::SupplyAir => o.supply_air_kg,
            State::SupplyPressure => o.supply_pressure_pa,
        }
    }
}
