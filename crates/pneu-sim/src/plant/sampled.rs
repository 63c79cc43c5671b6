//! The sampled plant: one controller period of any plant, stepped the one way every caller
//! steps it (the closed loop, the batched benches, log replay and the linearisation of the
//! design map).
//!
//! Per controller period `Ts`:
//! 1. [`SampledPlant::measure`]: the sensors sample the true `(y, v, pP, pN)`;
//! 2. [`SampledPlant::hold`]: the command enters the valves' dead-time line, and the one that
//!    leaves it is held over the period;
//! 3. [`SampledPlant::integrate`]: RK4 in `n` sub-steps of `h = Ts/n` under the held command
//!    and the load, then a non-finite state is an error that names the state and the time.
//!
//! [`SampledPlant::advance`] is steps 2-3 in one call. The plant itself is passed by `&` at
//! each call (rapier's habit: parameters by reference, state by `&mut`), so that lanes share
//! one plant and a fault can swap it between periods.

use pneu_core::control::Command;

use crate::error::SimError;
use crate::integrate::rk4_step;
use crate::plant::load::LoadDrive;
use crate::plant::sensors::{Readings, SensorParams, Sensors};
use crate::plant::valves::CommandDelay;
use crate::plant::{Driven, SimPlant};

/// Most controller periods of valve dead time: the delay line's length, checked by
/// [`SampledPlant::new`] before it is allocated.
pub const MAX_DELAY_SAMPLES: usize = 100_000;

/// The state of a plant sampled every controller period: the plant state, the sensor chain
/// and the dead-time line, with the period's RK4 sub-steps.
#[derive(Debug, Clone)]
pub struct SampledPlant<const N: usize> {
    /// The plant state (units per [`SimPlant::state_names`]).
    pub x: [f64; N],
    /// The sensor chain (noise generator, filter, delay).
    pub sensors: Sensors,
    /// The valves' dead time, in whole controller periods.
    pub delay: CommandDelay,
    period_s: f64,
    substeps: usize,
}

impl<const N: usize> SampledPlant<N> {
    /// `plant` at state `x`, sensed by `sensors`, sampled every `period_s` seconds in
    /// `substeps` (>= 1) RK4 steps; the dead-time line starts full of the idle command. A
    /// dead time of more than [`MAX_DELAY_SAMPLES`] periods
    /// is refused before its line is allocated (the `fmu_inputs` fuzz target found a bench
    /// FMU's dead time of 1e300 s sizing it past `isize::MAX`).
    pub fn new<P: SimPlant<N>>(
        plant: &P,
        x: [f64; N],
        sensors: SensorParams,
        period_s: f64,
        substeps: usize,
    ) -> Result<Self, SimError> {
        let max = MAX_DELAY_SAMPLES;
        let dead = plant.dead_time_s() / period_s;
        if !(dead <= max as f64) {
            return Err(SimError::Mismatch(format!(
                "a valve dead time of {} s is {dead} controller periods (at most {max})",
                plant.dead_time_s()
            )));
        }
        Ok(SampledPlant {
            x,
            sensors: Sensors::new(sensors),
            delay: CommandDelay::new(plant.dead_time_s(), period_s, plant.idle_command()),
            period_s,
            substeps: substeps.max(1),
        })
    }

    /// The controller period `Ts` (s).
    pub fn period_s(&self) -> f64 {
        self.period_s
    }

    /// The RK4 step `h = Ts/n` (s).
    pub fn plant_step_s(&self) -> f64 {
        self.period_s / self.substeps as f64
    }

    /// Step 1: what the sensors read of the true state now.
    #[inline]
    pub fn measure<P: SimPlant<N>>(&mut self, plant: &P) -> Readings {
        let [y, v, pp, pn] = plant.sense(&self.x);
        self.sensors.sample(y, v, pp, pn, self.period_s)
    }

    /// Step 2: pushes this period's command into the dead-time line and returns the command
    /// the valves hold over the period.
    #[inline]
    pub fn hold(&mut self, command: Command<f64>) -> Command<f64> {
        self.delay.push(command)
    }

    /// Step 3: integrates the period from `t_s` under the `held` command and `load`. A
    /// non-finite state is [`SimError::NonFinite`] at the period's end (the state is left as
    /// it went).
    #[inline]
    pub fn integrate<P: SimPlant<N>>(
        &mut self,
        plant: &P,
        t_s: f64,
        held: Command<f64>,
        load: LoadDrive<'_>,
    ) -> Result<(), SimError> {
        let h = self.plant_step_s();
        let sys = Driven { plant, command: held, load };
        for j in 0..self.substeps {
            rk4_step(&sys, t_s + j as f64 * h, &mut self.x, h);
        }
        match self.x.iter().position(|v| !v.is_finite()) {
            Some(i) => Err(SimError::NonFinite {
                time_s: t_s + self.period_s,
                state: plant.state_names().get(i).copied().unwrap_or("state"),
            }),
            None => Ok(()),
        }
    }

    /// Steps 2 and 3: holds `command` and integrates the period; returns the held command.
    #[inline]
    pub fn advance<P: SimPlant<N>>(
        &mut self,
        plant: &P,
        t_s: f64,
        command: Command<f64>,
        load: LoadDrive<'_>,
    ) -> Result<Command<f64>, SimError> {
        let held = self.hold(command);
        self.integrate(plant, t_s, held, load)?;
        Ok(held)
    }
}
