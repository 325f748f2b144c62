//! Runs the selected workloads: builds each computation, times it, checks it, and collects
//! the records and arrays of the output files.

use std::path::PathBuf;
use std::time::Instant;

use lieflow_core::{Path, System};
use lieflow_expr::ExprModel;
use rayon::{ThreadPool, ThreadPoolBuilder};

use crate::calibration;
use crate::error::{BenchError, Result};
use crate::generated::{Finish, GeneratedTable};
use crate::models::{Family, KIN_LOOK_MODEL_FILE, Robot, RobotModel, RobotOutput};
use crate::points::PointSet;
use crate::reference::{Reference, TOLERANCE, check_groups, det_error};
use crate::report::{Array, Record, Summary, write_arrays, write_summary};
use crate::timing::{batch, time_call, time_interleaved};
use crate::workloads::{
    self, PointFn, Prepared, W1_ORDER, W1K_ORDERS, W4_WIDTH, W5_DIMS, W5_ORDERS, path_key,
    robot_key,
};

/// Points of the robot set (W1–W3).
const ROBOT_POINTS: usize = 10_000;
/// Points of W4 and of each family set (W5).
const SMALL_POINTS: usize = 1_000;
/// Points with reference values.
const REFERENCE_POINTS: usize = 3;

/// A workload of §8.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Workload {
    /// L_f^k h, k = 1..8.
    W1,
    /// L_f^k h for one k (growth study).
    W1k,
    /// ad_f^k g_j, k = 1..4.
    W2,
    /// The decoupling matrix and its determinant.
    W3,
    /// The involutivity SVDs.
    W4,
    /// The scalable family.
    W5,
}

impl Workload {
    /// Every workload, in order.
    pub const ALL: [Workload; 6] = [
        Workload::W1,
        Workload::W1k,
        Workload::W2,
        Workload::W3,
        Workload::W4,
        Workload::W5,
    ];

    /// `W1`, `W1_k`, … (case-insensitive).
    pub fn parse(name: &str) -> Result<Self> {
        Self::ALL
            .into_iter()
            .find(|w| w.key().eq_ignore_ascii_case(name.trim()))
            .ok_or_else(|| BenchError::UnknownWorkload {
                name: name.to_string(),
            })
    }

    /// The name used in the records.
    pub fn key(self) -> &'static str {
        match self {
            Workload::W1 => "W1",
            Workload::W1k => "W1_k",
            Workload::W2 => "W2",
            Workload::W3 => "W3",
            Workload::W4 => "W4",
            Workload::W5 => "W5",
        }
    }
}

/// What to run and where to write.
#[derive(Debug, Clone)]
pub struct Options {
    /// The output folder.
    pub out: PathBuf,
    /// The workloads to run.
    pub workloads: Vec<Workload>,
    /// Threads of the parallel records of W1 and W5 (1: none).
    pub threads: usize,
    /// The reference values.
    pub expected: PathBuf,
    /// The engine paths to run (the arrays come from the first).
    pub paths: Vec<Path>,
    /// Whether to run the generated path too, where a workload has generated tables.
    pub generated: bool,
    /// Whether to run the graph path too (W1, W1_k, W2, W3, W5): the tables of the runtime
    /// `System` compiled from its graph (`GraphBatch`), each timed interleaved with the engine
    /// paths' tables.
    pub graph: bool,
    /// The robot models to run (W1–W4).
    pub models: Vec<RobotModel>,
}

/// `kin` or `dyn`.
pub fn parse_model(name: &str) -> Result<RobotModel> {
    RobotModel::ALL
        .into_iter()
        .find(|m| m.key().eq_ignore_ascii_case(name.trim()))
        .ok_or_else(|| BenchError::UnknownModel {
            name: name.to_string(),
        })
}

/// `taylor` or `nested`, or `generated` (`None`: the generated path).
pub fn parse_path(name: &str) -> Result<Option<Path>> {
    match name.trim().to_ascii_lowercase().as_str() {
        "taylor" => Ok(Some(Path::Taylor)),
        "nested" => Ok(Some(Path::Nested)),
        "generated" => Ok(None),
        _ => Err(BenchError::UnknownPath {
            name: name.to_string(),
        }),
    }
}

/// The selectors of one record.
#[derive(Debug, Clone, Copy)]
struct Job {
    workload: Workload,
    model: Option<RobotModel>,
    output: Option<RobotOutput>,
    k: Option<usize>,
    n: Option<usize>,
    /// The record's path: an engine path's key, or `generated`.
    path: &'static str,
    width: usize,
    setup_s: f64,
    parallel: bool,
}

impl Job {
    fn new(workload: Workload, path: Path, width: usize, setup_s: f64) -> Self {
        Self {
            workload,
            model: None,
            output: None,
            k: None,
            n: None,
            path: path_key(path),
            width,
            setup_s,
            parallel: false,
        }
    }

