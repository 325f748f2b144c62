//! Models written generically over the scalar, recorded by the free functions
//! (`lie_derivatives`, `lie_derivatives_batch`) into their runtime graph at the point: closed
//! forms to high orders, every elementary function, branches, `abs` and `atan2` against the
//! model's own nested dual numbers (`LieDerivative` nested k times), what the recording does
//! with functions that have no graph rule, a model that calls the engine while it is being
//! recorded, threads, truncated orders, non-finite drifts and empty dimensions.

use lieflow_core::graph::GraphError;
use lieflow_core::{
    ControlAffine, Domain, Drift, LieDerivative, LieError, Output, Scalar, Signature, eval_at,
    lie_derivatives, lie_derivatives_batch,
};

mod common;
use common::elementary_terms;

type Result<T> = lieflow_core::Result<T>;

/// Stands for a generic `fn eval<S: Scalar>(x, out)`: one impl per concrete map below.
trait Eval {
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]);
}

/// A system without inputs, ẋ = f(x), y = h(x), on ℝⁿ with p outputs.
struct Flow<F, H> {
    signature: Signature,
    f: F,
    h: H,
}

impl<F: Eval, H: Eval> ControlAffine for Flow<F, H> {
    fn signature(&self) -> &Signature {
        &self.signature
    }
    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        self.f.eval(x, f);
    }
    fn input_fields<S: Scalar>(&self, _x: &[S], _g: &mut [S]) {}
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        self.h.eval(x, y);
    }
}

/// ẋ = f(x), y = h(x) on ℝⁿ (states x0, x1, …) with p outputs (y0, y1, …).
fn flow<F: Eval, H: Eval>(n: usize, p: usize, f: F, h: H) -> Result<Flow<F, H>> {
    let names = |prefix: &str, count: usize| (0..count).map(|i| format!("{prefix}{i}")).collect();
    let signature = Signature::from_names(
        "flow",
        names("x", n),
        Vec::new(),
        names("y", p),
        Domain::cube(n, 2.0)?,
    )?;
    Ok(Flow { signature, f, h })
}

/// L_f^k h(x) for k = 0..=4 by the model's own maps on nested dual numbers: h, then
/// `LieDerivative::new(f, ·)` nested k times (2^k evaluations of h, independent of the
/// recording and of the Taylor propagation).
fn nested_rows<F: Eval, H: Eval>(model: &Flow<F, H>, x: &[f64]) -> Result<[Vec<f64>; 5]> {
    let (f, h) = (Drift(model), Output(model));
    let l1 = LieDerivative::new(&f, &h)?;
    let l2 = LieDerivative::new(&f, &l1)?;
    let l3 = LieDerivative::new(&f, &l2)?;
    let l4 = LieDerivative::new(&f, &l3)?;
    Ok([
        eval_at(&h, x)?,
        eval_at(&l1, x)?,
        eval_at(&l2, x)?,
        eval_at(&l3, x)?,
        eval_at(&l4, x)?,
    ])
}

/// Asserts |got − want| ≤ `tol`·max(1, max |want|) for one row.
fn assert_row_close(got: &[f64], want: &[f64], tol: f64, what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    let scale = want.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= tol * scale,
            "{what}, entry {i}: {g:e} vs {w:e}"
        );
    }
}

/// ẋ = x²: x(t) = x₀/(1 − x₀t), so L_f^k x = k!·x₀^{k+1}.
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

/// ẋ₁ = x₂, ẋ₂ = −x₁: L_f^k x cycles through x, (x₂, −x₁), −x, (−x₂, x₁).
struct Rotation;
impl Eval for Rotation {
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        out[0] = x[1];
        out[1] = -x[0];
    }
}

/// A drift on ℝ³ using every elementary function with a graph rule, constants on either side,
/// a branch on a value, `abs` of a value that changes sign, `atan2`, and constant components
/// (not `%`: see [`Remainder`]).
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
        out[0] = s + e / (b * b + 1.0) - (c * c + 2.0).recip() + branch * 0.3;
        out[1] = l * 0.3 - r * 0.1 + (a * b).recip() * 0.01 + S::from(2.0) - (a - c * 0.5).abs();
        out[2] = t * 0.2 - c + S::from(0.5);
    }
}

/// A two-output function of ℝ³ for [`Everything`]: a·sin b + c and the constant 5/4.
struct Outputs;
impl Eval for Outputs {
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        out[0] = x[0] * x[1].sin() + x[2];
        out[1] = S::from(1.25);
    }
}

