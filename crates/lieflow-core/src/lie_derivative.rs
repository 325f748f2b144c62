//! The Lie derivative L_X h = (∂h/∂x) X of a map along a vector field, by one dual level.

use num_dual::Dual;
use num_traits::Zero;

use crate::bracket::seed;
use crate::map::check_field_and_map;
use crate::{Result, Scalar, SmoothMap};

/// The Lie derivative of `function` (h: ℝⁿ → ℝᵖ) along `field` (X: ℝⁿ → ℝⁿ):
///
/// ```math
/// (L_X h)(x) = \frac{\partial h}{\partial x}(x)\, X(x)
///            = \frac{d}{d\varepsilon}\, h\big(x + \varepsilon X(x)\big) \Big|_{\varepsilon = 0}
/// ```
///
/// computed exactly with one level of [`num_dual::Dual`] on top of the caller's scalar. It is a
/// [`SmoothMap`] again, so it can be differentiated further: `L_X L_X h` is
/// `LieDerivative::new(&x, LieDerivative::new(&x, &h)?)?`, at a cost that doubles with each
/// level. For high orders use [`crate::lie_derivatives`] (Taylor propagation on the
/// system's graph), whose cost grows polynomially.
#[derive(Debug, Clone, Copy)]
pub struct LieDerivative<X, H> {
    field: X,
    function: H,
}

impl<X: SmoothMap, H: SmoothMap> LieDerivative<X, H> {
    /// L_X h; `field` must be a vector field on the domain of `function`.
    pub fn new(field: X, function: H) -> Result<Self> {
        check_field_and_map(&field, &function, "the field of a Lie derivative")?;
        Ok(Self { field, function })
    }
}

impl<X: SmoothMap, H: SmoothMap> SmoothMap for LieDerivative<X, H> {
    fn dim_in(&self) -> usize {
        self.function.dim_in()
    }
    fn dim_out(&self) -> usize {
        self.function.dim_out()
    }
    fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        lie_derivative_at(&self.field, &self.function, x, out);
    }
}

/// (L_X h)(x): h evaluated at the dual point x + ε X(x), keeping the ε part.
pub(crate) fn lie_derivative_at<S: Scalar>(
    field: &impl SmoothMap,
    function: &impl SmoothMap,
    x: &[S],
    out: &mut [S],
) {
    let mut direction = vec![S::zero(); x.len()];
    field.eval(x, &mut direction);
    let mut value = vec![Dual::<S>::zero(); out.len()];
    function.eval(&seed(x, &direction), &mut value);
    for (o, v) in out.iter_mut().zip(&value) {
        *o = v.eps;
    }
}
