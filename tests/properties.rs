//! Identities of the engine as property tests: automatic differentiation against central
//! finite differences, the algebra of brackets, and agreement of the two engine paths.

#![expect(
    clippy::expect_used,
    reason = "a test fails loudly on a broken fixture"
)]

mod common;

use common::{Stress, normwise_error};
use lieflow::core::{
    ControlAffine, Domain, Drift, InputField, LieBracket, LieDerivative, Output, Path, Result,
    Scalar, Signature, SmoothMap, ad_sequence, eval_at, jacobian, lie_derivatives,
    mixed_lie_derivatives, nested, taylor,
};
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;

fn point3() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(-1.0..1.0f64, 3)
}

/// The fourth-order central difference of `map` at x along v,
/// (−φ(x + 2δv) + 8φ(x + δv) − 8φ(x − δv) + φ(x − 2δv)) / 12δ, truncation error O(δ⁴).
fn central_difference(map: &impl SmoothMap, x: &[f64], v: &[f64], delta: f64) -> Vec<f64> {
    let at = |s: f64| -> Vec<f64> {
        let shifted: Vec<f64> = x.iter().zip(v).map(|(a, b)| a + s * delta * b).collect();
        eval_at(map, &shifted).expect("finite")
    };
    let (p2, p1, m1, m2) = (at(2.0), at(1.0), at(-1.0), at(-2.0));
    (0..p1.len())
        .map(|i| (-p2[i] + 8.0 * p1[i] - 8.0 * m1[i] + m2[i]) / (12.0 * delta))
        .collect()
}

/// max |a − b| over the components, relative to the size of the terms of the directional
/// derivative ∂φ·v (Σₗ |∂ₗφᵢ| |vₗ|): a derivative that nearly cancels is judged against the
/// terms that cancel, not against its own small value.
fn error_against_terms(a: &[f64], b: &[f64], jac: &DMatrix<f64>, v: &[f64]) -> f64 {
    (0..a.len())
        .map(|i| {
            let terms: f64 = (0..v.len()).map(|l| jac[(i, l)].abs() * v[l].abs()).sum();
            (a[i] - b[i]).abs() / terms.max(f64::MIN_POSITIVE)
        })
        .fold(0.0, f64::max)
}

/// ẋ = x² on ℝ.
struct Square;

impl SmoothMap for Square {
    fn dim_in(&self) -> usize {
        1
    }
    fn dim_out(&self) -> usize {
        1
    }
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        out[0] = x[0] * x[0];
    }
}

/// h(x) = x on ℝ.
struct Identity;

impl SmoothMap for Identity {
    fn dim_in(&self) -> usize {
        1
    }
    fn dim_out(&self) -> usize {
        1
    }
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        out[0] = x[0];
    }
}

/// A linear system ẋ = A x + B u, y = C x of dimension 4, from 4·4 + 4·2 + 2·4 numbers.
struct Linear {
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    signature: Signature,
}

impl Linear {
    fn new(entries: &[f64]) -> Self {
        let a = DMatrix::from_row_slice(4, 4, &entries[..16]);
        let b = DMatrix::from_column_slice(4, 2, &entries[16..24]);
        let c = DMatrix::from_row_slice(2, 4, &entries[24..32]);
        let signature = Signature::new(
            "linear",
            &["x1", "x2", "x3", "x4"],
            &["u1", "u2"],
            &["y1", "y2"],
            Domain::cube(4, 1.0).expect("box"),
        )
        .expect("signature");
        Self { a, b, c, signature }
    }
}

fn mat_vec<S: Scalar>(m: &DMatrix<f64>, x: &[S], out: &mut [S]) {
    for (i, o) in out.iter_mut().enumerate() {
        *o = (0..m.ncols()).fold(S::zero(), |acc, j| acc + x[j] * m[(i, j)]);
    }
}

