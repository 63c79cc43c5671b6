//! `pneu-pil [--uart] ELF SCENARIO[@BENCH][:SECONDS]...`: runs each scenario (its first
//! SECONDS, when given) twice on its bench, with the
//! target's controller (the firmware's `pil` image under QEMU) and with the same `f32`
//! controller on the host, and compares the two traces bit for bit. Prints one line per
//! scenario ending in MATCH or MISMATCH (the first differing sample and signal); exits 1 on a
//! mismatch or a link failure. The link is a pair of named pipes the firmware reads and writes
//! by semihosting (about 18 000 samples a second); `--uart` takes QEMU's UART0 on a socket
//! instead (about 450).

use std::path::PathBuf;
use std::time::Duration;

use pneu_pil::run::{Link, run};
use pneu_sim::{RunOptions, catalogue};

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
        let link = if uart { Link::Uart } else { Link::Pipes };
        let one = || -> Result<_, pneu_pil::run::Fail> {
            let mut sc = catalogue::scenario(&scenario)?;
            if let Some(d) = duration {
                sc.duration_s = sc.duration_s.min(d);
            }
            let b = catalogue::bench_or_file(&bench)?;
            run(&PathBuf::from(elf), &b, &sc, &RunOptions::default(), link, timeout)
        };
        match one() {
            Ok(o) => {
                let (mean, max) = o.instructions_mean_max();
                ok &= o.difference.is_none();
                let verdict = o.verdict();
                println!(
                    "PIL {scenario} on M4F ({bench}{}): {} samples in {:.1} s, instructions per step mean {mean} max {max}; {verdict}",
                    if uart { ", UART" } else { "" },
                    o.target.len(),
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