fn factorial(k: usize) -> f64 {
    (1..=k).map(|i| i as f64).product()
}

#[test]
fn square_matches_the_closed_form() -> Result<()> {
    let model = flow(1, 1, Square, Identity)?;
    for x0 in [0.3, -0.7, 1.1] {
        for order in [0, 2, 3, 8, 16, 31, 40] {
            let table = lie_derivatives(&model, &[x0], order)?;
            assert_eq!(table.shape(), (order + 1, 1));
            for k in 0..=order {
                let want = factorial(k) * x0.powi(k as i32 + 1);
                let got = table[(k, 0)];
                assert!(
                    (got - want).abs() <= 1e-13 * want.abs().max(1.0),
                    "x0 = {x0}, order {order}, k = {k}: {got} vs {want}"
                );
            }
        }
    }
    Ok(())
}

#[test]
fn rotation_cycles() -> Result<()> {
    let model = flow(2, 2, Rotation, Identity)?;
    let x = [0.4, -1.3];
    let order = 40;
    let table = lie_derivatives(&model, &x, order)?;
    let cycle = [[x[0], x[1]], [x[1], -x[0]], [-x[0], -x[1]], [-x[1], x[0]]];
    for k in 0..=order {
        for i in 0..2 {
            let (got, want) = (table[(k, i)], cycle[k % 4][i]);
            assert!(
                (got - want).abs() <= 1e-13,
                "k = {k}, i = {i}: {got} vs {want}"
            );
        }
    }
    Ok(())
}

#[test]
fn every_operation_agrees_with_the_nested_duals() -> Result<()> {
    let model = flow(3, 2, Everything, Outputs)?;
    // Points on both sides of the branch a > b, and on both sides of a = c/2 (the abs).
    for x in [[0.3, -0.2, 0.5], [-0.6, 0.4, -1.1], [0.1, 0.8, 0.05]] {
        let nested = nested_rows(&model, &x)?;
        for order in [0, 1, 4, 6, 11, 15] {
            let table = lie_derivatives(&model, &x, order)?;
            assert_eq!(table.shape(), (order + 1, 2));
            for (k, want) in nested.iter().enumerate().take(order + 1) {
                let got: Vec<f64> = table.row(k).iter().copied().collect();
                let what = format!("x = {x:?}, order {order}, k = {k}");
                assert_row_close(&got, want, 1e-12, &what);
            }
            // The constant output: h at k = 0, zero above.
            assert_eq!(table[(0, 1)], 1.25);
            assert!((1..=order).all(|k| table[(k, 1)] == 0.0));
        }
    }
    Ok(())
}

/// A drift that takes a remainder of a state, `%`: it has no graph operation (lieflow-graph's
/// `record`), and num-dual's `%` of duals is `unimplemented!()`, so it has no nested-dual
/// reference either — hence not in [`Everything`].
struct Remainder;
impl Eval for Remainder {
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        out[0] = x[1] % 1.7;
        out[1] = -x[0];
    }
}

/// A drift that calls a spherical Bessel function of a state, which has no graph rule.
struct Bessel;
impl Eval for Bessel {
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        out[0] = x[0].sph_j0() + x[1];
        out[1] = -x[0];
    }
}

/// [`Bessel`] with the Bessel function of a constant: j₀(0.7) = sin(0.7)/0.7, computed in
/// `f64` while the model is recorded.
struct BesselOfAConstant;
impl Eval for BesselOfAConstant {
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        out[0] = S::from(0.7).sph_j0() + x[1];
        out[1] = -x[0];
    }
}

