//! The batch functions (`lie_derivatives_batch`, `mixed_lie_derivatives_batch`,
//! `ad_sequence_batch`), the tables prepared once ([`GraphBatch`]) and the compiled Lie words
//! ([`CompiledWords`]) against their single-point functions at every point: the same values
//! (to round-off where the compiled program may sum in another order), the same errors, the
//! same behaviour on models that branch.
//!
//! The contract of a compiled table changed from `==` to round-off: L_f^k h and L_g L_f^k h
//! may be compiled on the forward-mode route (L_f^{k+1} h = (∂L_f^k h/∂x)·f as a graph), which
//! sums the same terms in another order than the single-point Taylor sweep. Those values are
//! compared by [`assert_close`], the bound of `graph_batch.rs`: max |b − s| ≤ 1e-11·(1 + max |s|)
//! per point. Equality (`==`, so ±0 equal) still holds, and is asserted, for ad_f^k g (the
//! bracket graphs are the single-point function's own), for Lie words that share no sub-word,
//! and for errors: a batch with a bad point fails with exactly the error of that point alone.

use lieflow_core::{
    CompiledWords, ControlAffine, Domain, GraphBatch, LieError, LieWord, MAX_TABLE_BYTES, Scalar,
    Signature, SplitMix64, System, SystemFields, ad_sequence, ad_sequence_batch, lie_derivatives,
    lie_derivatives_batch, mixed_lie_derivatives, mixed_lie_derivatives_batch,
};

use std::ops::RangeInclusive;
use std::sync::Mutex;

mod common;
use common::{assert_close, elementary_terms};

type Result<T> = lieflow_core::Result<T>;

/// Which drift a [`Model`] has.
#[derive(Clone, Copy, PartialEq, Debug)]
enum Kind {
    /// Every elementary function with a graph rule, constants on either side, constant
    /// components: compiled.
    Smooth,
    /// [`Kind::Smooth`] plus a branch and `abs`: the recording has a guard, so its graph does
    /// not hold everywhere, and the batch goes point by point (recorded at each point).
    Branching,
    /// h₁ = x₃ + 0·x₁/(x₂ − 1/2) (a parameter set to zero) and h₂ = x₁ + 1/x₂. At x₂ = 1/2,
    /// h₁ is 0/0 = NaN on `f64` (the recording folds 0·x₁ to 0 but keeps 0/(x₂ − 1/2)); at
    /// x₂ = 0, h₂ is infinite.
    Pole,
}

/// A system on ℝ³ with two inputs and two outputs.
#[derive(Clone)]
struct Model {
    signature: Signature,
    kind: Kind,
}

impl Model {
    fn new(kind: Kind) -> Result<Self> {
        let domain = Domain::cube(3, 1.0)?;
        let signature =
            Signature::new("model", &["a", "b", "c"], &["u", "v"], &["y", "z"], domain)?;
        Ok(Self { signature, kind })
    }
}

impl ControlAffine for Model {
    fn signature(&self) -> &Signature {
        &self.signature
    }

    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        let (a, b, c) = (x[0], x[1], x[2]);
        if self.kind == Kind::Pole {
            f.copy_from_slice(&[b, S::from(0.5), -a]);
            return;
        }
        let [s, e, l, r] = elementary_terms(a, b, c);
        let t = (a * 0.4).asin() + (b * 0.3).acos() + c.atan() + c.asinh() - (c * c + 2.0).acosh()
            + (a * 0.3).atanh()
            + b.cosh();
        f[0] = s + e / (b * b + 1.0) - (c * c + 2.0).recip() - S::from(3.0) / (a * a + 1.0);
        // Operations that do not commute, also on swapped operands (a − b is in e): merging
        // them would be wrong.
        let (p, q) = (a * a + 1.0, b * b + 1.0);
        let swapped = (b - a) * 0.25 + (p / q - q / p) * 0.1;
        f[1] = l * 0.3 - r * 0.1 + S::from(2.0) - a / 4.0 + swapped;
        f[2] = -(t * 0.2) - c + S::from(0.5) - (S::from(1.5) - b);
        if self.kind == Kind::Branching {
            let branch = if a > b { a - b } else { (b - a) * 2.0 };
            f[0] += branch.abs() * 0.1;
        }
    }

    fn input_fields<S: Scalar>(&self, x: &[S], g: &mut [S]) {
        let zero = S::zero();
        if self.kind == Kind::Pole {
            g.copy_from_slice(&[S::one(), zero, zero, zero, zero, S::one()]);
            return;
        }
        // g₁ = e₁ (constant), g₂ = (sin b, a·c, 1).
        g[..3].copy_from_slice(&[S::one(), zero, zero]);
        g[3..].copy_from_slice(&[x[1].sin(), x[0] * x[2], S::one()]);
    }

    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        match self.kind {
            Kind::Pole => {
                y[0] = x[2] + x[0] * 0.0 / (x[1] - 0.5);
                y[1] = x[0] + x[1].recip();
            }
            _ => {
                y[0] = x[0] * x[1].sin() + x[2];
                y[1] = (x[0] * x[0] + x[2]).cos();
            }
        }
    }
}

/// The runtime form of the model of `kind` that follows it across its branches
/// ([`System::record`]: recorded again on the other side of a branch).
fn recorded(kind: Kind) -> Result<System> {
    System::record(Model::new(kind)?)
}

