//! The sampled plant: one controller period of any plant, stepped the one way every caller
//! steps it (the closed loop, [`BatchBench`](crate::batch::BatchBench), log replay and the
//! linearisation of the design map).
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

use crate::SimError;
use crate::integrate::rk4_step;
use crate::plant::load::LoadDrive;
use crate::plant::sensors::{Readings, SensorParams, Sensors};
use crate::plant::valves::CommandDelay;
use crate::plant::{Driven, SimPlant};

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
    /// `substeps` (>= 1) RK4 steps; the dead-time line starts full of the idle command.
    pub fn new<P: SimPlant<N>>(plant: &P, x: [f64; N], sensors: SensorParams, period_s: f64, substeps: usize) -> Self {
        SampledPlant {
            x,
            sensors: Sensors::new(sensors),
            delay: CommandDelay::new(plant.dead_time_s(), period_s, plant.idle_command()),
            period_s,
            substeps: substeps.max(1),
        }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::catalogue;

    /// The stepper is the loop's: one period of `advance` equals `n` RK4 steps of the driven
    /// plant written out by hand, bit for bit, and a dead time delays the command.
    #[test]
    fn advance_is_n_rk4_steps_under_the_delayed_command() {
        let bench = catalogue::bench("zheng16_onoff").expect("shipped bench");
        let inst = bench.instantiate().expect("builds");
        let crate::bench::BuiltPlant::Realistic(plant) = inst.plant else { panic!("realistic plant") };
        let ts = 1e-3;
        let x0 = plant.rest_state(0.0, inst.initial_pressure_pa, None);
        let mut s = SampledPlant::new(&plant, x0, SensorParams::exact(), ts, 4);
        let open = Command::OnOff {
            p: pneu_core::predictor::ValvePosition::Supply,
            n: pneu_core::predictor::ValvePosition::Exhaust,
        };
        let lag = (plant.dead_time_s() / ts).round() as usize;
        assert!(lag >= 1, "the on/off bench has a dead time");
        let mut x = x0;
        for k in 0..lag + 3 {
            let held = s.advance(&plant, k as f64 * ts, open, LoadDrive::Force(0.0)).expect("finite");
            assert_eq!(held == open, k >= lag, "sample {k}");
            let sys = Driven { plant: &plant, command: held, load: LoadDrive::Force(0.0) };
            for j in 0..4 {
                rk4_step(&sys, k as f64 * ts + j as f64 * ts / 4.0, &mut x, ts / 4.0);
            }
            assert_eq!(s.x, x);
        }
        assert!(s.x != x0, "the open valves moved the plant");
    }

    #[test]
    fn a_non_finite_state_names_the_state_and_the_time() {
        let bench = catalogue::bench("abry16_realistic").expect("shipped bench");
        let inst = bench.instantiate().expect("builds");
        let crate::bench::BuiltPlant::Realistic(plant) = inst.plant else { panic!("realistic plant") };
        let mut x = plant.rest_state(0.0, inst.initial_pressure_pa, None);
        x[0] = f64::NAN;
        let mut s = SampledPlant::new(&plant, x, SensorParams::exact(), 2e-3, 2);
        let idle = plant.idle_command();
        match s.advance(&plant, 1.0, idle, LoadDrive::Force(0.0)) {
            Err(SimError::NonFinite { time_s, state }) => {
                assert_eq!(time_s, 1.002);
                assert_eq!(state, plant.state_names()[0]);
            }
            other => panic!("expected NonFinite, got {other:?}"),
        }
    }
}
