//! Taylor propagation over programs, against closed forms and against derivatives computed by
//! num-dual's nested third-order duals.

use std::f64::consts::FRAC_PI_2;

use lieflow_graph::taylor::{directional_lie_derivatives, flow_series, lie_derivatives};
use lieflow_graph::{Builder, Fun, GraphError, Id, Program, eval};
use num_dual::{Dual3, Dual3_64, Dual64, DualNum};

/// |a − b| ≤ tol·max(|b|, 1).
fn assert_close(got: f64, want: f64, tol: f64, what: &str) {
    assert!(
        (got - want).abs() <= tol * want.abs().max(1.0),
        "{what}: got {got:e}, want {want:e} (difference {:e})",
        (got - want).abs()
    );
}

fn factorial(k: usize) -> f64 {
    (1..=k).map(|j| j as f64).product()
}

/// Nested third-order duals: x = x₀ + s + t with s⁴ = t⁴ = 0, so that the coefficient of
/// sⁱtʲ (as a derivative: the part `vi.vj`) of φ(x) is φ⁽ⁱ⁺ʲ⁾(x₀).
type D = Dual3<Dual3_64>;

fn seed(x0: f64) -> D {
    Dual3::new(
        Dual3::new(x0, 1.0, 0.0, 0.0),
        Dual3::new(1.0, 0.0, 0.0, 0.0),
        Dual3::from_re(0.0),
        Dual3::from_re(0.0),
    )
}

/// φ⁽ᵐ⁾(x₀) for m = 0..=6 from φ on nested duals.
fn derivatives(phi: impl Fn(D) -> D, x0: f64) -> [f64; 7] {
    let y = phi(seed(x0));
    [
        y.re.re, y.re.v1, y.re.v2, y.re.v3, y.v1.v3, y.v2.v3, y.v3.v3,
    ]
}

/// The single-state system ẋ = 1 (x(t) = x₀ + t) with outputs `h(builder, x)`: the program
/// whose coefficients are [hᵢ]_k = hᵢ⁽ᵏ⁾(x₀)/k!.
#[expect(
    clippy::expect_used,
    reason = "a test helper: a failure fails the test"
)]
fn unit_flow(n_params: usize, h: impl FnOnce(&mut Builder, Id) -> Vec<Id>) -> Program {
    let mut b = Builder::new(1, n_params);
    let x = b.input(0);
    let one = b.constant(1.0);
    let mut outputs = vec![one];
    outputs.extend(h(&mut b, x));
    Program::new(&b.finish(), &outputs).expect("valid outputs")
}

/// u(x) = c₀ + c₁x + c₂x², a smooth argument with nonzero coefficients of every order up to 2
/// (so that the rules see u_k ≠ 0 and products of them).
fn quadratic(b: &mut Builder, x: Id, c: [f64; 3]) -> Id {
    let c0 = b.constant(c[0]);
    let c1 = b.constant(c[1]);
    let c2 = b.constant(c[2]);
    let lin = b.mul(c1, x);
    let xx = b.mul(x, x);
    let quad = b.mul(c2, xx);
    let s = b.add(c0, lin);
    b.add(s, quad)
}

fn quadratic_d(x: D, c: [f64; 3]) -> D {
    x * x * c[2] + x * c[1] + c[0]
}

/// Checks the 0..=6 coefficients of h = φ(u(x)) along ẋ = 1 against φ∘u on nested duals.
#[expect(
    clippy::expect_used,
    reason = "a test helper: a failure fails the test"
)]
fn check_composite(
    name: &str,
    x0: f64,
    c: [f64; 3],
    build: impl Fn(&mut Builder, Id) -> Id,
    reference: impl Fn(D) -> D,
) {
    let program = unit_flow(0, |b, x| {
        let u = quadratic(b, x, c);
        vec![build(b, u)]
    });
    let series = flow_series::<f64>(&program, &[x0], &[], 6).expect("lengths match");
    let want = derivatives(|x| reference(quadratic_d(x, c)), x0);
    for k in 0..=6 {
        assert_close(
            series[k],
            want[k] / factorial(k),
            1e-12,
            &format!("{name}: [h]_{k}"),
        );
    }
    // Coefficient 0 is the evaluation, bit for bit.
    let values = eval(program.graph(), &[x0], &[]).expect("lengths match");
    let h = program.outputs()[1];
    assert_eq!(
        series[0].to_bits(),
        values[h.index()].to_bits(),
        "{name}: [h]_0"
    );
}

