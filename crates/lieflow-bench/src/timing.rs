//! The timing protocol of `WORKLOADS.md` §10: one warm-up call, then 5 repeats (7 for cheap
//! calls), each looping the call until it lasts about 20 ms; the median per call.

use std::hint::black_box;
use std::time::Instant;

use rayon::ThreadPool;
use rayon::prelude::*;

use crate::points::PointSet;
use crate::workloads::PointFn;

/// How long one repeat should last at least (s).
const REPEAT_TARGET_S: f64 = 0.02;
/// A call cheaper than this is "cheap" and gets 7 repeats.
const CHEAP_CALL_S: f64 = 0.005;

/// The median of some timings.
pub fn median(mut times: Vec<f64>) -> f64 {
    times.sort_by(f64::total_cmp);
    match times.len() {
        0 => f64::NAN,
        len if len % 2 == 1 => times[len / 2],
        len => 0.5 * (times[len / 2 - 1] + times[len / 2]),
    }
}

/// Points per task of a parallel batch: a multiple of the Taylor sweep's lanes and of the
/// compiled programs' 32 and 128, small enough for the two threads to balance a 1 000-point batch.
const CHUNK: usize = 128;
const _: () = assert!(CHUNK.is_multiple_of(lieflow_core::taylor::BATCH_LANES));

/// One batch call: computes the quantity at every point into a fresh output array
/// (`width` values per point), serially (one call with all points) or on the pool's threads
/// (one call per chunk of [`CHUNK`] points; a prepared `CompiledBatch` is shared by the
/// threads).
pub fn batch(
    work: &PointFn<'_>,
    points: &PointSet,
    width: usize,
    pool: Option<&ThreadPool>,
) -> lieflow_core::Result<Vec<f64>> {
    let mut out = vec![0.0; points.len() * width];
    match pool {
        None => work(&points.data, &mut out)?,
        Some(pool) => pool.install(|| {
            out.par_chunks_mut(width * CHUNK)
                .zip(points.data.par_chunks(points.n * CHUNK))
                .try_for_each(|(o, x)| work(x, o))
        })?,
    }
    Ok(out)
}

/// Median time (s) of `call` under the protocol, and the result of the warm-up call.
pub fn time_call<T>(
    mut call: impl FnMut() -> lieflow_core::Result<T>,
) -> lieflow_core::Result<(f64, T)> {
    let start = Instant::now();
    let warm = call()?;
    let first = start.elapsed().as_secs_f64().max(1e-9);
    // A second estimate for calls so short that the first one is mostly cold caches.
    let estimate = if first < 1e-4 {
        let loops = 100;
        let start = Instant::now();
        for _ in 0..loops {
            black_box(call()?);
        }
        start.elapsed().as_secs_f64() / f64::from(loops)
    } else {
        first
    };
    let loops = (REPEAT_TARGET_S / estimate.max(1e-9)).ceil().max(1.0) as u64;
    let repeats = if estimate < CHEAP_CALL_S { 7 } else { 5 };
    let mut times = Vec::with_capacity(repeats);
    for _ in 0..repeats {
        let start = Instant::now();
        for _ in 0..loops {
            black_box(call()?);
        }
        times.push(start.elapsed().as_secs_f64() / loops as f64);
    }
    Ok((median(times), warm))
}
