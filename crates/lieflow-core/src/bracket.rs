//! The Lie bracket [X, Y] = (∂Y/∂x) X − (∂X/∂x) Y of two vector fields, by one dual level.

use num_dual::Dual;
use num_traits::Zero;

use crate::map::{check_finite, check_point, vector_field_dim};
use crate::{LieError, Result, Scalar, SmoothMap};

/// The Lie bracket of two vector fields on ℝⁿ,
///
/// ```math
/// [X, Y](x) = \frac{\partial Y}{\partial x}(x)\, X(x) - \frac{\partial X}{\partial x}(x)\, Y(x),
/// ```
///
/// so that $L_{[X, Y]} h = L_X L_Y h - L_Y L_X h$ and $\operatorname{ad}\nolimits_f g = [f, g]$.
///
/// **Sign convention.** This is the convention of Isidori (*Nonlinear Control Systems*, 1995,
/// §1.2), Nijmeijer & van der Schaft (1990) and of Yun & Yamamoto (1992, §2.1); differential
/// geometers who define vector fields as derivations get the same bracket, while some robotics
/// texts (e.g. Murray, Li & Sastry) write `[X, Y] = (∂X/∂x)Y − (∂Y/∂x)X`, the negative.
///
/// Each directional derivative is taken exactly with one [`num_dual::Dual`] level; the bracket
/// is a [`SmoothMap`] again, so iterated brackets nest: `[X, [X, Y]]` is
/// `LieBracket::new(&x, LieBracket::new(&x, &y)?)?`.
#[derive(Debug, Clone, Copy)]
pub struct LieBracket<X, Y> {
    x: X,
    y: Y,
}

impl<X: SmoothMap, Y: SmoothMap> LieBracket<X, Y> {
    /// [X, Y]; both must be vector fields on the same ℝⁿ.
    pub fn new(x: X, y: Y) -> Result<Self> {
        let n = vector_field_dim(&x, "the first field of a bracket")?;
        let m = vector_field_dim(&y, "the second field of a bracket")?;
        if n != m {
            return Err(LieError::DimensionMismatch {
                what: "second field of a bracket",
                expected: n,
                found: m,
            });
        }
        Ok(Self { x, y })
    }
}

impl<X: SmoothMap, Y: SmoothMap> SmoothMap for LieBracket<X, Y> {
    fn dim_in(&self) -> usize {
        self.x.dim_in()
    }
    fn dim_out(&self) -> usize {
        self.x.dim_out()
    }
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        bracket_at(&self.x, &self.y, x, out);
    }
}

/// [X, Y](x) = DY·X − DX·Y, the two directional derivatives taken with one dual level each.
pub(crate) fn bracket_at<S: Scalar>(
    x_field: &impl SmoothMap,
    y_field: &impl SmoothMap,
    x: &[S],
    out: &mut [S],
) {
    let n = x.len();
    let mut xv = vec![S::zero(); n];
    let mut yv = vec![S::zero(); n];
    x_field.eval(x, &mut xv);
    y_field.eval(x, &mut yv);
    let mut dy_x = vec![Dual::<S>::zero(); n];
    let mut dx_y = vec![Dual::<S>::zero(); n];
    y_field.eval(&seed(x, &xv), &mut dy_x);
    x_field.eval(&seed(x, &yv), &mut dx_y);
    for ((o, a), b) in out.iter_mut().zip(&dy_x).zip(&dx_y) {
        *o = a.eps - b.eps;
    }
}

