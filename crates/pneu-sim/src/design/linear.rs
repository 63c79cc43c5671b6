//! The sampled-data loop of a bench, linearised about its rest point: its discrete
//! closed-loop eigenvalues and stability margin for any `(Kcl, Bcl)`.
//!
//! The state of the loop at a controller sample `k` is everything the next sample depends on:
//!
//! ```text
//! s[k] = [ plant state x (chambers, valve spools or lags, motor, ...),
//!          sensor chain state (velocity filter, one-sample delay),
//!          controller state (integrator z3i, observer, filters),
//!          commands waiting in the valves' dead-time line ]
//! ```
//!
//! One sample maps `s[k]` to `s[k+1] = F(s[k])` exactly as the run loop does (sense, step the
//! controller, delay, integrate the plant over the period with RK4), with the references held
//! at a rest point `y0` (the natural-stiffness Kpneu reference, no external force). The
//! linearisation is the Jacobian `J = dF/ds` at the fixed point `s* = F(s*)`, by central
//! differences (D1). The loop is locally stable iff the spectral radius `ρ(J) < 1` (D2); each
//! eigenvalue `z` has the continuous-time equivalent `λ = ln(z)/Ts`, a frequency `|Im λ|/2π`
//! and a damping ratio `-Re λ/|λ|` (D3).
//!
//! Choices, each of which a user can see in [`Linearisation`]:
//! - **States that never act are dropped** (D4): a state whose column of `J` is the unit
//!   vector neither changes by itself nor affects anything (air-use integrals, unused valve
//!   slots, a delay buffer that is off). Its eigenvalue 1 is split off exactly, since `J` is
//!   block-triangular in it.
//! - **Dry friction is bracketed** (D5). The plant's Coulomb and static friction, and the
//!   law's compensation of it (44), are relays: a relay's describing-function gain
//!   `4Fc/(πA)` falls with the velocity amplitude `A`, from the small-signal slope at rest
//!   (`Fs/v_eps` = 1.2e5 N·s/m on the \[Abry16\] bench, five times the minimal `Bcl` at
//!   5e5 N/m) for `A` below the smoothing velocity, to 0 for large `A`. The loop is therefore
//!   linearised twice: [`DryFriction::Removed`] (plant and law without dry friction; the
//!   law's ramp alone would be negative damping that real seals cancel) and
//!   [`DryFriction::SmallSignal`] (both as they are). An oscillation that starts small sees
//!   the second, one that has grown sees the first; the nonlinear loop's boundary lies
//!   between the two. Viscous friction stays in both.
//! - **Spool overlap is left out** (D6): a servovalve's overlap is a dead band, set to 0 (the
//!   characterised flow table follows it). The table inverse steps over the band for any
//!   flow above the leakage, and a dead band's describing-function gain tends to 1 for
//!   amplitudes large against it; at rest inside the band the small-signal valve gain would
//!   be the leakage's alone, and the loop would look open.
//! - **Sensors are noiseless and unquantised**; their velocity filter and delay stay.
//! - The fixed point is found by running the loop for `settle_s` at the bench's own tuning,
//!   then by Newton's method on `F(s) - s` (least squares, so a marginal mode cannot make it
//!   singular) at each tuning.

use nalgebra::{DMatrix, DVector};
use pneu_core::control::{Command, CommandKind, Controller, Reference, References};

use crate::bench::controller::ControllerVisitor;
use crate::bench::{Bench, BuiltPlant};
use crate::error::SimError;
use crate::plant::SimPlant;
use crate::plant::load::LoadDrive;
use crate::plant::sampled::SampledPlant;
use crate::plant::sensors::{SensorParams, Sensors};

/// Where and how to linearise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearOptions {
    /// The rest position `y0` (m) held by the reference.
    pub position_m: f64,
    /// Time (s) the loop runs at the bench's tuning before Newton's method refines the rest
    /// point.
    pub settle_s: f64,
    /// How the dry friction enters (D5).
    pub dry_friction: DryFriction,
    /// Also return the loop broken at the valve command ([`OpenLoop`]).
    pub open_loop: bool,
}

impl Default for LinearOptions {
    fn default() -> Self {
        LinearOptions { position_m: 0.0, settle_s: 1.0, dry_friction: DryFriction::Removed, open_loop: false }
    }
}