/// Every function of one argument, at order 6, against num-dual's derivatives: (function,
/// x₀ and u = c₀ + c₁x + c₂x² with u(x₀) inside the domain, reference on duals).
#[test]
fn every_function_matches_the_derivatives_of_num_dual() {
    type Case = (Fun, f64, [f64; 3], fn(D) -> D);
    let cases: [Case; 19] = [
        (Fun::Sqrt, 0.4, [1.2, 0.5, -0.3], |u| u.sqrt()),
        (Fun::Cbrt, 0.4, [-1.2, 0.5, -0.3], |u| u.cbrt()),
        (Fun::Exp, 0.4, [0.2, 0.5, -0.3], |u| u.exp()),
        (Fun::ExpM1, 0.4, [0.2, 0.5, -0.3], |u| u.exp_m1()),
        (Fun::Ln, 0.4, [1.2, 0.5, -0.3], |u| u.ln()),
        (Fun::Ln1p, 0.4, [0.2, 0.5, -0.3], |u| u.ln_1p()),
        (Fun::Sin, 0.4, [0.2, 0.9, -0.3], |u| u.sin()),
        (Fun::Cos, 0.4, [0.2, 0.9, -0.3], |u| u.cos()),
        (Fun::Tan, 0.4, [0.2, 0.9, -0.3], |u| u.tan()),
        (Fun::Asin, 0.4, [0.1, 0.5, -0.3], |u| u.asin()),
        (Fun::Acos, 0.4, [0.1, 0.5, -0.3], |u| u.acos()),
        (Fun::Atan, 0.4, [0.2, 0.9, -0.3], |u| u.atan()),
        (Fun::Sinh, 0.4, [0.2, 0.9, -0.3], |u| u.sinh()),
        (Fun::Cosh, 0.4, [0.2, 0.9, -0.3], |u| u.cosh()),
        (Fun::Tanh, 0.4, [0.2, 0.9, -0.3], |u| u.tanh()),
        (Fun::Asinh, 0.4, [0.2, 0.9, -0.3], |u| u.asinh()),
        (Fun::Acosh, 0.4, [1.5, 0.9, -0.3], |u| u.acosh()),
        (Fun::Atanh, 0.4, [0.1, 0.5, -0.3], |u| u.atanh()),
        // |u| with u(x₀) < 0: −u.
        (Fun::Abs, 0.4, [-1.2, 0.5, -0.3], |u| -u),
    ];
    for (fun, x0, c, reference) in cases {
        check_composite(fun.name(), x0, c, |b, u| b.unary(fun, u), reference);
    }
    // |u| with u(x₀) > 0: u.
    check_composite(
        "abs (u > 0)",
        0.4,
        [1.2, 0.5, -0.3],
        |b, u| b.unary(Fun::Abs, u),
        |u| u,
    );
}

