//! The valves of the plant, one model a file: the servovalve pair ([`servo`]), the on/off
//! valve pair ([`onoff`]), the single 5/3 proportional valve ([`proportional`]) and the ideal
//! flow source ([`ideal`]). Each owns its parameters, its state (up to four numbers), its flows
//! and its dead time. Adding a valve model touches its file and [`ValveSpec`]/[`Valves`] here.

pub mod ideal;
pub mod onoff;
pub mod proportional;
pub mod servo;

use pneu_core::ParamError;
use pneu_core::control::{Command, CommandKind};
use pneu_core::flow::NozzleParams;
use serde::{Deserialize, Serialize};

pub use ideal::IdealSource;
pub use onoff::{OnOffSpec, OnOffValve, OnOffValveParams};
pub use proportional::ProportionalValve;
pub use servo::{Servovalve, ServovalvePlantParams, ServovalveSpec};

/// The air supply, the atmosphere and the gas, as every valve of a bench sees them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Supply {
    /// Supply pressure (Pa absolute).
    pub pressure_pa: f64,
    /// Atmospheric (exhaust) pressure (Pa absolute).
    pub atmosphere_pa: f64,
    /// Supply air temperature (K).
    pub temperature_k: f64,
    /// Specific gas constant `r` (J/(kg·K)).
    pub gas_constant_j_kg_k: f64,
    /// Ratio of specific heats `γ`.
    pub heat_capacity_ratio: f64,
}

impl Supply {
    /// The nozzle law (\[Zheng16\] (21)-(26)) of an orifice with discharge coefficient `cf`
    /// and critical ratio `cr` on this gas, upstream temperature the supply's.
    pub fn nozzle(&self, cf: f64, cr: f64) -> NozzleParams<f64> {
        NozzleParams {
            discharge_coefficient: cf,
            critical_ratio: cr,
            heat_capacity_ratio: self.heat_capacity_ratio,
            gas_constant_j_kg_k: self.gas_constant_j_kg_k,
            temperature_k: self.temperature_k,
        }
    }
}

/// Flows of one valve into one chamber.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ValveFlows {
    /// Net mass flow into the chamber (kg/s).
    pub net_kg_s: f64,
    /// Part drawn from the supply (kg/s, >= 0 unless the chamber is above supply).
    pub from_supply_kg_s: f64,
}

/// The valves of a bench, as its file describes them (`kind = "servovalves"`, ...).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ValveSpec {
    /// One proportional servovalve per chamber (\[Abry16\]).
    Servovalves(ServovalveSpec),
    /// One three-position on/off valve per chamber (\[Zheng16\]).
    OnOff(OnOffSpec),
    /// One 5/3 proportional valve driving both chambers in opposition (\[Zheng16\] PID
    /// baseline): spool `x` feeds P with `x` and N with `-x`.
    Proportional(ServovalveSpec),
    /// Ideal flow sources: the commanded mass flows, exactly (sanity benches), or through a
    /// first-order lag.
    Ideal {
        /// Lag time constant (s). Default 0: none.
        #[serde(default)]
        time_constant_s: f64,
    },
}

impl ValveSpec {
    /// Validates the valves at the bench's supply.
    pub fn build(&self, supply: &Supply) -> Result<Valves, ParamError> {
        Ok(match self {
            ValveSpec::Servovalves(v) => Valves::Servo(Servovalve::new(v.plant_params(supply))?),
            ValveSpec::OnOff(v) => Valves::OnOff(OnOffValve::new(v.plant_params(supply))?),
            ValveSpec::Proportional(v) => {
                Valves::Proportional(ProportionalValve::new(Servovalve::new(v.plant_params(supply))?))
            }
            ValveSpec::Ideal { time_constant_s } => {
                pneu_core::check::non_negative("time_constant_s", *time_constant_s)?;
                Valves::Ideal(IdealSource { time_constant_s: *time_constant_s })
            }
        })
    }

    /// The command kind these valves take.
    pub fn kind(&self) -> CommandKind {
        match self {
            ValveSpec::Servovalves(_) => CommandKind::Servo,
            ValveSpec::OnOff(_) => CommandKind::OnOff,
            ValveSpec::Proportional(_) => CommandKind::Proportional,
            ValveSpec::Ideal { .. } => CommandKind::Flows,
        }
    }

