//! [`Controller`]: the one interface of every sampled-data controller, so that one loop (the
//! simulator's, a firmware's) runs any of them.
//!
//! Per sample a controller takes a [`Measurement`] and the [`References`] and returns a
//! [`Control`]: a [`Command`] of its [`CommandKind`] with fault flags. It writes its internal
//! terms (errors, flows, estimates) into a caller-owned slice named by
//! [`Controller::TERM_NAMES`], so logging costs no allocation. Its sample period lives in its
//! parameters.

use crate::Real;
use crate::control::signals::{CommandKind, Control, Measurement, References};
use crate::error::ParamError;

/// A sampled-data controller. `step` never panics and never allocates; on a non-finite or
/// implausible measurement or reference it returns its documented safe command with the
/// fault flags set, and it recovers by itself at the next valid sample.
///
/// ```
/// use pneu_core::control::{Backstepping, BacksteppingParams, Controller, Measurement, References, Reference};
/// let mut c = Backstepping::new(BacksteppingParams::<f64>::default())?;
/// let mut terms = [0.0; <Backstepping<f64> as Controller<f64>>::TERM_NAMES.len()];
/// let m = Measurement { position_m: 0.0, velocity_m_s: 0.0, pressure_p_pa: 4e5, pressure_n_pa: 4e5 };
/// let r = References { motion: Reference { stiffness_n_per_m: 3e5, ..Reference::default() }, spring: None };
/// let out = Controller::step(&mut c, &m, &r, &mut terms);
/// assert!(!out.fault.is_fault());
/// assert_eq!(<Backstepping<f64> as Controller<f64>>::TERM_NAMES[6], "z3_n");
/// # Ok::<(), pneu_core::ParamError>(())
/// ```
pub trait Controller<T: Real> {
    /// The kind of command the controller produces; a loop checks it against the plant's
    /// valves before it runs.
    const COMMAND: CommandKind;
    /// Names, with unit suffixes, of the terms [`Controller::step`] writes.
    const TERM_NAMES: &'static [&'static str];

    /// The sample period (s).
    fn sample_period_s(&self) -> T;

    /// One sample. Writes up to `TERM_NAMES.len()` terms into `terms` (fewer if it is
    /// shorter).
    fn step(&mut self, m: &Measurement<T>, r: &References<T>, terms: &mut [T]) -> Control<T>;

    /// Clears the internal state (integrators, filters, valve cycles).
    fn reset(&mut self);

    /// The closed-loop `(Kcl, Bcl)` (N/m, N·s/m) in force, for controllers tuned by them
    /// (\[Abry16\] (36)-(50)); `None` for the others.
    fn tuning(&self) -> Option<(T, T)> {
        None
    }

    /// Changes `(Kcl, Bcl)` between two samples; `bcl_n_s_per_m = None` selects the (43)
    /// minimum. Controllers without such a tuning refuse it.
    fn set_tuning(&mut self, kcl_n_per_m: T, bcl_n_s_per_m: Option<T>) -> Result<(), ParamError> {
        let _ = (kcl_n_per_m, bcl_n_s_per_m);
        Err(ParamError::Infeasible { field: "kcl_n_per_m", reason: "this controller has no (Kcl, Bcl) tuning" })
    }

    /// The internal state as numbers (integrators, filters, held previous samples), for
    /// linear analysis and checkpoints. Writes up to `out.len()` values and returns the
    /// length of the whole state; a previous sample not yet taken reads as 0. `None` for a
    /// controller that does not expose it: a switching controller has no linearisation.
    fn state(&self, out: &mut [T]) -> Option<usize> {
        let _ = out;
        None
    }

    /// Restores a state in the order of [`Controller::state`]; held previous samples count
    /// as taken. Missing values leave their part unchanged, extra ones are ignored.
    fn set_state(&mut self, s: &[T]) {
        let _ = s;
    }
}

/// Copies `values` into the front of `out` as far as both go and returns `values.len()`:
/// the body of [`Controller::state`].
#[inline]
pub(crate) fn write_state<T: Copy>(out: &mut [T], values: &[T]) -> Option<usize> {
    write_terms(out, values);
    Some(values.len())
}

/// Copies `values` into the front of `terms`, as far as both go (never panics).
#[inline]
pub(crate) fn write_terms<T: Copy>(terms: &mut [T], values: &[T]) {
    for (d, s) in terms.iter_mut().zip(values) {
        *d = *s;
    }
}

/// The [`Controller`] methods of a wrapper around the \[Abry16\] law (a field `law` of type
/// `Backstepping<T>`) whose valve inverse is stateless: reset, state and tuning are the law's.
macro_rules! forward_to_law {
    () => {
        fn reset(&mut self) {
            self.law.reset();
        }

        /// The law's state (the valve inverse is stateless).
        fn state(&self, out: &mut [T]) -> Option<usize> {
            Controller::state(&self.law, out)
        }

        fn set_state(&mut self, s: &[T]) {
            Controller::set_state(&mut self.law, s);
        }

        fn tuning(&self) -> Option<(T, T)> {
            Controller::tuning(&self.law)
        }

        fn set_tuning(&mut self, kcl_n_per_m: T, bcl_n_s_per_m: Option<T>) -> Result<(), ParamError> {
            Controller::set_tuning(&mut self.law, kcl_n_per_m, bcl_n_s_per_m)
        }
    };
}
pub(crate) use forward_to_law;
