//! The batch functions whose nested path runs a compiled program (`lie_derivatives_batch`,
//! `ad_sequence_batch`, `mixed_lie_derivatives_batch`, and [`CompiledWords`]) against their
//! single-point functions at every point: the same values, the same errors, the same
//! behaviour on models that branch.

use lieflow_core::{
    CompiledBatch, CompiledWords, ControlAffine, Domain, LieError, LieWord, Path, Scalar,
    Signature, SplitMix64, SystemFields, ad_sequence, ad_sequence_batch, lie_derivatives,
    lie_derivatives_batch, mixed_lie_derivatives, mixed_lie_derivatives_batch,
};

use std::ops::RangeInclusive;

mod common;
use common::elementary_terms;

type Result<T> = lieflow_core::Result<T>;

/// Which drift a [`Model`] has.
#[derive(Clone, Copy, PartialEq)]
enum Kind {
    /// Every elementary function with a tape rule, constants on either side, constant
    /// components: compiled.
    Smooth,
    /// [`Kind::Smooth`] plus a branch and `abs`: the model reads values, and the batch goes
    /// point by point.
    Branching,
    /// h₁ = x₃ + 0·x₁/(x₂ − 1/2) (a parameter set to zero) and h₂ = x₁ + 1/x₂. At x₂ = 1/2,
    /// h₁ is 0/0 = NaN on `f64`, and so is its derivative along g₁ = e₁; at x₂ = 0 the
    /// derivative of h₂ is 1 + (−∞)·0 = NaN. A folded program would give x₃, 0 and 1.
    Pole,
}

/// A system on ℝ³ with two inputs and two outputs.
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
        // g₁ = e₁ (constant: its dual parts are exact zeros), g₂ = (sin b, a·c, 1).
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