    /// A job of the graph path.
    fn graph(workload: Workload, width: usize, setup_s: f64) -> Self {
        Self {
            path: "graph",
            ..Self::new(workload, Path::Taylor, width, setup_s)
        }
    }

    fn label(&self) -> String {
        let mut label = self.workload.key().to_string();
        if let Some(m) = self.model {
            label += &format!("/{}", m.key());
        }
        if let Some(o) = self.output {
            label += &format!("/{}", o.key());
        }
        if let Some(n) = self.n {
            label += &format!(" n={n}");
        }
        if let Some(k) = self.k {
            label += &format!(" k={k}");
        }
        label + &format!(" [{}]", self.path)
    }
}

struct Bench {
    reference: Reference,
    pool: Option<(usize, ThreadPool)>,
    records: Vec<Record>,
    arrays: Vec<Array>,
    notes: Vec<String>,
    paths: Vec<Path>,
    generated: bool,
    graph: bool,
    models: Vec<RobotModel>,
}

/// Seconds taken by `build`, and its value.
pub(crate) fn timed<T>(build: impl FnOnce() -> T) -> (f64, T) {
    let start = Instant::now();
    let value = build();
    (start.elapsed().as_secs_f64(), value)
}

/// The median time (s) of one call of `work` (`width` results) at point 0 of `points`.
fn latency(work: &PointFn<'_>, points: &PointSet, width: usize) -> Result<f64> {
    let x0 = points.point(0);
    let (latency_s, _) = time_call(|| {
        let mut o = vec![0.0; width];
        work(x0, &mut o)?;
        Ok(o)
    })?;
    Ok(latency_s)
}

/// Rows `rows` of every point's `width` values, `[point][row][..]` → the chosen part.
fn columns(data: &[f64], width: usize, range: std::ops::Range<usize>) -> Vec<f64> {
    data.chunks(width)
        .flat_map(|point| point[range.clone()].iter().copied())
        .collect()
}

impl Bench {
    /// Times the prepared computation over `points` (batch on one thread, latency at point
    /// 0, and the batch on the pool if the job is parallel) and its single-point call at
    /// point 0, records the results, and returns the warm-up output.
    fn measure(
        &mut self,
        job: Job,
        prepared: &Prepared<'_>,
        points: &PointSet,
    ) -> Result<Vec<f64>> {
        let work = &prepared.work;
        let pool = self.pool.as_ref().filter(|_| job.parallel);
        let (batch_s, out, parallel) = match pool {
            None => {
                let (batch_s, out) = time_call(|| batch(work, points, job.width, None))?;
                (batch_s, out, None)
            }
            Some((threads, pool)) => {
                // One thread and two, and the machine's yardstick on both, in turn.
                let (
                    [
                        batch_s,
                        parallel_s,
                        serial_yardstick_s,
                        parallel_yardstick_s,
                    ],
                    outs,
                ) = time_interleaved([
                    &mut || batch(work, points, job.width, None),
                    &mut || batch(work, points, job.width, Some(pool)),
                    &mut || Ok(calibration::serial()),
                    &mut || Ok(calibration::parallel(pool)),
                ])?;
                let [out, parallel_out, ..] = outs;
                let yardstick = serial_yardstick_s / parallel_yardstick_s;
                (
                    batch_s,
                    out,
                    Some((*threads, parallel_s, parallel_out, yardstick)),
                )
            }
        };
        let latency_s = latency(work, points, job.width)?;
        let single_call_s = latency(&prepared.single, points, job.width)?;
        let npts = points.len();
        let record = Record {
            workload: job.workload.key(),
            model: job.model.map(RobotModel::key),
            output: job.output.map(RobotOutput::key),
            k: job.k,
            n: job.n,
            path: job.path,
            threads: 1,
            setup_s: job.setup_s,
            batch_s,
            per_point_s: batch_s / npts as f64,
            latency_s,
            single_call_s,
            npts,
        };
        eprintln!(
            "{:<28} 1 thread : {:>10.1} ns/point, latency {:>10.1} ns (single-point API {:>10.1} ns)",
            job.label(),
            record.per_point_s * 1e9,
            latency_s * 1e9,
            single_call_s * 1e9
        );
        self.records.push(record.clone());
        if let Some((threads, batch_s, parallel_out, yardstick)) = parallel {
            if parallel_out
                .iter()
                .zip(&out)
                .any(|(a, b)| a.to_bits() != b.to_bits())
            {
                self.notes.push(format!(
                    "{}: the {threads}-thread batch differs from the serial one",
                    job.label()
                ));
            }
            let per_point_s = batch_s / npts as f64;
            let speed_up = record.per_point_s / per_point_s;
            eprintln!(
                "{:<28} {threads} threads: {:>10.1} ns/point, speed-up {speed_up:.2} (the machine's {yardstick:.2})",
                job.label(),
                per_point_s * 1e9,
            );
            self.notes.push(format!(
                "{}: {threads} threads ran the batch {speed_up:.3}x as fast as one; the machine's own speed-up, a pure compute loop timed in turn with them (calibration.rs), was {yardstick:.3}x",
                job.label()
            ));
            self.records.push(Record {
                threads,
                batch_s,
                per_point_s,
                ..record
            });
        }
        Ok(out)
    }