#[test]
fn powers_quotients_and_atan2_match_the_derivatives_of_num_dual() {
    let c = [1.2, 0.5, -0.3];
    check_composite("u^2.5", 0.4, c, |b, u| b.powf(u, 2.5), |u| u.powf(2.5));
    check_composite("u^-0.7", 0.4, c, |b, u| b.powf(u, -0.7), |u| u.powf(-0.7));
    check_composite(
        "sin(x)/u",
        0.4,
        c,
        |b, u| {
            let x = b.input(0);
            let s = b.unary(Fun::Sin, x);
            b.div(s, u)
        },
        |u| {
            // u is quadratic_d(x); x is recovered from the seed.
            let x = seed(0.4);
            x.sin() / u
        },
    );
    // atan2(y, x) on the four quadrants (y = u, x = ±(0.7 + x) or y = −u).
    for (sy, sx) in [(1.0, 1.0), (1.0, -1.0), (-1.0, -1.0), (-1.0, 1.0)] {
        check_composite(
            &format!("atan2({sy}·u, {sx}·(0.7 + x))"),
            0.4,
            c,
            |b, u| {
                let x = b.input(0);
                let (ky, kx, seven) = (b.constant(sy), b.constant(sx), b.constant(0.7));
                let y = b.mul(ky, u);
                let s = b.add(seven, x);
                let xx = b.mul(kx, s);
                b.atan2(y, xx)
            },
            move |u| {
                let x = seed(0.4);
                (u * sy).atan2((x + 0.7) * sx)
            },
        );
    }
}

/// Closed-form Taylor coefficients at a high order along ẋ = 1: (e^x)_k = e^{x₀}/k!,
/// (ln x)_k = (−1)^{k+1}/(k x₀^k), (sin x)_k = sin(x₀ + kπ/2)/k!, (x^a)_k = C(a, k) x₀^{a−k},
/// (1/x)_k = (−1)^k / x₀^{k+1}, (√x)_k = C(1/2, k) x₀^{1/2−k}.
#[test]
fn elementary_series_at_order_25() {
    let order = 25;
    let x0: f64 = 0.8;
    let program = unit_flow(0, |b, x| {
        let one = b.constant(1.0);
        vec![
            b.unary(Fun::Exp, x),
            b.unary(Fun::Ln, x),
            b.unary(Fun::Sin, x),
            b.unary(Fun::Cos, x),
            b.powf(x, 1.7),
            b.div(one, x),
            b.unary(Fun::Sqrt, x),
            b.unary(Fun::Cbrt, x),
        ]
    });
    let s = flow_series::<f64>(&program, &[x0], &[], order).expect("lengths match");
    let row = |i: usize, k: usize| s[i * (order + 1) + k];
    let binomial = |a: f64, k: usize| {
        (0..k)
            .map(|j| (a - j as f64) / (j + 1) as f64)
            .product::<f64>()
    };
    for k in 0..=order {
        let kf = k as f64;
        let tol = 1e-12;
        assert_close(row(0, k), x0.exp() / factorial(k), tol, "exp");
        let ln = if k == 0 {
            x0.ln()
        } else {
            -(-1.0f64).powi(k as i32) / (kf * x0.powi(k as i32))
        };
        assert_close(row(1, k), ln, tol, "ln");
        assert_close(
            row(2, k),
            (x0 + kf * FRAC_PI_2).sin() / factorial(k),
            tol,
            "sin",
        );
        assert_close(
            row(3, k),
            (x0 + kf * FRAC_PI_2).cos() / factorial(k),
            tol,
            "cos",
        );
        let rel = |got: f64, want: f64, what: &str| {
            assert!(
                (got - want).abs() <= tol * want.abs(),
                "{what}_{k}: {got:e} vs {want:e}"
            );
        };
        rel(row(4, k), binomial(1.7, k) * x0.powf(1.7 - kf), "x^1.7");
        rel(
            row(5, k),
            (-1.0f64).powi(k as i32) / x0.powi(k as i32 + 1),
            "1/x",
        );
        rel(row(6, k), binomial(0.5, k) * x0.powf(0.5 - kf), "sqrt");
        rel(
            row(7, k),
            binomial(1.0 / 3.0, k) * x0.powf(1.0 / 3.0 - kf),
            "cbrt",
        );
    }
}

/// ẋ = −a x (a a parameter): L_f^k x = (−a)^k x₀.
#[test]
fn linear_decay() {
    let mut b = Builder::new(1, 1);
    let (x, a) = (b.input(0), b.param(0));
    let ax = b.mul(a, x);
    let f = b.neg(ax);
    let program = Program::new(&b.finish(), &[f, x]).expect("valid outputs");
    let (x0, a) = (1.3, 0.7);
    let order = 30;
    let lie = lie_derivatives(&program, &[x0], &[a], order).expect("lengths match");
    for (k, &l) in lie.iter().enumerate() {
        let want = (-a).powi(k as i32) * x0;
        assert!(
            (l - want).abs() <= 1e-13 * want.abs(),
            "k = {k}: {l:e} vs {want:e}"
        );
    }
}

