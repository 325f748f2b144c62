//! The scalar type every model is generic over.

use num_dual::DualNum;

/// A number the engine can differentiate through: `f64`, a num-dual type (`Dual64`,
/// `Dual<Dual64>`, …) or a Taylor [`Jet`](crate::Jet) of any of these.
///
/// It is an alias for `DualNum<Primitive = f64> + Copy`: write models as
/// `fn eval<S: Scalar>(&self, x: &[S], out: &mut [S])` and every derivative the engine takes is
/// exact (no finite differences anywhere).
pub trait Scalar: DualNum<Primitive = f64> + Copy {}

impl<T: DualNum<Primitive = f64> + Copy> Scalar for T {}
