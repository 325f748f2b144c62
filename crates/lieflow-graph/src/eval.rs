//! Evaluation of a graph at a point, on `f64` or on any num-dual number.

use num_dual::DualNum;

use crate::error::{GraphError, Result};
use crate::graph::Graph;
use crate::lu::{lu_factor, lu_solve};
use crate::op::{Fun, Op};

/// φ(u) on a num-dual number.
#[inline]
pub(crate) fn apply<S: DualNum<Primitive = f64> + Copy>(fun: Fun, u: S) -> S {
    match fun {
        Fun::Sqrt => u.sqrt(),
        Fun::Cbrt => u.cbrt(),
        Fun::Exp => u.exp(),
        Fun::ExpM1 => u.exp_m1(),
        Fun::Ln => u.ln(),
        Fun::Ln1p => u.ln_1p(),
        Fun::Sin => u.sin(),
        Fun::Cos => u.cos(),
        Fun::Tan => u.tan(),
        Fun::Asin => u.asin(),
        Fun::Acos => u.acos(),
        Fun::Atan => u.atan(),
        Fun::Sinh => u.sinh(),
        Fun::Cosh => u.cosh(),
        Fun::Tanh => u.tanh(),
        Fun::Asinh => u.asinh(),
        Fun::Acosh => u.acosh(),
        Fun::Atanh => u.atanh(),
        Fun::Abs => {
            // |u| = sign(u₀)·u, so that the derivative parts follow (num-dual's abs does too).
            if u.re() < 0.0 { -u } else { u }
        }
    }
}

/// atan2(y, x) on a num-dual number, with derivatives defined wherever (x, y) ≠ 0:
///
/// ```text
/// |x| ≥ |y|:  atan(y/x) + (0 if x > 0, π if x < 0 and y ≥ 0, −π if x < 0 and y < 0)
/// |x| < |y|:  sign(y) π/2 − atan(x/y)
/// ```
///
/// The branch is chosen on the values; both have the derivative (x dy − y dx)/(x² + y²), and
/// the quotient never divides by a vanishing number (num-dual's own `atan2` is atan(y/x), whose
/// derivatives are NaN on the y-axis). The value is `f64::atan2`'s, at (0, 0) too (±0 or ±π by
/// the zeros' signs), where there is no derivative: a number that carries derivatives is NaN
/// there, value included, so that a derivative at that point is an error.
fn atan2<S: DualNum<Primitive = f64> + Copy>(y: S, x: S) -> S {
    let (y0, x0) = (y.re(), x.re());
    let angle = y0.atan2(x0);
    if S::NDERIV == 0 && y0 == 0.0 && x0 == 0.0 {
        // A value alone: nothing to differentiate, and both branches would divide 0 by 0.
        return S::from(angle);
    }
    let branch = if x0.abs() >= y0.abs() {
        (y / x).atan()
    } else {
        -(x / y).atan()
    };
    // Replace the value by f64's, keeping the derivatives: branch − branch₀ + angle.
    branch - branch.re() + angle
}

/// The values of every node of `graph` at the inputs `x` and parameters `p`, written to
/// `values` (resized to the graph's length).
///
/// A solve is computed by Gaussian elimination with partial pivoting on the primal values
/// (one factorization for all right-hand sides); a singular A gives non-finite entries, which
/// the caller reports. Guards are not checked here ([`Graph::guards`]).
pub fn eval_into<S: DualNum<Primitive = f64> + Copy>(
    graph: &Graph,
    x: &[S],
    p: &[f64],
    values: &mut Vec<S>,
) -> Result<()> {
    check_len("point", graph.n_inputs(), x.len())?;
    check_len("parameters", graph.n_params(), p.len())?;
    values.clear();
    values.resize(graph.len(), S::zero());
    for (i, op) in graph.nodes().iter().enumerate() {
        let v = |id: &crate::Id| values[id.index()];
        let value = match op {
            Op::Input(k) => x[*k as usize],
            Op::Param(j) => S::from(p[*j as usize]),
            Op::Const(c) => S::from(*c),
            Op::Add(a, b) => v(a) + v(b),
            Op::Sub(a, b) => v(a) - v(b),
            Op::Mul(a, b) => v(a) * v(b),
            Op::Div(a, b) => v(a) / v(b),
            Op::Neg(a) => -v(a),
            Op::Powf(a, e) => v(a).powf(*e),
            Op::Unary(f, a) => apply(*f, v(a)),
            Op::Atan2(y, x) => atan2(v(y), v(x)),
            Op::Solve { n, r, args } => {
                let (n, r) = (*n as usize, *r as usize);
                let mut a: Vec<S> = args[..n * n].iter().map(v).collect();
                let mut b: Vec<S> = args[n * n..].iter().map(v).collect();
                let mut pivots = vec![0; n];
                lu_factor(n, &mut a, &mut pivots);
                lu_solve(n, r, &a, &pivots, &mut b);
                values[i + 1..i + n * r].copy_from_slice(&b[1..]);
                b[0]
            }
            Op::SolveOut(..) => values[i],
        };
        values[i] = value;
    }
    Ok(())
}

/// The values of `graph` at `x` and `p` (see [`eval_into`]).
pub fn eval<S: DualNum<Primitive = f64> + Copy>(
    graph: &Graph,
    x: &[S],
    p: &[f64],
) -> Result<Vec<S>> {
    let mut values = Vec::new();
    eval_into(graph, x, p, &mut values)?;
    Ok(values)
}

fn check_len(what: &'static str, expected: usize, found: usize) -> Result<()> {
    if expected == found {
        Ok(())
    } else {
        Err(GraphError::DimensionMismatch {
            what,
            expected,
            found,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Builder;
    use num_dual::Dual64;

    #[test]
    fn values_and_derivatives_of_a_small_graph() {
        let mut b = Builder::new(2, 1);
        let (x, y, p) = (b.input(0), b.input(1), b.param(0));
        let s = b.unary(Fun::Sin, x);
        let t = b.mul(s, y);
        let out = b.add(t, p);
        let g = b.finish();
        let v = eval(&g, &[0.5, 2.0], &[3.0]).expect("lengths match");
        assert_eq!(v[out.index()], 0.5f64.sin() * 2.0 + 3.0);
        let d = eval(&g, &[Dual64::new(0.5, 1.0), Dual64::from(2.0)], &[3.0]).expect("lengths");
        assert_eq!(d[out.index()].eps, 0.5f64.cos() * 2.0);
        assert!(eval(&g, &[0.5], &[3.0]).is_err());
    }

    #[test]
    fn a_solve_needs_pivoting_and_gives_every_entry() {
        // A = [[0, 1], [2, 3]], B = [[1, 0], [0, 1]]: X = A⁻¹ = [[−1.5, 0.5], [1, 0]].
        let mut b = Builder::new(4, 0);
        let a: Vec<_> = (0..4).map(|i| b.input(i)).collect();
        let (zero, one) = (b.constant(0.0), b.constant(1.0));
        let x = b.solve(2, &a, &[one, zero, zero, one]).expect("sizes");
        let g = b.finish();
        let v = eval(&g, &[0.0, 1.0, 2.0, 3.0], &[]).expect("lengths match");
        let got: Vec<f64> = x.iter().map(|id| v[id.index()]).collect();
        assert_eq!(got, vec![-1.5, 0.5, 1.0, 0.0]);
    }
}