/// `count` seeded points in [−0.8, 0.8)³, one after the other.
fn points(count: usize, seed: u64) -> Vec<f64> {
    let mut rng = SplitMix64::new(seed);
    (0..3 * count)
        .map(|_| -0.8 + 1.6 * rng.next_unit())
        .collect()
}

/// The tables of [`lie_derivatives`] at every point, laid out as [`lie_derivatives_batch`]
/// says.
fn lie_one_by_one(model: &Model, xs: &[f64], order: usize) -> Result<Vec<f64>> {
    let mut all = Vec::new();
    for x in xs.chunks(3) {
        all.extend_from_slice(lie_derivatives(model, x, order)?.transpose().as_slice());
    }
    Ok(all)
}

/// The tables of [`ad_sequence`] at every point, laid out as [`ad_sequence_batch`] says.
fn ad_one_by_one(model: &Model, xs: &[f64], order: usize) -> Result<Vec<f64>> {
    let mut all = Vec::new();
    for x in xs.chunks(3) {
        for table in ad_sequence(model, x, order)? {
            all.extend_from_slice(table.as_slice());
        }
    }
    Ok(all)
}

/// The tables of [`mixed_lie_derivatives`] at every point, laid out as
/// [`mixed_lie_derivatives_batch`] says.
fn mixed_one_by_one(model: &Model, xs: &[f64], order: usize) -> Result<Vec<f64>> {
    let mut all = Vec::new();
    for x in xs.chunks(3) {
        for table in mixed_lie_derivatives(model, x, order)? {
            all.extend_from_slice(table.transpose().as_slice());
        }
    }
    Ok(all)
}

/// Asserts `batch == single` entry by entry (so ±0 count as equal), naming the first entry
/// that differs.
fn assert_equal(batch: &[f64], single: &[f64], what: &str) {
    assert_eq!(batch.len(), single.len(), "{what}: length");
    for (i, (b, s)) in batch.iter().zip(single).enumerate() {
        assert!(
            b == s,
            "{what}: entry {i} is {b:e} in the batch, {s:e} alone"
        );
    }
}

/// An error as text: errors that carry a NaN (the point, its value) are not equal to
/// themselves, their text is.
fn text(result: Result<Vec<f64>>) -> String {
    match result {
        Ok(values) => panic!("expected an error, got {} values", values.len()),
        Err(e) => format!("{e:?}"),
    }
}

/// `eval` of the points of `xs` (three states each) before point `split` on one thread and of
/// the others on a second, the results joined.
fn on_two_threads(
    xs: &[f64],
    split: usize,
    eval: impl Fn(&[f64]) -> Result<Vec<f64>> + Sync,
) -> Result<Vec<f64>> {
    let halves = std::thread::scope(|s| {
        let (a, b) = xs.split_at(split * 3);
        let first = s.spawn(|| eval(a));
        let second = s.spawn(|| eval(b));
        [first.join(), second.join()]
    });
    let mut joined = Vec::new();
    for half in halves {
        joined.extend(half.unwrap_or_else(|panic| std::panic::resume_unwind(panic))?);
    }
    Ok(joined)
}

#[test]
fn batches_equal_single_points() -> Result<()> {
    // 300 points: whole groups and a remainder of 12 (a batch compiles from 256 points on);
    // the branching model's 300 points and 37 points go one by one.
    for (count, kind) in [
        (300, Kind::Smooth),
        (300, Kind::Branching),
        (37, Kind::Smooth),
    ] {
        let xs = points(count, 11);
        let model = Model::new(kind)?;
        for order in [0, 2, 4] {
            let what = |t: &str| format!("{t}, {kind:?}, {count} points, order {order}");
            let batch = ad_sequence_batch(&model, &xs, order)?;
            assert_equal(
                &batch,
                &ad_one_by_one(&model, &xs, order)?,
                &what("ad_f^k g"),
            );
            let batch = mixed_lie_derivatives_batch(&model, &xs, order)?;
            let single = mixed_one_by_one(&model, &xs, order)?;
            assert_close(&batch, &single, (order + 1) * 4, &what("L_g L_f^k h"));
        }
        for order in [0, 3, 6] {
            let batch = lie_derivatives_batch(&model, &xs, order)?;
            let single = lie_one_by_one(&model, &xs, order)?;
            let what = format!("L_f^k h, {kind:?}, {count} points, order {order}");
            assert_close(&batch, &single, (order + 1) * 2, &what);
        }
    }
    Ok(())
}

#[test]
fn a_point_on_a_pole_fails_the_batch_with_its_own_error() -> Result<()> {
    let model = Model::new(Kind::Pole)?;
    let mut xs = points(300, 13);
    // Point 40 (in the first group of 64) on either pole.
    for pole in [0.5, 0.0] {
        xs[40 * 3 + 1] = pole;
        for order in 0..=3 {
            let alone = mixed_lie_derivatives(&model, &xs[120..123], order).unwrap_err();
            assert!(matches!(alone, LieError::NonFinite { .. }), "{alone:?}");
            let batch = mixed_lie_derivatives_batch(&model, &xs, order).unwrap_err();
            assert_eq!(batch, alone, "L_g L_f^k h, order {order}, pole {pole}");
            let alone = lie_derivatives(&model, &xs[120..123], order).unwrap_err();
            assert!(matches!(alone, LieError::NonFinite { .. }), "{alone:?}");
            let batch = lie_derivatives_batch(&model, &xs, order).unwrap_err();
            assert_eq!(batch, alone, "L_f^k h, order {order}, pole {pole}");
        }
    }
    // Without the poles, the same batch is computed, and L_g₁ h₂ = ∂(x₁ + 1/x₂)/∂x₁ = 1
    // everywhere.
    xs[40 * 3 + 1] = 0.25;
    let batch = mixed_lie_derivatives_batch(&model, &xs, 0)?;
    assert_close(
        &batch,
        &mixed_one_by_one(&model, &xs, 0)?,
        4,
        "pole-free batch",
    );
    assert!(batch.chunks(4).all(|t| t[2] == 1.0));
    Ok(())
}