impl ControlAffine for Linear {
    fn signature(&self) -> &Signature {
        &self.signature
    }
    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        mat_vec(&self.a, x, f);
    }
    fn input_fields<S: Scalar>(&self, _x: &[S], g: &mut [S]) {
        for (o, v) in g.iter_mut().zip(self.b.iter()) {
            *o = S::from(*v);
        }
    }
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        mat_vec(&self.c, x, y);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn lie_derivative_and_jacobian_agree_with_finite_differences(x in point3()) {
        let stress = Stress::new().expect("system");
        let (f, h) = (Drift(&stress), Output(&stress));
        let fx = eval_at(&f, &x).expect("f");
        let jac = jacobian(&h, &x).expect("Jacobian");
        let ad = eval_at(&LieDerivative::new(&f, &h).expect("L_f h"), &x).expect("value");
        let fd = central_difference(&h, &x, &fx, 1e-3);
        let err = error_against_terms(&ad, &fd, &jac, &fx);
        prop_assert!(err < 1e-9, "L_f h {ad:?} vs {fd:?}: {err:e}");
        for l in 0..3 {
            let e: Vec<f64> = (0..3).map(|i| if i == l { 1.0 } else { 0.0 }).collect();
            let fd = central_difference(&h, &x, &e, 1e-3);
            let col: Vec<f64> = jac.column(l).iter().copied().collect();
            prop_assert!(normwise_error(&col, &fd) < 1e-9, "column {l}: {col:?} vs {fd:?}");
        }
    }

    #[test]
    fn bracket_agrees_with_finite_differences(x in point3()) {
        let stress = Stress::new().expect("system");
        let (f, g) = (Drift(&stress), InputField::new(&stress, 1).expect("g2"));
        let scales = stress.signature().domain().scales();
        let (bracket, _) = lieflow::core::bracket_with_terms(&f, &g, &x, &scales).expect("[f,g]");
        let fx = eval_at(&f, &x).expect("f");
        let gx = eval_at(&g, &x).expect("g");
        let dg_f = central_difference(&g, &x, &fx, 1e-3);
        let df_g = central_difference(&f, &x, &gx, 1e-3);
        for i in 0..3 {
            let fd = dg_f[i] - df_g[i];
            // The truncation error of the differences scales with the terms |Dg·f| + |Df·g|.
            let terms = dg_f[i].abs() + df_g[i].abs();
            prop_assert!(
                (bracket[i] - fd).abs() <= 1e-9 * terms.max(1e-300),
                "[f,g]_{i} = {} vs {fd}", bracket[i]
            );
        }
    }

    #[test]
    fn bracket_is_antisymmetric_and_satisfies_jacobi(x in point3()) {
        let stress = Stress::new().expect("system");
        let f = Drift(&stress);
        let g1 = InputField::new(&stress, 0).expect("g1");
        let g2 = InputField::new(&stress, 1).expect("g2");
        let fg = eval_at(&LieBracket::new(&f, &g1).expect("b"), &x).expect("v");
        let gf = eval_at(&LieBracket::new(&g1, &f).expect("b"), &x).expect("v");
        for (a, b) in fg.iter().zip(&gf) {
            prop_assert!((a + b).abs() <= 1e-14 * (1.0 + a.abs()));
        }
        let t1 = eval_at(&LieBracket::new(&f, LieBracket::new(&g1, &g2).expect("b")).expect("b"), &x).expect("v");
        let t2 = eval_at(&LieBracket::new(&g1, LieBracket::new(&g2, &f).expect("b")).expect("b"), &x).expect("v");
        let t3 = eval_at(&LieBracket::new(&g2, LieBracket::new(&f, &g1).expect("b")).expect("b"), &x).expect("v");
        let scale = t1.iter().chain(&t2).chain(&t3).fold(0.0f64, |m, v| m.max(v.abs()));
        for i in 0..3 {
            prop_assert!((t1[i] + t2[i] + t3[i]).abs() <= 1e-13 * scale, "Jacobi residual at {i}");
        }
    }

    #[test]
    fn derivative_along_a_bracket_is_the_commutator(x in point3()) {
        // L_[f,g] h = L_f L_g h − L_g L_f h.
        let stress = Stress::new().expect("system");
        let (f, g, h) = (Drift(&stress), InputField::new(&stress, 0).expect("g1"), Output(&stress));
        let lhs = eval_at(&LieDerivative::new(LieBracket::new(&f, &g).expect("b"), &h).expect("L"), &x).expect("v");
        let fg = eval_at(&LieDerivative::new(&f, LieDerivative::new(&g, &h).expect("L")).expect("L"), &x).expect("v");
        let gf = eval_at(&LieDerivative::new(&g, LieDerivative::new(&f, &h).expect("L")).expect("L"), &x).expect("v");
        let rhs: Vec<f64> = fg.iter().zip(&gf).map(|(a, b)| a - b).collect();
        let scale = fg.iter().chain(&gf).fold(0.0f64, |m, v| m.max(v.abs()));
        for (a, b) in lhs.iter().zip(&rhs) {
            prop_assert!((a - b).abs() <= 1e-13 * scale);
        }
    }

    #[test]
    fn taylor_path_equals_nested_path(x in point3()) {
        let stress = Stress::new().expect("system");
        let taylor = lie_derivatives(&stress, &x, 7, Path::Taylor).expect("taylor");
        let nested = lie_derivatives(&stress, &x, 7, Path::Nested).expect("nested");
        for k in 0..=7 {
            let a: Vec<f64> = taylor.row(k).iter().copied().collect();
            let b: Vec<f64> = nested.row(k).iter().copied().collect();
            prop_assert!(normwise_error(&a, &b) < 1e-12, "L_f^{k} h: {a:?} vs {b:?}");
        }
        let mt = mixed_lie_derivatives(&stress, &x, 5, Path::Taylor).expect("taylor");
        let mn = mixed_lie_derivatives(&stress, &x, 5, Path::Nested).expect("nested");
        for (a, b) in mt.iter().zip(&mn) {
            prop_assert!(normwise_error(a.as_slice(), b.as_slice()) < 1e-12);
        }
        let at = ad_sequence(&stress, &x, 5, Path::Taylor).expect("taylor");
        let an = ad_sequence(&stress, &x, 5, Path::Nested).expect("nested");
        for (k, (a, b)) in at.iter().zip(&an).enumerate() {
            for j in 0..2 {
                let (ca, cb): (Vec<f64>, Vec<f64>) = (a.column(j).iter().copied().collect(), b.column(j).iter().copied().collect());
                prop_assert!(normwise_error(&ca, &cb) < 1e-12, "ad_f^{k} g{j}: {ca:?} vs {cb:?}");
            }
        }
    }

    #[test]
    fn linear_systems_have_closed_form_derivatives(
        entries in prop::collection::vec(-1.0..1.0f64, 32),
        x in prop::collection::vec(-1.0..1.0f64, 4),
    ) {
        // L_f^k h = C A^k x, L_g L_f^k h = C A^k B, ad_f^k b = (−A)^k b, up to the largest
        // order of the Taylor path (all four jet capacities).
        let system = Linear::new(&entries);
        let xv = DVector::from_column_slice(&x);
        let lie = lie_derivatives(&system, &x, 31, Path::Taylor).expect("lie");
        let mixed = mixed_lie_derivatives(&system, &x, 31, Path::Taylor).expect("mixed");
        let ad = ad_sequence(&system, &x, 31, Path::Taylor).expect("ad");
        // Errors are judged against the products of absolute values |C| |A|^k |x| etc. — the
        // size of the terms of each entry — so that entries that nearly cancel do not fail.
        let abs = |m: &DMatrix<f64>| m.map(f64::abs);
        let (a_abs, b_abs, c_abs) = (abs(&system.a), abs(&system.b), abs(&system.c));
        let x_abs = xv.map(f64::abs);
        let mut power = DMatrix::<f64>::identity(4, 4);
        let mut neg_power = DMatrix::<f64>::identity(4, 4);
        let mut abs_power = DMatrix::<f64>::identity(4, 4);
        for k in 0..=31 {
            let within = |got: &[f64], want: &[f64], terms: &[f64]| {
                got.iter().zip(want).zip(terms).all(|((g, w), t)| (g - w).abs() <= 1e-12 * t.max(1e-300))
            };
            let y = &system.c * &power * &xv;
            let row: Vec<f64> = lie.row(k).iter().copied().collect();
            let terms = &c_abs * &abs_power * &x_abs;
            prop_assert!(within(&row, y.as_slice(), terms.as_slice()), "L_f^{k} h: {row:?} vs {y}");
            let cab = &system.c * &power * &system.b;
            let terms = &c_abs * &abs_power * &b_abs;
            prop_assert!(within(mixed[k].as_slice(), cab.as_slice(), terms.as_slice()), "L_g L_f^{k} h");
            let adk = &neg_power * &system.b;
            let terms = &abs_power * &b_abs;
            prop_assert!(within(ad[k].as_slice(), adk.as_slice(), terms.as_slice()), "ad_f^{k} g");
            power = &system.a * power;
            neg_power = -&system.a * neg_power;
            abs_power = &a_abs * abs_power;
        }
    }

    #[test]
    fn quadratic_flow_has_closed_form_lie_derivatives(x0 in -0.9..0.9f64) {
        // ẋ = x², h = x: L_f^k h = k! x^(k+1), every order of both paths.
        let f = Square;
        let taylor = taylor::lie_derivatives(&f, &Identity, &[x0], 31).expect("taylor");
        let nested = nested::lie_derivatives_nested(&f, &Identity, &[x0], 8).expect("nested");
        let mut factorial = 1.0;
        for k in 0..=31 {
            if k > 0 {
                factorial *= k as f64;
            }
            let want = factorial * x0.powi(k as i32 + 1);
            prop_assert!((taylor[(k, 0)] - want).abs() <= 1e-13 * want.abs(), "k = {k}");
            if k <= 8 {
                prop_assert!((nested[(k, 0)] - want).abs() <= 1e-13 * want.abs(), "nested k = {k}");
            }
        }
    }

    #[test]
    fn high_orders_stay_exact_on_the_taylor_path(x in point3()) {
        // The Taylor path at order 24 against its own order-8 evaluation (coefficients of a
        // lower order must not change when more are computed).
        let stress = Stress::new().expect("system");
        let (f, h) = (Drift(&stress), Output(&stress));
        let low = taylor::lie_derivatives(&f, &h, &x, 8).expect("low");
        let high = taylor::lie_derivatives(&f, &h, &x, 24).expect("high");
        for k in 0..=8 {
            for i in 0..2 {
                prop_assert!((low[(k, i)] - high[(k, i)]).abs() <= 1e-13 * low.row(k).amax().max(1e-300));
            }
        }
        let nested8 = nested::lie_derivatives_nested(&f, &h, &x, 8).expect("nested");
        prop_assert!(normwise_error(low.row(8).transpose().as_slice(), nested8.row(8).transpose().as_slice()) < 1e-12);
    }
}

