//! The machine's own two-thread speed-up, the yardstick of the parallel records: a loop with
//! no memory traffic and nothing shared between its tasks, which any pool could only slow by
//! its own overhead, run on one thread and on the bench's pool, timed in turn with the
//! records it is compared with ([`crate::timing::time_interleaved`]).
//!
//! On a shared 2-core VM the second core is not always a whole core: on 2026-12-20 this loop
//! ran 0.81–2.07× as fast on two threads as on one (416 records of 8 runs), from one second to
//! the next.

use std::hint::black_box;

use rayon::ThreadPool;
use rayon::prelude::*;

/// Tasks per call: about the 79 chunks of a 10 000-point batch of the bench's pool.
const TASKS: usize = 80;
/// Steps per task: a call then takes about 0.5 ms, as W1 kin's compiled batch does.
const STEPS: usize = 500;

/// One task: `STEPS` sines of a slowly moving argument, summed (a few registers, no memory).
fn task(seed: usize) -> f64 {
    let mut x = seed as f64;
    let mut sum = 0.0;
    for _ in 0..STEPS {
        x = x * 1.000_000_001 + 1e-9;
        sum += x.sin();
    }
    sum
}

/// The tasks one after the other on the calling thread (their sums, so that none is elided).
pub fn serial() -> Vec<f64> {
    (0..TASKS).map(|t| black_box(task(t))).collect()
}

/// The tasks on `pool`'s threads.
pub fn parallel(pool: &ThreadPool) -> Vec<f64> {
    pool.install(|| {
        (0..TASKS)
            .into_par_iter()
            .map(|t| black_box(task(t)))
            .collect()
    })
}