/// h₁ of [`Kind::Smooth`] at (0.3, −0.2, 0.1): a·sin b + c.
fn inner_value() -> f64 {
    0.3 * (-0.2f64).sin() + 0.1
}

/// A model whose drift and first output add a value computed by a batch of its own (L_f^0 h₁
/// of the smooth model at (0.3, −0.2, 0.1), a compiled [`GraphBatch`] evaluated at every call
/// of `drift` and `output`): f = (b + v/10, 1/2 + 1/(100·(b − 1/2)), −a), g = (e₁, e₃),
/// h = (c + v, a·b). The drift has a pole at b = 1/2.
struct CallingBatch {
    signature: Signature,
    inner: GraphBatch,
    /// The values the inner batch gave, call by call (NaN for a failed call).
    seen: Mutex<Vec<f64>>,
}

impl CallingBatch {
    /// The inner batch's value, recorded in `seen`; NaN (which fails the outer computation)
    /// if it failed.
    fn inner(&self) -> f64 {
        let value = self
            .inner
            .eval(&[0.3, -0.2, 0.1])
            .map_or(f64::NAN, |v| v[0]);
        self.seen
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .push(value);
        value
    }

    /// The values the inner batch has given so far.
    fn seen(&self) -> Vec<f64> {
        self.seen
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .clone()
    }
}

impl ControlAffine for CallingBatch {
    fn signature(&self) -> &Signature {
        &self.signature
    }

    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        let v = self.inner();
        f[0] = x[1] + v * 0.1;
        f[1] = S::from(0.5) + (x[1] - 0.5).recip() * 0.01;
        f[2] = -x[0];
    }

    fn input_fields<S: Scalar>(&self, _x: &[S], g: &mut [S]) {
        let (zero, one) = (S::zero(), S::one());
        g.copy_from_slice(&[one, zero, zero, zero, zero, one]);
    }

    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        let v = self.inner();
        y[0] = x[2] + v;
        y[1] = x[0] * x[1];
    }
}

#[test]
fn a_model_that_runs_a_batch_of_its_own_in_a_failed_point_gets_its_answer() -> Result<()> {
    let inner = GraphBatch::lie_derivatives(&recorded(Kind::Smooth)?, 0..=0)?;
    assert!(inner.is_compiled());
    let v = inner.eval(&[0.3, -0.2, 0.1])?[0];
    assert!((v - inner_value()).abs() <= 1e-15, "{v}");
    let model = CallingBatch {
        signature: Model::new(Kind::Smooth)?.signature,
        inner,
        seen: Mutex::new(Vec::new()),
    };
    let mut xs = points(100, 5);

    // A table of the model's graph: the inner value is a constant of the recording, and the
    // values are the single points' and the closed forms L_f^0 h₁ = c + v, L_f h₁ = −a,
    // L_f² h₁ = −b − v/10.
    let table = GraphBatch::lie_derivatives(&System::snapshot(&model)?, 0..=2)?;
    assert!(table.is_compiled());
    let alone = |x: &[f64]| lie_derivatives(&model, x, 2);
    let batch = table.eval(&xs)?;
    for (p, x) in xs.chunks(3).enumerate() {
        let single = alone(x)?.transpose();
        let block = &batch[p * 6..(p + 1) * 6];
        assert_close(block, single.as_slice(), 6, "no pole");
        let want = [x[2] + v, -x[0], -x[1] - v * 0.1];
        for (k, want) in want.iter().enumerate() {
            assert!(
                (block[2 * k] - want).abs() <= 1e-14,
                "point {p}, L_f^{k} h₁"
            );
        }
    }
    // On the pole (point 70, in the second group of 64): the single point's error.
    xs[70 * 3 + 1] = 0.5;
    let failed = table.eval(&xs).unwrap_err();
    assert!(matches!(failed, LieError::NonFinite { .. }), "{failed:?}");
    assert_eq!(failed, alone(&xs[210..213]).unwrap_err());

    // Compiled words of the model: a point the program refuses is recomputed by
    // LieWord::eval_at, which records the model there; the model's own batch then runs
    // inside the outer program's run, on slots of its own, and gets its answer.
    let fields = SystemFields(&model);
    let word = [LieWord::Generator(0)];
    xs[70 * 3 + 1] = 0.25;
    let columns = CompiledWords::new(&fields, &word, &xs[..3])?;
    assert!(columns.is_compiled());
    let values = columns.eval(&xs)?;
    for (p, x) in xs.chunks(3).enumerate() {
        assert_equal(
            &values[p * 3..p * 3 + 3],
            &word[0].eval_at(&fields, x)?,
            "f without the pole",
        );
        assert!(
            (values[p * 3] - (x[1] + v * 0.1)).abs() <= 1e-15,
            "point {p}"
        );
    }
    xs[70 * 3 + 1] = 0.5;
    let before = model.seen().len();
    let failed = columns.eval(&xs).unwrap_err();
    let during = model.seen()[before..].to_vec();
    assert!(!during.is_empty(), "no inner batch ran in the fallback");
    assert!(
        during.iter().all(|&d| d.to_bits() == v.to_bits()),
        "the inner batch gave {during:?} inside the fallback, {v} alone"
    );
    assert!(matches!(failed, LieError::NonFinite { .. }), "{failed:?}");
    assert_eq!(failed, word[0].eval_at(&fields, &xs[210..213]).unwrap_err());
    Ok(())
}

