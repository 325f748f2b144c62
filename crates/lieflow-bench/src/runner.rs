//! Runs the selected workloads: builds each computation, times it, checks it, and collects
//! the records and arrays of the output files.

use std::path::PathBuf;
use std::time::Instant;

use lieflow_core::System;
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
    self, PointFn, Prepared, W1_ORDER, W1K_ORDERS, W4_WIDTH, W5_DIMS, W5_ORDERS, robot_key,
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
    /// Whether to run the generated path too, where a workload has generated tables (the
    /// graph path always runs: the arrays are its results).
    pub generated: bool,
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

/// `graph` (`false`) or `generated` (`true`).
pub fn parse_path(name: &str) -> Result<bool> {
    match name.trim().to_ascii_lowercase().as_str() {
        "graph" => Ok(false),
        "generated" => Ok(true),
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
    /// The record's path: `graph` or `generated`.
    path: &'static str,
    width: usize,
    setup_s: f64,
    parallel: bool,
}

impl Job {
    /// A job of the graph path.
    fn new(workload: Workload, width: usize, setup_s: f64) -> Self {
        Self {
            workload,
            model: None,
            output: None,
            k: None,
            n: None,
            path: "graph",
            width,
            setup_s,
            parallel: false,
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
    generated: bool,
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
        if let Some(count) = prepared.instructions {
            self.notes.push(format!(
                "{}: a compiled program of {count} instructions",
                job.label()
            ));
        }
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

    /// The generated path's record of `table`, for the workload of `job` (a job of the graph
    /// path, whose setup is the model's and its recording's): its batch is timed like the
    /// others, and must equal the graph path's batch (of the table `graph` prepares, in the
    /// workload's layout) bit for bit at every point. `finish` is that of
    /// [`workloads::generated`]. Nothing if the generated path is off or the table is not
    /// generated.
    fn measure_generated<'a>(
        &mut self,
        table: GeneratedTable,
        job: Job,
        graph: impl FnOnce() -> lieflow_core::Result<Prepared<'a>>,
        points: &PointSet,
        finish: Option<Finish>,
    ) -> Result<()> {
        if !self.generated || !GeneratedTable::all().contains(&table) {
            return Ok(());
        }
        let graph = graph()?;
        let expected = batch(&graph.work, points, job.width, None)?;
        let generated = workloads::generated(table, job.width, graph, finish)?;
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
            "{}: equal to the graph path bit for bit at all {} points; setup is the model and its recording, preparing the table and writing its source, and rustc -C opt-level=3 on the source ({:.3} s in all; the graph table the refused points go to is the same preparation, not counted twice)",
            job.label(),
            points.len(),
            job.setup_s
        ));
        Ok(())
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

    /// Checks the batch `out` of `prepared` against its single-point function at every point
    /// (normwise in groups of `group`): the compiled table against the graph's own evaluation.
    fn check_single(
        &mut self,
        job: &Job,
        prepared: &Prepared<'_>,
        out: &[f64],
        points: &PointSet,
        group: usize,
    ) -> Result<()> {
        let mut single = vec![0.0; out.len()];
        for (p, o) in single.chunks_mut(job.width).enumerate() {
            (prepared.single)(points.point(p), o)?;
        }
        let err = check_groups(
            &job.label(),
            "the single-point functions",
            out,
            &single,
            job.width,
            group,
        )?;
        self.note_accuracy(&job.label(), "the single-point functions (all points)", err);
        Ok(())
    }

    fn push_array(&mut self, key: String, shape: Vec<usize>, data: Vec<f64>) {
        self.arrays.push(Array { key, shape, data });
    }

    fn w1(&mut self, points: &PointSet) -> Result<()> {
        for model in self.models.clone() {
            let key = robot_key("W1", model, None);
            let reference = self.reference.array(&key)?;
            let (model_s, robot) = timed(|| Robot::new(model, RobotOutput::Look));
            let (system_s, system) = timed(|| System::record(robot?));
            let system = system?;
            let prepared = workloads::lie(&system, 1..=W1_ORDER)?;
            let setup_s = model_s + system_s;
            let job = Job {
                model: Some(model),
                parallel: true,
                ..Job::new(Workload::W1, 2 * W1_ORDER, setup_s + prepared.setup_s)
            };
            let out = self.measure(job, &prepared, points)?;
            self.check_reference(&job, &key, &out, 0..job.width, &reference, 2)?;
            self.check_single(&job, &prepared, &out, points, 2)?;
            let job = Job { setup_s, ..job };
            let graph = || workloads::lie(&system, 1..=W1_ORDER);
            self.measure_generated(GeneratedTable::W1(model), job, graph, points, None)?;
            if model == RobotModel::Kin {
                self.w1_model_file(points, &key, &reference)?;
            }
            self.push_array(key, vec![points.len(), W1_ORDER, 2], out);
        }
        Ok(())
    }

    /// The model-file target: W1 kin from [`KIN_LOOK_MODEL_FILE`] compiled straight into the
    /// runtime graph (lieflow-expr), against the same model in Rust recorded into its graph.
    /// Reported in the notes (the records of §11 have no selector for it); setup is parsing
    /// the file, building its graph and compiling the table.
    fn w1_model_file(&mut self, points: &PointSet, key: &str, reference: &[f64]) -> Result<()> {
        let start = Instant::now();
        let system = ExprModel::parse(KIN_LOOK_MODEL_FILE, "kin_look.toml")?
            .system()
            .clone();
        let work = workloads::lie(&system, 1..=W1_ORDER)?.work;
        let setup_s = start.elapsed().as_secs_f64();
        let width = 2 * W1_ORDER;
        let (batch_s, out) = time_call(|| batch(&work, points, width, None))?;
        let head = &out[..REFERENCE_POINTS * width];
        let err = check_groups(key, "the reference values", head, reference, width, 2)?;
        let rust = self
            .records
            .iter()
            .find(|r| r.workload == "W1" && r.model == Some("kin") && r.path == "graph")
            .map(|r| r.per_point_s);
        let per_point = batch_s / points.len() as f64;
        eprintln!(
            "W1/kin model file [graph]    1 thread : {:>10.1} ns/point",
            per_point * 1e9
        );
        self.notes.push(format!(
            "W1/kin from a model file (lieflow-expr, compiled into the runtime graph): {:.1} ns per point, setup (parse, graph, table) {:.1} us, max normwise relative error against the reference {err:.2e}; the same model in Rust: {} ns per point (ratio {}, target <= 3)",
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
            let (model_s, robot) = timed(|| Robot::new(model, RobotOutput::Look));
            let robot = robot?;
            let (system_s, system) = timed(|| System::record(robot.clone()));
            let system = system?;
            for k in W1K_ORDERS {
                let key = format!("{}/{k}", robot_key("W1_k", model, None));
                let prepared = workloads::lie(&system, k..=k)?;
                let job = Job {
                    model: Some(model),
                    k: Some(k),
                    ..Job::new(Workload::W1k, 2, model_s + system_s + prepared.setup_s)
                };
                let out = self.measure(job, &prepared, points)?;
                if k <= W1_ORDER {
                    let reference = columns(&w1_reference, 2 * W1_ORDER, 2 * (k - 1)..2 * k);
                    self.check_reference(&job, &key, &out, 0..2, &reference, 2)?;
                } else {
                    self.notes.push(format!(
                        "{key}: no reference value beyond order {W1_ORDER}; checked against the single-point functions"
                    ));
                }
                self.check_single(&job, &prepared, &out, points, 2)?;
                self.push_array(key, vec![points.len(), 2], out);
            }
            self.note_order_costs(model, &robot, points)?;
        }
        Ok(())
    }

    /// The order targets of the issue, as notes: t(16)/t(8) of W1_k, and the cost of
    /// L_f^0..k h in evaluations of f and h on `f64` (against 2k²).
    fn note_order_costs(
        &mut self,
        model: RobotModel,
        robot: &Robot,
        points: &PointSet,
    ) -> Result<()> {
        let (eval_s, _) = time_call(|| batch(&workloads::f_and_h(robot), points, 8, None))?;
        let eval = eval_s / points.len() as f64;
        let at = |k: usize| {
            self.records
                .iter()
                .find(|r| {
                    r.workload == "W1_k"
                        && r.model == Some(model.key())
                        && r.k == Some(k)
                        && r.threads == 1
                })
                .map(|r| r.per_point_s)
        };
        let mut costs = Vec::new();
        for k in W1K_ORDERS {
            if let Some(t) = at(k) {
                costs.push(format!("k={k}: {:.0} (2k² = {})", t / eval, 2 * k * k));
            }
        }
        self.notes.push(format!(
            "W1_k/{}: f and h on f64 cost {:.1} ns per point; L_f^k h costs, in such evaluations: {}",
            model.key(),
            eval * 1e9,
            costs.join(", ")
        ));
        if let (Some(t8), Some(t16)) = (at(8), at(16)) {
            self.notes.push(format!(
                "W1_k/{}: t(16)/t(8) = {:.2} (target <= 4.5)",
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
            let (model_s, robot) = timed(|| Robot::new(model, RobotOutput::Look));
            let (system_s, system) = timed(|| System::record(robot?));
            let system = system?;
            let setup_s = model_s + system_s;
            let width = workloads::W2_ORDER * 2 * 6;
            let prepared = workloads::w2(&system)?;
            let job = Job {
                model: Some(model),
                ..Job::new(Workload::W2, width, setup_s + prepared.setup_s)
            };
            let out = self.measure(job, &prepared, points)?;
            self.check_reference(&job, &key, &out, 0..width, &reference, 6)?;
            self.check_single(&job, &prepared, &out, points, 6)?;
            let job = Job { setup_s, ..job };
            let graph = || workloads::w2(&system);
            self.measure_generated(GeneratedTable::W2(model), job, graph, points, None)?;
            self.push_array(key, vec![points.len(), workloads::W2_ORDER, 2, 6], out);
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
                let (model_s, robot) = timed(|| Robot::new(model, output));
                let (system_s, system) = timed(|| System::record(robot?));
                let system = system?;
                let setup_s = model_s + system_s;
                let prepared = workloads::w3(&system)?;
                let job = Job {
                    model: Some(model),
                    output: Some(output),
                    ..Job::new(Workload::W3, 5, setup_s + prepared.setup_s)
                };
                let out = self.measure(job, &prepared, points)?;
                self.check_reference(&job, &format!("{key}/A"), &out, 0..4, &a_ref, 4)?;
                self.check_single(&job, &prepared, &out, points, 4)?;
                let label = format!("{key}/det [graph]");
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
                let job = Job { setup_s, ..job };
                let graph = || workloads::w3(&system);
                let table = GeneratedTable::W3(model, output);
                let finish = Some(workloads::decoupling_into as Finish);
                self.measure_generated(table, job, graph, points, finish)?;
                self.push_array(
                    format!("{key}/A"),
                    vec![points.len(), 2, 2],
                    columns(&out, 5, 0..4),
                );
                self.push_array(
                    format!("{key}/det"),
                    vec![points.len()],
                    columns(&out, 5, 4..5),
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
            let (model_s, robot) = timed(|| Robot::new(model, RobotOutput::Look));
            let (system_s, system) = timed(|| System::record(robot?));
            let system = system?;
            let prepared = workloads::w4(&system, points.point(0))?;
            let job = Job {
                model: Some(model),
                ..Job::new(
                    Workload::W4,
                    W4_WIDTH,
                    model_s + system_s + prepared.setup_s,
                )
            };
            let out = self.measure(job, &prepared, points)?;
            self.check_reference(&job, &format!("{key}/sv_d2"), &out, 0..4, &sv_d2_ref, 4)?;
            self.check_reference(&job, &format!("{key}/sv_aug"), &out, 4..10, &sv_aug_ref, 6)?;
            for (point, o) in out.chunks(W4_WIDTH).enumerate() {
                for (found, expected) in [(o[10], 4), (o[11], 5)] {
                    if found != expected as f64 {
                        return Err(BenchError::RankMismatch {
                            key: job.label(),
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
            for (name, range) in [("sv_d2", 0..4), ("sv_aug", 4..10)] {
                let len = range.len();
                let values = columns(&out, W4_WIDTH, range);
                self.push_array(format!("{key}/{name}"), vec![points.len(), len], values);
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
            let (model_s, family) = timed(|| Family::new(n));
            let (system_s, system) = timed(|| System::record(family?));
            let system = system?;
            let setup_s = model_s + system_s;
            for k in W5_ORDERS {
                let key = format!("W5/{n}/{k}");
                let prepared = workloads::lie(&system, k..=k)?;
                let job = Job {
                    k: Some(k),
                    n: Some(n),
                    parallel: true,
                    ..Job::new(Workload::W5, 1, setup_s + prepared.setup_s)
                };
                let out = self.measure(job, &prepared, &points)?;
                let per_k = columns(&reference, 6, k - 1..k);
                self.check_reference(&job, &key, &out, 0..1, &per_k, 1)?;
                self.check_single(&job, &prepared, &out, &points, 1)?;
                let job = Job { setup_s, ..job };
                let graph = || workloads::lie(&system, k..=k);
                let table = GeneratedTable::W5 { n, k };
                self.measure_generated(table, job, graph, &points, None)?;
                self.push_array(key, vec![points.len()], out);
            }
        }
        Ok(())
    }
}

/// Runs the benchmark and writes `lieflow.json` and `lieflow_arrays.json` into `options.out`.
pub fn run(options: Options) -> Result<()> {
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
        generated: options.generated,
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
        "All results were checked against expected_values.json (first 3 points, normwise relative error <= 1e-9, §9) and the compiled tables against the single-point functions of the recorded system at every point; the program stops with a nonzero exit status on any mismatch.".to_string(),
        "Every workload runs on the runtime form of its model (path graph): the model recorded once into a System, its tables compiled from the graph (GraphBatch), W4's columns one CompiledWords of its fields; the arrays are the graph path's. The generated path is the graph path's programs written out as Rust (GraphBatch::rust_source) and compiled into the bench.".to_string(),
        "setup_s is the run-time construction of the model, its recording into a System and the preparation of the computation; the models are Rust code compiled ahead of time, so code generation is the crate's build (see docs/performance.md).".to_string(),
        "latency_s is the single-thread latency of one call at point 0 of the prepared computation (GraphBatch::eval_into, for W4 CompiledWords::eval_into, with one point, as one calls a lambdified or jitted function after its setup); single_call_s is one call at point 0 through the single-point functions of the recorded System (lie_derivatives, ad, mixed_lie_derivatives, LieWord::eval_at), which prepare nothing else: the Taylor propagation or the bracket graphs are built at every call. Both include their checks and allocations.".to_string(),
        "W4: the ten columns one CompiledWords of LieWords of the system's fields; singular values by nalgebra's SVD, unscaled as §8 defines them.".to_string(),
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
