//! The scalar type every model is generic over.

use num_dual::DualNum;
use num_traits::Num;

/// A number the engine can differentiate through: `f64`, a num-dual type (`Dual64`,
/// `Dual<Dual64>`, …) or a Taylor [`Jet`](crate::Jet) of any of these.
///
/// It is an alias for `DualNum<Primitive = f64> + Copy`: write models as
/// `fn eval<S: Scalar>(&self, x: &[S], out: &mut [S])` and every derivative the engine takes is
/// exact (no finite differences anywhere).
pub trait Scalar: DualNum<Primitive = f64> + Copy {}

impl<T: DualNum<Primitive = f64> + Copy> Scalar for T {}

/// `f64::from_str_radix` for the scalars' `Num` impls, with a radix outside `2..=36` an error
/// (num-traits panics there).
pub(crate) fn parse_f64(src: &str, radix: u32) -> Result<f64, <f64 as Num>::FromStrRadixErr> {
    let (src, radix) = if (2..=36).contains(&radix) {
        (src, radix)
    } else {
        ("unsupported radix", 10)
    };
    <f64 as Num>::from_str_radix(src, radix)
}