#[test]
fn bad_batches_are_errors() -> Result<()> {
    let model = Model::new(Kind::Smooth)?;
    let mut xs = points(300, 14);
    let short = &xs[..29];
    for result in [
        lie_derivatives_batch(&model, short, 2),
        mixed_lie_derivatives_batch(&model, short, 2),
        ad_sequence_batch(&model, short, 2),
    ] {
        assert!(
            matches!(result, Err(LieError::DimensionMismatch { .. })),
            "{result:?}"
        );
    }
    assert_eq!(lie_derivatives_batch(&model, &[], 2)?, vec![]);
    assert_eq!(ad_sequence_batch(&model, &[], 2)?, vec![]);
    assert_eq!(mixed_lie_derivatives_batch(&model, &[], 2)?, vec![]);
    // Orders are bounded by the memory of the table alone (the single-point functions' bound
    // is tested in the workspace's edge_cases.rs): the batches meet it before any point is
    // computed.
    let max = |per_order: usize| MAX_TABLE_BYTES / (8 * per_order + 64) - 1;
    assert_eq!(
        ad_sequence_batch(&model, &xs, max(6) + 1),
        Err(LieError::OrderTooHigh {
            order: max(6) + 1,
            max: max(6)
        })
    );
    assert_eq!(
        mixed_lie_derivatives_batch(&model, &xs, usize::MAX),
        Err(LieError::OrderTooHigh {
            order: usize::MAX,
            max: max(4)
        })
    );
    // A NaN in point 295 (in the remainder after the groups), and in point 0 (the first):
    // the error of that point alone.
    for at in [295 * 3 + 2, 1] {
        xs[at] = f64::NAN;
        let p = at / 3;
        let x = &xs[3 * p..3 * p + 3];
        for (batch, alone) in [
            (
                lie_derivatives_batch(&model, &xs, 2),
                lie_derivatives(&model, x, 2).map(|_| vec![]),
            ),
            (
                ad_sequence_batch(&model, &xs, 2),
                ad_sequence(&model, x, 2).map(|_| vec![]),
            ),
            (
                mixed_lie_derivatives_batch(&model, &xs, 2),
                mixed_lie_derivatives(&model, x, 2).map(|_| vec![]),
            ),
        ] {
            let (batch, alone) = (text(batch), text(alone));
            assert!(
                batch.starts_with(&format!("NonFinitePoint {{ index: {}", at % 3)),
                "{batch}"
            );
            assert_eq!(batch, alone);
        }
        xs[at] = 0.5;
    }
    Ok(())
}

/// The three tables of the single-point functions at every point of `xs`, of the orders in
/// `orders` only, each laid out as a [`GraphBatch`] of those orders says.
fn tables_of_orders(
    model: &Model,
    xs: &[f64],
    orders: RangeInclusive<usize>,
) -> Result<[Vec<f64>; 3]> {
    let (lo, hi) = (*orders.start(), *orders.end());
    let [mut lie, mut mixed, mut ad] = [Vec::new(), Vec::new(), Vec::new()];
    for x in xs.chunks(3) {
        let table = lie_derivatives(model, x, hi)?;
        for k in orders.clone() {
            lie.extend(table.row(k).iter());
        }
        for table in &mixed_lie_derivatives(model, x, hi)?[lo..] {
            mixed.extend_from_slice(table.transpose().as_slice());
        }
        for table in &ad_sequence(model, x, hi)?[lo..] {
            ad.extend_from_slice(table.as_slice());
        }
    }
    Ok([lie, mixed, ad])
}

#[test]
fn a_table_of_a_range_of_orders_holds_those_orders_of_the_single_points() -> Result<()> {
    // 140 points (two groups of 64 and a remainder of 12), compiled, for the smooth model; 60
    // point by point (recorded again on the other side of the branch) for the branching one.
    for (kind, count) in [(Kind::Smooth, 140), (Kind::Branching, 60)] {
        let model = Model::new(kind)?;
        let system = recorded(kind)?;
        let xs = points(count, 21);
        for (lo, hi) in [(0, 0), (1, 1), (0, 2), (1, 3), (2, 2), (3, 3), (1, 4)] {
            let [lie, mixed, ad] = tables_of_orders(&model, &xs, lo..=hi)?;
            let tables = [
                GraphBatch::lie_derivatives(&system, lo..=hi)?,
                GraphBatch::mixed_lie_derivatives(&system, lo..=hi)?,
                GraphBatch::ad(&system, lo..=hi)?,
            ];
            for (((table, single), per_order), name) in tables
                .iter()
                .zip([lie, mixed, ad])
                .zip([2, 4, 6])
                .zip(["lie", "mixed", "ad"])
            {
                let what = format!("{name}, {kind:?}, orders {lo}..={hi}");
                assert_eq!(table.orders(), lo..=hi, "{what}");
                assert_eq!(table.width(), (hi + 1 - lo) * per_order, "{what}");
                assert_eq!(table.is_compiled(), kind == Kind::Smooth, "{what}");
                let batch = table.eval(&xs)?;
                match name {
                    "ad" => assert_equal(&batch, &single, &what),
                    _ => assert_close(&batch, &single, table.width(), &what),
                }
            }
        }
    }
    // A point on the pole fails a compiled table of orders 1..=2 with its own error.
    let pole = Model::new(Kind::Pole)?;
    let mut xs = points(100, 22);
    let table = GraphBatch::lie_derivatives(&System::snapshot(&pole)?, 1..=2)?;
    assert!(table.is_compiled());
    xs[50 * 3 + 1] = 0.5;
    let alone = lie_derivatives(&pole, &xs[150..153], 2).unwrap_err();
    assert_eq!(table.eval(&xs).unwrap_err(), alone);
    // No orders, or orders whose table exceeds the memory bound: errors.
    let system = recorded(Kind::Smooth)?;
    assert_eq!(
        GraphBatch::ad(&system, RangeInclusive::new(3, 2)).err(),
        Some(LieError::EmptyOrders {
            lowest: 3,
            highest: 2
        })
    );
    let max = MAX_TABLE_BYTES / (8 * 2 + 64) - 1;
    assert_eq!(
        GraphBatch::lie_derivatives(&system, max + 1..=max + 1).err(),
        Some(LieError::OrderTooHigh {
            order: max + 1,
            max
        })
    );
    Ok(())
}