    /// The name used in bench files.
    pub fn name(&self) -> &'static str {
        match self {
            ValveSpec::Servovalves(_) => "servovalves",
            ValveSpec::OnOff(_) => "on_off",
            ValveSpec::Proportional(_) => "proportional",
            ValveSpec::Ideal { .. } => "ideal",
        }
    }
}

/// Validated valves of a plant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Valves {
    /// Two servovalves.
    Servo(Servovalve),
    /// Two on/off valves.
    OnOff(OnOffValve),
    /// One 5/3 proportional valve.
    Proportional(ProportionalValve),
    /// Ideal flow sources.
    Ideal(IdealSource),
}

impl Valves {
    /// The name used in bench files (as [`ValveSpec::name`]).
    pub fn name(&self) -> &'static str {
        match self {
            Valves::Servo(_) => "servovalves",
            Valves::OnOff(_) => "on_off",
            Valves::Proportional(_) => "proportional",
            Valves::Ideal(_) => "ideal",
        }
    }

    /// The command kind these valves take.
    pub fn kind(&self) -> CommandKind {
        match self {
            Valves::Servo(_) => CommandKind::Servo,
            Valves::OnOff(_) => CommandKind::OnOff,
            Valves::Proportional(_) => CommandKind::Proportional,
            Valves::Ideal(_) => CommandKind::Flows,
        }
    }

    /// Dead time (s) between a command and the valve's response (the on/off valve's delay).
    pub fn dead_time_s(&self) -> f64 {
        match self {
            Valves::OnOff(v) => v.params().delay_s,
            _ => 0.0,
        }
    }

    /// The command that keeps the chambers closed: servo spools and the proportional valve
    /// centred, on/off valves closed, zero ideal flows.
    pub fn idle_command(&self) -> Command<f64> {
        use pneu_core::predictor::ValvePosition;
        match self {
            Valves::Servo(v) => {
                let u0 = v.model().params().neutral_voltage_v;
                Command::Servo { voltage_p_v: u0, voltage_n_v: u0 }
            }
            Valves::OnOff(_) => Command::OnOff { p: ValvePosition::Closed, n: ValvePosition::Closed },
            Valves::Proportional(v) => {
                Command::Proportional { voltage_v: v.valve().model().params().neutral_voltage_v }
            }
            Valves::Ideal(_) => Command::Flows { qm_p_kg_s: 0.0, qm_n_kg_s: 0.0 },
        }
    }

    /// The same valves on another supply pressure (Pa absolute), for a supply fault.
    pub fn with_supply(&self, pressure_pa: f64) -> Result<Self, ParamError> {
        Ok(match self {
            Valves::Servo(v) => Valves::Servo(v.with_supply(pressure_pa)?),
            Valves::OnOff(v) => Valves::OnOff(v.with_supply(pressure_pa)?),
            Valves::Proportional(v) => {
                Valves::Proportional(ProportionalValve::new(v.valve().with_supply(pressure_pa)?))
            }
            Valves::Ideal(v) => Valves::Ideal(*v),
        })
    }

    /// The largest steady flows (kg/s, both positive) each chamber's valve can pass at the
    /// chamber pressures `[pP, pN]` and gas temperature `t_k`: `[(fill P, exhaust P), (fill N,
    /// exhaust N)]`, with the spool at full travel or the valve fully open, leakage included.
    /// Ideal sources have no limit of their own (infinite).
    pub fn max_flows(&self, p_pa: [f64; 2], t_k: f64) -> [(f64, f64); 2] {
        let per = |i: usize| -> (f64, f64) {
            let p = p_pa[i];
            match self {
                Valves::Servo(v) => (v.flows(p, t_k, 1.0).net_kg_s, -v.flows(p, t_k, -1.0).net_kg_s),
                Valves::Proportional(v) => {
                    (v.valve().flows(p, t_k, 1.0).net_kg_s, -v.valve().flows(p, t_k, -1.0).net_kg_s)
                }
                // openings are fractions of the full area
                Valves::OnOff(v) => (v.flows(p, t_k, 1.0, 0.0).net_kg_s, -v.flows(p, t_k, 0.0, 1.0).net_kg_s),
                Valves::Ideal(_) => (f64::INFINITY, f64::INFINITY),
            }
        };
        [per(0), per(1)]
    }

    /// Flows into P and N at pressures `pp`, `pn` and temperatures `tp`, `tn` with the valve
    /// states `s` under the command `cmd`.
    #[inline]
    pub fn flows(
        &self,
        s: &[f64; 4],
        pp: f64,
        tp: f64,
        pn: f64,
        tn: f64,
        cmd: &Command<f64>,
    ) -> (ValveFlows, ValveFlows) {
        match self {
            Valves::Servo(v) => (v.flows(pp, tp, s[0]), v.flows(pn, tn, s[2])),
            Valves::OnOff(v) => (v.flows(pp, tp, s[0], s[1]), v.flows(pn, tn, s[2], s[3])),
            Valves::Proportional(v) => v.flows(pp, tp, pn, tn, s[0]),
            Valves::Ideal(v) => v.flows(s, cmd),
        }
    }

    /// Rates of the valve states under `cmd` into `ds` (zero for a command of another kind,
    /// which the bench refuses when it is built).
    #[inline]
    pub fn rates(&self, s: &[f64; 4], cmd: &Command<f64>, ds: &mut [f64; 4]) {
        *ds = [0.0; 4];
        match (self, cmd) {
            (Valves::Servo(sv), Command::Servo { voltage_p_v, voltage_n_v }) => {
                *ds = [
                    s[1],
                    sv.spool_acceleration(s[0], s[1], *voltage_p_v),
                    s[3],
                    sv.spool_acceleration(s[2], s[3], *voltage_n_v),
                ];
            }
            (Valves::OnOff(ov), Command::OnOff { p, n }) => {
                let (sa, ea) = ov.opening_rates(s[0], s[1], *p);
                let (sb, eb) = ov.opening_rates(s[2], s[3], *n);
                *ds = [sa, ea, sb, eb];
            }
            (Valves::Proportional(pv), Command::Proportional { voltage_v }) => {
                ds[0] = s[1];
                ds[1] = pv.valve().spool_acceleration(s[0], s[1], *voltage_v);
            }
            (Valves::Ideal(iv), _) => {
                let (a, b) = iv.rates((s[0], s[1]), cmd);
                ds[0] = a;
                ds[1] = b;
            }
            _ => debug_assert!(false, "command kind checked at bench build"),
        }
    }
}