/// The loop broken at the valve command (D7), about the same rest point: with `w` the
/// command perturbation the valves receive and `u` the controller's command perturbation,
///
/// ```text
/// x[k+1] = A x[k] + B w[k],   u[k] = C x[k]
/// ```
///
/// over the acting states. Closing it, `w = u`, gives the loop's `J = A + B C`. `B` is
/// `dF/dw`, `C` is `du/ds` (the command at sample `k` depends on the state at `k` only, so
/// there is no direct term), both by central differences like `J`, and `A = J - B C`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct OpenLoop {
    /// `A`, row by row.
    pub a: Vec<Vec<f64>>,
    /// `B`, row by row (one column per command value).
    pub b: Vec<Vec<f64>>,
    /// `C`, row by row (one row per command value).
    pub c: Vec<Vec<f64>>,
    /// The command values (inputs `w` and outputs `u`), with their units.
    pub commands: Vec<String>,
    /// The command at the rest point (the operating point of `w` and `u`).
    pub command_at_rest: Vec<f64>,
    /// The sample period (s).
    pub sample_period_s: f64,
}

/// The two readings of dry friction that bracket its describing-function gain (D5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DryFriction {
    /// Gain 0: oscillations large against the smoothing velocities (a lower bound on the
    /// stable Kcl range's end).
    Removed,
    /// The small-signal slope at rest: oscillations smaller than the smoothing velocity,
    /// where the seals act as a stiff damper (an upper bound).
    SmallSignal,
}

/// One eigenvalue of the linearised loop and its continuous-time reading (D3).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Mode {
    /// Real part of the discrete eigenvalue `z`.
    pub re: f64,
    /// Imaginary part of `z`.
    pub im: f64,
    /// `|z|`: the mode's growth per sample (stable below 1).
    pub magnitude: f64,
    /// `|Im ln(z)|/(2π Ts)` (Hz).
    pub frequency_hz: f64,
    /// `-Re λ/|λ|` with `λ = ln(z)/Ts`; negative for a growing mode.
    pub damping_ratio: f64,
}

/// The linearised loop at one tuning.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Linearisation {
    /// `Kcl` (N/m) of this linearisation; NaN for a controller without that tuning.
    pub kcl_n_per_m: f64,
    /// `Bcl` (N·s/m).
    pub bcl_n_s_per_m: f64,
    /// The spectral radius `ρ(J)` (D2): the loop is locally stable iff it is below 1.
    pub spectral_radius: f64,
    /// The modes, the largest `|z|` first.
    pub modes: Vec<Mode>,
    /// Names of the states kept (D4), in the order of the Jacobian.
    pub states: Vec<String>,
    /// `|F(s*) - s*|`, scaled by each state's magnitude: how exactly the rest point was found.
    pub fixed_point_residual: f64,
    /// The loop broken at the valve command, when [`LinearOptions::open_loop`] asks for it.
    pub open_loop: Option<OpenLoop>,
}

impl Linearisation {
    /// Locally stable: `ρ(J) < 1`.
    pub fn stable(&self) -> bool {
        self.spectral_radius < 1.0
    }
}

/// Linearises `bench`'s loop at each tuning `(Kcl, Bcl or None for the (43) minimum)`.
/// The rest point is found once at the bench's tuning and refined for each.
pub fn linearise(
    bench: &Bench,
    tunings: &[(f64, Option<f64>)],
    opt: &LinearOptions,
) -> Result<Vec<Linearisation>, SimError> {
    let mut b = bench.clone();
    if opt.dry_friction == DryFriction::Removed {
        b.friction = b.friction.viscous_only();
        b.controller.unit_mut().without_dry_friction();
    }
    b.valves.unit_mut().linearisable();
    b.sensors = SensorParams { position_resolution_m: 0.0, position_noise_m: 0.0, pressure_noise_pa: 0.0, ..b.sensors };
    let inst = b.instantiate()?;
    let kd0 = b.default_stiffness_at(&inst.geometry, opt.position_m, 0.0).0;
    let env = Env { bench: &b, tunings, opt, kd0, p0: inst.initial_pressure_pa };
    match inst.plant {
        BuiltPlant::Realistic(plant) => {
            inst.controller.accept(Visit::<_, { crate::plant::STATE_LEN }> { plant, env: &env })
        }
        BuiltPlant::Model(plant) => {
            inst.controller.accept(Visit::<_, { crate::plant::model_plant::MODEL_STATE_LEN }> { plant, env: &env })
        }
        BuiltPlant::Tubed(plant) => {
            inst.controller.accept(Visit::<_, { crate::plant::tubed::TUBED_STATE_LEN }> { plant, env: &env })
        }
    }
}