#[test]
fn batches_of_every_size_equal_single_points() -> Result<()> {
    // Groups of 64 points, then nothing, one point alone, a group of up to 8 or a group of up
    // to 64, the last two padded: 1 to 70 points, and more (long programs, which run on
    // groups of 128, are tested in `compiled.rs`).
    let model = Model::new(Kind::Smooth)?;
    let xs = points(191, 18);
    let table = GraphBatch::mixed_lie_derivatives(&System::snapshot(&model)?, 0..=2)?;
    assert!(table.is_compiled());
    let single = mixed_one_by_one(&model, &xs, 2)?;
    let width = table.width();
    assert_eq!(width, 3 * 4);
    for count in (1..=70).chain([127, 128, 129, 160, 161, 168, 169, 191]) {
        let batch = table.eval(&xs[..3 * count])?;
        let what = format!("{count} points");
        assert_close(&batch, &single[..count * width], width, &what);
    }
    // A point on the pole, or NaN, in a group of 64 (65 points: the first), as the last point
    // alone (65: the last), in a short group (69: lane 2 of 5, and its last lane), or in a
    // padded group of 64 (100: lanes 0 and 35 of 36), fails the batch with its own error.
    let pole = Model::new(Kind::Pole)?;
    let table = GraphBatch::mixed_lie_derivatives(&System::snapshot(&pole)?, 0..=0)?;
    assert!(table.is_compiled());
    for (count, at) in [(65, 0), (65, 64), (69, 66), (69, 68), (100, 64), (100, 99)] {
        let mut bad = xs[..3 * count].to_vec();
        for (index, value) in [(1, 0.5), (2, f64::NAN)] {
            let saved = bad[3 * at + index];
            bad[3 * at + index] = value;
            let alone = mixed_lie_derivatives(&pole, &bad[3 * at..3 * at + 3], 0).map(|_| vec![]);
            // Compared as text: the NaN in the error is not equal to itself.
            assert_eq!(text(table.eval(&bad)), text(alone), "{count}, {at}");
            bad[3 * at + index] = saved;
        }
        assert_close(
            &table.eval(&bad)?,
            &mixed_one_by_one(&pole, &bad, 0)?,
            4,
            &format!("{count} points without the pole"),
        );
    }
    Ok(())
}

#[test]
fn a_graph_batch_is_prepared_once_and_shared_by_threads() -> Result<()> {
    let xs = points(40, 15);
    for (kind, compiled) in [(Kind::Smooth, true), (Kind::Branching, false)] {
        let model = Model::new(kind)?;
        let system = recorded(kind)?;
        let table = GraphBatch::ad(&system, 0..=3)?;
        assert_eq!(table.is_compiled(), compiled);
        assert_eq!(table.width(), 4 * 3 * 2);
        // Prepared explicitly, it is compiled for 40 points too; the values are the
        // single-point ones (ad_f^k g: the same operations, `==`).
        let serial = table.eval(&xs)?;
        assert_equal(
            &serial,
            &ad_one_by_one(&model, &xs, 3)?,
            "prepared ad_f^k g",
        );
        let mut into = vec![f64::NAN; serial.len()];
        table.eval_into(&xs, &mut into)?;
        assert_equal(&into, &serial, "eval_into");
        assert!(matches!(
            table.eval_into(&xs, &mut into[1..]),
            Err(LieError::DimensionMismatch { .. })
        ));
        // Two threads share the one prepared table; each point is computed by the same
        // operations whichever group it is in.
        let parallel = on_two_threads(&xs, 20, |half| table.eval(half))?;
        assert_equal(&parallel, &serial, "two threads");
        let mixed = GraphBatch::mixed_lie_derivatives(&system, 0..=2)?;
        assert_eq!(mixed.is_compiled(), compiled);
        let single = mixed_one_by_one(&model, &xs, 2)?;
        let parallel = on_two_threads(&xs, 13, |half| mixed.eval(half))?;
        assert_close(&mixed.eval(&xs)?, &single, 12, "prepared L_g L_f^k h");
        assert_close(&parallel, &single, 12, "L_g L_f^k h on two threads");
    }
    // The point a model is recorded at is checked.
    let model = Model::new(Kind::Smooth)?;
    assert!(matches!(
        System::recorded_at(&model, &[0.0, f64::INFINITY, 0.0]),
        Err(LieError::NonFinitePoint { index: 1, .. })
    ));
    assert!(matches!(
        System::recorded_at(&model, &[0.0; 2]),
        Err(LieError::DimensionMismatch { .. })
    ));
    Ok(())
}

