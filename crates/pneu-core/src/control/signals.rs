//! The vocabulary every controller shares: what it measures ([`Measurement`]), what it is
//! asked for ([`Reference`], [`SpringCommand`], together [`References`]) and what it commands
//! ([`Command`]). SI units, pressures absolute.
//!
//! Chambers are named P and N throughout: P is the chamber whose volume grows with `y` (the
//! rodless chamber `a` of a single-rod cylinder in \[Zheng16\]), N the other (`b`).

use crate::Real;
use crate::control::fault::Fault;
use crate::predictor::ValvePosition;

/// One sample of the measured state (SI, pressures absolute).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Measurement<T> {
    /// Piston position `y` (m, 0 at mid-stroke).
    pub position_m: T,
    /// Piston velocity `v` (m/s).
    pub velocity_m_s: T,
    /// Chamber P (a) pressure `pP` (Pa absolute).
    pub pressure_p_pa: T,
    /// Chamber N (b) pressure `pN` (Pa absolute).
    pub pressure_n_pa: T,
}

impl<T: Copy> Measurement<T> {
    /// From `[y (m), v (m/s), pP (Pa), pN (Pa)]`, the order of the fields (logs, wire
    /// messages, fuzz inputs).
    #[inline]
    pub const fn from_array(m: [T; 4]) -> Self {
        Measurement { position_m: m[0], velocity_m_s: m[1], pressure_p_pa: m[2], pressure_n_pa: m[3] }
    }
}

/// One sample of the position and pneumatic-stiffness references (\[Abry16\] Sec. V-VI).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Reference<T> {
    /// Desired position `yd` (m).
    pub position_m: T,
    /// `vd = dyd/dt` (m/s).
    pub velocity_m_s: T,
    /// `ad = d²yd/dt²` (m/s²).
    pub acceleration_m_s2: T,
    /// `jd = d³yd/dt³` (m/s³).
    pub jerk_m_s3: T,
    /// Desired pneumatic stiffness `Kd` (N/m), > 0, eq. (31) of \[Abry16\].
    pub stiffness_n_per_m: T,
    /// `dKd/dt` (N/(m·s)).
    pub stiffness_rate_n_per_m_s: T,
}

impl<T: Copy> Reference<T> {
    /// From `[yd (m), vd (m/s), ad (m/s²), jd (m/s³), Kd (N/m), dKd/dt (N/(m·s))]`, the order
    /// of the fields.
    #[inline]
    pub const fn from_array(r: [T; 6]) -> Self {
        Reference {
            position_m: r[0],
            velocity_m_s: r[1],
            acceleration_m_s2: r[2],
            jerk_m_s3: r[3],
            stiffness_n_per_m: r[4],
            stiffness_rate_n_per_m_s: r[5],
        }
    }
}

/// A spring command of \[Zheng16\]: the desired stiffness and equilibrium.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SpringCommand<T> {
    /// Desired stiffness `K` (N/m).
    pub stiffness_n_per_m: T,
    /// Desired equilibrium `xe` (m from mid-stroke).
    pub equilibrium_m: T,
}

/// Everything a controller may be asked for in one sample. Each controller reads what its law
/// uses: position controllers the motion [`Reference`], spring controllers the
/// [`SpringCommand`] (none before the first command: they keep their valves shut).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct References<T> {
    /// Position and stiffness references.
    pub motion: Reference<T>,
    /// The spring command in force, if any.
    pub spring: Option<SpringCommand<T>>,
}

/// What a controller sends to its actuators in one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Command<T> {
    /// One servovalve per chamber: control voltages (V).
    Servo {
        /// Chamber-P valve voltage (V).
        voltage_p_v: T,
        /// Chamber-N valve voltage (V).
        voltage_n_v: T,
    },
    /// One three-position on/off valve per chamber.
    OnOff {
        /// Chamber-P (a) valve.
        p: ValvePosition,
        /// Chamber-N (b) valve.
        n: ValvePosition,
    },
    /// One 5/3 proportional valve driving both chambers in opposition: its voltage (V).
    Proportional {
        /// Voltage (V).
        voltage_v: T,
    },
    /// Ideal mass flow sources (kg/s, positive into the chamber).
    Flows {
        /// Into P (kg/s).
        qm_p_kg_s: T,
        /// Into N (kg/s).
        qm_n_kg_s: T,
    },
}