/// `count` seeded points in [−0.8, 0.8)³, one after the other.
fn points(count: usize, seed: u64) -> Vec<f64> {
    let mut rng = SplitMix64::new(seed);
    (0..3 * count)
        .map(|_| -0.8 + 1.6 * rng.next_unit())
        .collect()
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
fn compiled_batches_equal_single_points() -> Result<()> {
    // 300 points: whole groups and a remainder of 12 (a batch compiles from 256 points
    // on); 37 points go one by one.
    for (count, kind) in [
        (300, Kind::Smooth),
        (300, Kind::Branching),
        (37, Kind::Smooth),
    ] {
        let xs = points(count, 11);
        let model = Model::new(kind)?;
        for order in 0..=4 {
            let batch = ad_sequence_batch(&model, &xs, order)?;
            assert_equal(&batch, &ad_one_by_one(&model, &xs, order)?, "ad_f^k g");
            let batch = mixed_lie_derivatives_batch(&model, &xs, order)?;
            assert_equal(
                &batch,
                &mixed_one_by_one(&model, &xs, order)?,
                "L_g L_f^k h",
            );
        }
        for order in [0, 1, 3, 6] {
            let batch = lie_derivatives_batch(&model, &xs, order)?;
            let mut single = Vec::new();
            for x in xs.chunks(3) {
                let table = lie_derivatives(&model, x, order)?;
                single.extend_from_slice(table.transpose().as_slice());
            }
            assert_equal(&batch, &single, "L_f^k h");
        }
    }
    Ok(())
}

#[test]
fn taylor_batches_are_the_single_point_taylor_values() -> Result<()> {
    let xs = points(9, 12);
    let model = Model::new(Kind::Smooth)?;
    let batch = ad_sequence_batch(&model, &xs, 3)?;
    for (x, block) in xs.chunks(3).zip(batch.chunks(4 * 6)) {
        let tables = ad_sequence(&model, x, 3)?;
        let single: Vec<f64> = tables.iter().flat_map(|t| t.as_slice().to_vec()).collect();
        assert_equal(block, &single, "ad_f^k g, Taylor");
    }
    let batch = mixed_lie_derivatives_batch(&model, &xs, 2)?;
    for (x, block) in xs.chunks(3).zip(batch.chunks(3 * 4)) {
        let tables = mixed_lie_derivatives(&model, x, 2)?;
        let single: Vec<f64> = tables
            .iter()
            .flat_map(|t| t.transpose().as_slice().to_vec())
            .collect();
        assert_equal(block, &single, "L_g L_f^k h, Taylor");
    }
    Ok(())
}

#[test]
fn a_point_on_a_pole_fails_the_batch_with_its_own_error() -> Result<()> {
    let model = Model::new(Kind::Pole)?;
    let mut xs = points(300, 13);
    // Point 40 (in the first group of 64) on either pole.
    // From order 1 on, the recording evaluates the calls of the order below on duals, and the
    // folded zeros' checks come from those calls.
    for pole in [0.5, 0.0] {
        xs[40 * 3 + 1] = pole;
        for order in 0..=3 {
            let alone = mixed_lie_derivatives(&model, &xs[120..123], order).unwrap_err();
            assert!(matches!(alone, LieError::NonFinite { .. }), "{alone:?}");
            let batch = mixed_lie_derivatives_batch(&model, &xs, order).unwrap_err();
            assert_eq!(batch, alone, "L_g L_f^k h, order {order}, pole {pole}");
            let alone = lie_derivatives(&model, &xs[120..123], order).unwrap_err();
            let batch = lie_derivatives_batch(&model, &xs, order).unwrap_err();
            assert_eq!(batch, alone, "L_f^k h, order {order}, pole {pole}");
        }
    }
    // Without the poles, the same batch is computed, and L_g₁ h₂ = 1 everywhere.
    xs[40 * 3 + 1] = 0.25;
    let batch = mixed_lie_derivatives_batch(&model, &xs, 0)?;
    assert_equal(
        &batch,
        &mixed_one_by_one(&model, &xs, 0)?,
        "pole-free batch",
    );
    assert!(batch.chunks(4).all(|t| t[2] == 1.0));
    Ok(())
}

/// The [`Kind::Pole`] model, whose first output adds a value computed by a batch of its own:
/// L_f^0 h₁ of the smooth model at a fixed point, evaluated at every call of `output`.
struct CallingBatch<'a> {
    pole: Model,
    inner: CompiledBatch<'a, Model>,
    inner_calls: std::sync::atomic::AtomicUsize,
}

impl ControlAffine for CallingBatch<'_> {
    fn signature(&self) -> &Signature {
        self.pole.signature()
    }

    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        self.pole.drift(x, f);
    }

    fn input_fields<S: Scalar>(&self, x: &[S], g: &mut [S]) {
        self.pole.input_fields(x, g);
    }

    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        self.pole.output(x, y);
        // A failed inner batch makes the output NaN, which fails the outer computation.
        let inner = self.inner.eval(&[0.3, -0.2, 0.1]);
        self.inner_calls
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        y[0] += inner.map_or(f64::NAN, |v| v[0]);
    }
}

#[test]
fn a_model_that_runs_a_batch_of_its_own_in_a_failed_point_gets_its_answer() -> Result<()> {
    // The outer batch falls back to the single point at the pole, while it runs; the model's
    // own batch then runs inside it, on slots of its own.
    let smooth = Model::new(Kind::Smooth)?;
    let inner = CompiledBatch::lie_derivatives(&smooth, 0..=0, Path::Nested, &[0.3, -0.2, 0.1])?;
    assert!(inner.is_compiled());
    let model = CallingBatch {
        pole: Model::new(Kind::Pole)?,
        inner,
        inner_calls: 0.into(),
    };
    let mut xs = points(100, 5);
    let table = CompiledBatch::lie_derivatives(&model, 0..=2, Path::Nested, &xs[..3])?;
    assert!(table.is_compiled());
    let alone = |x: &[f64]| lie_derivatives(&model, x, 2);
    // Without the pole: the single points' values, with the inner value as a constant.
    let batch = table.eval(&xs)?;
    for (p, x) in xs.chunks(3).enumerate() {
        let single = alone(x)?.transpose();
        assert_equal(&batch[p * 6..(p + 1) * 6], single.as_slice(), "no pole");
    }
    // On the pole (point 70, in the second group of 64): the single point's error.
    xs[70 * 3 + 1] = 0.5;
    let calls = || model.inner_calls.load(std::sync::atomic::Ordering::Relaxed);
    let before = calls();
    let failed = table.eval(&xs).unwrap_err();
    // The program never calls the model: the calls were the fallback's, inside the batch.
    assert!(calls() > before, "no inner batch ran in the fallback");
    assert_eq!(failed, alone(&xs[210..213]).unwrap_err());
    Ok(())
}

