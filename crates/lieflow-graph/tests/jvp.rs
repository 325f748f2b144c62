//! Forward mode as a graph transform: every rule against closed forms and against num-dual's
//! evaluation of the original graph, Lie brackets (the unicycle, antisymmetry, Jacobi), iterated
//! Lie derivatives to depth 12 and the size of the graphs they build.

use lieflow_graph::jvp::{jacobian, jvp, lie_bracket, lie_derivative};
use lieflow_graph::{Builder, Fun, Id, Op, eval};
use num_dual::{Dual64, HyperDual64};

const TOL: f64 = 1e-12;

/// |a − b| ≤ tol·max(1, |a|, |b|).
fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * 1f64.max(a.abs()).max(b.abs())
}

#[track_caller]
fn assert_close(got: f64, want: f64, what: &str) {
    assert!(
        close(got, want, TOL),
        "{what}: got {got:e}, want {want:e} (diff {:e})",
        (got - want).abs()
    );
}

/// The `f64` values of `nodes` at `x`, `p`.
fn values(b: &Builder, nodes: &[Id], x: &[f64], p: &[f64]) -> Vec<f64> {
    let g = b.clone().finish();
    let v = eval(&g, x, p).unwrap_or_else(|e| panic!("eval: {e}"));
    nodes.iter().map(|id| v[id.index()]).collect()
}

/// The directional derivatives of `nodes` at `x` along `s` by num-dual on the original graph.
fn dual_dir(b: &Builder, nodes: &[Id], x: &[f64], s: &[f64], p: &[f64]) -> Vec<f64> {
    let g = b.clone().finish();
    let xd: Vec<Dual64> = x.iter().zip(s).map(|(&a, &d)| Dual64::new(a, d)).collect();
    let v = eval(&g, &xd, p).unwrap_or_else(|e| panic!("eval: {e}"));
    nodes.iter().map(|id| v[id.index()].eps).collect()
}

/// The second directional derivatives ∂²v/∂x² (s, t) by num-dual's hyper-dual numbers.
fn hyper_dir(b: &Builder, nodes: &[Id], x: &[f64], s: &[f64], t: &[f64], p: &[f64]) -> Vec<f64> {
    let g = b.clone().finish();
    let xd: Vec<HyperDual64> = (0..x.len())
        .map(|i| HyperDual64::new(x[i], s[i], t[i], 0.0))
        .collect();
    let v = eval(&g, &xd, p).unwrap_or_else(|e| panic!("eval: {e}"));
    nodes.iter().map(|id| v[id.index()].eps1eps2).collect()
}

fn constants(b: &mut Builder, c: &[f64]) -> Vec<Id> {
    c.iter().map(|&c| b.constant(c)).collect()
}

fn inputs(b: &mut Builder) -> Vec<Id> {
    (0..b.n_inputs()).map(|i| b.input(i)).collect()
}

/// φ, a point u₀ in its domain, φ′(u₀) and φ″(u₀) in closed form.
fn fun_cases() -> Vec<(Fun, f64, f64, f64)> {
    let mut cases = Vec::new();
    for &u in &[0.37f64, 1.9] {
        cases.push((Fun::Sqrt, u, 0.5 / u.sqrt(), -0.25 * u.powf(-1.5)));
        cases.push((Fun::Ln, u, 1.0 / u, -1.0 / (u * u)));
    }
    for &u in &[0.6f64, -0.7, 2.3] {
        let c = u.cbrt();
        cases.push((Fun::Cbrt, u, 1.0 / (3.0 * c * c), -2.0 / (9.0 * c.powi(5))));
    }
    for &u in &[-0.8f64, 0.3, 1.4] {
        cases.push((Fun::Exp, u, u.exp(), u.exp()));
        cases.push((Fun::ExpM1, u, u.exp(), u.exp()));
        cases.push((Fun::Sin, u, u.cos(), -u.sin()));
        cases.push((Fun::Cos, u, -u.sin(), -u.cos()));
        let t = u.tan();
        cases.push((Fun::Tan, u, 1.0 + t * t, 2.0 * t * (1.0 + t * t)));
        let a = 1.0 + u * u;
        cases.push((Fun::Atan, u, 1.0 / a, -2.0 * u / (a * a)));
        cases.push((Fun::Sinh, u, u.cosh(), u.sinh()));
        cases.push((Fun::Cosh, u, u.sinh(), u.cosh()));
        let th = u.tanh();
        cases.push((Fun::Tanh, u, 1.0 - th * th, -2.0 * th * (1.0 - th * th)));
        cases.push((Fun::Asinh, u, 1.0 / a.sqrt(), -u * a.powf(-1.5)));
        cases.push((Fun::Abs, u, u.signum(), 0.0));
    }
    for &u in &[-0.55f64, 0.2, 0.9] {
        let w = 1.0 - u * u;
        cases.push((Fun::Asin, u, 1.0 / w.sqrt(), u * w.powf(-1.5)));
        cases.push((Fun::Acos, u, -1.0 / w.sqrt(), -u * w.powf(-1.5)));
        cases.push((Fun::Atanh, u, 1.0 / w, 2.0 * u / (w * w)));
        cases.push((
            Fun::Ln1p,
            u,
            1.0 / (1.0 + u),
            -1.0 / ((1.0 + u) * (1.0 + u)),
        ));
    }
    for &u in &[1.2f64, 3.5] {
        let w = u * u - 1.0;
        cases.push((Fun::Acosh, u, 1.0 / w.sqrt(), -u * w.powf(-1.5)));
    }
    cases
}