/// ẋ = x²: x(t) = x₀/(1 − x₀t), so [x]_k = x₀^{k+1} and L_f^k x = k!·x₀^{k+1}; the tangent
/// in the direction 1 is (k+1)!·x₀^k.
#[test]
fn quadratic_blow_up() {
    let mut b = Builder::new(1, 0);
    let x = b.input(0);
    let f = b.mul(x, x);
    let program = Program::new(&b.finish(), &[f, x]).expect("valid outputs");
    let x0: f64 = 0.6;
    let order = 20;
    let series = flow_series::<f64>(&program, &[x0], &[], order).expect("lengths match");
    let lie = lie_derivatives(&program, &[x0], &[], order).expect("lengths match");
    let tangent =
        directional_lie_derivatives(&program, &[x0], &[1.0], &[], order).expect("lengths");
    for k in 0..=order {
        let coefficient = x0.powi(k as i32 + 1);
        assert!(
            (series[k] - coefficient).abs() <= 1e-13 * coefficient,
            "[x]_{k}"
        );
        let want = factorial(k) * coefficient;
        assert!((lie[k] - want).abs() <= 1e-13 * want, "L_f^{k} x");
        let want = factorial(k + 1) * x0.powi(k as i32);
        assert!((tangent[k] - want).abs() <= 1e-13 * want, "d L_f^{k} x");
    }
}

/// The pendulum f = (x₂, −sin x₁) with h = (x₁, x₂).
#[expect(
    clippy::expect_used,
    reason = "a test helper: a failure fails the test"
)]
fn pendulum() -> Program {
    let mut b = Builder::new(2, 0);
    let (x1, x2) = (b.input(0), b.input(1));
    let s = b.unary(Fun::Sin, x1);
    let f2 = b.neg(s);
    Program::new(&b.finish(), &[x2, f2, x1, x2]).expect("valid outputs")
}

/// L_f^k x₁ for k = 0..=5 of the pendulum, and their gradients (∂/∂x₁, ∂/∂x₂).
fn pendulum_closed_form(x1: f64, x2: f64) -> [(f64, [f64; 2]); 6] {
    let (s, c) = x1.sin_cos();
    let c2 = (2.0 * x1).cos();
    [
        (x1, [1.0, 0.0]),
        (x2, [0.0, 1.0]),
        (-s, [-c, 0.0]),
        (-c * x2, [s * x2, -c]),
        (s * x2 * x2 + c * s, [c * x2 * x2 + c2, 2.0 * s * x2]),
        (
            c * x2.powi(3) + c2 * x2 - 2.0 * s * s * x2,
            [
                -s * x2.powi(3) - 2.0 * (2.0 * x1).sin() * x2 - 4.0 * s * c * x2,
                3.0 * c * x2 * x2 + c2 - 2.0 * s * s,
            ],
        ),
    ]
}

#[test]
fn pendulum_lie_derivatives_and_mixed_derivatives() {
    let program = pendulum();
    let order = 4;
    let stride = order + 1;
    for (x1, x2) in [(0.7, -0.4), (-2.1, 1.3), (0.0, 0.5)] {
        let closed = pendulum_closed_form(x1, x2);
        let lie = lie_derivatives(&program, &[x1, x2], &[], order).expect("lengths match");
        // g = (0, 1) and an arbitrary direction v.
        for v in [[0.0, 1.0], [0.3, -0.7]] {
            let mixed =
                directional_lie_derivatives(&program, &[x1, x2], &v, &[], order).expect("lengths");
            for k in 0..=order {
                // h₁ = x₁: L_f^k x₁; h₂ = x₂ = L_f x₁: L_f^k x₂ = L_f^{k+1} x₁.
                for (i, shift) in [(0, 0), (1, 1)] {
                    let (value, grad) = closed[k + shift];
                    assert_close(lie[i * stride + k], value, 1e-12, &format!("L_f^{k} h_{i}"));
                    let want = grad[0] * v[0] + grad[1] * v[1];
                    assert_close(
                        mixed[i * stride + k],
                        want,
                        1e-12,
                        &format!("L_v L_f^{k} h_{i}"),
                    );
                }
            }
        }
    }
}