/// Words of depth 0 to 3 in (f, g₁, g₂): the fields, ad_f g₁, [g₁, g₂], ad_f² g₂,
/// [ad_f g₁, ad_f g₂] and [g₂, [f, [g₁, g₂]]] (the last two share sub-words with the others).
fn words() -> Vec<LieWord> {
    let (f, g1, g2) = (
        LieWord::Generator(0),
        LieWord::Generator(1),
        LieWord::Generator(2),
    );
    vec![
        f.clone(),
        g1.clone(),
        g2.clone(),
        LieWord::ad(0, 1, 1),
        LieWord::bracket(g1.clone(), g2.clone()),
        LieWord::ad(0, 2, 2),
        LieWord::bracket(LieWord::ad(0, 1, 1), LieWord::ad(0, 1, 2)),
        LieWord::bracket(g2.clone(), LieWord::bracket(f, LieWord::bracket(g1, g2))),
    ]
}

/// The words' values at every point by [`LieWord::eval_at`], laid out as
/// [`CompiledWords::eval`] says; the first error if there is one.
fn words_one_by_one(model: &Model, words: &[LieWord], xs: &[f64]) -> Result<Vec<f64>> {
    let mut all = Vec::new();
    for x in xs.chunks(3) {
        for word in words {
            all.extend(word.eval_at(&SystemFields(model), x)?);
        }
    }
    Ok(all)
}

#[test]
fn compiled_words_equal_single_points() -> Result<()> {
    let all = words();
    // The first six share no sub-word but the generators: their values are `==`
    // LieWord::eval_at's; with the last two, shared brackets are built once and summed as
    // the graph's builder merged them, to round-off.
    let disjoint = &all[..6];
    // 140 points: two groups of 64 and a remainder of 12.
    let xs = points(140, 16);
    for (kind, compiled) in [(Kind::Smooth, true), (Kind::Branching, false)] {
        let model = Model::new(kind)?;
        let fields = SystemFields(&model);
        for (words, exact) in [(disjoint, true), (&all[..], false)] {
            let what = |t: &str| format!("{t}, {kind:?}, {} words", words.len());
            let columns = CompiledWords::new(&fields, words, &xs[..3])?;
            assert_eq!(columns.is_compiled(), compiled, "{}", what("compiled"));
            assert_eq!(columns.width(), words.len() * 3);
            assert_eq!(columns.words(), words);
            let width = columns.width();
            let serial = columns.eval(&xs)?;
            let single = words_one_by_one(&model, words, &xs)?;
            if exact || !compiled {
                assert_equal(&serial, &single, &what("words"));
            } else {
                assert_close(&serial, &single, width, &what("words"));
            }
            let parallel = on_two_threads(&xs, 70, |half| columns.eval(half))?;
            assert_equal(&parallel, &serial, &what("words on two threads"));
            // One point at a time, as a control loop calls it.
            let mut one = vec![f64::NAN; width];
            for (x, expected) in xs.chunks(3).zip(serial.chunks(width)).take(5) {
                columns.eval_into(x, &mut one)?;
                assert_equal(&one, expected, &what("words at one point"));
            }
        }
    }
    Ok(())
}

#[test]
fn compiled_words_fail_as_their_single_points_do() -> Result<()> {
    let model = Model::new(Kind::Smooth)?;
    let fields = SystemFields(&model);
    let words = words();
    let mut xs = points(300, 17);
    // A reference to a family is a family.
    let columns = CompiledWords::new(&fields, &words, &xs[..3])?;
    assert!(columns.is_compiled());
    // asin(0.4 a) is NaN for a = 3 (f is not finite there): point 40 is in the first group
    // of 64, point 295 in the remainder.
    for at in [40, 295] {
        xs[at * 3] = 3.0;
        let x = xs[at * 3..at * 3 + 3].to_vec();
        let alone = words[0].eval_at(&fields, &x).unwrap_err();
        assert!(matches!(alone, LieError::NonFinite { .. }), "{alone:?}");
        assert_eq!(columns.eval(&xs).unwrap_err(), alone);
        xs[at * 3] = 0.5;
    }
    // Points with a NaN, batches of partial points, outputs of the wrong length.
    xs[100 * 3 + 1] = f64::NAN;
    assert_eq!(
        text(columns.eval(&xs)),
        text(words[0].eval_at(&fields, &xs[300..303]))
    );
    assert!(matches!(
        columns.eval(&xs),
        Err(LieError::NonFinitePoint { index: 1, .. })
    ));
    assert!(matches!(
        columns.eval(&xs[..29]),
        Err(LieError::DimensionMismatch { .. })
    ));
    let mut out = vec![0.0; columns.width() - 1];
    assert!(matches!(
        columns.eval_into(&xs[..3], &mut out),
        Err(LieError::DimensionMismatch { .. })
    ));
    assert_eq!(columns.eval(&[])?, vec![]);
    // A word of depth 9 is compiled like any other and equals its single points.
    let deep = (0..9).fold(LieWord::Generator(1), |w, _| {
        LieWord::bracket(LieWord::Generator(0), w)
    });
    let prepared = CompiledWords::new(SystemFields(&model), std::slice::from_ref(&deep), &xs[..3])?;
    assert!(prepared.is_compiled());
    assert_equal(
        &prepared.eval(&xs[..6])?,
        &[
            deep.eval_at(&fields, &xs[..3])?,
            deep.eval_at(&fields, &xs[3..6])?,
        ]
        .concat(),
        "a word of depth 9",
    );
    // Words the family does not have, and bad points to compile at.
    for (bad, at) in [
        (LieWord::Generator(3), &xs[..3]),
        (LieWord::Generator(0), &xs[..2]),
        (LieWord::Generator(0), &xs[300..303]),
    ] {
        let expected =
            match CompiledWords::new(SystemFields(&model), std::slice::from_ref(&bad), at) {
                Err(e) => e,
                Ok(_) => panic!("{bad:?} at {at:?} was accepted"),
            };
        // Compared as text: the NaN point's error holds a NaN.
        let alone = bad.eval_at(&fields, at).unwrap_err();
        assert_eq!(format!("{alone:?}"), format!("{expected:?}"));
    }
    Ok(())
}