#[test]
fn every_fun_first_and_second_derivative_match_closed_forms() {
    let cases = fun_cases();
    let all = [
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
        Fun::Acosh,
        Fun::Atanh,
        Fun::Abs,
    ];
    for f in all {
        assert!(cases.iter().any(|c| c.0 == f), "no case for {}", f.name());
    }
    for (fun, u0, d1, d2) in cases {
        let mut b = Builder::new(1, 0);
        let x = b.input(0);
        let v = b.unary(fun, x);
        let one = b.constant(1.0);
        let dv = jvp(&mut b, &[v], &[one]).expect("sizes")[0];
        let ddv = jvp(&mut b, &[dv], &[one]).expect("sizes")[0];
        let got = values(&b, &[dv, ddv], &[u0], &[]);
        let name = fun.name();
        assert_close(got[0], d1, &format!("{name}′({u0})"));
        assert_close(got[1], d2, &format!("{name}″({u0})"));
    }
}

#[test]
fn every_fun_of_a_composite_matches_num_dual_along_a_field() {
    // v = φ(w(x)) with w = c + 0.1·x₀ + 0.05·x₀x₁ near the case's u₀, along the non-constant
    // field s = (x₁, sin x₀); the second derivative along (e₀, e₁) against hyper-duals.
    for (fun, u0, _, _) in fun_cases() {
        let mut b = Builder::new(2, 0);
        let x = inputs(&mut b);
        let c = b.constant(u0 - 0.1 * 0.3 - 0.05 * 0.3 * 0.4);
        let (k1, k2) = (b.constant(0.1), b.constant(0.05));
        let t1 = b.mul(k1, x[0]);
        let x01 = b.mul(x[0], x[1]);
        let t2 = b.mul(k2, x01);
        let w0 = b.add(c, t1);
        let w = b.add(w0, t2);
        let v = b.unary(fun, w);
        let s = [x[1], b.unary(Fun::Sin, x[0])];
        let dv = jvp(&mut b, &[v], &s).expect("sizes")[0];
        let (zero, one) = (b.constant(0.0), b.constant(1.0));
        let d0 = jvp(&mut b, &[v], &[one, zero]).expect("sizes")[0];
        let d01 = jvp(&mut b, &[d0], &[zero, one]).expect("sizes")[0];
        for pt in [[0.3f64, 0.4], [0.31, 0.38]] {
            let sv = [pt[1], pt[0].sin()];
            let want = dual_dir(&b, &[v], &pt, &sv, &[])[0];
            let want2 = hyper_dir(&b, &[v], &pt, &[1.0, 0.0], &[0.0, 1.0], &[])[0];
            let got = values(&b, &[dv, d01], &pt, &[]);
            assert_close(got[0], want, &format!("d {} along s", fun.name()));
            assert_close(got[1], want2, &format!("∂²{}/∂x₀∂x₁", fun.name()));
        }
    }
}

#[test]
fn abs_has_no_derivative_at_zero() {
    let mut b = Builder::new(1, 0);
    let x = b.input(0);
    let v = b.unary(Fun::Abs, x);
    let one = b.constant(1.0);
    let dv = jvp(&mut b, &[v], &[one]).expect("sizes")[0];
    assert!(!values(&b, &[dv], &[0.0], &[])[0].is_finite());
    assert_eq!(values(&b, &[dv], &[-2.0], &[])[0], -1.0);
}

