//! The coefficient-at-a-time sweep behind `taylor::lie_derivatives` (orders ≥ 2) against
//! closed forms and against the Picard passes of `taylor::lie_series`.

use lieflow_core::taylor::{lie_derivatives, lie_series};
use lieflow_core::{Scalar, SmoothMap};

mod common;
use common::elementary_terms;

/// A map given by a generic function.
struct Map<F> {
    n_in: usize,
    n_out: usize,
    f: F,
}

/// Stands for a generic `fn eval<S: Scalar>(x, out)`: one impl per concrete map below.
trait Eval {
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]);
}

impl<F: Eval> SmoothMap for Map<F> {
    fn dim_in(&self) -> usize {
        self.n_in
    }
    fn dim_out(&self) -> usize {
        self.n_out
    }
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        self.f.eval(x, out);
    }
}

/// ẋ = x²: x(t) = x₀/(1 − x₀t), so L_f^k x = k! x₀^{k+1}.
struct Square;
impl Eval for Square {
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        out[0] = x[0] * x[0];
    }
}

/// h(x) = x.
struct Identity;
impl Eval for Identity {
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        out.copy_from_slice(x);
    }
}

/// ẋ₁ = x₂, ẋ₂ = −x₁ with h = exp(x₁): not closed, but every operation of the tape is used by
/// [`Everything`]; here the rotation gives L_f^k x₁ = x₁, x₂, −x₁, −x₂, … .
struct Rotation;
impl Eval for Rotation {
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        out[0] = x[1];
        out[1] = -x[0];
    }
}

/// A drift on ℝ³ using every elementary function with a tape rule, constants on either side,
/// a branch on the primal value, and constant components.
struct Everything;
impl Eval for Everything {
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        let (a, b, c) = (x[0], x[1], x[2]);
        let [s, e, l, r] = elementary_terms(a, b, c);
        let t = (a * 0.4).asin() + (b * 0.3).acos() + c.atan() + a.atan2(b + 3.0)
            - b.atan2(a * 0.1)
            + c.asinh()
            + (c * c + 2.0).acosh()
            + (a * 0.3).atanh()
            + b.cosh();
        let branch = if a > b { a - b } else { (b - a) * 2.0 };
        out[0] = s + e / (b * b + 1.0) - (c * c + 2.0).recip() + branch.abs() % 1.7;
        out[1] = l * 0.3 - r * 0.1 + (a * b).recip() * 0.01 + S::from(2.0) - a % b;
        out[2] = t * 0.2 - c + S::from(0.5);
    }
}

/// [`Everything`] without what reads a value (the branch, `abs`, `%`, `atan2`), plus
/// negation and constants divided by states: a batch records it once and replays it.
struct Smooth;
impl Eval for Smooth {
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        let (a, b, c) = (x[0], x[1], x[2]);
        let [s, e, l, r] = elementary_terms(a, b, c);
        let t = (a * 0.4).asin()
            + (b * 0.3).acos()
            + c.atan()
            + c.asinh()
            + (c * c + 2.0).acosh()
            + (a * 0.3).atanh()
            + b.cosh();
        out[0] = s + e / (b * b + 1.0) - (c * c + 2.0).recip() - S::from(3.0) / (a * a + 1.0);
        out[1] = l * 0.3 - r * 0.1 + (a * b).recip() * 0.01 + S::from(2.0) - a / 4.0;
        out[2] = -(t * 0.2) - c + S::from(0.5) - (S::from(1.5) - b);
    }
}

/// A two-output function of ℝ³ for [`Everything`].
struct Outputs;
impl Eval for Outputs {
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        out[0] = x[0] * x[1].sin() + x[2];
        out[1] = S::from(1.25);
    }
}

/// A drift that calls a spherical Bessel function, which has no tape rule.
struct Bessel;
impl Eval for Bessel {
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        out[0] = x[0].sph_j0() + x[1];
        out[1] = -x[0];
    }
}

/// A drift whose evaluation calls the engine on `f64` (a nested call during a recording).
struct Nested;
impl Eval for Nested {
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        let inner = Map {
            n_in: 1,
            n_out: 1,
            f: Square,
        };
        let h = Map {
            n_in: 1,
            n_out: 1,
            f: Identity,
        };
        let l3 = lie_derivatives(&inner, &h, &[0.5], 3).map_or(f64::NAN, |t| t[(3, 0)]);
        out[0] = x[1] * l3;
        out[1] = -x[0].sin();
    }
}

fn map<F: Eval>(n_in: usize, n_out: usize, f: F) -> Map<F> {
    Map { n_in, n_out, f }
}

fn factorial(k: usize) -> f64 {
    (1..=k).map(|i| i as f64).product()
}

#[test]
fn square_matches_the_closed_form() {
    let (f, h) = (map(1, 1, Square), map(1, 1, Identity));
    for &x0 in &[0.3, -0.7, 1.1] {
        for order in [2, 3, 8, 16, 31] {
            let table = lie_derivatives(&f, &h, &[x0], order).unwrap();
            for k in 0..=order {
                let want = factorial(k) * x0.powi(k as i32 + 1);
                let got = table[(k, 0)];
                assert!(
                    (got - want).abs() <= 1e-13 * want.abs().max(1.0),
                    "x0 = {x0}, k = {k}: {got} vs {want}"
                );
            }
        }
    }
}