    /// The generated path's record of `table`, for the workload of `job` (a job of the nested
    /// path, whose setup is the model's): its batch is timed like the others, and must equal
    /// the nested path's batch (of the table `nested` prepares, in the workload's layout) bit
    /// for bit at every point. `finish` is that of [`workloads::generated`]. Nothing if the
    /// generated path is off or the table is not generated.
    fn measure_generated<'a>(
        &mut self,
        table: GeneratedTable,
        job: Job,
        nested: impl FnOnce() -> lieflow_core::Result<Prepared<'a>>,
        points: &PointSet,
        finish: Option<Finish>,
    ) -> Result<()> {
        if !self.generated || !GeneratedTable::all().contains(&table) {
            return Ok(());
        }
        let nested = nested()?;
        let expected = batch(&nested.work, points, job.width, None)?;
        let generated = workloads::generated(table, job.width, nested, finish)?;
        let job = Job {
            path: "generated",
            setup_s: job.setup_s + generated.setup_s,
            ..job
        };
        let out = self.measure(job, &generated, points)?;
        let differs = out
            .iter()
            .zip(&expected)
            .position(|(a, b)| a.to_bits() != b.to_bits());
        if let Some(i) = differs {
            return Err(BenchError::NotBitIdentical {
                key: job.label(),
                point: i / job.width,
                quantity: i % job.width,
                found: out[i],
                expected: expected[i],
            });
        }
        self.notes.push(format!(
            "{}: equal to the nested path bit for bit at all {} points; setup is the model, preparing the table and writing its source, and rustc -C opt-level=3 on the source ({:.3} s in all; the nested table the refused points go to is the same preparation, not counted twice)",
            job.label(),
            points.len(),
            job.setup_s
        ));
        Ok(())
    }

    /// The graph path's record of `job` (a job of the graph path): its batch and one-point
    /// latency timed interleaved with those of each engine path's preparation in `olds` (the
    /// same table; `old_outs` their batches), repeat by repeat, so that the ratios are the
    /// code's and not the machine's phase; the record takes the times against the first. Its
    /// batch must agree with each engine path's to 1e-9 (normwise, in groups of `group`).
    fn measure_graph(
        &mut self,
        job: Job,
        olds: &[(Path, Prepared<'_>)],
        old_outs: &[Vec<f64>],
        graph: &Prepared<'_>,
        points: &PointSet,
        group: usize,
    ) -> Result<Vec<f64>> {
        let width = job.width;
        let x0 = points.point(0);
        let one = |work: &PointFn<'_>| -> lieflow_core::Result<Vec<f64>> {
            let mut o = vec![0.0; width];
            work(x0, &mut o)?;
            Ok(o)
        };
        let npts = points.len() as f64;
        let mut first = None;
        for ((path, old), old_out) in olds.iter().zip(old_outs) {
            let ([old_s, graph_s], [_, out]) =
                time_interleaved([&mut || batch(&old.work, points, width, None), &mut || {
                    batch(&graph.work, points, width, None)
                }])?;
            let ([old_latency_s, graph_latency_s], _) =
                time_interleaved([&mut || one(&old.work), &mut || one(&graph.work)])?;
            let err = check_groups(&job.label(), "an engine path", &out, old_out, width, group)?;
            let path = path_key(*path);
            let count =
                |p: &Prepared<'_>| p.instructions.map_or("-".to_string(), |c| c.to_string());
            let instructions = format!("{} against {}", count(graph), count(old));
            eprintln!(
                "{:<28} against [{path}], interleaved: {:>8.1} against {:>8.1} ns/point ({:.3}x), latency {:>9.1} against {:>9.1} ns ({:.3}x), instructions {instructions}",
                job.label(),
                graph_s / npts * 1e9,
                old_s / npts * 1e9,
                graph_s / old_s,
                graph_latency_s * 1e9,
                old_latency_s * 1e9,
                graph_latency_s / old_latency_s,
            );
            self.notes.push(format!(
                "{}: timed interleaved with the {path} path's table: {:.1} against {:.1} ns per point (graph/{path} = {:.3}), latency {:.1} against {:.1} ns ({:.3}); instructions {instructions}; max normwise relative difference {err:.2e}",
                job.label(),
                graph_s / npts * 1e9,
                old_s / npts * 1e9,
                graph_s / old_s,
                graph_latency_s * 1e9,
                old_latency_s * 1e9,
                graph_latency_s / old_latency_s,
            ));
            first.get_or_insert((graph_s, graph_latency_s, out));
        }
        let (batch_s, latency_s, out) = match first {
            Some(first) => first,
            None => {
                let (batch_s, out) = time_call(|| batch(&graph.work, points, width, None))?;
                (batch_s, latency(&graph.work, points, width)?, out)
            }
        };
        let single_call_s = latency(&graph.single, points, width)?;
        self.records.push(Record {
            workload: job.workload.key(),
            model: job.model.map(RobotModel::key),
            output: job.output.map(RobotOutput::key),
            k: job.k,
            n: job.n,
            path: job.path,
            threads: 1,
            setup_s: job.setup_s,
            batch_s,
            per_point_s: batch_s / npts,
            latency_s,
            single_call_s,
            npts: points.len(),
        });
        Ok(out)
    }

    fn note_accuracy(&mut self, label: &str, against: &str, err: f64) {
        self.notes.push(format!(
            "{label}: max normwise relative error against {against}: {err:.2e}"
        ));
    }

    /// Checks the first points' `range` of each point against `reference`.
    fn check_reference(
        &mut self,
        job: &Job,
        key: &str,
        out: &[f64],
        range: std::ops::Range<usize>,
        reference: &[f64],
        group: usize,
    ) -> Result<()> {
        let per_point = range.len();
        let head = columns(&out[..REFERENCE_POINTS * job.width], job.width, range);
        let err = check_groups(
            &format!("{key} [{}]", job.path),
            "the reference values",
            &head,
            reference,
            per_point,
            group,
        )?;
        self.note_accuracy(&job.label(), "the reference (first 3 points)", err);
        Ok(())
    }

    /// Checks the nested path against the Taylor path at every point.
    fn check_paths(
        &mut self,
        key: &str,
        taylor: &[f64],
        nested: &[f64],
        per_point: usize,
        group: usize,
    ) -> Result<()> {
        let err = check_groups(key, "the Taylor path", nested, taylor, per_point, group)?;
        self.note_accuracy(
            &format!("{key} nested"),
            "the Taylor path (all points)",
            err,
        );
        Ok(())
    }

    fn push_array(&mut self, key: String, shape: Vec<usize>, data: Vec<f64>) {
        self.arrays.push(Array { key, shape, data });
    }

    fn w1(&mut self, points: &PointSet) -> Result<()> {
        for model in self.models.clone() {
            let key = robot_key("W1", model, None);
            let reference = self.reference.array(&key)?;
            let (setup_s, robot) = timed(|| Robot::new(model, RobotOutput::Look));
            let robot = robot?;
            let mut outs = Vec::new();
            let mut olds = Vec::new();
            for path in self.paths.clone() {
                let prepared = workloads::w1(&robot, path, points.point(0))?;
                let job = Job {
                    model: Some(model),
                    parallel: true,
                    ..Job::new(Workload::W1, path, 2 * W1_ORDER, setup_s + prepared.setup_s)
                };
                let out = self.measure(job, &prepared, points)?;
                self.check_reference(&job, &key, &out, 0..job.width, &reference, 2)?;
                outs.push(out);
                olds.push((path, prepared));
            }
            if let [taylor, nested] = &outs[..] {
                self.check_paths(&key, taylor, nested, 2 * W1_ORDER, 2)?;
            }
            if self.graph {
                let (system_s, system) = timed(|| System::record(robot.clone()));
                let system = system?;
                let graph = workloads::graph_lie(&system, 1..=W1_ORDER)?;
                let setup = setup_s + system_s + graph.setup_s;
                let job = Job {
                    model: Some(model),
                    ..Job::graph(Workload::W1, 2 * W1_ORDER, setup)
                };
                let out = self.measure_graph(job, &olds, &outs, &graph, points, 2)?;
                self.check_reference(&job, &key, &out, 0..job.width, &reference, 2)?;
            }
            let job = Job {
                model: Some(model),
                parallel: true,
                ..Job::new(Workload::W1, Path::Nested, 2 * W1_ORDER, setup_s)
            };
            let nested = || workloads::w1(&robot, Path::Nested, points.point(0));
            self.measure_generated(GeneratedTable::W1(model), job, nested, points, None)?;
            if model == RobotModel::Kin && self.paths.contains(&Path::Taylor) {
                self.w1_model_file(points, &key, &reference)?;
            }
            self.push_array(key, vec![points.len(), W1_ORDER, 2], outs.swap_remove(0));
        }
        Ok(())
    }

    /// The model-file target: W1 kin from [`KIN_LOOK_MODEL_FILE`] through lieflow-expr's
    /// compiled tape on the Taylor path, against the same model in Rust. Reported in the notes
    /// (the records of §11 have no selector for it); setup is parsing and compiling the file.
    fn w1_model_file(&mut self, points: &PointSet, key: &str, reference: &[f64]) -> Result<()> {
        let start = Instant::now();
        let model = ExprModel::parse(KIN_LOOK_MODEL_FILE, "kin_look.toml")?;
        let setup_s = start.elapsed().as_secs_f64();
        let work = workloads::w1(&model, Path::Taylor, points.point(0))?.work;
        let width = 2 * W1_ORDER;
        let (batch_s, out) = time_call(|| batch(&work, points, width, None))?;
        let head = &out[..REFERENCE_POINTS * width];
        let err = check_groups(key, "the reference values", head, reference, width, 2)?;
        let rust = self
            .records
            .iter()
            .find(|r| r.workload == "W1" && r.model == Some("kin") && r.path == "taylor")
            .map(|r| r.per_point_s);
        let per_point = batch_s / points.len() as f64;
        eprintln!(
            "W1/kin model file [taylor]   1 thread : {:>10.1} ns/point",
            per_point * 1e9
        );
        self.notes.push(format!(
            "W1/kin from a model file (lieflow-expr tape), Taylor path: {:.1} ns per point, setup (parse + compile) {:.1} us, max normwise relative error against the reference {err:.2e}; the same model in Rust: {} ns per point (ratio {}, target <= 3)",
            per_point * 1e9,
            setup_s * 1e6,
            rust.map_or("-".to_string(), |t| format!("{:.1}", t * 1e9)),
            rust.map_or("-".to_string(), |t| format!("{:.2}", per_point / t)),
        ));
        Ok(())
    }

    fn w1_k(&mut self, points: &PointSet) -> Result<()> {
        for model in self.models.clone() {
            let w1_reference = self.reference.array(&robot_key("W1", model, None))?;
            let (setup_s, robot) = timed(|| Robot::new(model, RobotOutput::Look));
            let robot = robot?;
            let (system_s, system) = timed(|| System::record(robot.clone()));
            let system = system?;
            for k in W1K_ORDERS {
                let key = format!("{}/{k}", robot_key("W1_k", model, None));
                let mut outs = Vec::new();
                let mut olds = Vec::new();
                for path in self
                    .paths
                    .clone()
                    .into_iter()
                    .filter(|p| k <= p.max_order())
                {
                    let prepared = workloads::w1_k(&robot, k, path, points.point(0))?;
                    let job = Job {
                        model: Some(model),
                        k: Some(k),
                        ..Job::new(Workload::W1k, path, 2, setup_s + prepared.setup_s)
                    };
                    let out = self.measure(job, &prepared, points)?;
                    if k <= W1_ORDER {
                        let reference = columns(&w1_reference, 2 * W1_ORDER, 2 * (k - 1)..2 * k);
                        self.check_reference(&job, &key, &out, 0..2, &reference, 2)?;
                    }
                    outs.push(out);
                    olds.push((path, prepared));
                }
                if self.graph {
                    let graph = workloads::graph_lie(&system, k..=k)?;
                    let job = Job {
                        model: Some(model),
                        k: Some(k),
                        ..Job::graph(Workload::W1k, 2, setup_s + system_s + graph.setup_s)
                    };
                    let out = self.measure_graph(job, &olds, &outs, &graph, points, 2)?;
                    if k <= W1_ORDER {
                        let reference = columns(&w1_reference, 2 * W1_ORDER, 2 * (k - 1)..2 * k);
                        self.check_reference(&job, &key, &out, 0..2, &reference, 2)?;
                    }
                }
                if let [taylor, nested] = &outs[..] {
                    self.check_paths(&key, taylor, nested, 2, 2)?;
                } else if k > W1_ORDER {
                    self.notes.push(format!(
                        "{key}: no reference value and no second path beyond order {W1_ORDER}"
                    ));
                }
                if !outs.is_empty() {
                    self.push_array(key, vec![points.len(), 2], outs.swap_remove(0));
                }
            }
            self.note_order_costs(model, &robot, points)?;
        }
        Ok(())
    }

    /// The order targets of the issue, as notes: t(16)/t(8) of W1_k on the Taylor path, and
    /// the cost of L_f^0..k h in evaluations of f and h on `f64` (against 2k²).
    fn note_order_costs(
        &mut self,
        model: RobotModel,
        robot: &Robot,
        points: &PointSet,
    ) -> Result<()> {
        let (eval_s, _) = time_call(|| batch(&workloads::f_and_h(robot), points, 8, None))?;
        let eval = eval_s / points.len() as f64;
        let taylor = |k: usize| {
            self.records
                .iter()
                .find(|r| {
                    r.workload == "W1_k"
                        && r.model == Some(model.key())
                        && r.k == Some(k)
                        && r.path == "taylor"
                        && r.threads == 1
                })
                .map(|r| r.per_point_s)
        };
        let mut costs = Vec::new();
        for k in W1K_ORDERS {
            if let Some(t) = taylor(k) {
                costs.push(format!("k={k}: {:.0} (2k² = {})", t / eval, 2 * k * k));
            }
        }
        self.notes.push(format!(
            "W1_k/{}: f and h on f64 cost {:.1} ns per point; L_f^0..k h on the Taylor path costs, in such evaluations: {}",
            model.key(),
            eval * 1e9,
            costs.join(", ")
        ));
        if let (Some(t8), Some(t16)) = (taylor(8), taylor(16)) {
            self.notes.push(format!(
                "W1_k/{}: t(16)/t(8) on the Taylor path = {:.2} (target <= 4.5)",
                model.key(),
                t16 / t8
            ));
        }
        Ok(())
    }

    fn w2(&mut self, points: &PointSet) -> Result<()> {
        for model in self.models.clone() {
            let key = robot_key("W2", model, None);
            let reference = self.reference.array(&key)?;
            let (setup_s, robot) = timed(|| Robot::new(model, RobotOutput::Look));
            let robot = robot?;
            let width = workloads::W2_ORDER * 2 * 6;
            let mut outs = Vec::new();
            let mut olds = Vec::new();
            for path in self.paths.clone() {
                let prepared = workloads::w2(&robot, path, points.point(0))?;
                let job = Job {
                    model: Some(model),
                    ..Job::new(Workload::W2, path, width, setup_s + prepared.setup_s)
                };
                let out = self.measure(job, &prepared, points)?;
                self.check_reference(&job, &key, &out, 0..width, &reference, 6)?;
                outs.push(out);
                olds.push((path, prepared));
            }
            if self.graph {
                let (system_s, system) = timed(|| System::record(robot.clone()));
                let system = system?;
                let graph = workloads::graph_w2(&system)?;
                let setup = setup_s + system_s + graph.setup_s;
                let job = Job {
                    model: Some(model),
                    ..Job::graph(Workload::W2, width, setup)
                };
                let out = self.measure_graph(job, &olds, &outs, &graph, points, 6)?;
                self.check_reference(&job, &key, &out, 0..width, &reference, 6)?;
            }
            if let [taylor, nested] = &outs[..] {
                self.check_paths(&key, taylor, nested, width, 6)?;
            }
            let job = Job {
                model: Some(model),
                ..Job::new(Workload::W2, Path::Nested, width, setup_s)
            };
            let nested = || workloads::w2(&robot, Path::Nested, points.point(0));
            self.measure_generated(GeneratedTable::W2(model), job, nested, points, None)?;
            self.push_array(
                key,
                vec![points.len(), workloads::W2_ORDER, 2, 6],
                outs.swap_remove(0),
            );
        }
        Ok(())
    }

    /// det against `det_ref` (one value or one per point) at every point, scaled by the
    /// products of `scale_a` (row-major A, 5 values per point with det last).
    fn check_det(
        &mut self,
        key: &str,
        against: &'static str,
        out: &[f64],
        det_ref: impl Fn(usize) -> f64,
        scale_a: &[f64],
    ) -> Result<f64> {
        let mut worst: f64 = 0.0;
        for (point, (o, a)) in out.chunks(5).zip(scale_a.chunks(5)).enumerate() {
            let err = det_error(o[4], det_ref(point), &a[..4]);
            if err.is_nan() || err > TOLERANCE {
                return Err(BenchError::Mismatch {
                    key: key.to_string(),
                    against,
                    point,
                    quantity: 0,
                    err,
                    tol: TOLERANCE,
                });
            }
            worst = worst.max(err);
        }
        Ok(worst)
    }

    fn w3(&mut self, points: &PointSet) -> Result<()> {
        for model in self.models.clone() {
            for output in RobotOutput::ALL {
                let key = robot_key("W3", model, Some(output));
                let a_ref = self.reference.array(&format!("{key}/A"))?;
                let det_ref = self.reference.array(&format!("{key}/det"))?;
                let (setup_s, robot) = timed(|| Robot::new(model, output));
                let robot = robot?;
                let mut outs = Vec::new();
                let mut olds = Vec::new();
                for path in self.paths.clone() {
                    let prepared = workloads::w3(&robot, path, points.point(0))?;
                    let job = Job {
                        model: Some(model),
                        output: Some(output),
                        ..Job::new(Workload::W3, path, 5, setup_s + prepared.setup_s)
                    };
                    let out = self.measure(job, &prepared, points)?;
                    self.check_reference(&job, &format!("{key}/A"), &out, 0..4, &a_ref, 4)?;
                    let label = format!("{key}/det [{}]", path_key(path));
                    // The reference A (5-wide, det last) for the scale of the first points.
                    let scale: Vec<f64> = a_ref
                        .chunks(4)
                        .flat_map(|a| a.iter().copied().chain([0.0]))
                        .collect();
                    let err = self.check_det(
                        &label,
                        "the reference values",
                        &out[..REFERENCE_POINTS * 5],
                        |p| det_ref[p],
                        &scale,
                    )?;
                    self.note_accuracy(&label, "the reference (first 3 points)", err);
                    // The structure of §8 at every point: det ≡ 0 (center), det = const (look).
                    let constant = match output {
                        RobotOutput::Center => 0.0,
                        RobotOutput::Look => det_ref[0],
                    };
                    let err =
                        self.check_det(&label, "the expected structure", &out, |_| constant, &out)?;
                    self.note_accuracy(&label, "its constant value (all points)", err);
                    outs.push(out);
                    olds.push((path, prepared));
                }
                if self.graph {
                    let (system_s, system) = timed(|| System::record(robot.clone()));
                    let system = system?;
                    let graph = workloads::graph_w3(&system)?;
                    let job = Job {
                        model: Some(model),
                        output: Some(output),
                        ..Job::graph(Workload::W3, 5, setup_s + system_s + graph.setup_s)
                    };
                    let out = self.measure_graph(job, &olds, &outs, &graph, points, 5)?;
                    self.check_reference(&job, &format!("{key}/A"), &out, 0..4, &a_ref, 4)?;
                }
                let job = Job {
                    model: Some(model),
                    output: Some(output),
                    ..Job::new(Workload::W3, Path::Nested, 5, setup_s)
                };
                let nested = || workloads::w3(&robot, Path::Nested, points.point(0));
                let table = GeneratedTable::W3(model, output);
                let finish = Some(workloads::decoupling_into as Finish);
                self.measure_generated(table, job, nested, points, finish)?;
                let taylor_a = columns(&outs[0], 5, 0..4);
                if let [taylor, nested] = &outs[..] {
                    let nested_a = columns(nested, 5, 0..4);
                    self.check_paths(&format!("{key}/A"), &taylor_a, &nested_a, 4, 4)?;
                    let label = format!("{key}/det");
                    let det = |p: usize| taylor[5 * p + 4];
                    let err = self.check_det(&label, "the Taylor path", nested, det, taylor)?;
                    let label = format!("{label} nested");
                    self.note_accuracy(&label, "the Taylor path (all points)", err);
                }
                let taylor = outs.swap_remove(0);
                self.push_array(format!("{key}/A"), vec![points.len(), 2, 2], taylor_a);
                self.push_array(
                    format!("{key}/det"),
                    vec![points.len()],
                    columns(&taylor, 5, 4..5),
                );
            }
        }
        Ok(())
    }

    fn w4(&mut self, points: &PointSet) -> Result<()> {
        for model in self.models.clone() {
            let key = robot_key("W4", model, None);
            let sv_d2_ref = self.reference.array(&format!("{key}/sv_d2"))?;
            let sv_aug_ref = self.reference.array(&format!("{key}/sv_aug"))?;
            let (setup_s, robot) = timed(|| Robot::new(model, RobotOutput::Look));
            let robot = robot?;
            let mut outs = Vec::new();
            for path in self.paths.clone() {
                let prepared = workloads::w4(&robot, path, points.point(0))?;
                let job = Job {
                    model: Some(model),
                    ..Job::new(Workload::W4, path, W4_WIDTH, setup_s + prepared.setup_s)
                };
                let out = self.measure(job, &prepared, points)?;
                self.check_reference(&job, &format!("{key}/sv_d2"), &out, 0..4, &sv_d2_ref, 4)?;
                self.check_reference(&job, &format!("{key}/sv_aug"), &out, 4..10, &sv_aug_ref, 6)?;
                for (point, o) in out.chunks(W4_WIDTH).enumerate() {
                    for (found, expected) in [(o[10], 4), (o[11], 5)] {
                        if found != expected as f64 {
                            return Err(BenchError::RankMismatch {
                                key: format!("{key} [{}]", path_key(path)),
                                point,
                                found: found as usize,
                                expected,
                            });
                        }
                    }
                }
                self.notes.push(format!(
                    "{}: rank_d2 = 4 and rank_aug = 5 at all {} points",
                    job.label(),
                    points.len()
                ));
                outs.push(out);
            }
            for (name, range) in [("sv_d2", 0..4), ("sv_aug", 4..10)] {
                let len = range.len();
                let first = columns(&outs[0], W4_WIDTH, range.clone());
                if let Some(nested) = outs.get(1) {
                    let second = columns(nested, W4_WIDTH, range);
                    self.check_paths(&format!("{key}/{name}"), &first, &second, len, len)?;
                }
                self.push_array(format!("{key}/{name}"), vec![points.len(), len], first);
            }
        }
        Ok(())
    }

    fn w5(&mut self) -> Result<()> {
        for n in W5_DIMS {
            let points = PointSet::family(n, SMALL_POINTS);
            self.reference
                .check_points(&format!("family/{n}"), &points)?;
            let reference = self.reference.array(&format!("W5/{n}"))?;
            let (setup_s, family) = timed(|| Family::new(n));
            let family = family?;
            let (system_s, system) = timed(|| System::record(family.clone()));
            let system = system?;
            for k in W5_ORDERS {
                let key = format!("W5/{n}/{k}");
                let mut outs = Vec::new();
                let mut olds = Vec::new();
                for path in self.paths.clone() {
                    let prepared = workloads::w5(&family, k, path, points.point(0))?;
                    let job = Job {
                        k: Some(k),
                        n: Some(n),
                        parallel: true,
                        ..Job::new(Workload::W5, path, 1, setup_s + prepared.setup_s)
                    };
                    let out = self.measure(job, &prepared, &points)?;
                    let per_k = columns(&reference, 6, k - 1..k);
                    self.check_reference(&job, &key, &out, 0..1, &per_k, 1)?;
                    outs.push(out);
                    olds.push((path, prepared));
                }
                if self.graph {
                    let graph = workloads::graph_lie(&system, k..=k)?;
                    let job = Job {
                        k: Some(k),
                        n: Some(n),
                        ..Job::graph(Workload::W5, 1, setup_s + system_s + graph.setup_s)
                    };
                    let out = self.measure_graph(job, &olds, &outs, &graph, &points, 1)?;
                    let per_k = columns(&reference, 6, k - 1..k);
                    self.check_reference(&job, &key, &out, 0..1, &per_k, 1)?;
                }
                if let [taylor, nested] = &outs[..] {
                    self.check_paths(&key, taylor, nested, 1, 1)?;
                }
                let job = Job {
                    k: Some(k),
                    n: Some(n),
                    parallel: true,
                    ..Job::new(Workload::W5, Path::Nested, 1, setup_s)
                };
                let nested = || workloads::w5(&family, k, Path::Nested, points.point(0));
                let table = GeneratedTable::W5 { n, k };
                self.measure_generated(table, job, nested, &points, None)?;
                self.push_array(key, vec![points.len()], outs.swap_remove(0));
            }
        }
        Ok(())
    }
}