#[test]
fn powf_follows_the_power_rule() {
    for &a in &[2.5, -0.5, 1.0 / 3.0, 0.75, -1.7] {
        let mut b = Builder::new(1, 0);
        let x = b.input(0);
        let v = b.powf(x, a);
        assert!(matches!(b.op(v), Op::Powf(..)));
        let one = b.constant(1.0);
        let dv = jvp(&mut b, &[v], &[one]).expect("sizes")[0];
        let ddv = jvp(&mut b, &[dv], &[one]).expect("sizes")[0];
        for &u in &[0.4, 1.0, 2.7] {
            let got = values(&b, &[dv, ddv], &[u], &[]);
            assert_close(got[0], a * u.powf(a - 1.0), &format!("d x^{a}"));
            assert_close(
                got[1],
                a * (a - 1.0) * u.powf(a - 2.0),
                &format!("d² x^{a}"),
            );
            assert_close(got[0], dual_dir(&b, &[v], &[u], &[1.0], &[])[0], "dual");
        }
    }
    // Integer exponents are products, whose rule is the product rule: d x^1.5 needs x^0.5.
    let mut b = Builder::new(1, 0);
    let x = b.input(0);
    let v = b.powf(x, 3.0);
    let one = b.constant(1.0);
    let dv = jvp(&mut b, &[v], &[one]).expect("sizes")[0];
    assert_close(values(&b, &[dv], &[0.0], &[])[0], 0.0, "d x³ at 0");
    assert_close(values(&b, &[dv], &[1.3], &[])[0], 3.0 * 1.69, "d x³");
}

#[test]
fn atan2_in_every_quadrant() {
    let mut b = Builder::new(2, 0);
    let x = inputs(&mut b);
    let v = b.atan2(x[0], x[1]);
    let jac = jacobian(&mut b, &[v]).expect("sizes");
    let s = [x[1], x[0]];
    let dv = jvp(&mut b, &[v], &s).expect("sizes")[0];
    for (y0, x0) in [(0.3, 1.2), (0.8, -0.4), (-0.5, -1.1), (-1.3, 0.2)] {
        let r2 = x0 * x0 + y0 * y0;
        let got = values(&b, &jac, &[y0, x0], &[]);
        assert_close(got[0], x0 / r2, "∂atan2/∂y");
        assert_close(got[1], -y0 / r2, "∂atan2/∂x");
        let want = dual_dir(&b, &[v], &[y0, x0], &[x0, y0], &[])[0];
        assert_close(values(&b, &[dv], &[y0, x0], &[])[0], want, "atan2 along s");
        assert_close(want, (x0 * x0 - y0 * y0) / r2, "closed form along s");
    }
}

#[test]
fn division_quotient_rule() {
    // v = (x₀² + sin x₁)/(1 + x₀x₁), and 1/x with d = −1/x², d² = 2/x³.
    let mut b = Builder::new(2, 0);
    let x = inputs(&mut b);
    let x00 = b.mul(x[0], x[0]);
    let s1 = b.unary(Fun::Sin, x[1]);
    let num = b.add(x00, s1);
    let one = b.constant(1.0);
    let x01 = b.mul(x[0], x[1]);
    let den = b.add(one, x01);
    let v = b.div(num, den);
    let rec = b.div(one, x[0]);
    let jac = jacobian(&mut b, &[v, rec]).expect("sizes");
    let zero = b.constant(0.0);
    let drec = jac[2];
    let ddrec = jvp(&mut b, &[drec], &[one, zero]).expect("sizes")[0];
    for pt in [[0.7, -0.3], [1.9, 0.45], [-0.6, 0.8]] {
        let got = values(&b, &jac, &pt, &[]);
        let d0 = dual_dir(&b, &[v], &pt, &[1.0, 0.0], &[])[0];
        let d1 = dual_dir(&b, &[v], &pt, &[0.0, 1.0], &[])[0];
        assert_close(got[0], d0, "∂v/∂x₀");
        assert_close(got[1], d1, "∂v/∂x₁");
        let (n, d) = (pt[0] * pt[0] + pt[1].sin(), 1.0 + pt[0] * pt[1]);
        assert_close(
            got[0],
            (2.0 * pt[0] * d - n * pt[1]) / (d * d),
            "closed ∂v/∂x₀",
        );
        assert_close(
            got[1],
            (pt[1].cos() * d - n * pt[0]) / (d * d),
            "closed ∂v/∂x₁",
        );
        assert_close(got[2], -1.0 / (pt[0] * pt[0]), "d(1/x)");
        assert_close(got[3], 0.0, "∂(1/x₀)/∂x₁");
        let dd = values(&b, &[ddrec], &pt, &[])[0];
        assert_close(dd, 2.0 / pt[0].powi(3), "d²(1/x)");
    }
    // The row of 1/x₀ in x₁ is the constant 0, not a node to evaluate.
    assert_eq!(b.constant_value(jac[3]), Some(0.0));
}

