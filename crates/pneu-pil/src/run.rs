//! One PIL run ([`run`]): a scenario with the bench's controller on the target and the same
//! `f32` controller on the host, and the comparison of the two traces.

use std::cell::RefCell;
use std::path::Path;
use std::rc::Rc;
use std::time::{Duration, Instant};

use pneu_core::control::{
    Backstepping, BacksteppingParams, PredictiveController, PredictiveParams, ServoController, min_damping,
};
use pneu_core::flow::FlowTable;
use pneu_sim::bench::Bench;
use pneu_sim::bench::controller::Built;
use pneu_sim::record::Trace;
use pneu_sim::scenario::Scenario;
use pneu_sim::{RunOptions, run_controller};

use crate::host::{Kind, Local, OnOff, Remote, Servo, Target, first_difference};
use crate::message::{FromTarget, ToTarget};

/// A failed PIL run: the link, the bench, or the target's refusal, in words.
pub type Fail = Box<dyn std::error::Error + Send + Sync>;

/// `f64` parameters as `f32` (serde: every field, nested ones too, whatever the struct).
fn to_f32<A: serde::Serialize, B: serde::de::DeserializeOwned>(p: &A) -> Result<B, Fail> {
    Ok(serde_json::from_value(serde_json::to_value(p)?)?)
}

/// How the host reaches the target.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Link {
    /// Two named pipes the firmware reads and writes by semihosting ([`Target::start`]).
    Pipes,
    /// QEMU's UART0 on a Unix socket ([`Target::start_uart`]).
    Uart,
}

/// One scenario run twice: with the target's controller and with the same `f32` controller on
/// the host.
pub struct PilRun {
    /// The run with the controller on the target.
    pub target: Trace,
    /// The run with the same `f32` controller on the host.
    pub host: Trace,
    /// Instructions of every step on the target (SysTick under `-icount`).
    pub instructions: Vec<u32>,
    /// Wall time of both runs (s).
    pub wall_s: f64,
    /// The first sample and signal where the two traces differ, `None` when identical
    /// ([`first_difference`]).
    pub difference: Option<(usize, f64, String)>,
}

impl PilRun {
    /// The mean and the largest instructions per step on the target (0, 0 for no step).
    pub fn instructions_mean_max(&self) -> (u64, u32) {
        let n = self.instructions.len().max(1) as u64;
        let mean = self.instructions.iter().map(|&i| u64::from(i)).sum::<u64>() / n;
        (mean, self.instructions.iter().copied().max().unwrap_or(0))
    }

    /// The comparison in words, ending in `MATCH` or `MISMATCH`.
    pub fn verdict(&self) -> String {
        match &self.difference {
            None => "trace identical to the host-only f32 run: MATCH".into(),
            Some((i, t, s)) => format!("first difference at sample {i} (t = {t} s), signal {s}: MISMATCH"),
        }
    }
}

/// The run with the controller on the target; a link failure the controller met (it cannot
/// fail a step itself) is the run's error.
fn remote_run<K: Kind>(b: &Bench, sc: &Scenario, opt: &RunOptions, r: Remote<K>) -> Result<Trace, Fail>
where
    Remote<K>: pneu_core::control::Controller<f64> + Clone,
{
    let err = r.error.clone();
    let trace = run_controller(b, sc, opt, r)?.trace;
    match err.borrow_mut().take() {
        Some(e) => Err(e.into()),
        None => Ok(trace),
    }
}