#[test]
fn functions_without_a_graph_rule_are_an_error_of_the_recording() -> Result<()> {
    // sph_j0 of a state and a remainder of a state cannot be recorded: the free functions
    // fail with the recording's error, at every order and in batches, rather than compute
    // something else (or panic).
    let x = [0.7, -0.4];
    let points = [0.7, -0.4, 0.1, 0.2, -0.5, 0.9];
    let bessel = flow(2, 2, Bessel, Identity)?;
    let remainder = flow(2, 2, Remainder, Identity)?;
    for (result, why) in [
        (
            lie_derivatives(&bessel, &x, 0).err(),
            "sph_j0 has no graph rule",
        ),
        (
            lie_derivatives(&bessel, &x, 6).err(),
            "sph_j0 has no graph rule",
        ),
        (
            lie_derivatives_batch(&bessel, &points, 6).err(),
            "sph_j0 has no graph rule",
        ),
        (
            lie_derivatives(&remainder, &x, 3).err(),
            "a % b has no graph rule",
        ),
        (
            lie_derivatives_batch(&remainder, &points, 3).err(),
            "a % b has no graph rule",
        ),
    ] {
        assert_eq!(
            result,
            Some(LieError::Graph(GraphError::Unrecordable(why))),
            "{why}"
        );
    }
    // Of a constant, they are computed in f64: L_f x₁ = j₀(0.7) + x₂, L_f² x₁ = −x₁,
    // L_f x₂ = −x₁, L_f² x₂ = −j₀(0.7) − x₂.
    let constant = flow(2, 2, BesselOfAConstant, Identity)?;
    let j0 = 0.7f64.sin() / 0.7;
    let table = lie_derivatives(&constant, &x, 6)?;
    let nested = nested_rows(&constant, &x)?;
    let closed = [[x[0], x[1]], [j0 + x[1], -x[0]], [-x[0], -j0 - x[1]]];
    for (k, want) in closed.iter().enumerate() {
        let got: Vec<f64> = table.row(k).iter().copied().collect();
        assert_row_close(&got, want, 1e-15, &format!("k = {k}, closed form"));
    }
    for (k, want) in nested.iter().enumerate() {
        let got: Vec<f64> = table.row(k).iter().copied().collect();
        assert_row_close(&got, want, 1e-14, &format!("k = {k}, nested duals"));
    }
    Ok(())
}

/// A drift whose evaluation calls the engine on `f64`: L_f^3 x at 0.5 for ẋ = x², which is
/// 3!·0.5⁴ = 0.375, recorded (a recording nested in the model's own) at every call.
struct Nested;
impl Eval for Nested {
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        let l3 = flow(1, 1, Square, Identity)
            .and_then(|inner| lie_derivatives(&inner, &[0.5], 3))
            .map_or(f64::NAN, |t| t[(3, 0)]);
        out[0] = x[1] * l3;
        out[1] = -x[0].sin();
    }
}

#[test]
fn an_engine_call_inside_a_recording_is_answered() -> Result<()> {
    let model = flow(2, 2, Nested, Identity)?;
    let x = [0.2, 0.9];
    let l3 = 6.0 * 0.5f64.powi(4);
    assert_eq!(l3, 0.375);
    let table = lie_derivatives(&model, &x, 5)?;
    // L_f x₁ = x₂·L_f^3 x(0.5), L_f² x₁ = −sin x₁·L_f^3 x(0.5).
    assert_eq!(table[(1, 0)], x[1] * l3);
    assert!((table[(2, 0)] + x[0].sin() * l3).abs() <= 1e-15);
    let nested = nested_rows(&model, &x)?;
    for (k, want) in nested.iter().enumerate() {
        let got: Vec<f64> = table.row(k).iter().copied().collect();
        assert_row_close(&got, want, 1e-13, &format!("k = {k}"));
    }
    // A batch records the model once (300 points: compiled) and gets the same answer.
    let points: Vec<f64> = (0..600).map(|i| f64::from(i) / 300.0 - 1.0).collect();
    let batch = lie_derivatives_batch(&model, &points, 2)?;
    for (p, x) in points.chunks(2).enumerate() {
        let row = &batch[p * 6..p * 6 + 6];
        assert!((row[2] - x[1] * l3).abs() <= 1e-15, "point {p}: {row:?}");
        assert!(
            (row[4] + x[0].sin() * l3).abs() <= 1e-15,
            "point {p}: {row:?}"
        );
    }
    Ok(())
}

#[test]
fn threads_and_lower_orders_agree() -> Result<()> {
    let model = flow(3, 2, Everything, Outputs)?;
    let x = [0.3, -0.2, 0.5];
    let order = 20;
    let serial = lie_derivatives(&model, &x, order)?;
    let threaded = std::thread::scope(|s| {
        let handles: Vec<_> = (0..2)
            .map(|_| s.spawn(|| lie_derivatives(&model, &x, order)))
            .collect();
        handles
            .into_iter()
            .map(|t| {
                t.join()
                    .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
            })
            .collect::<Vec<_>>()
    });
    for t in threaded {
        assert_eq!(t?, serial);
    }
    // A lower order is the leading rows of the higher-order table: coefficient k of the
    // propagation depends on the coefficients below it only.
    for low in 0..=5 {
        let table = lie_derivatives(&model, &x, low)?;
        assert_eq!(table, serial.rows(0, low + 1).into_owned(), "order {low}");
    }
    Ok(())
}

