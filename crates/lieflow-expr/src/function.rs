//! The elementary functions and constants of the expression language, evaluated generically.

use lieflow_core::Scalar;

/// A function of one argument.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unary {
    /// sin a
    Sin,
    /// cos a
    Cos,
    /// tan a
    Tan,
    /// arcsin a
    Asin,
    /// arccos a
    Acos,
    /// arctan a
    Atan,
    /// sinh a
    Sinh,
    /// cosh a
    Cosh,
    /// tanh a
    Tanh,
    /// eᵃ
    Exp,
    /// ln a (`log` and `ln`)
    Ln,
    /// log₁₀ a
    Log10,
    /// √a (its derivative at 0 is infinite: evaluation there is reported as non-finite)
    Sqrt,
    /// |a|, decided on the value: a if a ≥ 0, −a otherwise, so its derivative at 0 is +1
    Abs,
}

/// A function of two arguments.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Binary {
    /// atan2(y, x): the angle of the point (x, y), in (−π, π]
    Atan2,
    /// pow(a, b) = aᵇ, the same as `a^b`
    Pow,
}

/// A function known to the language, by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Function {
    /// One argument.
    Unary(Unary),
    /// Two arguments.
    Binary(Binary),
}

impl Function {
    /// Every function name, in the order of the documentation.
    pub const NAMES: [&'static str; 17] = [
        "sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sinh", "cosh", "tanh", "exp", "log",
        "ln", "log10", "sqrt", "abs", "pow",
    ];

    /// The function called `name`, if there is one.
    pub fn named(name: &str) -> Option<Self> {
        use Unary::*;
        Some(match name {
            "sin" => Self::Unary(Sin),
            "cos" => Self::Unary(Cos),
            "tan" => Self::Unary(Tan),
            "asin" => Self::Unary(Asin),
            "acos" => Self::Unary(Acos),
            "atan" => Self::Unary(Atan),
            "sinh" => Self::Unary(Sinh),
            "cosh" => Self::Unary(Cosh),
            "tanh" => Self::Unary(Tanh),
            "exp" => Self::Unary(Exp),
            "log" | "ln" => Self::Unary(Ln),
            "log10" => Self::Unary(Log10),
            "sqrt" => Self::Unary(Sqrt),
            "abs" => Self::Unary(Abs),
            "atan2" => Self::Binary(Binary::Atan2),
            "pow" => Self::Binary(Binary::Pow),
            _ => return None,
        })
    }

    /// How many arguments it takes.
    pub fn arity(self) -> usize {
        match self {
            Self::Unary(_) => 1,
            Self::Binary(_) => 2,
        }
    }
}

/// The value of a named constant: `pi` = π, `e` = e.
pub fn constant(name: &str) -> Option<f64> {
    match name {
        "pi" => Some(std::f64::consts::PI),
        "e" => Some(std::f64::consts::E),
        _ => None,
    }
}

impl Unary {
    /// f(a) on any scalar.
    pub fn apply<S: Scalar>(self, a: S) -> S {
        match self {
            Unary::Sin => a.sin(),
            Unary::Cos => a.cos(),
            Unary::Tan => a.tan(),
            Unary::Asin => a.asin(),
            Unary::Acos => a.acos(),
            Unary::Atan => a.atan(),
            Unary::Sinh => a.sinh(),
            Unary::Cosh => a.cosh(),
            Unary::Tanh => a.tanh(),
            Unary::Exp => a.exp(),
            Unary::Ln => a.ln(),
            Unary::Log10 => a.log10(),
            Unary::Sqrt => a.sqrt(),
            Unary::Abs => {
                if a.re() >= 0.0 {
                    a
                } else {
                    -a
                }
            }
        }
    }
}

/// atan2(y, x) on any scalar, with derivatives defined wherever (x, y) ≠ 0:
///
/// ```text
/// |x| ≥ |y|:  atan(y/x) + (0 if x > 0, π if x < 0 and y ≥ 0, −π if x < 0 and y < 0)
/// |x| < |y|:  sign(y) π/2 − atan(x/y)
/// ```
///
/// (the branch is chosen on the values; both branches have the derivative
/// (x dy − y dx)/(x² + y²), and the quotient never divides by a vanishing number). The value
/// is the one of `f64::atan2`, at (0, 0) too (±0 or ±π by the zeros' signs), where there is
/// no derivative: a scalar that carries derivatives is NaN there, value included, so that a
/// derivative of the model at that point is an error.
pub fn atan2<S: Scalar>(y: S, x: S) -> S {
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

/// aᵇ for a variable exponent: exp(b ln a), defined for a > 0.
pub fn pow<S: Scalar>(a: S, b: S) -> S {
    a.powd(b)
}