/// A(x) (n×n, diagonally dominant) and B(x) (n×r) in `b`, from 3 inputs.
fn solve_system(b: &mut Builder, n: usize, r: usize) -> Vec<Id> {
    let x = inputs(b);
    let mut a = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let xi = x[(i + j) % 3];
            let e = if i == j {
                let c = b.constant(4.0 + i as f64);
                let s = b.unary(Fun::Sin, xi);
                b.add(c, s)
            } else {
                let c = b.constant(0.3 * (i as f64 + 1.0) - 0.2 * j as f64);
                let xx = b.mul(xi, x[(i + 2 * j + 1) % 3]);
                let t = b.mul(c, xx);
                let e = b.unary(Fun::Exp, x[j % 3]);
                let k = b.constant(0.1);
                let ke = b.mul(k, e);
                b.add(t, ke)
            };
            a.push(e);
        }
    }
    let mut rhs = Vec::new();
    for i in 0..n {
        for k in 0..r {
            let c = b.unary(Fun::Cos, x[(i + k) % 3]);
            let p = b.mul(x[k % 3], x[(i + 1) % 3]);
            let kk = b.constant(1.0 + k as f64);
            let t = b.mul(kk, p);
            rhs.push(b.sub(c, t));
        }
    }
    b.solve(n, &a, &rhs).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn solve_tangents_match_num_dual_through_eval_lu() {
    for (n, r) in [(2, 1), (2, 2), (3, 2), (3, 1)] {
        let mut b = Builder::new(3, 0);
        let xs = solve_system(&mut b, n, r);
        assert_eq!(xs.len(), n * r);
        let x = inputs(&mut b);
        let s = [b.unary(Fun::Cos, x[2]), x[0], b.constant(0.7)];
        let dx = jvp(&mut b, &xs, &s).expect("sizes");
        let jac = jacobian(&mut b, &xs).expect("sizes");
        // Second derivatives along (e₀, e₂): jvp of the jvp, a solve of a solve.
        let (zero, one) = (b.constant(0.0), b.constant(1.0));
        let d0 = jvp(&mut b, &xs, &[one, zero, zero]).expect("sizes");
        let d02 = jvp(&mut b, &d0, &[zero, zero, one]).expect("sizes");
        // The transform keeps the graph closed: the tangents are entries of new solves.
        assert!(
            dx.iter()
                .all(|id| matches!(b.op(*id), Op::Solve { .. } | Op::SolveOut(..)))
        );
        for pt in [[0.2f64, -0.5, 0.9], [1.1, 0.3, -0.7], [-0.4, 0.8, 0.1]] {
            let sv = [pt[2].cos(), pt[0], 0.7];
            let want = dual_dir(&b, &xs, &pt, &sv, &[]);
            let got = values(&b, &dx, &pt, &[]);
            for k in 0..n * r {
                assert_close(got[k], want[k], &format!("{n}×{n}, r = {r}: dX[{k}]"));
            }
            let gj = values(&b, &jac, &pt, &[]);
            for j in 0..3 {
                let mut e = [0.0; 3];
                e[j] = 1.0;
                let want = dual_dir(&b, &xs, &pt, &e, &[]);
                for k in 0..n * r {
                    assert_close(gj[k * 3 + j], want[k], &format!("∂X[{k}]/∂x{j}"));
                }
            }
            let want2 = hyper_dir(&b, &xs, &pt, &[1.0, 0.0, 0.0], &[0.0, 0.0, 1.0], &[]);
            let got2 = values(&b, &d02, &pt, &[]);
            for k in 0..n * r {
                assert_close(got2[k], want2[k], &format!("∂²X[{k}]/∂x₀∂x₂"));
            }
        }
    }
}