#[test]
fn bad_batches_are_errors() -> Result<()> {
    let model = Model::new(Kind::Smooth)?;
    let mut xs = points(300, 14);
    let short = &xs[..29];
    for path in [Path::Nested, Path::Taylor] {
        assert!(matches!(
            ad_sequence_batch(&model, short, 2, path),
            Err(LieError::DimensionMismatch { .. })
        ));
        assert!(matches!(
            mixed_lie_derivatives_batch(&model, short, 2, path),
            Err(LieError::DimensionMismatch { .. })
        ));
        assert!(matches!(
            ad_sequence_batch(&model, &xs, path.max_order() + 1, path),
            Err(LieError::OrderTooHigh { .. })
        ));
        assert_eq!(ad_sequence_batch(&model, &[], 2, path).unwrap(), vec![]);
        assert_eq!(
            mixed_lie_derivatives_batch(&model, &[], 2, path).unwrap(),
            vec![]
        );
    }
    // A NaN in point 295 (in the remainder after the groups), and in point 0 (where
    // the program is recorded).
    for at in [295 * 3 + 2, 1] {
        xs[at] = f64::NAN;
        let expected = LieError::NonFinitePoint {
            index: at % 3,
            value: f64::NAN,
        };
        for result in [
            ad_sequence_batch(&model, &xs, 2),
            mixed_lie_derivatives_batch(&model, &xs, 2),
        ] {
            let err = result.unwrap_err();
            assert!(
                matches!(err, LieError::NonFinitePoint { index, .. } if index == at % 3),
                "{err:?}, expected {expected:?}"
            );
        }
        xs[at] = 0.5;
    }
    Ok(())
}

/// The three tables of the single-point functions at every point of `xs`, of the orders in
/// `orders` only, each laid out as a [`CompiledBatch`] of those orders says.
fn tables_of_orders(
    model: &Model,
    xs: &[f64],
    orders: RangeInclusive<usize>,
    path: Path,
) -> Result<[Vec<f64>; 3]> {
    let (lo, hi) = (*orders.start(), *orders.end());
    let [mut lie, mut mixed, mut ad] = [Vec::new(), Vec::new(), Vec::new()];
    for x in xs.chunks(3) {
        let table = lie_derivatives(model, x, hi, path)?;
        for k in orders.clone() {
            lie.extend(table.row(k).iter());
        }
        for table in &mixed_lie_derivatives(model, x, hi, path)?[lo..] {
            mixed.extend_from_slice(table.transpose().as_slice());
        }
        for table in &ad_sequence(model, x, hi, path)?[lo..] {
            ad.extend_from_slice(table.as_slice());
        }
    }
    Ok([lie, mixed, ad])
}

