//! The realistic plant with a tube ([`tube`](super::tube)) between each valve port and its
//! chamber. The valves see the pressure and temperature at their ports (node 0 of each line),
//! their flow fills the line, and the chambers receive what the lines' last links deliver.
//! The pressure sensors stay on the chambers, and the cylinder's dead volumes gain the lines'
//! last half segments. A bench without a tube (or with `length_m = 0`) builds the plain
//! [`Plant`] instead, so its results stay bit-identical.
//!
//! State: the plant's [`STATE_LEN`] numbers, then line P and line N, each
//! [`LINE_STATE_LEN`] long (node masses, node temperatures, link flows).

use pneu_core::ParamError;
use pneu_core::control::{Command, CommandKind};

use super::chamber::ChamberFlow;
use super::load::{LoadDrive, MotionSource};
use super::tube::{LINE_STATE_LEN, LineEnd, MAX_SEGMENTS, Tube};
use super::{Observation, Plant, STATE_LEN, STATE_NAMES, SimPlant, ix};

/// Length of the tubed plant's state.
pub const TUBED_STATE_LEN: usize = STATE_LEN + 2 * LINE_STATE_LEN;

/// Where line P (`0`) or line N (`1`) starts in the state.
pub const fn line_offset(side: usize) -> usize {
    STATE_LEN + side * LINE_STATE_LEN
}

macro_rules! line_names {
    ($side:literal) => {
        [
            concat!("tube_", $side, "_node0_mass_kg"),
            concat!("tube_", $side, "_node1_mass_kg"),
            concat!("tube_", $side, "_node2_mass_kg"),
            concat!("tube_", $side, "_node3_mass_kg"),
            concat!("tube_", $side, "_node4_mass_kg"),
            concat!("tube_", $side, "_node5_mass_kg"),
            concat!("tube_", $side, "_node6_mass_kg"),
            concat!("tube_", $side, "_node7_mass_kg"),
            concat!("tube_", $side, "_node0_temperature_k"),
            concat!("tube_", $side, "_node1_temperature_k"),
            concat!("tube_", $side, "_node2_temperature_k"),
            concat!("tube_", $side, "_node3_temperature_k"),
            concat!("tube_", $side, "_node4_temperature_k"),
            concat!("tube_", $side, "_node5_temperature_k"),
            concat!("tube_", $side, "_node6_temperature_k"),
            concat!("tube_", $side, "_node7_temperature_k"),
            concat!("tube_", $side, "_link0_flow_kg_s"),
            concat!("tube_", $side, "_link1_flow_kg_s"),
            concat!("tube_", $side, "_link2_flow_kg_s"),
            concat!("tube_", $side, "_link3_flow_kg_s"),
            concat!("tube_", $side, "_link4_flow_kg_s"),
            concat!("tube_", $side, "_link5_flow_kg_s"),
            concat!("tube_", $side, "_link6_flow_kg_s"),
            concat!("tube_", $side, "_link7_flow_kg_s"),
        ]
    };
}

const LINE_NAMES: [[&str; LINE_STATE_LEN]; 2] = [line_names!("p"), line_names!("n")];
const _: () = assert!(MAX_SEGMENTS == 8, "line_names! lists 8 segments");

const fn names() -> [&'static str; TUBED_STATE_LEN] {
    let mut out = [""; TUBED_STATE_LEN];
    let mut i = 0;
    while i < STATE_LEN {
        out[i] = STATE_NAMES[i];
        i += 1;
    }
    let mut k = 0;
    while k < 2 * LINE_STATE_LEN {
        out[STATE_LEN + k] = LINE_NAMES[k / LINE_STATE_LEN][k % LINE_STATE_LEN];
        k += 1;
    }
    out
}

/// Names of the tubed plant's state components.
pub static TUBED_STATE_NAMES: [&str; TUBED_STATE_LEN] = names();

/// The realistic plant with its tubes.
#[derive(Debug, Clone, Copy)]
pub struct TubedPlant {
    plant: Plant,
    tube: Tube,
}

impl TubedPlant {
    /// The plant (its dead volumes already holding the lines' last half segments) with a line
    /// of `tube` on each side.
    pub fn new(plant: Plant, tube: Tube) -> Self {
        TubedPlant { plant, tube }
    }

    /// The plant between the tubes.
    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    /// The tube of each side.
    pub fn tube(&self) -> &Tube {
        &self.tube
    }

    /// Line `side` (0 = P, 1 = N) of the state `x`.
    pub fn line(x: &[f64; TUBED_STATE_LEN], side: usize) -> [f64; LINE_STATE_LEN] {
        let o = line_offset(side);
        let mut l = [0.0; LINE_STATE_LEN];
        l.copy_from_slice(&x[o..o + LINE_STATE_LEN]);
        l
    }