/// The unicycle ṗx = v cos θ, ṗy = v sin θ, θ̇ = ω (v, ω parameters), h = px:
/// px(t) = px₀ + (v/ω)(sin(θ₀ + ωt) − sin θ₀), so L_f^k px = v ω^{k−1} sin(θ₀ + kπ/2) for
/// k ≥ 1, and in the direction (a, b, c): L_(a,b,c) L_f^k px = c·v ω^{k−1} cos(θ₀ + kπ/2)
/// (a for k = 0).
#[test]
fn unicycle_at_order_12() {
    let mut b = Builder::new(3, 2);
    let theta = b.input(2);
    let (v, w) = (b.param(0), b.param(1));
    let (c, s) = (b.unary(Fun::Cos, theta), b.unary(Fun::Sin, theta));
    let f0 = b.mul(v, c);
    let f1 = b.mul(v, s);
    let px = b.input(0);
    let program = Program::new(&b.finish(), &[f0, f1, w, px]).expect("valid outputs");
    let x0 = [0.3, -1.0, 0.9];
    let p = [1.5, 0.8];
    let order = 12;
    let lie = lie_derivatives(&program, &x0, &p, order).expect("lengths match");
    let dir = [0.4, -0.2, 1.1];
    let mixed = directional_lie_derivatives(&program, &x0, &dir, &p, order).expect("lengths");
    let (v, w, th) = (p[0], p[1], x0[2]);
    for k in 0..=order {
        let kf = k as f64;
        let (value, tangent) = if k == 0 {
            (x0[0], dir[0])
        } else {
            let scale = v * w.powi(k as i32 - 1);
            (
                scale * (th + kf * FRAC_PI_2).sin(),
                dir[2] * scale * (th + kf * FRAC_PI_2).cos(),
            )
        };
        assert_close(lie[k], value, 1e-12, &format!("L_f^{k} px"));
        assert_close(mixed[k], tangent, 1e-12, &format!("L_v L_f^{k} px"));
    }
}

/// ẋ = 1 and X = A(x)⁻¹B(x) with A = [[0.1x, 1 + x], [2 − x, sin x]] (A₀₀ small: the solve
/// pivots) and B = [[1 + x², x], [cos x, 1]], against the closed-form inverse
/// A⁻¹ = [[a₁₁, −a₀₁], [−a₁₀, a₀₀]]/det on nested duals.
#[test]
fn a_two_by_two_solve_matches_the_closed_form_inverse() {
    let x0 = 0.3;
    let program = unit_flow(0, |b, x| {
        let (tenth, one, two) = (b.constant(0.1), b.constant(1.0), b.constant(2.0));
        let a00 = b.mul(tenth, x);
        let a01 = b.add(one, x);
        let a10 = b.sub(two, x);
        let a11 = b.unary(Fun::Sin, x);
        let xx = b.mul(x, x);
        let b00 = b.add(one, xx);
        let b10 = b.unary(Fun::Cos, x);
        b.solve(2, &[a00, a01, a10, a11], &[b00, x, b10, one])
            .expect("sizes")
    });
    let order = 6;
    let series = flow_series::<f64>(&program, &[x0], &[], order).expect("lengths match");
    let entry = |e: usize| {
        move |x: D| {
            let (a00, a01, a10, a11) = (x * 0.1, x + 1.0, -x + 2.0, x.sin());
            let (b00, b01, b10, b11) = (x * x + 1.0, x, x.cos(), D::from(1.0));
            let det = a00 * a11 - a01 * a10;
            let inv = [a11 / det, -a01 / det, -a10 / det, a00 / det];
            let (row, col) = (e / 2, e % 2);
            let bc = if col == 0 { [b00, b10] } else { [b01, b11] };
            inv[row * 2] * bc[0] + inv[row * 2 + 1] * bc[1]
        }
    };
    for e in 0..4 {
        let want = derivatives(entry(e), x0);
        for k in 0..=order {
            assert_close(
                series[e * (order + 1) + k],
                want[k] / factorial(k),
                1e-12,
                &format!("[X_{e}]_{k}"),
            );
        }
    }
    let values = eval(program.graph(), &[x0], &[]).expect("lengths match");
    for (e, h) in program.outputs()[1..].iter().enumerate() {
        assert_eq!(
            series[e * (order + 1)].to_bits(),
            values[h.index()].to_bits()
        );
    }
}