#[test]
fn a_table_of_a_range_of_orders_holds_those_orders_of_the_single_points() -> Result<()> {
    // 300 points on the nested path (compiled, or point by point for the branching model) and
    // 40 on the Taylor path (L_f^k h through the sweep, which starts at order 0).
    for (kind, path, count) in [
        (Kind::Smooth, Path::Nested, 300),
        (Kind::Branching, Path::Nested, 300),
        (Kind::Smooth, Path::Taylor, 40),
    ] {
        let model = Model::new(kind)?;
        let xs = points(count, 21);
        let at = &xs[..3];
        for (lo, hi) in [(0, 0), (1, 1), (0, 2), (1, 3), (2, 2), (3, 3), (1, 4)] {
            let [lie, mixed, ad] = tables_of_orders(&model, &xs, lo..=hi, path)?;
            let tables = [
                CompiledBatch::lie_derivatives(&model, lo..=hi, path, at)?,
                CompiledBatch::mixed_lie_derivatives(&model, lo..=hi, path, at)?,
                CompiledBatch::ad_sequence(&model, lo..=hi, path, at)?,
            ];
            let per_order = [2, 4, 6];
            for (((table, single), per_order), name) in tables
                .iter()
                .zip([lie, mixed, ad])
                .zip(per_order)
                .zip(["lie", "mixed", "ad"])
            {
                let what = format!("{name}, orders {lo}..={hi}, {per_order} values per order");
                assert_eq!(table.orders(), lo..=hi);
                assert_eq!(table.width(), (hi + 1 - lo) * per_order, "{what}");
                // The Taylor path compiles its sweep of L_f^k h from order 1 on.
                let compiled =
                    kind == Kind::Smooth && (path == Path::Nested || (name == "lie" && hi >= 1));
                assert_eq!(table.is_compiled(), compiled, "{what}");
                assert_equal(&table.eval(&xs)?, &single, &what);
            }
        }
    }
    // A point on the pole fails a compiled table of orders 1..=2 with its own error.
    let pole = Model::new(Kind::Pole)?;
    let mut xs = points(100, 22);
    let table = CompiledBatch::lie_derivatives(&pole, 1..=2, Path::Nested, &xs[..3])?;
    assert!(table.is_compiled());
    xs[50 * 3 + 1] = 0.5;
    let alone = lie_derivatives(&pole, &xs[150..153], 2).unwrap_err();
    assert_eq!(table.eval(&xs).unwrap_err(), alone);
    // No orders, or orders beyond the nested path's: errors.
    let model = Model::new(Kind::Smooth)?;
    assert!(matches!(
        CompiledBatch::ad_sequence(&model, RangeInclusive::new(3, 2), Path::Nested, &xs[..3]),
        Err(LieError::EmptyOrders {
            lowest: 3,
            highest: 2
        })
    ));
    assert!(matches!(
        CompiledBatch::lie_derivatives(&model, 9..=9, Path::Nested, &xs[..3]),
        Err(LieError::OrderTooHigh { order: 9, .. })
    ));
    Ok(())
}

#[test]
fn batches_of_every_size_equal_single_points() -> Result<()> {
    // Groups of 64 points, then nothing, one point alone, a group of up to 8 or a group of up
    // to 64, the last two padded: 1 to 70 points, and more (long programs, which run on
    // groups of 128, are tested in `compiled.rs`).
    let model = Model::new(Kind::Smooth)?;
    let xs = points(191, 18);
    let table = CompiledBatch::mixed_lie_derivatives(&model, 0..=2, Path::Nested, &xs[..3])?;
    assert!(table.is_compiled());
    let single = mixed_one_by_one(&model, &xs, 2)?;
    let width = table.width();
    for count in (1..=70).chain([127, 128, 129, 160, 161, 168, 169, 191]) {
        let batch = table.eval(&xs[..3 * count])?;
        assert_equal(&batch, &single[..count * width], &format!("{count} points"));
    }
    // A point on the pole, or NaN, in a group of 64 (65 points: the first), as the last point
    // alone (65: the last), in a short group (69: lane 2 of 5, and its last lane), or in a
    // padded group of 64 (100: lanes 0 and 35 of 36), fails the batch with its own error.
    let pole = Model::new(Kind::Pole)?;
    let table = CompiledBatch::mixed_lie_derivatives(&pole, 0..=0, Path::Nested, &xs[..3])?;
    assert!(table.is_compiled());
    for (count, at) in [(65, 0), (65, 64), (69, 66), (69, 68), (100, 64), (100, 99)] {
        let mut bad = xs[..3 * count].to_vec();
        for (index, value) in [(1, 0.5), (2, f64::NAN)] {
            let saved = bad[3 * at + index];
            bad[3 * at + index] = value;
            let alone = mixed_lie_derivatives(&pole, &bad[3 * at..3 * at + 3], 0).unwrap_err();
            // Compared as text: the NaN in the error is not equal to itself.
            let batch = table.eval(&bad).unwrap_err();
            assert_eq!(format!("{batch:?}"), format!("{alone:?}"), "{count}, {at}");
            bad[3 * at + index] = saved;
        }
        assert_equal(
            &table.eval(&bad)?,
            &mixed_one_by_one(&pole, &bad, 0)?,
            &format!("{count} points without the pole"),
        );
    }
    Ok(())
}