    fn own(x: &[f64; TUBED_STATE_LEN]) -> [f64; STATE_LEN] {
        let mut s = [0.0; STATE_LEN];
        s.copy_from_slice(&x[..STATE_LEN]);
        s
    }

    /// Pressure and temperature at the valve ports `[(pP, TP), (pN, TN)]` (Pa, K).
    pub fn ports(&self, x: &[f64; TUBED_STATE_LEN]) -> [(f64, f64); 2] {
        [0, 1].map(|side| {
            let l = Self::line(x, side);
            (self.tube.port_pressure_pa(&l), l[MAX_SEGMENTS])
        })
    }

    /// Air held in the lines `[P, N]` (kg).
    pub fn line_masses_kg(&self, x: &[f64; TUBED_STATE_LEN]) -> [f64; 2] {
        [0, 1].map(|side| self.tube.mass_kg(&Self::line(x, side)))
    }
}

impl SimPlant<TUBED_STATE_LEN> for TubedPlant {
    fn state_names(&self) -> &'static [&'static str] {
        &TUBED_STATE_NAMES
    }

    fn command_kind(&self) -> CommandKind {
        self.plant.command_kind()
    }

    fn rest_state(
        &self,
        y_m: f64,
        pressures_pa: [f64; 2],
        motion: Option<&dyn MotionSource>,
    ) -> [f64; TUBED_STATE_LEN] {
        let own = self.plant.rest_state(y_m, pressures_pa, motion);
        let t = self.plant.params().gas.wall_temperature_k;
        let mut x = [0.0; TUBED_STATE_LEN];
        x[..STATE_LEN].copy_from_slice(&own);
        for side in 0..2 {
            let o = line_offset(side);
            x[o..o + LINE_STATE_LEN].copy_from_slice(&self.tube.rest(pressures_pa[side], t));
        }
        x
    }

    fn derivatives(
        &self,
        t_s: f64,
        x: &[f64; TUBED_STATE_LEN],
        cmd: &Command<f64>,
        load: LoadDrive<'_>,
        dx: &mut [f64; TUBED_STATE_LEN],
    ) {
        let own = Self::own(x);
        let [(pp, tp), (pn, tn)] = self.ports(x);
        let (fp, fn_) =
            self.plant.valves().flows(&Plant::valve_states(x), self.plant.supply_at(x), pp, tp, pn, tn, cmd);
        let (cp, cn) = self.plant.pressures(&own);
        let ts = self.plant.params().gas.supply_temperature_k;
        let ends = [
            (fp.net_kg_s, LineEnd { pressure_pa: cp, temperature_k: own[ix::T_P] }),
            (fn_.net_kg_s, LineEnd { pressure_pa: cn, temperature_k: own[ix::T_N] }),
        ];
        let mut feed = [ChamberFlow { mass_flow_kg_s: 0.0, inflow_temperature_k: ts }; 2];
        for (side, (q, end)) in ends.into_iter().enumerate() {
            let o = line_offset(side);
            let line = Self::line(x, side);
            let mut dl = [0.0; LINE_STATE_LEN];
            let valve = ChamberFlow { mass_flow_kg_s: q, inflow_temperature_k: ts };
            feed[side] = self.tube.rates(&line, valve, end, &mut dl);
            dx[o..o + LINE_STATE_LEN].copy_from_slice(&dl);
        }
        let mut d_own = [0.0; STATE_LEN];
        self.plant.rates_fed(t_s, &own, cmd, load, (fp, fn_), feed, &mut d_own);
        dx[..STATE_LEN].copy_from_slice(&d_own);
    }

    fn sense(&self, x: &[f64; TUBED_STATE_LEN]) -> [f64; 4] {
        self.plant.sense(&Self::own(x))
    }

    fn dead_time_s(&self) -> f64 {
        self.plant.dead_time_s()
    }

    fn idle_command(&self) -> Command<f64> {
        self.plant.idle_command()
    }

    fn observe(&self, x: &[f64; TUBED_STATE_LEN], cmd: &Command<f64>) -> Observation {
        // the valves' flows at their ports, into the lines
        let [(pp, tp), (pn, tn)] = self.ports(x);
        let flows = self.plant.valves().flows(&Plant::valve_states(x), self.plant.supply_at(x), pp, tp, pn, tn, cmd);
        self.plant.observation(&Self::own(x), flows)
    }

    fn faulted(&self, supply_pa: Option<f64>, leak_m2: Option<f64>) -> Result<Self, ParamError> {
        Ok(TubedPlant { plant: self.plant.faulted(supply_pa, leak_m2)?, tube: self.tube })
    }
}