#[test]
fn solve_with_a_constant_matrix_and_an_output_entry() {
    // A = [[2, p], [1, 3]] (p a parameter), B = (x₀², sin x₁): X = A⁻¹B, dX = A⁻¹dB; the
    // derivative is asked for the SolveOut entry alone.
    let mut b = Builder::new(2, 1);
    let x = inputs(&mut b);
    let p = b.param(0);
    let a = [b.constant(2.0), p, b.constant(1.0), b.constant(3.0)];
    let rhs = [b.mul(x[0], x[0]), b.unary(Fun::Sin, x[1])];
    let xs = b.solve(2, &a, &rhs).expect("sizes");
    let jac = jacobian(&mut b, &[xs[1]]).expect("sizes");
    for pt in [[0.3, 0.4], [-1.2, 2.0]] {
        let pv = 0.5;
        let det = 6.0 - pv;
        // X₁ = (2·B₁ − B₀)/det.
        let got = values(&b, &jac, &pt, &[pv]);
        assert_close(got[0], -2.0 * pt[0] / det, "∂X₁/∂x₀");
        assert_close(got[1], 2.0 * pt[1].cos() / det, "∂X₁/∂x₁");
    }
    // The derivative solves reuse A's nodes as they are.
    for id in &jac {
        if let Op::Solve { args, .. } = b.op(*id) {
            assert_eq!(&args[..4], &a);
        }
    }
}

#[test]
fn parameters_and_constants_have_zero_tangent() {
    let mut b = Builder::new(1, 1);
    let x = b.input(0);
    let p = b.param(0);
    let sp = b.unary(Fun::Sin, p);
    let ep = b.unary(Fun::Exp, sp);
    let v = b.mul(x, ep);
    let (zero, one) = (b.constant(0.0), b.constant(1.0));
    let before = b.len();
    let d = jvp(&mut b, &[ep, sp, p], &[one]).expect("sizes");
    assert_eq!(d, vec![zero; 3]);
    assert!(d.iter().all(|id| b.constant_value(*id) == Some(0.0)));
    let dv = jvp(&mut b, &[v], &[one]).expect("sizes")[0];
    // d(x·e^{sin p}) = e^{sin p}: the node ep itself, no cos p built.
    assert_eq!(dv, ep);
    assert_eq!(b.len(), before);
    assert!(!(0..b.len()).any(|i| matches!(b.op(Id(i as u32)), Op::Unary(Fun::Cos, _))));
}

#[test]
fn unicycle_bracket() {
    // States (x, y, θ): g₁ = (cos θ, sin θ, 0), g₂ = (0, 0, 1), [g₁, g₂] = (sin θ, −cos θ, 0).
    let mut b = Builder::new(3, 0);
    let th = b.input(2);
    let (zero, one) = (b.constant(0.0), b.constant(1.0));
    let g1 = [b.unary(Fun::Cos, th), b.unary(Fun::Sin, th), zero];
    let g2 = [zero, zero, one];
    let br = lie_bracket(&mut b, &g1, &g2).expect("sizes");
    assert_eq!(b.constant_value(br[2]), Some(0.0));
    // [g₁, g₂] = −(∂g₁/∂θ): sin θ is the node already there.
    assert_eq!(br[0], g1[1]);
    let rev = lie_bracket(&mut b, &g2, &g1).expect("sizes");
    for &t in &[0.0, 0.4, 2.1, -2.9] {
        let got = values(&b, &br, &[1.0, -2.0, t], &[]);
        assert_close(got[0], t.sin(), "[g₁, g₂]₀");
        assert_close(got[1], -t.cos(), "[g₁, g₂]₁");
        assert_eq!(got[2], 0.0);
        let r = values(&b, &rev, &[1.0, -2.0, t], &[]);
        assert_close(r[0], -t.sin(), "[g₂, g₁]₀");
        assert_close(r[1], t.cos(), "[g₂, g₁]₁");
    }
}