#[test]
fn rotation_cycles() {
    let (f, h) = (map(2, 2, Rotation), map(2, 2, Identity));
    let x = [0.4, -1.3];
    let table = lie_derivatives(&f, &h, &x, 12).unwrap();
    let cycle = [[x[0], x[1]], [x[1], -x[0]], [-x[0], -x[1]], [-x[1], x[0]]];
    for k in 0..=12 {
        for i in 0..2 {
            let (got, want) = (table[(k, i)], cycle[k % 4][i]);
            assert!((got - want).abs() <= 1e-14, "k = {k}: {got} vs {want}");
        }
    }
}

#[test]
fn every_operation_agrees_with_the_picard_passes() {
    let (f, h) = (map(3, 3, Everything), map(3, 2, Outputs));
    for x in [[0.3, -0.2, 0.5], [-0.6, 0.4, -1.1], [0.1, 0.8, 0.05]] {
        for order in [2, 3, 6, 11, 15] {
            let swept = lie_derivatives(&f, &h, &x, order).unwrap();
            let picard = lie_series(&f, &h, &x, order);
            for k in 0..=order {
                for i in 0..2 {
                    let (a, b) = (swept[(k, i)], picard[k * 2 + i]);
                    let scale = picard[k * 2..k * 2 + 2]
                        .iter()
                        .fold(1.0f64, |m, v| m.max(v.abs()));
                    assert!(
                        (a - b).abs() <= 1e-12 * scale,
                        "x = {x:?}, order {order}, k = {k}, i = {i}: {a} vs {b}"
                    );
                }
            }
            // the constant output: h at k = 0, zero above
            assert_eq!(swept[(0, 1)], 1.25);
            assert!((1..=order).all(|k| swept[(k, 1)] == 0.0));
        }
    }
}

#[test]
fn functions_without_a_tape_rule_use_the_picard_passes() {
    let (f, h) = (map(2, 2, Bessel), map(2, 2, Identity));
    let x = [0.7, -0.4];
    let table = lie_derivatives(&f, &h, &x, 6).unwrap();
    let picard = lie_series(&f, &h, &x, 6);
    for k in 0..=6 {
        for i in 0..2 {
            assert_eq!(
                table[(k, i)].to_bits(),
                picard[k * 2 + i].to_bits(),
                "k = {k}"
            );
        }
    }
}

#[test]
fn an_engine_call_inside_a_recording_is_answered() {
    let (f, h) = (map(2, 2, Nested), map(2, 2, Identity));
    let x = [0.2, 0.9];
    let table = lie_derivatives(&f, &h, &x, 5).unwrap();
    let picard = lie_series(&f, &h, &x, 5);
    // L_f^3 x at 0.5 for ẋ = x² is 3!·0.5⁴.
    assert_eq!(table[(1, 0)], x[1] * 6.0 * 0.5f64.powi(4));
    for k in 0..=5 {
        for i in 0..2 {
            let (a, b) = (table[(k, i)], picard[k * 2 + i]);
            assert!((a - b).abs() <= 1e-13 * b.abs().max(1.0), "k = {k}");
        }
    }
}

#[test]
fn low_orders_and_threads_agree() {
    let (f, h) = (map(3, 3, Everything), map(3, 2, Outputs));
    let x = [0.3, -0.2, 0.5];
    let serial = lie_derivatives(&f, &h, &x, 9).unwrap();
    let threaded = std::thread::scope(|s| {
        let handles: Vec<_> = (0..2)
            .map(|_| s.spawn(|| lie_derivatives(&f, &h, &x, 9).unwrap()))
            .collect();
        handles
            .into_iter()
            .map(|t| t.join().unwrap())
            .collect::<Vec<_>>()
    });
    for t in threaded {
        assert_eq!(t, serial);
    }
    for order in 0..3 {
        let low = lie_derivatives(&f, &h, &x, order).unwrap();
        for k in 0..=order {
            assert!((low[(k, 0)] - serial[(k, 0)]).abs() <= 1e-12 * serial[(k, 0)].abs().max(1.0));
        }
    }
}

#[test]
fn replayed_batches_equal_single_points_bit_for_bit() {
    use lieflow_core::taylor::{BATCH_LANES, lie_derivatives_batch};
    // A model that never reads a value is recorded at the first point of each group and
    // replayed at the others; every point must still get its own recording's results.
    let (f, h) = (map(3, 3, Smooth), map(3, 2, Outputs));
    let count = 3 * BATCH_LANES;
    let points: Vec<f64> = (0..count)
        .flat_map(|j| {
            let t = j as f64 / count as f64;
            [0.6 - 0.5 * t, -0.4 + 0.3 * t, 0.8 * t - 0.3]
        })
        .collect();
    for order in [2, 5, 8] {
        let batch = lie_derivatives_batch(&f, &h, &points, order).unwrap();
        let width = (order + 1) * 2;
        for (x, block) in points.chunks(3).zip(batch.chunks(width)) {
            let single = lie_derivatives(&f, &h, x, order).unwrap();
            let picard = lie_series(&f, &h, x, order);
            for k in 0..=order {
                for i in 0..2 {
                    let (got, want) = (block[k * 2 + i], single[(k, i)]);
                    assert_eq!(got.to_bits(), want.to_bits(), "x = {x:?}, k = {k}, i = {i}");
                    let p = picard[k * 2 + i];
                    assert!(
                        (got - p).abs() <= 1e-11 * p.abs().max(1.0),
                        "x = {x:?}, k = {k}, i = {i}: {got} vs Picard {p}"
                    );
                }
            }
        }
    }
}