#[test]
fn a_compiled_batch_is_prepared_once_and_shared_by_threads() -> Result<()> {
    let xs = points(40, 15);
    for (kind, compiled) in [(Kind::Smooth, true), (Kind::Branching, false)] {
        let model = Model::new(kind)?;
        let table = CompiledBatch::ad_sequence(&model, 0..=3, Path::Nested, &xs[..3])?;
        assert_eq!(table.is_compiled(), compiled);
        assert_eq!(table.width(), 4 * 3 * 2);
        // Prepared explicitly, it is compiled for 40 points too; the values are the
        // single-point ones.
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
        let parallel = on_two_threads(&xs, 20, |half| table.eval(half))?;
        assert_equal(&parallel, &serial, "two threads");
        let mixed = CompiledBatch::mixed_lie_derivatives(&model, 0..=2, Path::Nested, &xs[..3])?;
        assert_eq!(mixed.is_compiled(), compiled);
        assert_equal(
            &mixed.eval(&xs)?,
            &mixed_one_by_one(&model, &xs, 2)?,
            "prepared L_g L_f^k h",
        );
    }
    // The point it is prepared at is checked.
    let model = Model::new(Kind::Smooth)?;
    assert!(matches!(
        CompiledBatch::lie_derivatives(&model, 0..=2, Path::Nested, &[0.0, f64::INFINITY, 0.0]),
        Err(LieError::NonFinitePoint { index: 1, .. })
    ));
    assert!(matches!(
        CompiledBatch::lie_derivatives(&model, 0..=2, Path::Nested, &[0.0; 2]),
        Err(LieError::DimensionMismatch { .. })
    ));
    Ok(())
}

