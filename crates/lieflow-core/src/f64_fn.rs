//! The `f64` operations a compiled program applies, each function with the Rust code that
//! applies it, so that a program both runs them and writes them out as Rust source
//! ([`GraphBatch::rust_source`](crate::GraphBatch::rust_source)) with the same bits.

use std::ops::{Add, Div, Mul, Sub};

/// The four arithmetic operations, evaluated without a function call.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Arith {
    /// a + b.
    Add,
    /// a − b.
    Sub,
    /// a·b.
    Mul,
    /// a/b.
    Div,
}

impl Arith {
    /// a ∘ b, on any operands with arithmetic (two `f64`, or `f64` lanes).
    #[inline(always)]
    pub(crate) fn apply<A, B>(self, a: A, b: B) -> A
    where
        A: Add<B, Output = A> + Sub<B, Output = A> + Mul<B, Output = A> + Div<B, Output = A>,
    {
        match self {
            Arith::Add => a + b,
            Arith::Sub => a - b,
            Arith::Mul => a * b,
            Arith::Div => a / b,
        }
    }
}

/// An `f64` function as a recording applies it: `eval`, and `rust`, a Rust expression that
/// computes exactly `eval`, with `{0}` (and `{1}`) for its arguments, which are variables or
/// literals (arguments of [`F64Fn::code`]). Two values are the same computation only if they
/// apply the same `F64Fn` (by [`F64Fn::id`]) to the same operands.
#[derive(Debug)]
pub(crate) struct F64Fn<F> {
    pub(crate) eval: F,
    pub(crate) rust: &'static str,
}

/// φ(a).
pub(crate) type Unary = F64Fn<fn(f64) -> f64>;
/// φ(a, b).
pub(crate) type Binary = F64Fn<fn(f64, f64) -> f64>;
/// (φ(a), ψ(a)) from one call.
pub(crate) type Pair = F64Fn<fn(f64) -> (f64, f64)>;

impl<F> F64Fn<F> {
    /// The address that identifies the function.
    pub(crate) fn id(&'static self) -> usize {
        std::ptr::from_ref(self) as usize
    }

    /// The Rust expression of the function at the arguments `args`.
    pub(crate) fn code(&self, args: &[&str]) -> String {
        args.iter()
            .enumerate()
            .fold(self.rust.to_string(), |code, (i, arg)| {
                code.replace(&format!("{{{i}}}"), arg)
            })
    }
}

/// Defines `F64Fn` statics: name, type, function, Rust template.
macro_rules! f64_fns {
    ($($(#[$doc:meta])* $name:ident: $ty:ty = $eval:expr, $rust:literal;)*) => {
        $($(#[$doc])* pub(crate) static $name: $ty = F64Fn { eval: $eval, rust: $rust };)*
    };
}

f64_fns! {
    /// √u.
    SQRT: Unary = f64::sqrt, "f64::sqrt({0})";
    /// ∛u.
    CBRT: Unary = f64::cbrt, "f64::cbrt({0})";
    /// eᵘ.
    EXP: Unary = f64::exp, "f64::exp({0})";
    /// eᵘ − 1.
    EXP_M1: Unary = f64::exp_m1, "f64::exp_m1({0})";
    /// ln u.
    LN: Unary = f64::ln, "f64::ln({0})";
    /// ln(1 + u).
    LN_1P: Unary = f64::ln_1p, "f64::ln_1p({0})";
    /// tan u.
    TAN: Unary = f64::tan, "f64::tan({0})";
    /// asin u.
    ASIN: Unary = f64::asin, "f64::asin({0})";
    /// acos u.
    ACOS: Unary = f64::acos, "f64::acos({0})";
    /// atan u.
    ATAN: Unary = f64::atan, "f64::atan({0})";
    /// tanh u.
    TANH: Unary = f64::tanh, "f64::tanh({0})";
    /// asinh u.
    ASINH: Unary = f64::asinh, "f64::asinh({0})";
    /// acosh u.
    ACOSH: Unary = f64::acosh, "f64::acosh({0})";
    /// atanh u.
    ATANH: Unary = f64::atanh, "f64::atanh({0})";
    /// |u| (a graph's [`Fun::Abs`](lieflow_graph::Fun::Abs) node, decided lane by lane).
    ABS: Unary = f64::abs, "f64::abs({0})";
    /// aᵇ.
    POWF: Binary = f64::powf, "f64::powf({0}, {1})";
    /// atan2(a, b).
    ATAN2: Binary = f64::atan2, "f64::atan2({0}, {1})";
    /// (sin u, cos u).
    SIN_COS: Pair = f64::sin_cos, "f64::sin_cos({0})";
    /// (sinh u, cosh u).
    SINH_COSH: Pair = |u| (u.sinh(), u.cosh()), "(f64::sinh({0}), f64::cosh({0}))";
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_template_takes_its_arguments_in_order() {
        assert_eq!(POWF.code(&["v1", "-0.5"]), "f64::powf(v1, -0.5)");
        assert_eq!(ATAN2.code(&["v7", "1.5"]), "f64::atan2(v7, 1.5)");
        assert_eq!(SINH_COSH.code(&["v2"]), "(f64::sinh(v2), f64::cosh(v2))");
    }

    #[test]
    fn distinct_functions_have_distinct_ids() {
        assert_ne!(SQRT.id(), CBRT.id());
        assert_eq!(SQRT.id(), SQRT.id());
    }
}