#[test]
fn batches_equal_single_points_bit_for_bit() {
    use lieflow_core::taylor::{BATCH_LANES, lie_derivatives_batch};
    let (f, h) = (map(3, 3, Everything), map(3, 2, Outputs));
    // Two groups and one point left over: the first group on one side of the model's branch
    // a > b (one sweep), the second on both sides (its tapes differ: point by point).
    let count = 2 * BATCH_LANES + 1;
    let points: Vec<f64> = (0..count)
        .flat_map(|j| {
            let t = j as f64;
            let b = match j {
                j if j < BATCH_LANES => -0.5,
                j if j == BATCH_LANES + 1 => 0.9,
                _ => 0.1,
            };
            [0.2 + 0.05 * t, b + 0.01 * t, 0.4 - 0.1 * t]
        })
        .collect();
    for order in [0, 2, 3, 8] {
        let batch = lie_derivatives_batch(&f, &h, &points, order).unwrap();
        let width = (order + 1) * 2;
        assert_eq!(batch.len(), count * width);
        for (x, block) in points.chunks(3).zip(batch.chunks(width)) {
            let single = lie_derivatives(&f, &h, x, order).unwrap();
            for k in 0..=order {
                for i in 0..2 {
                    assert_eq!(
                        block[k * 2 + i].to_bits(),
                        single[(k, i)].to_bits(),
                        "x = {x:?}, order {order}, k = {k}, i = {i}"
                    );
                }
            }
        }
    }
    assert!(lie_derivatives_batch(&f, &h, &points[..4], 3).is_err());
    let mut bad = points.clone();
    bad[7] = f64::NAN;
    assert!(lie_derivatives_batch(&f, &h, &bad, 3).is_err());
    assert!(lie_derivatives_batch(&f, &h, &[], 3).unwrap().is_empty());
}

/// ẋ = 1/x, not finite at 0.
struct Reciprocal;
impl Eval for Reciprocal {
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        out[0] = x[0].recip();
    }
}

#[test]
fn a_drift_that_is_not_finite_is_reported() {
    use lieflow_core::LieError;
    use lieflow_core::taylor::lie_derivatives_batch;
    let (f, h) = (map(1, 1, Reciprocal), map(1, 1, Identity));
    for order in [1, 3, 7] {
        match lie_derivatives(&f, &h, &[0.0], order) {
            Err(LieError::NonFinite { quantity, .. }) => assert_eq!(quantity, "drift"),
            other => panic!("order {order}: {other:?}"),
        }
        let points = [0.5, 1.0, 0.0, 2.0, 1.5];
        match lie_derivatives_batch(&f, &h, &points, order) {
            Err(LieError::NonFinite { quantity, point }) => {
                assert_eq!((quantity, point), ("drift", vec![0.0]));
            }
            other => panic!("order {order}: {other:?}"),
        }
    }
    // ẋ = 1/x: L_f x = 1/x, L_f² x = −1/x³, L_f³ x = 3/x⁵.
    let t = lie_derivatives(&f, &h, &[2.0], 3).unwrap();
    assert_eq!((t[(1, 0)], t[(2, 0)], t[(3, 0)]), (0.5, -0.125, 3.0 / 32.0));
}

/// No states: f and h on ℝ⁰.
struct Nothing;
impl Eval for Nothing {
    fn eval<S: Scalar>(&self, _x: &[S], out: &mut [S]) {
        out.fill(S::from(0.5));
    }
}

#[test]
fn empty_states_and_outputs() {
    use lieflow_core::taylor::lie_derivatives_batch;
    // ℝ⁰ with a constant output: h at k = 0, zero above (on the sweep, order ≥ 1).
    let (f, h) = (map(0, 0, Nothing), map(0, 1, Nothing));
    let t = lie_derivatives(&f, &h, &[], 4).unwrap();
    assert_eq!(t.column(0).as_slice(), &[0.5, 0.0, 0.0, 0.0, 0.0]);
    assert!(lie_derivatives_batch(&f, &h, &[], 4).is_err());
    // no outputs
    let (f, h) = (map(1, 1, Square), map(1, 0, Nothing));
    assert_eq!(lie_derivatives(&f, &h, &[0.3], 5).unwrap().len(), 0);
    let batch = lie_derivatives_batch(&f, &h, &[0.3; 9], 5).unwrap();
    assert!(batch.is_empty());
}