/// Runs the benchmark and writes `lieflow.json` and `lieflow_arrays.json` into `options.out`.
pub fn run(options: Options) -> Result<()> {
    if options.paths.is_empty() {
        return Err(BenchError::UnknownPath {
            name: String::new(),
        });
    }
    let reference = Reference::load(&options.expected)?;
    // The calling thread is one of the pool's threads: a parallel batch starts on it at once
    // and wakes only the others, and it does not sleep while they finish.
    let pool = match options.threads {
        1 => None,
        t => Some((
            t,
            ThreadPoolBuilder::new()
                .num_threads(t)
                .use_current_thread()
                .build()?,
        )),
    };
    let mut bench = Bench {
        reference,
        pool,
        records: Vec::new(),
        arrays: Vec::new(),
        notes: Vec::new(),
        paths: options.paths.clone(),
        generated: options.generated,
        graph: options.graph,
        models: options.models.clone(),
    };
    let robot_points = PointSet::robot(ROBOT_POINTS);
    bench.reference.check_points("robot", &robot_points)?;
    for workload in &options.workloads {
        match workload {
            Workload::W1 => bench.w1(&robot_points)?,
            Workload::W1k => bench.w1_k(&robot_points)?,
            Workload::W2 => bench.w2(&robot_points)?,
            Workload::W3 => bench.w3(&robot_points)?,
            Workload::W4 => bench.w4(&robot_points.head(SMALL_POINTS))?,
            Workload::W5 => bench.w5()?,
        }
    }
    bench.notes.extend([
        "All results were checked against expected_values.json (first 3 points, normwise relative error <= 1e-9, §9) and the nested path against the Taylor path at every point; the program stops with a nonzero exit status on any mismatch.".to_string(),
        format!("Arrays are those of the {} path.", path_key(options.paths[0])),
        "setup_s is the run-time construction of the model and the computation; the models are Rust code compiled ahead of time, so code generation is the crate's build (see docs/performance.md).".to_string(),
        "latency_s is the single-thread latency of one call at point 0 of the prepared computation (CompiledBatch::eval_into, or for W4 on the nested path CompiledWords::eval_into, with one point, as one calls a lambdified or jitted function after its setup); single_call_s is one call at point 0 through the single-point API (lie_derivatives, ad_sequence, mixed_lie_derivatives, LieWord::eval_at, LieBracket), which prepares nothing and records the computation at every call. Both include their checks and allocations.".to_string(),
        "W1_k with k > 8 runs on the Taylor path only (the nested path stops at order 8).".to_string(),
        "W4 [taylor]: D2 from ad_sequence on the Taylor path, brackets as LieBracket of InputField and taylor::IteratedBracket; W4 [nested]: the ten columns one CompiledWords of LieWords; singular values by nalgebra's SVD, unscaled as §8 defines them.".to_string(),
    ]);
    std::fs::create_dir_all(&options.out).map_err(|source| BenchError::Io {
        path: options.out.clone(),
        source,
    })?;
    let summary = Summary {
        tool: "lieflow",
        version: env!("CARGO_PKG_VERSION").to_string(),
        records: &bench.records,
        notes: &bench.notes,
    };
    write_summary(&options.out.join("lieflow.json"), &summary)?;
    write_arrays(&options.out.join("lieflow_arrays.json"), &bench.arrays)?;
    eprintln!(
        "wrote {} records and {} arrays to {}",
        bench.records.len(),
        bench.arrays.len(),
        options.out.display()
    );
    Ok(())
}
