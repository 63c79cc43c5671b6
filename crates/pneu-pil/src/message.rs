//! The messages, one per frame, in postcard (serde's compact binary format). The parameter
//! structs are pneu-core's own, in `f32`: what the host-only run builds is what the target
//! builds.

use pneu_core::control::{
    BacksteppingParams, Command, CommandKind, Control, Fault, Measurement, PredictiveParams, References,
};
use serde::{Deserialize, Serialize};

/// Host to target.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum ToTarget<'a> {
    /// Build the \[Abry16\] servo controller from `params` and a flow table of `np` pressures,
    /// `nu` voltages and `np*nu` flows (`f32` little-endian bytes, pressures first).
    InitServo {
        /// The law's parameters.
        params: BacksteppingParams<f32>,
        /// Pressures of the table.
        np: u16,
        /// Voltages of the table.
        nu: u16,
        /// The table's neutral voltage (V).
        neutral_v: f32,
        /// The table's floats as little-endian bytes.
        #[serde(borrow)]
        table: &'a [u8],
    },
    /// Build the \[Zheng16\] predictive controller.
    InitPredictive {
        /// Its parameters.
        params: PredictiveParams<f32>,
    },
    /// `(Kcl, Bcl)`; `None` for the (43) minimum.
    Tune {
        /// N/m.
        kcl_n_per_m: f32,
        /// N·s/m.
        bcl_n_s_per_m: Option<f32>,
    },
    /// One sample: the measurement, the motion reference and the spring command.
    Step {
        /// `[y, v, pP, pN]` (m, m/s, Pa, Pa).
        measurement: [f32; 4],
        /// `[yd, vd, ad, jd, Kd, dKd/dt]`.
        reference: [f32; 6],
        /// `[K, xe]`, when a spring is commanded.
        spring: Option<[f32; 2]>,
    },
    /// Clear the controller's state.
    Reset,
    /// The run is over: the target exits.
    End,
}

/// Target to host.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum FromTarget {
    /// The answer to an init, a tuning or a reset: 0 done, 1 invalid parameter, 2 no
    /// controller yet.
    Ready {
        /// The status.
        status: u8,
    },
    /// The answer to a step: the command's values (`Command::values`), the fault bits and the
    /// instructions the step took on the target.
    Command {
        /// The command as numbers.
        values: [f32; 2],
        /// Fault flags.
        fault: u8,
        /// Instructions of the step (SysTick under `-icount`).
        instructions: u32,
    },
}

/// The wire form of one sample: what both the target and the host-only run see, in `f32`.
pub fn wire_sample(m: &Measurement<f64>, r: &References<f64>) -> ([f32; 4], [f32; 6], Option<[f32; 2]>) {
    let o = &r.motion;
    (
        [m.position_m as f32, m.velocity_m_s as f32, m.pressure_p_pa as f32, m.pressure_n_pa as f32],
        [
            o.position_m as f32,
            o.velocity_m_s as f32,
            o.acceleration_m_s2 as f32,
            o.jerk_m_s3 as f32,
            o.stiffness_n_per_m as f32,
            o.stiffness_rate_n_per_m_s as f32,
        ],
        r.spring.map(|s| [s.stiffness_n_per_m as f32, s.equilibrium_m as f32]),
    )
}

/// The sample back from its wire form, in `f32`, as a controller takes it.
pub fn unwire_sample(m: [f32; 4], r: [f32; 6], spring: Option<[f32; 2]>) -> (Measurement<f32>, References<f32>) {
    use pneu_core::control::{Reference, SpringCommand};
    (
        Measurement::from_array(m),
        References {
            motion: Reference::from_array(r),
            spring: spring.map(|s| SpringCommand { stiffness_n_per_m: s[0], equilibrium_m: s[1] }),
        },
    )
}

/// A command as the wire carries it: `values` of `Command::values`, the fault bits.
pub fn wire_command(c: &Control<f32>) -> ([f32; 2], u8) {
    (c.command.values(), c.fault.bits())
}

/// The command back in `f64` for the plant; an undecodable one (not finite, not a valve
/// code) is `None`.
pub fn unwire_command(kind: CommandKind, values: [f32; 2], fault: u8) -> Option<Control<f64>> {
    let command: Command<f64> = kind.from_values([f64::from(values[0]), f64::from(values[1])])?;
    Some(Control { command, fault: Fault::from_bits(fault) })
}