/// Three random-ish vector fields on ℝ³ (polynomial and trigonometric, with a parameter).
fn three_fields(b: &mut Builder) -> [Vec<Id>; 3] {
    let x = inputs(b);
    let p = b.param(0);
    let c = |b: &mut Builder, v: f64| b.constant(v);
    // X = (x₁x₂ + sin x₀, p·x₀² − cos x₂, x₀ − x₁³)
    let x12 = b.mul(x[1], x[2]);
    let s0 = b.unary(Fun::Sin, x[0]);
    let x00 = b.mul(x[0], x[0]);
    let px00 = b.mul(p, x00);
    let c2 = b.unary(Fun::Cos, x[2]);
    let x1c = b.powi(x[1], 3);
    let fx = vec![b.add(x12, s0), b.sub(px00, c2), b.sub(x[0], x1c)];
    // Y = (exp(0.3 x₁), x₀x₂ − 0.5, atan(x₀ + x₁)·x₂)
    let k = c(b, 0.3);
    let kx1 = b.mul(k, x[1]);
    let e = b.unary(Fun::Exp, kx1);
    let x02 = b.mul(x[0], x[2]);
    let h = c(b, 0.5);
    let s01 = b.add(x[0], x[1]);
    let at = b.unary(Fun::Atan, s01);
    let fy = vec![e, b.sub(x02, h), b.mul(at, x[2])];
    // Z = (x₂², sin(x₀x₁), 1 + x₀/(2 + x₁²))
    let x22 = b.mul(x[2], x[2]);
    let x01 = b.mul(x[0], x[1]);
    let s = b.unary(Fun::Sin, x01);
    let two = c(b, 2.0);
    let x11 = b.mul(x[1], x[1]);
    let den = b.add(two, x11);
    let q = b.div(x[0], den);
    let one = c(b, 1.0);
    let fz = vec![x22, s, b.add(one, q)];
    [fx, fy, fz]
}

const POINTS: [[f64; 3]; 4] = [
    [0.3, -0.7, 1.1],
    [1.4, 0.2, -0.5],
    [-0.9, 1.3, 0.4],
    [0.05, -0.15, 2.2],
];

#[test]
fn brackets_are_antisymmetric_and_satisfy_jacobi() {
    let mut b = Builder::new(3, 1);
    let [fx, fy, fz] = three_fields(&mut b);
    let xy = lie_bracket(&mut b, &fx, &fy).expect("sizes");
    let yx = lie_bracket(&mut b, &fy, &fx).expect("sizes");
    let yz = lie_bracket(&mut b, &fy, &fz).expect("sizes");
    let zx = lie_bracket(&mut b, &fz, &fx).expect("sizes");
    let t1 = lie_bracket(&mut b, &fx, &yz).expect("sizes");
    let t2 = lie_bracket(&mut b, &fy, &zx).expect("sizes");
    let t3 = lie_bracket(&mut b, &fz, &xy).expect("sizes");
    // [X, X] = 0 exactly, by value numbering.
    let xx = lie_bracket(&mut b, &fx, &fx).expect("sizes");
    assert!(xx.iter().all(|id| b.constant_value(*id) == Some(0.0)));
    for pt in POINTS {
        for pv in [0.8, -1.3] {
            let p = [pv];
            let (a, r) = (values(&b, &xy, &pt, &p), values(&b, &yx, &pt, &p));
            let (u, v, w) = (
                values(&b, &t1, &pt, &p),
                values(&b, &t2, &pt, &p),
                values(&b, &t3, &pt, &p),
            );
            for i in 0..3 {
                let scale = 1f64.max(a[i].abs());
                assert!((a[i] + r[i]).abs() <= TOL * scale, "antisymmetry {i}");
                let scale = 1f64.max(u[i].abs()).max(v[i].abs()).max(w[i].abs());
                let sum = u[i] + v[i] + w[i];
                assert!(sum.abs() <= TOL * scale, "Jacobi {i} at {pt:?}: {sum:e}");
            }
            // [X, Y] against num-dual: (∂Y/∂x)·X − (∂X/∂x)·Y.
            let xv = values(&b, &fx, &pt, &p);
            let yv = values(&b, &fy, &pt, &p);
            let dyx = dual_dir(&b, &fy, &pt, &xv, &p);
            let dxy = dual_dir(&b, &fx, &pt, &yv, &p);
            for i in 0..3 {
                assert_close(a[i], dyx[i] - dxy[i], "[X, Y] vs num-dual");
            }
        }
    }
}