struct Env<'a> {
    bench: &'a Bench,
    tunings: &'a [(f64, Option<f64>)],
    opt: &'a LinearOptions,
    kd0: f64,
    p0: [f64; 2],
}

struct Visit<'a, P, const N: usize> {
    plant: P,
    env: &'a Env<'a>,
}

impl<P: SimPlant<N>, const N: usize> ControllerVisitor for Visit<'_, P, N> {
    type Output = Result<Vec<Linearisation>, SimError>;
    fn visit<C: Controller<f64> + Clone>(self, c: C) -> Self::Output {
        let e = self.env;
        let mut lp = LoopMap::new(self.plant, c, e)?;
        // settle at the bench's own tuning
        let ts = lp.ctl.sample_period_s();
        for _ in 0..((e.opt.settle_s / ts).round() as usize) {
            lp.sample();
        }
        let settled = lp.pack();
        let mut out = Vec::with_capacity(e.tunings.len());
        for &(kcl, bcl) in e.tunings {
            lp.unpack(&settled);
            lp.ctl.set_tuning(kcl, bcl).map_err(crate::error::within("tuning"))?;
            out.push(lp.linearisation()?);
        }
        Ok(out)
    }
}

/// The sampled-data loop as a map on a flat state vector.
#[derive(Clone)]
struct LoopMap<P, C, const N: usize> {
    plant: P,
    ctl: C,
    sp: SampledPlant<N>,
    refs: References<f64>,
    kind: CommandKind,
    ts: f64,
    ctl_len: usize,
    delay_len: usize,
    open: bool,
}

impl<P: SimPlant<N>, C: Controller<f64> + Clone, const N: usize> LoopMap<P, C, N> {
    fn new(plant: P, ctl: C, e: &Env<'_>) -> Result<Self, SimError> {
        let kind = C::COMMAND;
        if kind.continuous([0.0, 0.0]).is_none() || ctl.state(&mut []).is_none() {
            return Err(SimError::Mismatch(format!(
                "controller {} has no linearisation: it switches valves or does not expose its state",
                e.bench.controller.name()
            )));
        }
        let ts = ctl.sample_period_s();
        let n_sub = ((ts / e.bench.plant_step_for(ts)?).round() as usize).max(1);
        let ctl_len = ctl.state(&mut []).unwrap_or(0);
        let y0 = e.opt.position_m;
        let refs = References {
            motion: Reference { position_m: y0, stiffness_n_per_m: e.kd0, ..Reference::default() },
            spring: None,
        };
        let x = plant.rest_state(y0, e.p0, None);
        let sp = SampledPlant::new(&plant, x, e.bench.sensors, ts, n_sub)?;
        let delay_len = sp.delay.pending().count();
        Ok(LoopMap { sp, refs, kind, ts, ctl_len, delay_len, plant, ctl, open: e.opt.open_loop })
    }

    /// Names of the flat state's components, in [`LoopMap::pack`]'s order (for messages
    /// and the result; built once, not on every evaluation of the map).
    fn names(&self) -> Vec<String> {
        let mut names: Vec<String> = self.plant.state_names().iter().map(|s| format!("plant.{s}")).collect();
        let sensors = [
            "previous_position_m",
            "filtered_velocity_m_s",
            "delayed_position_m",
            "delayed_velocity_m_s",
            "delayed_pressure_p_pa",
            "delayed_pressure_n_pa",
        ];
        names.extend(sensors.iter().map(|s| format!("sensors.{s}")));
        names.extend((0..self.ctl_len).map(|i| format!("controller.state_{i}")));
        for k in 0..self.delay_len {
            for c in self.kind.column_names().iter().chain(["unused"].iter()).take(2) {
                names.push(format!("dead_time.{k}.{c}"));
            }
        }
        names
    }

    fn len(&self) -> usize {
        N + Sensors::STATE_LEN + self.ctl_len + 2 * self.delay_len
    }

    fn pack(&self) -> Vec<f64> {
        let mut s = Vec::with_capacity(self.len());
        s.extend_from_slice(&self.sp.x);
        s.extend_from_slice(&self.sp.sensors.state());
        let at = s.len();
        s.resize(at + self.ctl_len, 0.0);
        self.ctl.state(&mut s[at..]);
        for c in self.sp.delay.pending() {
            s.extend_from_slice(&c.values());
        }
        s
    }

