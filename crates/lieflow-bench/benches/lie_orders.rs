//! Cost per point of the runtime graph's derivatives as the order grows.
//!
//! `cargo bench -p lieflow-bench --bench lie_orders` prints one JSON document: for the robot's
//! reduced system (30) with the look-ahead output (46), recorded once into its runtime graph
//! (`lieflow_core::System`), the median time per point of L_f^0..k h (k = 1..48, Taylor
//! propagation on the graph) and of ad_f^0..k g (k = 1..12, bracket graphs), over points
//! drawn as in `shared/bench/WORKLOADS.md` §7. The summary gives t(2k)/t(k) of L_f^0..k h for
//! k = 8, 12 and 24 (target ≤ 4.5: the propagation costs O(k²) per node) and of ad_f^0..k g
//! for k = 6.

use std::hint::black_box;
use std::time::Instant;

use lieflow_core::{Domain, Result, System};
use lieflow_models::{ReducedRobot, RobotOutput, RobotParams};

const POINTS: usize = 200;
const REPEATS: usize = 7;

/// Median over `REPEATS` of the time per point of `work` over all points, in seconds.
fn per_point(points: &[Vec<f64>], mut work: impl FnMut(&[f64]) -> Result<f64>) -> Result<f64> {
    let mut sink = 0.0;
    for x in points.iter().take(10) {
        sink += work(x)?; // warm-up
    }
    let mut times = Vec::with_capacity(REPEATS);
    for _ in 0..REPEATS {
        let start = Instant::now();
        for x in points {
            sink += work(black_box(x))?;
        }
        times.push(start.elapsed().as_secs_f64() / points.len() as f64);
    }
    black_box(sink);
    times.sort_by(f64::total_cmp);
    Ok(times[REPEATS / 2])
}

fn series(
    name: &str,
    orders: impl Iterator<Item = usize>,
    mut time: impl FnMut(usize) -> Result<f64>,
) -> Result<(String, Vec<(usize, f64)>)> {
    let rows: Vec<(usize, f64)> = orders.map(|k| Ok((k, time(k)?))).collect::<Result<_>>()?;
    let json = rows
        .iter()
        .map(|(k, t)| format!("{{\"k\": {k}, \"per_point_s\": {t:.4e}}}"))
        .collect::<Vec<_>>()
        .join(", ");
    Ok((format!("    \"{name}\": [{json}]"), rows))
}

fn at(rows: &[(usize, f64)], k: usize) -> f64 {
    rows.iter()
        .find(|(j, _)| *j == k)
        .map_or(f64::NAN, |(_, t)| *t)
}

fn main() -> Result<()> {
    let robot = ReducedRobot::new(RobotParams::default(), RobotOutput::LookAhead)?;
    let domain = Domain::new(
        vec![-1.0, -1.0, -10.0, -10.0, -2.0, -2.0],
        vec![1.0, 1.0, 10.0, 10.0, 2.0, 2.0],
    )?;
    let points = domain.sample(POINTS, 20_240_601)?;
    let system = System::record(robot)?;
    let (lie_json, lie) = series("lie", [1, 2, 4, 8, 12, 16, 24, 48].into_iter(), |k| {
        per_point(&points, |x| Ok(system.lie_derivatives(x, k)?[(k, 0)]))
    })?;
    let (ad_json, ad) = series("ad", 1..=12, |k| {
        per_point(&points, |x| Ok(system.ad(x, k)?[k][(0, 0)]))
    })?;
    let lie_growth = [8, 12, 24].map(|k| at(&lie, 2 * k) / at(&lie, k));
    let ad_growth = at(&ad, 12) / at(&ad, 6);
    println!("{{");
    println!("  \"benchmark\": \"lie_orders\",");
    println!("  \"model\": \"robot reduced system (30), look-ahead output (46)\",");
    println!("  \"points\": {POINTS}, \"repeats\": {REPEATS}, \"statistic\": \"median\",");
    println!("  \"series\": {{");
    println!("{lie_json},\n{ad_json}");
    println!("  }},");
    println!("  \"summary\": {{");
    println!("    \"lie_t16_over_t8\": {:.3},", lie_growth[0]);
    println!("    \"lie_t24_over_t12\": {:.3},", lie_growth[1]);
    println!("    \"lie_t48_over_t24\": {:.3},", lie_growth[2]);
    println!("    \"lie_t2k_over_tk_target\": \"<= 4.5\",");
    println!("    \"ad_t12_over_t6\": {ad_growth:.3}");
    println!("  }}");
    println!("}}");
    Ok(())
}