/// A 3×3 solve whose entries depend on the state, inside the drift: ẋ = 1 and
/// x(t) = x₀ + t, h = A(x)⁻¹b(x), against num-dual's nested duals through the evaluation.
#[test]
fn a_three_by_three_solve_matches_nested_duals() {
    let x0 = 0.45;
    let build = |b: &mut Builder, x: Id| {
        let c = |b: &mut Builder, v: f64| b.constant(v);
        let (s, co, e) = (
            b.unary(Fun::Sin, x),
            b.unary(Fun::Cos, x),
            b.unary(Fun::Exp, x),
        );
        let (k1, k2, k3) = (c(b, 0.05), c(b, 3.0), c(b, -1.0));
        let a00 = b.mul(k1, x);
        let a01 = b.add(k2, s);
        let a02 = co;
        let a10 = e;
        let a11 = b.mul(x, x);
        let a12 = k3;
        let a20 = b.add(x, k2);
        let a21 = k1;
        let a22 = b.sub(e, s);
        let xs = b.mul(x, s);
        b.solve(
            3,
            &[a00, a01, a02, a10, a11, a12, a20, a21, a22],
            &[x, xs, co],
        )
        .expect("sizes")
    };
    let program = unit_flow(0, build);
    let order = 6;
    let series = flow_series::<f64>(&program, &[x0], &[], order).expect("lengths match");
    // The same graph evaluated on nested duals at x₀ + s + t (an independent solve: Gaussian
    // elimination on the duals).
    let values = eval(program.graph(), &[seed(x0)], &[]).expect("lengths match");
    for (e, h) in program.outputs()[1..].iter().enumerate() {
        let y = values[h.index()];
        let want = [
            y.re.re, y.re.v1, y.re.v2, y.re.v3, y.v1.v3, y.v2.v3, y.v3.v3,
        ];
        for k in 0..=order {
            assert_close(
                series[e * (order + 1) + k],
                want[k] / factorial(k),
                1e-11,
                &format!("[X_{e}]_{k}"),
            );
        }
    }
}