    fn unpack(&mut self, s: &[f64]) {
        self.sp.x.copy_from_slice(&s[..N]);
        let mut sens = [0.0; Sensors::STATE_LEN];
        sens.copy_from_slice(&s[N..N + Sensors::STATE_LEN]);
        self.sp.sensors.set_state(&sens);
        let at = N + Sensors::STATE_LEN;
        self.ctl.set_state(&s[at..at + self.ctl_len]);
        let kind = self.kind;
        let cmds = s[at + self.ctl_len..].chunks_exact(2).filter_map(|c| kind.continuous([c[0], c[1]]));
        self.sp.delay.set_pending(cmds.collect::<Vec<Command<f64>>>());
    }

    /// One controller sample, as the run loop does it.
    fn sample(&mut self) {
        self.sample_with([0.0, 0.0]);
    }

    /// One sample with `w` added to the controller's command (the loop broken there, D7).
    fn sample_with(&mut self, w: [f64; 2]) {
        let m = self.sp.measure(&self.plant);
        let mut terms = [0.0; 0];
        let out = self.ctl.step(&m, &self.refs, &mut terms);
        let v = out.command.values();
        let cmd = self.kind.continuous([v[0] + w[0], v[1] + w[1]]).unwrap_or(out.command);
        // a state that goes non-finite stays in the map's output, where the fixed-point search
        // and the Jacobian report it (`linearisation`)
        let _ = self.sp.advance(&self.plant, 0.0, cmd, LoadDrive::Force(0.0));
    }

    /// The controller's command at state `s` (what it would send at this sample).
    fn command_at(&self, s: &[f64]) -> [f64; 2] {
        let mut c = self.clone();
        c.unpack(s);
        let m = c.sp.measure(&c.plant);
        let mut terms = [0.0; 0];
        c.ctl.step(&m, &c.refs, &mut terms).command.values()
    }

    /// The loop broken at the command about `s` over the states `keep`, with `jr` its `J` (D7).
    fn open_loop(&self, s: &[f64], keep: &[usize], jr: &DMatrix<f64>) -> OpenLoop {
        let n_cmd = self.kind.column_names().len();
        let m = keep.len();
        let u0 = self.command_at(s);
        let mut b = DMatrix::zeros(m, n_cmd);
        for i in 0..n_cmd {
            let d = 1e-4 * u0[i].abs().max(1e-3);
            let mut w = [0.0; 2];
            w[i] = d;
            let mut c = self.clone();
            c.unpack(s);
            c.sample_with(w);
            let up = c.pack();
            w[i] = -d;
            let mut c = self.clone();
            c.unpack(s);
            c.sample_with(w);
            let dn = c.pack();
            for (r, &k) in keep.iter().enumerate() {
                b[(r, i)] = (up[k] - dn[k]) / (2.0 * d);
            }
        }
        let mut cm = DMatrix::zeros(n_cmd, m);
        let mut sp = s.to_vec();
        for (q, &k) in keep.iter().enumerate() {
            let d = 1e-6 * s[k].abs() + 1e-9;
            sp[k] = s[k] + d;
            let up = self.command_at(&sp);
            sp[k] = s[k] - d;
            let dn = self.command_at(&sp);
            sp[k] = s[k];
            for i in 0..n_cmd {
                cm[(i, q)] = (up[i] - dn[i]) / (2.0 * d);
            }
        }
        let a = jr - &b * &cm;
        let rows = |x: &DMatrix<f64>| (0..x.nrows()).map(|r| x.row(r).iter().copied().collect()).collect();
        OpenLoop {
            a: rows(&a),
            b: rows(&b),
            c: rows(&cm),
            commands: self.kind.column_names().iter().map(|s| s.to_string()).collect(),
            command_at_rest: u0[..n_cmd].to_vec(),
            sample_period_s: self.ts,
        }
    }

    fn map(&self, s: &[f64]) -> Vec<f64> {
        let mut c = self.clone();
        c.unpack(s);
        c.sample();
        c.pack()
    }

    /// `J = dF/ds` by central differences (D1), with steps relative to each state.
    fn jacobian(&self, s: &[f64]) -> DMatrix<f64> {
        let n = s.len();
        let mut j = DMatrix::zeros(n, n);
        let mut sp = s.to_vec();
        for i in 0..n {
            let d = 1e-6 * s[i].abs() + 1e-9;
            sp[i] = s[i] + d;
            let up = self.map(&sp);
            sp[i] = s[i] - d;
            let dn = self.map(&sp);
            sp[i] = s[i];
            for r in 0..n {
                j[(r, i)] = (up[r] - dn[r]) / (2.0 * d);
            }
        }
        j
    }