#[test]
fn errors_carry_the_numbers() -> Result<()> {
    use lieflow::core::LieError;
    let stress = Stress::new()?;
    let too_short = [0.1, 0.2];
    assert_eq!(
        lie_derivatives(&stress, &too_short, 2, Path::Taylor),
        Err(LieError::DimensionMismatch {
            what: "point",
            expected: 3,
            found: 2
        })
    );
    assert_eq!(
        lie_derivatives(&stress, &[0.0; 3], 9, Path::Nested),
        Err(LieError::OrderTooHigh {
            order: 9,
            max: 8,
            path: "nested"
        })
    );
    assert_eq!(
        lie_derivatives(&stress, &[0.0; 3], 32, Path::Taylor),
        Err(LieError::OrderTooHigh {
            order: 32,
            max: 31,
            path: "taylor"
        })
    );
    assert!(matches!(
        lie_derivatives(&stress, &[f64::NAN, 0.0, 0.0], 2, Path::Taylor),
        Err(LieError::NonFinitePoint { index: 0, .. })
    ));
    assert!(matches!(
        InputField::new(&stress, 2),
        Err(LieError::IndexOutOfRange {
            index: 2,
            count: 2,
            ..
        })
    ));
    // A model value that overflows, exp(0.3·x1) at x1 = 1e4, is reported, not returned.
    assert!(matches!(
        lie_derivatives(&stress, &[1e4, 0.0, 0.0], 2, Path::Taylor),
        Err(LieError::NonFinite { .. })
    ));
    Ok(())
}