/// Coefficient 0 is the evaluation bit for bit, on `f64` and on `Dual64`, for a drift and
/// outputs that use every operation; the tangent at order 0 is the derivative of the value.
#[test]
fn order_zero_is_the_evaluation() {
    let mut b = Builder::new(2, 1);
    let (x, y, p) = (b.input(0), b.input(1), b.param(0));
    let half = b.constant(0.5);
    let small = b.mul(half, x);
    let mut outs = Vec::new();
    for fun in [
        Fun::Sqrt,
        Fun::Cbrt,
        Fun::Exp,
        Fun::ExpM1,
        Fun::Ln,
        Fun::Ln1p,
        Fun::Sin,
        Fun::Cos,
        Fun::Tan,
        Fun::Asin,
        Fun::Acos,
        Fun::Atan,
        Fun::Sinh,
        Fun::Cosh,
        Fun::Tanh,
        Fun::Asinh,
        Fun::Atanh,
        Fun::Abs,
    ] {
        outs.push(b.unary(fun, small));
    }
    let two = b.constant(2.0);
    let big = b.add(two, y);
    outs.push(b.unary(Fun::Acosh, big));
    outs.push(b.atan2(y, x));
    outs.push(b.powf(big, -1.3));
    outs.push(b.div(x, big));
    let px = b.mul(p, x);
    let a = [px, y, x, big];
    let rhs = [half, x, y, p];
    outs.extend(b.solve(2, &a, &rhs).expect("sizes"));
    let s = b.unary(Fun::Sin, x);
    let f0 = b.mul(s, y);
    let f1 = b.sub(p, x);
    let mut outputs = vec![f0, f1];
    outputs.extend(&outs);
    let program = Program::new(&b.finish(), &outputs).expect("valid outputs");
    let outputs = program.outputs();
    let (x0, p0) = ([0.6, 0.35], [1.7]);
    let order = 5;
    let series = flow_series::<f64>(&program, &x0, &p0, order).expect("lengths match");
    let values = eval(program.graph(), &x0, &p0).expect("lengths match");
    for (i, h) in outputs[2..].iter().enumerate() {
        assert_eq!(
            series[i * (order + 1)].to_bits(),
            values[h.index()].to_bits(),
            "output {i}"
        );
        assert!(
            series[i * (order + 1)..(i + 1) * (order + 1)]
                .iter()
                .all(|c| c.is_finite())
        );
    }
    let v = [0.3, -1.1];
    let seeded = [Dual64::new(x0[0], v[0]), Dual64::new(x0[1], v[1])];
    let series = flow_series::<Dual64>(&program, &seeded, &p0, order).expect("lengths match");
    let values = eval(program.graph(), &seeded, &p0).expect("lengths match");
    let mixed = directional_lie_derivatives(&program, &x0, &v, &p0, order).expect("lengths");
    for (i, h) in outputs[2..].iter().enumerate() {
        let (got, want) = (series[i * (order + 1)], values[h.index()]);
        assert_eq!(got.re.to_bits(), want.re.to_bits(), "output {i}");
        assert_eq!(got.eps.to_bits(), want.eps.to_bits(), "output {i}");
        assert_eq!(
            mixed[i * (order + 1)].to_bits(),
            want.eps.to_bits(),
            "output {i}"
        );
    }
    // The real parts on Dual64 are the f64 series.
    let reals = flow_series::<f64>(&program, &x0, &p0, order).expect("lengths match");
    for (d, r) in series.iter().zip(&reals) {
        assert_close(d.re, *r, 1e-14, "real part");
    }
}

#[test]
fn dimension_mismatches_are_errors() {
    let program = pendulum();
    let mismatch = |r: Result<Vec<f64>, GraphError>| {
        assert!(
            matches!(r, Err(GraphError::DimensionMismatch { .. })),
            "{r:?}"
        );
    };
    mismatch(lie_derivatives(&program, &[0.1], &[], 3));
    mismatch(lie_derivatives(&program, &[0.1, 0.2], &[1.0], 3));
    mismatch(directional_lie_derivatives(
        &program,
        &[0.1, 0.2],
        &[1.0],
        &[],
        3,
    ));
    mismatch(directional_lie_derivatives(
        &program,
        &[0.1],
        &[1.0, 0.0],
        &[],
        3,
    ));
    assert!(matches!(
        flow_series::<Dual64>(&program, &[Dual64::from(0.1)], &[], 3),
        Err(GraphError::DimensionMismatch { .. })
    ));
    // Fewer outputs than states.
    let mut b = Builder::new(2, 0);
    let x = b.input(0);
    let short = Program::new(&b.finish(), &[x]).expect("valid outputs");
    mismatch(lie_derivatives(&short, &[0.1, 0.2], &[], 3));
    // No h: an empty result; order 0: the values.
    let mut b = Builder::new(1, 0);
    let x = b.input(0);
    let none = Program::new(&b.finish(), &[x]).expect("valid outputs");
    assert_eq!(lie_derivatives(&none, &[0.1], &[], 3), Ok(vec![]));
    assert_eq!(
        lie_derivatives(&pendulum(), &[0.1, 0.2], &[], 0),
        Ok(vec![0.1, 0.2])
    );
}