/// Words of depth 0 to 3 in (f, g₁, g₂): the fields, ad_f g₁, [g₁, g₂], ad_f² g₂,
/// [ad_f g₁, ad_f g₂] and [g₂, [f, [g₁, g₂]]].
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
    let words = words();
    // 300 points: whole groups and a remainder of 12.
    let xs = points(300, 16);
    for (kind, compiled) in [(Kind::Smooth, true), (Kind::Branching, false)] {
        let model = Model::new(kind)?;
        let fields = SystemFields(&model);
        let columns = CompiledWords::new(fields, &words, &xs[..3])?;
        assert_eq!(columns.is_compiled(), compiled);
        assert_eq!(columns.width(), words.len() * 3);
        assert_eq!(columns.words(), &words[..]);
        let serial = columns.eval(&xs)?;
        assert_equal(&serial, &words_one_by_one(&model, &words, &xs)?, "words");
        let parallel = on_two_threads(&xs, 150, |half| columns.eval(half))?;
        assert_equal(&parallel, &serial, "words on two threads");
        // One point at a time, as a control loop calls it.
        let mut one = vec![f64::NAN; columns.width()];
        for (x, expected) in xs.chunks(3).zip(serial.chunks(columns.width())).take(5) {
            columns.eval_into(x, &mut one)?;
            assert_equal(&one, expected, "words at one point");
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
    // No words: no values, and the points are still checked.
    let none = CompiledWords::new(&fields, &[], &xs[..3])?;
    assert_eq!(none.eval(&xs[..6])?, vec![]);
    assert!(matches!(
        none.eval(&xs),
        Err(LieError::NonFinitePoint { index: 1, .. })
    ));
    // A word of depth 9 is prepared like any other and equals its single points.
    let deep = (0..9).fold(LieWord::Generator(1), |w, _| {
        LieWord::bracket(LieWord::Generator(0), w)
    });
    let prepared = CompiledWords::new(SystemFields(&model), std::slice::from_ref(&deep), &xs[..3])?;
    assert_eq!(
        prepared.eval(&xs[..6])?,
        [
            deep.eval_at(&fields, &xs[..3])?,
            deep.eval_at(&fields, &xs[3..6])?
        ]
        .concat()
    );
    // Words the family does not have, and bad points to prepare at.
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
    let Ok(signature) = Signature::new("empty", &[], &[], &["y"], Domain::cube(0, 1.0)?) else {
        // Signatures need a state: nothing to batch.
        return Ok(());
    };
    let empty = Empty(signature);
    for path in [Path::Nested, Path::Taylor] {
        let table = CompiledBatch::lie_derivatives(&empty, 0..=2, path, &[])?;
        match path {
            Path::Nested => assert_eq!(table.eval(&[])?, vec![]),
            // The Taylor batch needs n ≥ 1 (the number of points is undefined).
            Path::Taylor => assert!(matches!(
                table.eval(&[]),
                Err(LieError::DimensionMismatch { .. })
            )),
        }
        assert_eq!(ad_sequence_batch(&empty, &[], 2, path)?, vec![]);
        assert_eq!(mixed_lie_derivatives_batch(&empty, &[], 1, path)?, vec![]);
    }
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
    let text = |e: LieError| format!("{e:?}");
    for path in [Path::Nested, Path::Taylor] {
        let alone = mixed_lie_derivatives(&system, &xs[290..291], 2, path).unwrap_err();
        let batch = mixed_lie_derivatives_batch(&system, &xs, 2, path).unwrap_err();
        assert!(matches!(batch, LieError::NonFinitePoint { index: 0, .. }));
        assert_eq!(text(batch), text(alone));
        let alone = ad_sequence(&system, &xs[290..291], 2, path).unwrap_err();
        let batch = ad_sequence_batch(&system, &xs, 2, path).unwrap_err();
        assert_eq!(text(batch), text(alone));
    }
    Ok(())
}

/// ẋ = (x₂, −x₁), g = (1, 0), y = x₁ + √0·x₂: √ has an infinite derivative at the constant 0,
/// so on duals L_f h and L_g h are NaN (0·∞), though y itself is finite.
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
fn a_constant_with_an_infinite_derivative_fails_the_batch_as_a_single_point() -> Result<()> {
    let signature = Signature::new(
        "singular",
        &["a", "b"],
        &["u"],
        &["y"],
        Domain::cube(2, 1.0)?,
    )?;
    let system = SingularConstant(signature);
    let xs: Vec<f64> = (0..600).map(|i| f64::from(i) / 600.0 - 0.4).collect();
    // From order 1 on the derivatives come from the calls of the order below, in which √0 is
    // not folded to the constant 0.
    for order in 1..=3 {
        let alone = lie_derivatives(&system, &xs[..2], order).unwrap_err();
        assert!(matches!(alone, LieError::NonFinite { .. }), "{alone:?}");
        let batch = lie_derivatives_batch(&system, &xs, order).unwrap_err();
        assert_eq!(
            format!("{batch:?}"),
            format!("{alone:?}"),
            "L_f^k h, order {order}"
        );
    }
    for order in 0..=2 {
        let alone = mixed_lie_derivatives(&system, &xs[..2], order).unwrap_err();
        let batch = mixed_lie_derivatives_batch(&system, &xs, order).unwrap_err();
        assert_eq!(
            format!("{batch:?}"),
            format!("{alone:?}"),
            "L_g L_f^k h, order {order}"
        );
    }
    Ok(())
}