#[test]
fn lie_derivative_along_a_bracket_is_the_commutator() {
    let mut b = Builder::new(3, 1);
    let [fx, fy, _] = three_fields(&mut b);
    let x = inputs(&mut b);
    // h = (x₀ sin x₁ + x₂², ln(2 + x₀²))
    let s = b.unary(Fun::Sin, x[1]);
    let a = b.mul(x[0], s);
    let x22 = b.mul(x[2], x[2]);
    let two = b.constant(2.0);
    let x00 = b.mul(x[0], x[0]);
    let w = b.add(two, x00);
    let h = vec![b.add(a, x22), b.unary(Fun::Ln, w)];
    let br = lie_bracket(&mut b, &fx, &fy).expect("sizes");
    let lhs = lie_derivative(&mut b, &h, &br).expect("sizes");
    let ly = lie_derivative(&mut b, &h, &fy).expect("sizes");
    let lxly = lie_derivative(&mut b, &ly, &fx).expect("sizes");
    let lx = lie_derivative(&mut b, &h, &fx).expect("sizes");
    let lylx = lie_derivative(&mut b, &lx, &fy).expect("sizes");
    let rhs: Vec<Id> = lxly.iter().zip(&lylx).map(|(&p, &q)| b.sub(p, q)).collect();
    for pt in POINTS {
        let p = [0.6];
        let (l, r) = (values(&b, &lhs, &pt, &p), values(&b, &rhs, &pt, &p));
        let (u, v) = (values(&b, &lxly, &pt, &p), values(&b, &lylx, &pt, &p));
        for i in 0..2 {
            let scale = 1f64.max(u[i].abs()).max(v[i].abs());
            assert!(
                (l[i] - r[i]).abs() <= TOL * scale,
                "L_[X,Y] h {i}: {} vs {}",
                l[i],
                r[i]
            );
        }
    }
}

#[test]
fn iterated_lie_derivatives_of_the_pendulum_to_depth_12() {
    // f = (x₂, −sin x₁), h = x₁: L_f h = x₂, L_f² h = −sin x₁, L_f³ h = −x₂ cos x₁,
    // L_f⁴ h = x₂² sin x₁ + sin x₁ cos x₁.
    let mut b = Builder::new(2, 0);
    let x = inputs(&mut b);
    let s = b.unary(Fun::Sin, x[0]);
    let f = [x[1], b.neg(s)];
    let mut l = vec![x[0]];
    for _ in 0..12 {
        let next = lie_derivative(&mut b, &[*l.last().expect("non-empty")], &f).expect("sizes")[0];
        l.push(next);
    }
    assert_eq!(l[1], x[1]);
    assert_eq!(l[2], f[1]);
    for pt in [[0.4, -1.1], [2.5, 0.7], [-1.3, 0.25]] {
        let (x1, x2) = (pt[0], pt[1]);
        let v = values(&b, &l, &pt, &[]);
        assert_close(v[1], x2, "L_f h");
        assert_close(v[2], -x1.sin(), "L_f² h");
        assert_close(v[3], -x2 * x1.cos(), "L_f³ h");
        assert_close(v[4], x2 * x2 * x1.sin() + x1.sin() * x1.cos(), "L_f⁴ h");
        // Each level is the num-dual derivative of the one before along f.
        let fv = [x2, -x1.sin()];
        for k in 0..12 {
            let want = dual_dir(&b, &[l[k]], &pt, &fv, &[])[0];
            assert!(v[k + 1].is_finite());
            assert_close(v[k + 1], want, &format!("L_f^{} h", k + 1));
        }
    }
    // Value numbering keeps depth 12 small (411 nodes when written; a tree would have
    // exponentially many).
    assert!(b.len() < 600, "{} nodes for L_f^12 h", b.len());
}