/// A fixed dead time on the command stream: a ring of `n` past commands, sized once.
#[derive(Debug, Clone)]
pub struct CommandDelay {
    ring: Vec<Command<f64>>,
    next: usize,
}

impl CommandDelay {
    /// A delay of `dead_time_s` rounded to whole periods of `period_s`, filled with `idle`.
    pub fn new(dead_time_s: f64, period_s: f64, idle: Command<f64>) -> Self {
        let n = (dead_time_s / period_s).round().max(0.0) as usize;
        CommandDelay { ring: vec![idle; n], next: 0 }
    }

    /// The commands waiting, oldest (the next to reach the valves) first.
    pub fn pending(&self) -> impl Iterator<Item = &Command<f64>> {
        let (a, b) = self.ring.split_at(self.next.min(self.ring.len()));
        b.iter().chain(a)
    }

    /// Replaces the waiting commands, oldest first (as [`CommandDelay::pending`] lists them).
    pub fn set_pending(&mut self, cmds: impl IntoIterator<Item = Command<f64>>) {
        self.next = 0;
        for (slot, c) in self.ring.iter_mut().zip(cmds) {
            *slot = c;
        }
    }

    /// Pushes this period's command and returns the one that reaches the valves now.
    #[inline]
    pub fn push(&mut self, cmd: Command<f64>) -> Command<f64> {
        match self.ring.get_mut(self.next) {
            None => cmd,
            Some(slot) => {
                let out = std::mem::replace(slot, cmd);
                self.next = (self.next + 1) % self.ring.len();
                out
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn delay_returns_commands_n_periods_late() {
        let idle = Command::Proportional { voltage_v: 5.0 };
        let mut d = CommandDelay::new(5e-3, 1e-3, idle);
        let out: Vec<Command<f64>> = (0..8).map(|k| d.push(Command::Proportional { voltage_v: k as f64 })).collect();
        assert_eq!(out[4], idle);
        assert_eq!(out[5], Command::Proportional { voltage_v: 0.0 });
        assert_eq!(out[7], Command::Proportional { voltage_v: 2.0 });
        let mut none = CommandDelay::new(0.0, 1e-3, idle);
        assert_eq!(none.push(Command::Proportional { voltage_v: 1.0 }), Command::Proportional { voltage_v: 1.0 });
    }
}