impl<T: Real> Command<T> {
    /// Which kind of actuation this is.
    #[inline]
    pub fn kind(&self) -> CommandKind {
        match self {
            Command::Servo { .. } => CommandKind::Servo,
            Command::OnOff { .. } => CommandKind::OnOff,
            Command::Proportional { .. } => CommandKind::Proportional,
            Command::Flows { .. } => CommandKind::Flows,
        }
    }

    /// The command as numbers in the order of [`CommandKind::column_names`] (valve positions
    /// as their codes -1/0/+1).
    #[inline]
    pub fn values(&self) -> [T; 2] {
        match *self {
            Command::Servo { voltage_p_v, voltage_n_v } => [voltage_p_v, voltage_n_v],
            Command::OnOff { p, n } => [T::from_f64(f64::from(p.code())), T::from_f64(f64::from(n.code()))],
            Command::Proportional { voltage_v } => [voltage_v, T::ZERO],
            Command::Flows { qm_p_kg_s, qm_n_kg_s } => [qm_p_kg_s, qm_n_kg_s],
        }
    }
}

/// The kinds of [`Command`]: what a plant's valves accept and a controller produces.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum CommandKind {
    /// Two servovalve voltages.
    Servo,
    /// Two on/off valve positions.
    OnOff,
    /// One proportional valve voltage.
    Proportional,
    /// Two ideal mass flows.
    Flows,
}

impl CommandKind {
    /// A short name (`servo`, `on_off`, `proportional`, `flows`) for messages and logs.
    pub const fn name(self) -> &'static str {
        match self {
            CommandKind::Servo => "servo",
            CommandKind::OnOff => "on_off",
            CommandKind::Proportional => "proportional",
            CommandKind::Flows => "flows",
        }
    }

    /// Every kind, in declaration order.
    pub const ALL: [CommandKind; 4] =
        [CommandKind::Servo, CommandKind::OnOff, CommandKind::Proportional, CommandKind::Flows];

    /// The kind whose [`CommandKind::name`] is `name`.
    pub fn named(name: &str) -> Option<CommandKind> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }

    /// Names, with units, of [`Command::values`]; the proportional command has one value.
    pub const fn column_names(self) -> &'static [&'static str] {
        match self {
            CommandKind::Servo => &["voltage_p_v", "voltage_n_v"],
            CommandKind::OnOff => &["valve_p", "valve_n"],
            CommandKind::Proportional => &["voltage_v"],
            CommandKind::Flows => &["command_qm_p_kg_s", "command_qm_n_kg_s"],
        }
    }

    /// The command of this kind with `values` in the order of [`Command::values`]: the
    /// inverse of `values` for the continuous kinds. `None` for on/off valves, whose
    /// positions are discrete.
    pub fn continuous<T: Real>(self, values: [T; 2]) -> Option<Command<T>> {
        let [a, b] = values;
        match self {
            CommandKind::Servo => Some(Command::Servo { voltage_p_v: a, voltage_n_v: b }),
            CommandKind::OnOff => None,
            CommandKind::Proportional => Some(Command::Proportional { voltage_v: a }),
            CommandKind::Flows => Some(Command::Flows { qm_p_kg_s: a, qm_n_kg_s: b }),
        }
    }

    /// The command of this kind with `values` in the order of [`Command::values`], on/off
    /// positions as their codes -1/0/+1: the inverse of `values` for every kind (a recorded
    /// or planned command). `None` for a value that is not finite or not a valve code.
    pub fn from_values<T: Real>(self, values: [T; 2]) -> Option<Command<T>> {
        let [a, b] = values;
        let n = self.column_names().len();
        if !a.is_finite() || (n == 2 && !b.is_finite()) {
            return None;
        }
        match self {
            CommandKind::OnOff => Some(Command::OnOff {
                p: crate::predictor::ValvePosition::from_code(a.to_f64())?,
                n: crate::predictor::ValvePosition::from_code(b.to_f64())?,
            }),
            k => k.continuous(values),
        }
    }
}