#[test]
fn ad_f_k_g_does_not_blow_up() {
    // A single-input system on ℝ³ with a parameter: f = (x₂, −p sin x₁ + x₃, −x₃ + x₁x₂),
    // g = (0, 0, 1 + x₁²); ad_f^k g = [f, ad_f^{k−1} g].
    let mut b = Builder::new(3, 1);
    let x = inputs(&mut b);
    let p = b.param(0);
    let s = b.unary(Fun::Sin, x[0]);
    let ps = b.mul(p, s);
    let x01 = b.mul(x[0], x[1]);
    let f = [x[1], b.sub(x[2], ps), b.sub(x01, x[2])];
    let (zero, one) = (b.constant(0.0), b.constant(1.0));
    let x00 = b.mul(x[0], x[0]);
    let g = vec![zero, zero, b.add(one, x00)];
    let mut ad = vec![g.clone()];
    let mut sizes = vec![b.len()];
    for _ in 0..8 {
        let next = lie_bracket(&mut b, &f, ad.last().expect("non-empty")).expect("sizes");
        ad.push(next);
        sizes.push(b.len());
    }
    // Building the same brackets again adds nothing: every node is merged with its twin.
    let len = b.len();
    let mut again = g;
    for level in &ad[1..] {
        again = lie_bracket(&mut b, &f, &again).expect("sizes");
        assert_eq!(&again, level);
    }
    assert_eq!(b.len(), len);
    // Growth per level stays polynomial: no level doubles what the one before added.
    let growth: Vec<usize> = sizes.windows(2).map(|w| w[1] - w[0]).collect();
    // (866 nodes when written, adding 3, 10, 28, 54, 91, 144, 215, 308 per level.)
    assert!(b.len() < 1200, "ad_f^8 g: {} nodes ({growth:?})", b.len());
    for w in growth[3..].windows(2) {
        assert!(w[1] < 2 * w[0], "a level doubles the graph: {growth:?}");
    }
    // The graph holds each node once.
    let g = b.clone().finish();
    let mut seen = std::collections::HashSet::new();
    for op in g.nodes() {
        assert!(seen.insert(format!("{op:?}")), "duplicate node {op:?}");
    }
    // And the values are right: ad_f g against num-dual.
    for pt in POINTS {
        let pv = [1.7];
        let fv = values(&b, &f, &pt, &pv);
        for k in 1..=8 {
            let prev = values(&b, &ad[k - 1], &pt, &pv);
            let d_prev_f = dual_dir(&b, &ad[k - 1], &pt, &fv, &pv);
            let df_prev = dual_dir(&b, &f, &pt, &prev, &pv);
            let got = values(&b, &ad[k], &pt, &pv);
            for i in 0..3 {
                assert_close(
                    got[i],
                    d_prev_f[i] - df_prev[i],
                    &format!("ad_f^{k} g [{i}]"),
                );
            }
        }
    }
}

#[test]
fn jacobian_is_row_major() {
    let mut b = Builder::new(2, 0);
    let x = inputs(&mut b);
    let x01 = b.mul(x[0], x[1]);
    let e = b.unary(Fun::Exp, x[1]);
    let outs = [x01, e, x[0]];
    let jac = jacobian(&mut b, &outs).expect("sizes");
    assert_eq!(jac.len(), 6);
    let got = values(&b, &jac, &[2.0, 0.5], &[]);
    let want = [0.5, 2.0, 0.0, 0.5f64.exp(), 1.0, 0.0];
    for k in 0..6 {
        assert_close(got[k], want[k], &format!("J[{k}]"));
    }
    let seeds = constants(&mut b, &[0.0, 0.0]);
    assert!(jvp(&mut b, &[], &seeds).expect("sizes").is_empty());
}

#[test]
fn wrong_sizes_and_foreign_nodes_are_errors_not_panics() {
    use lieflow_graph::GraphError;
    let mut b = Builder::new(2, 0);
    let x = b.input(0);
    let v = b.mul(x, x);
    let one = b.constant(1.0);
    // One seed for two inputs.
    assert!(matches!(
        jvp(&mut b, &[v], &[one]),
        Err(GraphError::DimensionMismatch {
            expected: 2,
            found: 1,
            ..
        })
    ));
    assert!(matches!(
        lie_bracket(&mut b, &[v, v], &[v]),
        Err(GraphError::DimensionMismatch { .. })
    ));
    // A node of another, longer graph.
    let mut other = Builder::new(2, 0);
    let mut last = other.input(0);
    for _ in 0..20 {
        last = other.mul(last, last);
    }
    assert!(matches!(
        jvp(&mut b, &[last], &[one, one]),
        Err(GraphError::NoSuchNode { .. })
    ));
    // A solve whose matrix is not n × n, or whose right-hand side is not a multiple of n.
    assert!(matches!(
        b.solve(2, &[v, v, v], &[one, one]),
        Err(GraphError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        b.solve(2, &[v, v, v, v], &[one]),
        Err(GraphError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        b.solve(0, &[], &[]),
        Err(GraphError::DimensionMismatch { .. })
    ));
}