/// Runs scenario `sc` on bench `b` with the controller of the bench on the target (the
/// firmware's `pil` image `elf` under QEMU) and on the host, each answer awaited up to
/// `timeout`. The servo and the predictive controllers run on the target; others are refused.
pub fn run(
    elf: &Path,
    b: &Bench,
    sc: &Scenario,
    opt: &RunOptions,
    link: Link,
    timeout: Duration,
) -> Result<PilRun, Fail> {
    let bench = if b.name.is_empty() { "this bench" } else { b.name.as_str() };
    let inst = b.instantiate()?;
    let start = |init: &ToTarget<'_>, tune: Option<ToTarget<'_>>| -> Result<Rc<RefCell<Target>>, Fail> {
        let mut t = match link {
            Link::Pipes => Target::start(elf, timeout)?,
            Link::Uart => Target::start_uart(elf, timeout)?,
        };
        for msg in std::iter::once(init.clone()).chain(tune) {
            match t.ask(&msg)? {
                FromTarget::Ready { status: 0 } => {}
                a => return Err(format!("the target refused {msg:?}: {a:?}").into()),
            }
        }
        Ok(Rc::new(RefCell::new(t)))
    };
    let t0 = Instant::now();
    let (local, remote, target) = match inst.controller {
        Built::Servo(s) => {
            let p64 = s.law().params();
            let minimal = (p64.bcl_n_s_per_m - min_damping(p64.cylinder.mass_kg, p64.kcl_n_per_m)).abs()
                <= 1e-12 * p64.bcl_n_s_per_m;
            let mut p: BacksteppingParams<f32> = to_f32(&p64)?;
            let (kcl, bcl) = (p64.kcl_n_per_m, if minimal { None } else { Some(p64.bcl_n_s_per_m) });
            // built with ample damping, then tuned as the bench is, on both sides alike
            p.bcl_n_s_per_m = 2.0 * min_damping(p.cylinder.mass_kg, p.kcl_n_per_m).max(p.bcl_n_s_per_m);
            let tb = s.table();
            let table: Vec<f32> =
                [tb.pressures_pa(), tb.voltages_v(), tb.flows_kg_s()].concat().iter().map(|&x| x as f32).collect();
            let (np, nu) = (tb.pressures_pa().len(), tb.voltages_v().len());
            let mut law = Backstepping::new(p)?;
            law.set_tuning(kcl as f32, bcl.map_or_else(|| min_damping(p.cylinder.mass_kg, kcl as f32), |b| b as f32))?;
            let servo =
                ServoController::new(law, FlowTable::new(np, nu, table.clone(), tb.neutral_voltage_v() as f32)?);
            let tuning = Some((p.cylinder.mass_kg, kcl, bcl));
            let ts = p64.sample_period_s;
            let local = run_controller(b, sc, opt, Local::new(servo, ts, tuning)?)?.trace;
            let bytes: Vec<u8> = table.iter().flat_map(|x| x.to_le_bytes()).collect();
            let init = ToTarget::InitServo {
                params: p,
                np: np as u16,
                nu: nu as u16,
                neutral_v: tb.neutral_voltage_v() as f32,
                table: &bytes,
            };
            let tune = ToTarget::Tune { kcl_n_per_m: kcl as f32, bcl_n_s_per_m: bcl.map(|b| b as f32) };
            let target = start(&init, Some(tune))?;
            let remote = remote_run(b, sc, opt, Remote::new(target.clone(), Servo, ts, tuning)?)?;
            (local, remote, target)
        }
        Built::Predictive(c) => {
            let p: PredictiveParams<f32> = to_f32(c.params())?;
            let ctl = PredictiveController::new(p)?;
            let ts = c.params().control_period_s;
            let local = run_controller(b, sc, opt, Local::new(ctl, ts, None)?)?.trace;
            let target = start(&ToTarget::InitPredictive { params: p }, None)?;
            let remote = remote_run(b, sc, opt, Remote::new(target.clone(), OnOff, ts, None)?)?;
            (local, remote, target)
        }
        _ => return Err(format!("{bench}: PIL runs the servo and the predictive controllers").into()),
    };
    let target = Rc::try_unwrap(target).map_err(|_| "the target is still in use")?.into_inner();
    let instructions = target.instructions.clone();
    let status = target.finish()?;
    if !status.success() {
        return Err(format!("the target exited with {status}").into());
    }
    let difference = first_difference(&local, &remote);
    Ok(PilRun { target: remote, host: local, instructions, wall_s: t0.elapsed().as_secs_f64(), difference })
}