#[test]
fn compiled_words_of_no_words_still_check_their_points() -> Result<()> {
    // No words: no values, and the points are still checked, as LieWord::eval_at checks
    // them (CompiledWords' docs: "the point is checked also when there are no words").
    let model = Model::new(Kind::Smooth)?;
    let fields = SystemFields(&model);
    let mut xs = points(300, 17);
    let none = CompiledWords::new(&fields, &[], &xs[..3])?;
    assert_eq!(none.width(), 0);
    assert_eq!(none.eval(&xs[..6])?, vec![]);
    xs[100 * 3 + 1] = f64::NAN;
    let checked = none.eval(&xs);
    assert!(
        matches!(checked, Err(LieError::NonFinitePoint { index: 1, .. })),
        "ENGINE BUG: CompiledWords of no words accepts a NaN point: {checked:?} \
         (compiled: {}); the single point checks it",
        none.is_compiled()
    );
    Ok(())
}

/// ẋ = (b, 0), g = e₁, y = b: nothing reads the state a.
struct UnreadState(Signature);

impl ControlAffine for UnreadState {
    fn signature(&self) -> &Signature {
        &self.0
    }
    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        f.copy_from_slice(&[x[1], S::zero()]);
    }
    fn input_fields<S: Scalar>(&self, _x: &[S], g: &mut [S]) {
        g.copy_from_slice(&[S::one(), S::zero()]);
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        y[0] = x[1];
    }
}

#[test]
fn a_nan_in_a_state_nothing_reads_fails_the_batch_as_a_single_point() -> Result<()> {
    // The docs: a point whose state is not finite is computed by the single-point function,
    // whose error (NonFinitePoint) is the batch's — also for a state the compiled program
    // never loads (here a, read by neither f, g nor h; and every state, for a constant word).
    let model = UnreadState(Signature::new(
        "unread",
        &["a", "b"],
        &["u"],
        &["y"],
        Domain::cube(2, 1.0)?,
    )?);
    let mut xs: Vec<f64> = (0..600).map(|i| f64::from(i) / 600.0).collect();
    xs[2 * 50] = f64::NAN;
    let alone = text(lie_derivatives(&model, &xs[100..102], 2).map(|_| vec![]));
    assert_eq!(alone, "NonFinitePoint { index: 0, value: NaN }");
    let system = System::snapshot(&model)?;
    let mut failures = Vec::new();
    for (what, result) in [
        (
            "GraphBatch L_f^k h",
            GraphBatch::lie_derivatives(&system, 0..=2)?.eval(&xs),
        ),
        (
            "GraphBatch L_g L_f^k h",
            GraphBatch::mixed_lie_derivatives(&system, 0..=1)?.eval(&xs),
        ),
        (
            "GraphBatch ad_f^k g",
            GraphBatch::ad(&system, 0..=1)?.eval(&xs),
        ),
        (
            "lie_derivatives_batch",
            lie_derivatives_batch(&model, &xs, 2),
        ),
        ("ad_sequence_batch", ad_sequence_batch(&model, &xs, 1)),
        (
            "CompiledWords [g]",
            CompiledWords::new(SystemFields(&model), &[LieWord::Generator(1)], &xs[..2])?.eval(&xs),
        ),
    ] {
        match result {
            Err(e) if format!("{e:?}") == alone => {}
            other => failures.push(format!("{what}: {:?}", other.map(|v| v.len()))),
        }
    }
    assert!(
        failures.is_empty(),
        "ENGINE BUG: a NaN in a state the compiled program does not read is accepted \
         (single point: {alone}):\n{}",
        failures.join("\n")
    );
    Ok(())
}

/// A system without states or inputs: y = 1/2.
struct Empty(Signature);

impl ControlAffine for Empty {
    fn signature(&self) -> &Signature {
        &self.0
    }
    fn drift<S: Scalar>(&self, _x: &[S], _f: &mut [S]) {}
    fn input_fields<S: Scalar>(&self, _x: &[S], _g: &mut [S]) {}
    fn output<S: Scalar>(&self, _x: &[S], y: &mut [S]) {
        y.fill(S::from(0.5));
    }
}