/// A controller's command for one sample, with its fault flags. When `fault` is set the
/// command is the controller's documented safe command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Control<T> {
    /// The command.
    pub command: Command<T>,
    /// Fault flags of this sample.
    pub fault: Fault,
}

/// The plausibility bounds of a measurement: the stroke, the pressure range and a velocity
/// limit. A sample outside them is a fault, and the controller returns its safe command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeasurementBounds<T> {
    /// Half stroke `ymax` (m): `|y| >= ymax` is out of range.
    pub half_stroke_m: T,
    /// Smallest plausible pressure (Pa absolute), typically a hundredth of the exhaust
    /// (atmospheric) pressure, 1 kPa: `p < min` is out of range. A chamber expanding against a
    /// closed valve can fall below the atmosphere, but not to a near vacuum; a pressure given in
    /// bar, MPa, kPa or psi where Pa is asked (3 for 3e5) falls far below it.
    pub min_pressure_pa: T,
    /// Largest plausible pressure (Pa absolute), typically twice the supply: `p > max` is out
    /// of range.
    pub max_pressure_pa: T,
    /// Largest plausible velocity magnitude (m/s).
    pub max_velocity_m_s: T,
}

impl<T: Real> MeasurementBounds<T> {
    /// The bounds every controller of pneu uses: `|y| < ymax` (m), pressures from a hundredth of
    /// `exhaust_pa` to twice `supply_pa` (Pa absolute), `|v| <= max_velocity_m_s` (m/s).
    #[inline]
    pub fn of(half_stroke_m: T, supply_pa: T, exhaust_pa: T, max_velocity_m_s: T) -> Self {
        MeasurementBounds {
            half_stroke_m,
            min_pressure_pa: exhaust_pa * T::from_f64(0.01),
            max_pressure_pa: T::TWO * supply_pa,
            max_velocity_m_s,
        }
    }

    /// The faults of measurement `m`: non-finite values, pressures outside `[min, max]` (and
    /// never `<= 0`), a position at or beyond the stroke, a velocity above its bound.
    ///
    /// ```
    /// use pneu_core::control::{Fault, Measurement, MeasurementBounds};
    /// let b = MeasurementBounds::of(0.025, 7e5, 1e5, 5.0);
    /// let m = Measurement { position_m: 0.03, velocity_m_s: 0.0, pressure_p_pa: 4e5, pressure_n_pa: f64::NAN };
    /// let f = b.check(&m);
    /// assert!(f.contains(Fault::POSITION_OUT_OF_RANGE) && f.contains(Fault::NON_FINITE_MEASUREMENT));
    /// // 4 bar given as 4: below the 1 kPa floor
    /// let bar = Measurement { position_m: 0.0, velocity_m_s: 0.0, pressure_p_pa: 4.0, pressure_n_pa: 4e5 };
    /// assert_eq!(b.check(&bar), Fault::PRESSURE_OUT_OF_RANGE);
    /// ```
    pub fn check(&self, m: &Measurement<T>) -> Fault {
        let mut f = Fault::NONE;
        let vals = [m.position_m, m.velocity_m_s, m.pressure_p_pa, m.pressure_n_pa];
        if !vals.iter().all(|x| x.is_finite()) {
            f |= Fault::NON_FINITE_MEASUREMENT;
        }
        let bad_p = |x: T| x.is_finite() && !(x > T::ZERO && x >= self.min_pressure_pa && x <= self.max_pressure_pa);
        if bad_p(m.pressure_p_pa) || bad_p(m.pressure_n_pa) {
            f |= Fault::PRESSURE_OUT_OF_RANGE;
        }
        if m.position_m.is_finite() && m.position_m.abs() >= self.half_stroke_m {
            f |= Fault::POSITION_OUT_OF_RANGE;
        }
        if m.velocity_m_s.is_finite() && m.velocity_m_s.abs() > self.max_velocity_m_s {
            f |= Fault::VELOCITY_OUT_OF_RANGE;
        }
        f
    }
}