#[test]
fn batches_equal_the_closed_forms_and_the_single_points() -> Result<()> {
    // ẋ = x², 300 points (compiled): k!·x^{k+1} at every point.
    let square = flow(1, 1, Square, Identity)?;
    let xs: Vec<f64> = (0..300).map(|i| f64::from(i) / 200.0 - 0.75).collect();
    for order in [0, 2, 8, 20] {
        let batch = lie_derivatives_batch(&square, &xs, order)?;
        assert_eq!(batch.len(), xs.len() * (order + 1));
        for (x0, row) in xs.iter().zip(batch.chunks(order + 1)) {
            for (k, got) in row.iter().enumerate() {
                let want = factorial(k) * x0.powi(k as i32 + 1);
                assert!(
                    (got - want).abs() <= 1e-12 * want.abs().max(1.0),
                    "x0 = {x0}, order {order}, k = {k}: {got} vs {want}"
                );
            }
        }
    }
    // The model that branches goes point by point, each point recorded on its side.
    let everything = flow(3, 2, Everything, Outputs)?;
    let count = 129;
    let points: Vec<f64> = (0..count)
        .flat_map(|j| {
            let t = f64::from(j) / f64::from(count);
            [0.65 - 0.9 * t, -0.4 + 0.8 * t, 0.8 * t - 0.3]
        })
        .collect();
    for order in [0, 3, 8] {
        let batch = lie_derivatives_batch(&everything, &points, order)?;
        let width = (order + 1) * 2;
        assert_eq!(batch.len(), points.len() / 3 * width);
        for (x, block) in points.chunks(3).zip(batch.chunks(width)) {
            let single = lie_derivatives(&everything, x, order)?.transpose();
            assert_row_close(block, single.as_slice(), 1e-11, &format!("x = {x:?}"));
        }
    }
    Ok(())
}

/// ẋ = 1/x, not finite at 0.
struct Reciprocal;
impl Eval for Reciprocal {
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        out[0] = x[0].recip();
    }
}

#[test]
fn a_drift_that_is_not_finite_is_reported() -> Result<()> {
    let model = flow(1, 1, Reciprocal, Identity)?;
    for order in [0, 1, 3, 7] {
        assert_eq!(
            lie_derivatives(&model, &[0.0], order).err(),
            Some(LieError::NonFinite {
                quantity: "drift",
                point: vec![0.0]
            }),
            "order {order}"
        );
        let points = [0.5, 1.0, 0.0, 2.0, 1.5];
        assert_eq!(
            lie_derivatives_batch(&model, &points, order).err(),
            Some(LieError::NonFinite {
                quantity: "drift",
                point: vec![0.0]
            }),
            "order {order}"
        );
    }
    // ẋ = 1/x: L_f x = 1/x, L_f² x = −1/x³, L_f³ x = 3/x⁵.
    let t = lie_derivatives(&model, &[2.0], 3)?;
    assert_eq!((t[(1, 0)], t[(2, 0)], t[(3, 0)]), (0.5, -0.125, 3.0 / 32.0));
    Ok(())
}

/// A constant 1/2 in every component (no states: f and h on ℝ⁰).
struct Half;
impl Eval for Half {
    fn eval<S: Scalar>(&self, _x: &[S], out: &mut [S]) {
        out.fill(S::from(0.5));
    }
}

#[test]
fn empty_states_and_outputs() -> Result<()> {
    // ℝ⁰ with a constant output: h at k = 0, zero above; a batch of states of dimension 0
    // has no points.
    let model = flow(0, 1, Half, Half)?;
    let t = lie_derivatives(&model, &[], 4)?;
    assert_eq!(t.column(0).as_slice(), &[0.5, 0.0, 0.0, 0.0, 0.0]);
    assert_eq!(lie_derivatives_batch(&model, &[], 4)?, vec![]);
    // No outputs: tables of no columns, batches of no values, for 9 points (one by one) and
    // 300 (compiled).
    let model = flow(1, 0, Square, Half)?;
    assert_eq!(lie_derivatives(&model, &[0.3], 5)?.shape(), (6, 0));
    assert_eq!(lie_derivatives_batch(&model, &[0.3; 9], 5)?, vec![]);
    assert_eq!(lie_derivatives_batch(&model, &[0.3; 300], 5)?, vec![]);
    // The points are still checked.
    let mut xs = [0.3; 300];
    xs[200] = f64::INFINITY;
    assert_eq!(
        lie_derivatives_batch(&model, &xs, 5).err(),
        Some(LieError::NonFinitePoint {
            index: 0,
            value: f64::INFINITY
        })
    );
    Ok(())
}