/// \[X, Y\](x) and the size of the terms behind each component, for the zero test of
/// [`crate::numerical_rank_with_terms`]:
///
/// ```text
/// tᵢ = |DY·X|ᵢ + |DX·Y|ᵢ + |Yᵢ| Σₖ |Xₖ|/ℓₖ + |Xᵢ| Σₖ |Yₖ|/ℓₖ,
/// ```
///
/// with ℓ the state scales (the widths of the sampling box). The first two terms catch a
/// bracket that vanishes identically by cancellation; the last two say how large the bracket
/// would be if X and Y changed by their own size across the box, so that a derivative below
/// `zero_rtol` of that — a field constant but for round-off, as a constant field is after a
/// rotation of the coordinates — counts as zero too. The floor has the units of the bracket,
/// so the decision does not depend on the units of the states or of time.
pub fn bracket_with_terms(
    x_field: &impl SmoothMap,
    y_field: &impl SmoothMap,
    x: &[f64],
    scales: &[f64],
) -> Result<(Vec<f64>, Vec<f64>)> {
    LieBracket::new(x_field, y_field)?;
    check_point(x, x_field.dim_in())?;
    check_scales(scales, x.len())?;
    let n = x.len();
    let mut xv = vec![0.0; n];
    let mut yv = vec![0.0; n];
    x_field.eval(x, &mut xv);
    y_field.eval(x, &mut yv);
    // A bracket can be finite where a field is not (a constant Y only sees ∂X/∂x): check
    // the fields before their derivatives are taken.
    check_finite(&xv, "Lie bracket (first field)", x)?;
    check_finite(&yv, "Lie bracket (second field)", x)?;
    let mut dy_x = vec![Dual::<f64>::zero(); n];
    let mut dx_y = vec![Dual::<f64>::zero(); n];
    y_field.eval(&seed(x, &xv), &mut dy_x);
    x_field.eval(&seed(x, &yv), &mut dx_y);
    let dy_x: Vec<f64> = dy_x.iter().map(|d| d.eps).collect();
    let dx_y: Vec<f64> = dx_y.iter().map(|d| d.eps).collect();
    bracket_from_parts([&xv, &yv, &dy_x, &dx_y], x, scales)
}

/// \[X, Y\](x) = DY·X − DX·Y and the sizes of its terms (as [`bracket_with_terms`]) from
/// the parts `[X(x), Y(x), DY·X, DX·Y]`, checked finite (X and Y first). The state scales
/// must have been checked ([`check_scales`]).
pub fn bracket_from_parts(
    [xv, yv, dy_x, dx_y]: [&[f64]; 4],
    x: &[f64],
    scales: &[f64],
) -> Result<(Vec<f64>, Vec<f64>)> {
    // A bracket can be finite where a field is not (a constant Y only sees ∂X/∂x).
    check_finite(xv, "Lie bracket (first field)", x)?;
    check_finite(yv, "Lie bracket (second field)", x)?;
    let value: Vec<f64> = dy_x.iter().zip(dx_y).map(|(a, b)| a - b).collect();
    let rate = |v: &[f64]| -> f64 { v.iter().zip(scales).map(|(a, l)| a.abs() / l).sum() };
    let (x_rate, y_rate) = (rate(xv), rate(yv));
    let terms: Vec<f64> = (0..xv.len())
        .map(|i| dy_x[i].abs() + dx_y[i].abs() + yv[i].abs() * x_rate + xv[i].abs() * y_rate)
        .collect();
    check_finite(&value, "Lie bracket", x)?;
    Ok((value, terms))
}

/// State scales: n of them, each finite and positive, or [`LieError::InvalidScale`] /
/// [`LieError::DimensionMismatch`].
pub fn check_scales(scales: &[f64], n: usize) -> Result<()> {
    if scales.len() != n {
        return Err(LieError::DimensionMismatch {
            what: "state scales",
            expected: n,
            found: scales.len(),
        });
    }
    match scales.iter().find(|l| !(l.is_finite() && **l > 0.0)) {
        Some(&value) => Err(LieError::InvalidScale {
            what: "state scale",
            value,
        }),
        None => Ok(()),
    }
}

/// The dual point x + ε v.
pub(crate) fn seed<S: Scalar>(x: &[S], v: &[S]) -> Vec<Dual<S>> {
    x.iter()
        .zip(v)
        .map(|(&xi, &vi)| Dual::new(xi, vi))
        .collect()
}
