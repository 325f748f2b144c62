//! The operations of a graph: one scalar value per node, computed from earlier nodes.

use std::sync::Arc;

/// The index of a node in its [`Graph`](crate::Graph). Operands always have smaller indices
/// than the node that reads them, so the node list is a topological order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Id(pub u32);

impl Id {
    /// The index as a `usize`.
    #[inline]
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// A smooth function of one argument, v = φ(u). Each has a Taylor rule of the form
/// v′ = u′·q with q a function of u and v (see [`crate::taylor`]) and a tangent rule
/// dv = φ′(u)·du (see [`crate::jvp`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Fun {
    /// √u.
    Sqrt,
    /// ∛u (real, also for u < 0).
    Cbrt,
    /// eᵘ.
    Exp,
    /// eᵘ − 1.
    ExpM1,
    /// ln u.
    Ln,
    /// ln(1 + u).
    Ln1p,
    /// sin u.
    Sin,
    /// cos u.
    Cos,
    /// tan u.
    Tan,
    /// arcsin u.
    Asin,
    /// arccos u.
    Acos,
    /// arctan u.
    Atan,
    /// sinh u.
    Sinh,
    /// cosh u.
    Cosh,
    /// tanh u.
    Tanh,
    /// arsinh u.
    Asinh,
    /// arcosh u.
    Acosh,
    /// artanh u.
    Atanh,
    /// |u|: smooth where u ≠ 0, with derivative sign(u) (a piecewise-smooth operation whose
    /// side is decided at each point, not at the recording).
    Abs,
}

impl Fun {
    /// φ(u) in `f64`: the function [`crate::eval()`] applies (so |−0| is −0, the branch of
    /// |u| at u₀ = 0 that its derivative rules take).
    #[inline]
    pub fn eval(self, u: f64) -> f64 {
        crate::eval::apply(self, u)
    }

    /// The function's name as the model-file grammar and the Rust source write it.
    pub fn name(self) -> &'static str {
        match self {
            Fun::Sqrt => "sqrt",
            Fun::Cbrt => "cbrt",
            Fun::Exp => "exp",
            Fun::ExpM1 => "exp_m1",
            Fun::Ln => "ln",
            Fun::Ln1p => "ln_1p",
            Fun::Sin => "sin",
            Fun::Cos => "cos",
            Fun::Tan => "tan",
            Fun::Asin => "asin",
            Fun::Acos => "acos",
            Fun::Atan => "atan",
            Fun::Sinh => "sinh",
            Fun::Cosh => "cosh",
            Fun::Tanh => "tanh",
            Fun::Asinh => "asinh",
            Fun::Acosh => "acosh",
            Fun::Atanh => "atanh",
            Fun::Abs => "abs",
        }
    }
}

/// One node of a graph. Integer powers are not an operation: the builder writes them as
/// products (exact at u = 0, where the power rule of [`Op::Powf`] is not).
#[derive(Debug, Clone, PartialEq)]
pub enum Op {
    /// The i-th input (the states x₀…x_{n−1} of a system).
    Input(u32),
    /// The j-th parameter: constant in x, changeable without recording again.
    Param(u32),
    /// A constant.
    Const(f64),
    /// a + b.
    Add(Id, Id),
    /// a − b.
    Sub(Id, Id),
    /// a·b.
    Mul(Id, Id),
    /// a/b.
    Div(Id, Id),
    /// −a.
    Neg(Id),
    /// uᵃ for a real exponent a that is not an integer (u > 0).
    Powf(Id, f64),
    /// φ(u).
    Unary(Fun, Id),
    /// atan2(y, x), the angle of (x, y) in (−π, π]: smooth away from the half-line y = 0,
    /// x ≤ 0.
    Atan2(Id, Id),
    /// The linear solve X = A⁻¹B with A an n×n and B an n×r matrix, operands row-major (A's
    /// n² entries, then B's n·r). The node holds X₀₀; the entries X_ik with (i, k) ≠ (0, 0)
    /// are the [`Op::SolveOut`] nodes that follow it, row-major. One factorization per point.
    Solve {
        /// n, the size of A.
        n: u32,
        /// r, the number of right-hand sides.
        r: u32,
        /// A row-major, then B row-major.
        args: Arc<[Id]>,
    },
    /// Entry `k` (row-major, k ≥ 1) of the solve at the given node.
    SolveOut(Id, u32),
}

impl Op {
    /// The nodes this one reads.
    pub fn operands(&self) -> Operands<'_> {
        match self {
            Op::Input(_) | Op::Param(_) | Op::Const(_) => Operands::Fixed([Id(0); 2], 0),
            Op::Neg(a) | Op::Powf(a, _) | Op::Unary(_, a) | Op::SolveOut(a, _) => {
                Operands::Fixed([*a, Id(0)], 1)
            }
            Op::Add(a, b) | Op::Sub(a, b) | Op::Mul(a, b) | Op::Div(a, b) | Op::Atan2(a, b) => {
                Operands::Fixed([*a, *b], 2)
            }
            Op::Solve { args, .. } => Operands::Many(args),
        }
    }
}

/// The operands of a node (see [`Op::operands`]).
#[derive(Debug, Clone)]
pub enum Operands<'a> {
    /// Up to two operands.
    Fixed([Id; 2], usize),
    /// Those of a solve.
    Many(&'a [Id]),
}

impl Operands<'_> {
    /// The operands as a slice.
    pub fn as_slice(&self) -> &[Id] {
        match self {
            Operands::Fixed(ids, len) => &ids[..*len],
            Operands::Many(ids) => ids,
        }
    }
}
