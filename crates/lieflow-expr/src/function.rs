//! The elementary functions and constants of the expression language.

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
