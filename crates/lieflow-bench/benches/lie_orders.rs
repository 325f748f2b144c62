//! Cost per point of the engine's two paths as the order grows.
//!
//! `cargo bench -p lieflow-bench --bench lie_orders` prints one JSON document: for the robot's
//! reduced system (30) with the look-ahead output (46), the median time per point of L_f^0..k h
//! on the nested path (k = 1..8) and on the Taylor path (k = 1..24), and of ad_f^0..k g
//! (k = 1..12 Taylor, 1..8 nested), over points drawn as in `shared/bench/WORKLOADS.md` §7. The
//! summary gives the growth t(16)/t(8) of the Taylor path (polynomial: at most 8 for cubic
//! growth; the nested path doubles per order) and the speed-up of the Taylor path at k = 8.
//! The runtime form (`lieflow_core::System`, the model recorded into a graph) is timed too, at
//! k = 1..48, with t(2k)/t(k) for k = 12 and 24 (target ≤ 4.5: quadratic growth).

use std::hint::black_box;
use std::time::Instant;

use lieflow_core::{Domain, Path, Result, System, ad_sequence, lie_derivatives};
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
    let lie = |path: Path| {
        let robot = &robot;
        let points = &points;
        move |k: usize| per_point(points, |x| Ok(lie_derivatives(robot, x, k, path)?[(k, 0)]))
    };
    let ad = |path: Path| {
        let robot = &robot;
        let points = &points;
        move |k: usize| per_point(points, |x| Ok(ad_sequence(robot, x, k, path)?[k][(0, 0)]))
    };
    let (lie_nested_json, lie_nested) = series("lie_nested", 1..=8, lie(Path::Nested))?;
    let (lie_taylor_json, lie_taylor) = series("lie_taylor", 1..=24, lie(Path::Taylor))?;
    let (ad_nested_json, ad_nested) = series("ad_nested", 1..=8, ad(Path::Nested))?;
    let (ad_taylor_json, ad_taylor) = series("ad_taylor", 1..=12, ad(Path::Taylor))?;
    let graph = System::record(robot.clone())?;
    let (lie_graph_json, lie_graph) =
        series("lie_graph", [1, 2, 4, 8, 12, 16, 24, 48].into_iter(), |k| {
            per_point(&points, |x| Ok(graph.lie_derivatives(x, k)?[(k, 0)]))
        })?;
    let graph_growth = [12, 24].map(|k| at(&lie_graph, 2 * k) / at(&lie_graph, k));
    let growth = at(&lie_taylor, 16) / at(&lie_taylor, 8);
    let speedup = at(&lie_nested, 8) / at(&lie_taylor, 8);
    let ad_growth = at(&ad_taylor, 12) / at(&ad_taylor, 6);
    let ad_speedup = at(&ad_nested, 8) / at(&ad_taylor, 8);
    println!("{{");
    println!("  \"benchmark\": \"lie_orders\",");
    println!("  \"model\": \"robot reduced system (30), look-ahead output (46)\",");
    println!("  \"points\": {POINTS}, \"repeats\": {REPEATS}, \"statistic\": \"median\",");
    println!("  \"series\": {{");
    println!(
        "{lie_nested_json},\n{lie_taylor_json},\n{ad_nested_json},\n{ad_taylor_json},\n{lie_graph_json}"
    );
    println!("  }},");
    println!("  \"summary\": {{");
    println!("    \"lie_taylor_t16_over_t8\": {growth:.3},");
    println!("    \"lie_taylor_t16_over_t8_target\": \"<= 8\",");
    println!("    \"lie_nested_over_taylor_at_k8\": {speedup:.3},");
    println!("    \"ad_taylor_t12_over_t6\": {ad_growth:.3},");
    println!("    \"ad_nested_over_taylor_at_k8\": {ad_speedup:.3},");
    println!("    \"lie_graph_t24_over_t12\": {:.3},", graph_growth[0]);
    println!("    \"lie_graph_t48_over_t24\": {:.3},", graph_growth[1]);
    println!("    \"lie_graph_t2k_over_tk_target\": \"<= 4.5\",");
    println!(
        "    \"lie_graph_over_taylor_at_k8\": {:.3}",
        at(&lie_graph, 8) / at(&lie_taylor, 8)
    );
    println!("  }}");
    println!("}}");
    Ok(())
}
