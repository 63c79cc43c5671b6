//! What a bench can achieve, before and without a long simulation: the design map of
//! \[Abry16\] Sec. VIII and XI.
//! - [`commission`]: the default tuning of a new bench from its own map, verified;
//! - [`limits`]: force capacity, reachable Kpneu, minimum Bcl, force rate and the largest
//!   force step (static, from the cylinder, supply and valves);
//! - [`linear`]: the sampled-data loop linearised about its rest point, its eigenvalues and
//!   stability margin per `(Kcl, Bcl)`;
//! - [`map`]: the design map over a `(Kcl, Bcl)` grid, linear and simulated boundaries that
//!   check each other, the static limits and the measured stiffness error;
//! - [`probe`]: the short nonlinear run both use to confirm a tuning;
//! - [`sizing`]: the catalogue cylinders and valves that meet a specification, ranked by
//!   margin, with the limit that binds;
//! - [`tune`]: the `Bcl` per `Kcl` for a specification, and the limit that binds where none
//!   meets it;
//! - [`spring`]: the \[Zheng16\] spring's reachable `(K, xe)` and the stiffness step of one
//!   valve pulse.

pub mod commission;
pub mod limits;
pub mod linear;
pub mod map;
pub mod probe;
pub mod sizing;
pub mod spring;
pub mod tune;