#[test]
fn a_system_without_states_has_empty_batches() -> Result<()> {
    let signature = Signature::new("empty", &[], &[], &["y"], Domain::cube(0, 1.0)?)?;
    let empty = Empty(signature);
    let system = System::snapshot(&empty)?;
    // The number of points of a batch of states of dimension 0 is undefined: no points.
    let table = GraphBatch::lie_derivatives(&system, 0..=2)?;
    assert_eq!(table.width(), 3);
    assert_eq!(table.eval(&[])?, vec![]);
    assert_eq!(GraphBatch::ad(&system, 0..=2)?.eval(&[])?, vec![]);
    assert_eq!(lie_derivatives_batch(&empty, &[], 2)?, vec![]);
    assert_eq!(ad_sequence_batch(&empty, &[], 2)?, vec![]);
    assert_eq!(mixed_lie_derivatives_batch(&empty, &[], 1)?, vec![]);
    // A batch of states of dimension 0 with values in it is not a batch.
    assert!(matches!(
        lie_derivatives_batch(&empty, &[0.5], 2),
        Err(LieError::DimensionMismatch { .. })
    ));
    Ok(())
}

/// A system on ℝ with no input: ẋ = sin x, y = x².
struct NoInput(Signature);

impl ControlAffine for NoInput {
    fn signature(&self) -> &Signature {
        &self.0
    }
    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        f[0] = x[0].sin();
    }
    fn input_fields<S: Scalar>(&self, _x: &[S], _g: &mut [S]) {}
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        y[0] = x[0] * x[0];
    }
}

#[test]
fn empty_tables_still_check_their_points() -> Result<()> {
    let system = NoInput(Signature::new(
        "no input",
        &["x"],
        &[],
        &["y"],
        Domain::cube(1, 1.0)?,
    )?);
    // L_g L_f^k h and ad_f^k g have no entries without inputs, but a NaN point is still an
    // error, as at a single point (300 points: compiled).
    let mut xs: Vec<f64> = (0..300).map(|i| f64::from(i) / 300.0).collect();
    assert_eq!(mixed_lie_derivatives_batch(&system, &xs, 2)?, vec![]);
    assert_eq!(ad_sequence_batch(&system, &xs, 2)?, vec![]);
    xs[290] = f64::NAN;
    // The errors carry the NaN, so they are compared as text.
    let batch = mixed_lie_derivatives_batch(&system, &xs, 2);
    assert!(
        matches!(batch, Err(LieError::NonFinitePoint { index: 0, .. })),
        "{batch:?}"
    );
    let alone = mixed_lie_derivatives(&system, &xs[290..291], 2).map(|_| vec![]);
    assert_eq!(text(batch), text(alone));
    let alone = ad_sequence(&system, &xs[290..291], 2).map(|_| vec![]);
    assert_eq!(text(ad_sequence_batch(&system, &xs, 2)), text(alone));
    Ok(())
}

/// ẋ = (x₂, −x₁), g = (1, 0), y = x₁ + √0·x₂: √ has an infinite derivative at 0, but √0 of
/// the constant 0 is the constant 0, whose derivative is zero — y = x₁ on the recording.
struct SingularConstant(Signature);

impl ControlAffine for SingularConstant {
    fn signature(&self) -> &Signature {
        &self.0
    }
    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        f.copy_from_slice(&[x[1], -x[0]]);
    }
    fn input_fields<S: Scalar>(&self, _x: &[S], g: &mut [S]) {
        g.copy_from_slice(&[S::one(), S::zero()]);
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        y[0] = x[0] + S::zero().sqrt() * x[1];
    }
}

#[test]
fn a_constant_with_an_infinite_derivative_is_a_constant_in_batches_and_single_points() -> Result<()>
{
    // On nested duals √0 carried an infinite derivative (0·∞ = NaN in L_f h); recorded, it is
    // the constant 0, and y = x₁ exactly: L_f^k y cycles through a, b, −a, −b and
    // L_g L_f^k y through 1, 0, −1, 0, in the batch (300 points: compiled) as at single points.
    let signature = Signature::new(
        "singular",
        &["a", "b"],
        &["u"],
        &["y"],
        Domain::cube(2, 1.0)?,
    )?;
    let system = SingularConstant(signature);
    let xs: Vec<f64> = (0..600).map(|i| f64::from(i) / 600.0 - 0.4).collect();
    let order = 5;
    let lie = lie_derivatives_batch(&system, &xs, order)?;
    let mixed = mixed_lie_derivatives_batch(&system, &xs, order)?;
    for (p, x) in xs.chunks(2).enumerate() {
        let (a, b) = (x[0], x[1]);
        let cycle = [a, b, -a, -b];
        let single = lie_derivatives(&system, x, order)?;
        let tables = mixed_lie_derivatives(&system, x, order)?;
        // To round-off: the Taylor sweep divides coefficient k by k and multiplies it by k!.
        let close = |got: f64, want: f64, what: &str| {
            assert!(
                (got - want).abs() <= 1e-15,
                "point {p}, {what}: {got:e} vs {want:e}"
            );
        };
        for k in 0..=order {
            close(
                lie[p * (order + 1) + k],
                cycle[k % 4],
                &format!("L_f^{k} y"),
            );
            close(single[(k, 0)], cycle[k % 4], &format!("L_f^{k} y alone"));
            let want = [1.0, 0.0, -1.0, 0.0][k % 4];
            close(mixed[p * (order + 1) + k], want, &format!("L_g L_f^{k} y"));
            close(tables[k][(0, 0)], want, &format!("L_g L_f^{k} y alone"));
        }
    }
    Ok(())
}
