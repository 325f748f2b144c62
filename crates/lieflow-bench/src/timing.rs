//! The timing protocol of `WORKLOADS.md` §10: one warm-up call, then 5 repeats (7 for cheap
//! calls), each looping the call until it lasts about 20 ms; the median per call. Calls that
//! are compared (one thread against two) have their repeats interleaved.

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

/// Points per task of a parallel batch: a multiple of the compiled programs' 64 and 128 lanes,
/// small enough for the two threads to balance a 1 000-point batch.
const CHUNK: usize = 128;

/// One batch call: computes the quantity at every point into a fresh output array
/// (`width` values per point), serially (one call with all points) or on the pool's threads
/// (the array zeroed by them, then one call per chunk of [`CHUNK`] points; a prepared
/// `GraphBatch` is shared by the threads).
pub fn batch(
    work: &PointFn<'_>,
    points: &PointSet,
    width: usize,
    pool: Option<&ThreadPool>,
) -> lieflow_core::Result<Vec<f64>> {
    let len = points.len() * width;
    match pool {
        None => {
            let mut out = vec![0.0; len];
            work(&points.data, &mut out)?;
            Ok(out)
        }
        Some(pool) => pool.install(|| {
            // The fresh array is zeroed on the threads too: by one thread, W1's 1.28 MB
            // (10 000 points of 16 values) took 6–11 % of the two-thread batch.
            let mut out = Vec::with_capacity(len);
            out.par_extend(rayon::iter::repeat_n(0.0, len));
            out.par_chunks_mut(width * CHUNK)
                .zip(points.data.par_chunks(points.n * CHUNK))
                .try_for_each(|(o, x)| work(x, o))?;
            Ok(out)
        }),
    }
}

/// Median time (s) of `call` under the protocol, and the result of the warm-up call.
pub fn time_call<T>(
    mut call: impl FnMut() -> lieflow_core::Result<T>,
) -> lieflow_core::Result<(f64, T)> {
    let (plan, warm) = Plan::of(&mut call)?;
    let mut times = Vec::with_capacity(plan.repeats);
    for _ in 0..plan.repeats {
        times.push(plan.repeat(&mut call)?);
    }
    Ok((median(times), warm))
}

/// Median times (s) of several calls under the protocol, with their repeats interleaved (one
/// repeat of each call in turn, each getting as many repeats as the one that needs most), and
/// the results of their warm-up calls. A change in the machine's speed while they are
/// measured (this machine's phases last seconds) then slows them alike, so their ratios are
/// those of the code, not of the moment each was timed.
pub fn time_interleaved<const N: usize>(
    mut calls: [&mut dyn FnMut() -> lieflow_core::Result<Vec<f64>>; N],
) -> lieflow_core::Result<([f64; N], [Vec<f64>; N])> {
    let mut plans = Vec::with_capacity(N);
    let mut warm = Vec::with_capacity(N);
    for call in &mut calls {
        let (plan, out) = Plan::of(call)?;
        plans.push(plan);
        warm.push(out);
    }
    let repeats = plans.iter().map(|p| p.repeats).max().unwrap_or(0);
    let mut times = vec![Vec::with_capacity(repeats); N];
    for _ in 0..repeats {
        for ((call, plan), times) in calls.iter_mut().zip(&plans).zip(&mut times) {
            times.push(plan.repeat(call)?);
        }
    }
    let medians = std::array::from_fn(|i| median(std::mem::take(&mut times[i])));
    let warm = warm
        .try_into()
        .unwrap_or_else(|_| unreachable!("one warm-up per call"));
    Ok((medians, warm))
}

/// How a call is timed: the calls per repeat and the repeats.
struct Plan {
    loops: u64,
    repeats: usize,
}

impl Plan {
    /// The warm-up call, and from its time (and, for a call of under 0.1 ms, from 100 more)
    /// the calls per repeat (≥ 20 ms each) and the repeats (7 for a cheap call, else 5).
    fn of<T>(
        call: &mut impl FnMut() -> lieflow_core::Result<T>,
    ) -> lieflow_core::Result<(Self, T)> {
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
        let plan = Self {
            loops: (REPEAT_TARGET_S / estimate.max(1e-9)).ceil().max(1.0) as u64,
            repeats: if estimate < CHEAP_CALL_S { 7 } else { 5 },
        };
        Ok((plan, warm))
    }

    /// One repeat: the time (s) per call of `loops` calls.
    fn repeat<T>(
        &self,
        call: &mut impl FnMut() -> lieflow_core::Result<T>,
    ) -> lieflow_core::Result<f64> {
        let start = Instant::now();
        for _ in 0..self.loops {
            black_box(call()?);
        }
        Ok(start.elapsed().as_secs_f64() / self.loops as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interleaved_calls_give_each_its_own_warm_up_result_and_a_time() {
        let mut first_calls = 0_u32;
        let ([a_s, b_s], [a, b]) = time_interleaved([
            &mut || {
                first_calls += 1;
                Ok(vec![1.0])
            },
            &mut || Ok(vec![2.0, 3.0]),
        ])
        .unwrap();
        assert_eq!((a, b), (vec![1.0], vec![2.0, 3.0]));
        assert!(a_s > 0.0 && b_s > 0.0 && a_s.is_finite() && b_s.is_finite());
        // The warm-up, 100 calls for the estimate, and 7 repeats of at least one call.
        assert!(first_calls >= 108, "{first_calls} calls");
    }

    #[test]
    fn an_error_of_any_call_is_returned() {
        let error = time_interleaved([&mut || Ok(vec![]), &mut || {
            Err(lieflow_core::LieError::EmptyOrders {
                lowest: 2,
                highest: 1,
            })
        }]);
        assert!(matches!(
            error,
            Err(lieflow_core::LieError::EmptyOrders { lowest: 2, .. })
        ));
    }
}