    /// The states that act (D4): those whose column of `j` is not the unit vector.
    fn acting(j: &DMatrix<f64>, scale: &[f64]) -> Vec<usize> {
        let n = j.ncols();
        (0..n)
            .filter(|&i| {
                let col = j.column(i);
                let off = (0..n).filter(|&r| r != i).map(|r| (col[r] * scale[i] / scale[r]).abs()).fold(0.0, f64::max);
                !(off < 1e-9 && (col[i] - 1.0).abs() < 1e-6)
            })
            .collect()
    }

    fn linearisation(&mut self) -> Result<Linearisation, SimError> {
        let mut s = self.pack();
        let scale: Vec<f64> = s.iter().map(|v| v.abs().max(1e-6)).collect();
        let mut j = self.jacobian(&s);
        let keep = Self::acting(&j, &scale);
        // the residual over the acting states only: the others (air-use integrals) grow forever
        let residual = |f: &[f64], s: &[f64]| -> f64 {
            keep.iter().map(|&i| ((f[i] - s[i]) / scale[i]).powi(2)).sum::<f64>().sqrt()
        };
        let m = keep.len();
        let mut best = (residual(&self.map(&s), &s), s.clone(), j.clone());
        for _ in 0..8 {
            let f = self.map(&s);
            let r = residual(&f, &s);
            if !r.is_finite() || r > 10.0 * best.0 {
                break; // Newton left its basin: keep the best iterate
            }
            if r < best.0 {
                best = (r, s.clone(), j.clone());
            }
            if r < 1e-12 {
                break;
            }
            // Newton on F(s) - s = 0 over the acting states, scaled, least squares
            let a = DMatrix::from_fn(m, m, |p, q| {
                let (r, c) = (keep[p], keep[q]);
                (j[(r, c)] - if p == q { 1.0 } else { 0.0 }) * scale[c] / scale[r]
            });
            let b = DVector::from_fn(m, |p, _| -(f[keep[p]] - s[keep[p]]) / scale[keep[p]]);
            // nalgebra's iterations need finite input
            if !(a.iter().all(|v| v.is_finite()) && b.iter().all(|v| v.is_finite())) {
                break;
            }
            let Ok(dx) = a.svd(true, true).solve(&b, 1e-12) else { break };
            for (p, &c) in keep.iter().enumerate() {
                s[c] += dx[p] * scale[c];
            }
            j = self.jacobian(&s);
        }
        let f = self.map(&s);
        if residual(&f, &s) < best.0 && j.iter().all(|v| v.is_finite()) {
            best = (residual(&f, &s), s.clone(), j.clone());
        }
        let (residual, s, j) = best;
        if s.iter().any(|v| !v.is_finite()) || !residual.is_finite() {
            return Err(SimError::Mismatch("the loop has no finite rest point at this tuning".into()));
        }
        let jr = DMatrix::from_fn(keep.len(), keep.len(), |p, q| j[(keep[p], keep[q])]);
        if let Some(i) = jr.iter().position(|v| !v.is_finite()) {
            let (r, c) = (keep[i % keep.len()], keep[i / keep.len()]);
            return Err(SimError::Mismatch(format!(
                "the linearisation is not finite: d {} / d {} (the loop is not smooth at its rest point)",
                self.names()[r],
                self.names()[c]
            )));
        }
        let ev = jr.complex_eigenvalues();
        let mut modes: Vec<Mode> = ev
            .iter()
            .map(|z| {
                let magnitude = z.norm();
                let (lr, li) = (magnitude.ln() / self.ts, z.im.atan2(z.re) / self.ts);
                let w = (lr * lr + li * li).sqrt();
                Mode {
                    re: z.re,
                    im: z.im,
                    magnitude,
                    frequency_hz: li.abs() / (2.0 * std::f64::consts::PI),
                    damping_ratio: if w > 0.0 { -lr / w } else { 1.0 },
                }
            })
            .collect();
        modes.sort_by(|a, b| b.magnitude.total_cmp(&a.magnitude));
        let (kcl, bcl) = self.ctl.tuning().unwrap_or((f64::NAN, f64::NAN));
        let open_loop = self.open.then(|| self.open_loop(&s, &keep, &jr));
        self.unpack(&s);
        Ok(Linearisation {
            open_loop,
            kcl_n_per_m: kcl,
            bcl_n_s_per_m: bcl,
            spectral_radius: modes.first().map_or(0.0, |m| m.magnitude),
            modes,
            states: {
                let names = self.names();
                keep.iter().map(|&i| names[i].clone()).collect()
            },
            fixed_point_residual: residual,
        })
    }
}
