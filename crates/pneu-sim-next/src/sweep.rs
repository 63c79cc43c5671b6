//! Parallel sweeps over scenario variants. Each run is deterministic (seeded sensors, fixed
//! steps), results come back in input order, so they are identical whatever the thread count.

use rayon::prelude::*;

/// Runs `f` on every item, on `threads` threads (`None`: all cores), results in input order.
pub fn sweep<I: Sync, R: Send>(items: &[I], threads: Option<usize>, f: impl Fn(&I) -> R + Sync + Send) -> Vec<R> {
    let run = || items.par_iter().map(&f).collect::<Vec<R>>();
    match threads {
        Some(n) => match rayon::ThreadPoolBuilder::new().num_threads(n.max(1)).build() {
            Ok(pool) => pool.install(run),
            Err(_) => items.iter().map(&f).collect(),
        },
        None => run(),
    }
}
