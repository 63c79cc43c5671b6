//! `pneu-pil [--uart] ELF SCENARIO[@BENCH][:SECONDS]...`: runs each scenario (its first
//! SECONDS, when given) twice on its bench, with the
//! target's controller (the firmware's `pil` image under QEMU) and with the same `f32`
//! controller on the host, and compares the two traces bit for bit. Prints one line per
//! scenario ending in MATCH or MISMATCH (the first differing sample and signal); exits 1 on a
//! mismatch or a link failure. The link is a pair of named pipes the firmware reads and writes
//! by semihosting (about 18 000 samples a second); `--uart` takes QEMU's UART0 on a socket
//! instead (about 450).

use std::cell::RefCell;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::time::{Duration, Instant};

use pneu_core::control::{
    Backstepping, BacksteppingParams, PredictiveController, PredictiveParams, ServoController, min_damping,
};
use pneu_core::flow::FlowTable;
use pneu_pil::host::{Local, OnOff, Remote, Servo, Target, first_difference};
use pneu_pil::message::{FromTarget, ToTarget};
use pneu_sim::bench::controller::Built;
use pneu_sim::{RunOptions, catalogue, run_controller};

type Fail = Box<dyn std::error::Error>;

/// `f64` parameters as `f32` (serde: every field, nested ones too, whatever the struct).
fn to_f32<A: serde::Serialize, B: serde::de::DeserializeOwned>(p: &A) -> Result<B, Fail> {
    Ok(serde_json::from_value(serde_json::to_value(p)?)?)
}

struct Outcome {
    samples: usize,
    instructions: Vec<u32>,
    wall_s: f64,
    difference: Option<(usize, f64, String)>,
}

fn run_one(
    uart: bool,
    elf: &Path,
    scenario: &str,
    bench: &str,
    duration_s: Option<f64>,
    timeout: Duration,
) -> Result<Outcome, Fail> {
    let mut sc = catalogue::scenario(scenario)?;
    if let Some(d) = duration_s {
        sc.duration_s = sc.duration_s.min(d);
    }
    let b = catalogue::bench_or_file(bench)?;
    let opt = RunOptions::default();
    let inst = b.instantiate()?;
    let start = |init: &ToTarget<'_>, tune: Option<ToTarget<'_>>| -> Result<Rc<RefCell<Target>>, Fail> {
        let mut t = if uart { Target::start_uart(elf, timeout)? } else { Target::start(elf, timeout)? };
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
            let local = run_controller(&b, &sc, &opt, Local::new(servo, ts, tuning)?)?.trace;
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
            let r = Remote::new(target.clone(), Servo, ts, tuning)?;
            let err = r.error.clone();
            let remote = run_controller(&b, &sc, &opt, r)?.trace;
            if let Some(e) = err.borrow_mut().take() {
                return Err(e.into());
            }
            (local, remote, target)
        }
        Built::Predictive(c) => {
            let p: PredictiveParams<f32> = to_f32(c.params())?;
            let ctl = PredictiveController::new(p)?;
            let ts = c.params().control_period_s;
            let local = run_controller(&b, &sc, &opt, Local::new(ctl, ts, None)?)?.trace;
            let target = start(&ToTarget::InitPredictive { params: p }, None)?;
            let r = Remote::new(target.clone(), OnOff, ts, None)?;
            let err = r.error.clone();
            let remote = run_controller(&b, &sc, &opt, r)?.trace;
            if let Some(e) = err.borrow_mut().take() {
                return Err(e.into());
            }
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
    Ok(Outcome {
        samples: remote.len(),
        instructions,
        wall_s: t0.elapsed().as_secs_f64(),
        difference: first_difference(&local, &remote),
    })
}

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let uart = args.first().is_some_and(|a| a == "--uart");
    if uart {
        args.remove(0);
    }
    let Some((elf, runs)) = args.split_first() else {
        eprintln!("usage: pneu-pil [--uart] ELF SCENARIO[@BENCH][:SECONDS]...");
        std::process::exit(2);
    };
    let timeout = Duration::from_secs(10);
    let mut ok = true;
    for r in runs {
        let (r, duration) = match r.rsplit_once(':') {
            Some((s, d)) => (s.to_string(), d.parse::<f64>().ok()),
            None => (r.clone(), None),
        };
        let (scenario, bench) = match r.split_once('@') {
            Some((s, b)) => (s.to_string(), b.to_string()),
            None => (r.clone(), pneu_sim::reproduce::default_bench(&r).unwrap_or_default()),
        };
        match run_one(uart, &PathBuf::from(elf), &scenario, &bench, duration, timeout) {
            Ok(o) => {
                let n = o.instructions.len().max(1) as u64;
                let mean = o.instructions.iter().map(|&i| u64::from(i)).sum::<u64>() / n;
                let max = o.instructions.iter().copied().max().unwrap_or(0);
                let verdict = match &o.difference {
                    None => "trace identical to the host-only f32 run: MATCH".to_string(),
                    Some((i, t, s)) => {
                        ok = false;
                        format!("first difference at sample {i} (t = {t} s), signal {s}: MISMATCH")
                    }
                };
                println!(
                    "PIL {scenario} on M4F ({bench}{}): {} samples in {:.1} s, instructions per step mean {mean} max {max}; {verdict}",
                    if uart { ", UART" } else { "" },
                    o.samples,
                    o.wall_s
                );
            }
            Err(e) => {
                ok = false;
                println!("PIL {scenario} on M4F ({bench}): FAILED: {e}");
            }
        }
    }
    std::process::exit(if ok { 0 } else { 1 });
}
