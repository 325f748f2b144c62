//! Identities of the engine as property tests: automatic differentiation against central
//! finite differences, the algebra of brackets, closed forms at high orders, and the tables
//! of the runtime graph against the nested dual-number maps of the model itself.

#![expect(
    clippy::expect_used,
    reason = "a test fails loudly on a broken fixture"
)]

mod common;

use common::{Stress, normwise_error};
use lieflow::core::{
    ControlAffine, Domain, Drift, InputField, LieBracket, LieDerivative, Output, Result, Scalar,
    Signature, SmoothMap, ad_sequence, eval_at, jacobian, lie_derivatives, mixed_lie_derivatives,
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

/// ẋ = x², y = x on ℝ, no inputs.
struct Square(Signature);

impl Square {
    fn new() -> Self {
        let domain = Domain::cube(1, 1.0).expect("domain");
        Self(Signature::new("square", &["x"], &[], &["y"], domain).expect("signature"))
    }
}

impl ControlAffine for Square {
    fn signature(&self) -> &Signature {
        &self.0
    }
    fn drift<S: Scalar>(&self, x: &[S], f: &mut [S]) {
        f[0] = x[0] * x[0];
    }
    fn input_fields<S: Scalar>(&self, _x: &[S], _g: &mut [S]) {}
    fn output<S: Scalar>(&self, x: &[S], y: &mut [S]) {
        y[0] = x[0];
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
    fn graph_tables_equal_the_nested_maps_of_the_model(x in point3()) {
        // The runtime graph's Taylor propagation and bracket graphs against the model's own
        // generic code on nested duals (`LieDerivative`, `LieBracket`: one dual level each).
        let stress = Stress::new().expect("system");
        let (f, h) = (Drift(&stress), Output(&stress));
        let g: Vec<InputField<'_, Stress>> = (0..2).map(|j| InputField::new(&stress, j).expect("g")).collect();
        let l1 = LieDerivative::new(&f, &h).expect("L");
        let l2 = LieDerivative::new(&f, &l1).expect("L");
        let l3 = LieDerivative::new(&f, &l2).expect("L");
        let l4 = LieDerivative::new(&f, &l3).expect("L");
        let nested_lie = [
            eval_at(&h, &x).expect("h"),
            eval_at(&l1, &x).expect("L"),
            eval_at(&l2, &x).expect("L"),
            eval_at(&l3, &x).expect("L"),
            eval_at(&l4, &x).expect("L"),
        ];
        let lie = lie_derivatives(&stress, &x, 4).expect("lie");
        for (k, want) in nested_lie.iter().enumerate() {
            let got: Vec<f64> = lie.row(k).iter().copied().collect();
            prop_assert!(normwise_error(&got, want) < 1e-12, "L_f^{k} h: {got:?} vs {want:?}");
        }
        let mixed = mixed_lie_derivatives(&stress, &x, 2).expect("mixed");
        for (j, gj) in g.iter().enumerate() {
            let want = [
                eval_at(&LieDerivative::new(gj, &h).expect("L"), &x).expect("L"),
                eval_at(&LieDerivative::new(gj, &l1).expect("L"), &x).expect("L"),
                eval_at(&LieDerivative::new(gj, &l2).expect("L"), &x).expect("L"),
            ];
            for (k, want) in want.iter().enumerate() {
                let got: Vec<f64> = mixed[k].column(j).iter().copied().collect();
                prop_assert!(normwise_error(&got, want) < 1e-12, "L_g{j} L_f^{k} h: {got:?} vs {want:?}");
            }
        }
        let ad = ad_sequence(&stress, &x, 3).expect("ad");
        for (j, gj) in g.iter().enumerate() {
            let b1 = LieBracket::new(&f, gj).expect("b");
            let b2 = LieBracket::new(&f, &b1).expect("b");
            let b3 = LieBracket::new(&f, &b2).expect("b");
            let want = [
                eval_at(gj, &x).expect("g"),
                eval_at(&b1, &x).expect("b"),
                eval_at(&b2, &x).expect("b"),
                eval_at(&b3, &x).expect("b"),
            ];
            for (k, want) in want.iter().enumerate() {
                let got: Vec<f64> = ad[k].column(j).iter().copied().collect();
                prop_assert!(normwise_error(&got, want) < 1e-12, "ad_f^{k} g{j}: {got:?} vs {want:?}");
            }
        }
    }

    #[test]
    fn linear_systems_have_closed_form_derivatives(
        entries in prop::collection::vec(-1.0..1.0f64, 32),
        x in prop::collection::vec(-1.0..1.0f64, 4),
    ) {
        // L_f^k h = C A^k x, L_g L_f^k h = C A^k B, ad_f^k b = (−A)^k b, to order 31.
        let system = Linear::new(&entries);
        let xv = DVector::from_column_slice(&x);
        let lie = lie_derivatives(&system, &x, 31).expect("lie");
        let mixed = mixed_lie_derivatives(&system, &x, 31).expect("mixed");
        let ad = ad_sequence(&system, &x, 31).expect("ad");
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
        // ẋ = x², h = x: L_f^k h = k! x^(k+1), at every order to 40.
        let lie = lie_derivatives(&Square::new(), &[x0], 40).expect("lie");
        let mut factorial = 1.0;
        for k in 0..=40 {
            if k > 0 {
                factorial *= k as f64;
            }
            let want = factorial * x0.powi(k as i32 + 1);
            prop_assert!((lie[(k, 0)] - want).abs() <= 1e-13 * want.abs(), "k = {k}");
        }
    }

    #[test]
    fn lower_orders_do_not_change_when_more_are_computed(x in point3()) {
        let stress = Stress::new().expect("system");
        let low = lie_derivatives(&stress, &x, 8).expect("low");
        let high = lie_derivatives(&stress, &x, 24).expect("high");
        for k in 0..=8 {
            for i in 0..2 {
                prop_assert!((low[(k, i)] - high[(k, i)]).abs() <= 1e-13 * low.row(k).amax().max(1e-300));
            }
        }
    }
}

#[test]
fn errors_carry_the_numbers() -> Result<()> {
    use lieflow::core::LieError;
    let stress = Stress::new()?;
    let too_short = [0.1, 0.2];
    assert_eq!(
        lie_derivatives(&stress, &too_short, 2),
        Err(LieError::DimensionMismatch {
            what: "point",
            expected: 3,
            found: 2
        })
    );
    assert!(matches!(
        lie_derivatives(&stress, &[f64::NAN, 0.0, 0.0], 2),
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
        lie_derivatives(&stress, &[1e4, 0.0, 0.0], 2),
        Err(LieError::NonFinite { .. })
    ));
    Ok(())
}
