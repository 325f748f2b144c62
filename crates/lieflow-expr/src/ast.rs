//! The syntax tree of one expression, with byte spans into the expression's text.

use std::ops::Range;

/// A binary operator of the expression language.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BinaryOp {
    /// a + b
    Add,
    /// a − b
    Sub,
    /// a · b
    Mul,
    /// a / b
    Div,
    /// aᵇ (right-associative: `2^3^2` = 2⁹)
    Pow,
}

impl BinaryOp {
    /// The operator as written.
    pub fn symbol(self) -> char {
        match self {
            BinaryOp::Add => '+',
            BinaryOp::Sub => '-',
            BinaryOp::Mul => '*',
            BinaryOp::Div => '/',
            BinaryOp::Pow => '^',
        }
    }
}

/// What an expression node is.
#[derive(Debug, Clone, PartialEq)]
pub enum ExprKind {
    /// A finite number literal (`12`, `0.5`, `1e-3`).
    Number(f64),
    /// A name: a state, a parameter, a def or a constant (`pi`, `e`).
    Name(String),
    /// −a (binds looser than `^`: `-x^2` is −(x²)).
    Neg(Box<Expr>),
    /// a ∘ b (a power; sums and products of two or more terms are a [`ExprKind::Chain`]).
    Binary(BinaryOp, Box<Expr>, Box<Expr>),
    /// a₀ ∘₁ a₁ ∘₂ a₂ ⋯, evaluated left to right as ((a₀ ∘₁ a₁) ∘₂ a₂) ⋯: a run of sums and
    /// differences, or of products and quotients, as one node, so that a sum of k terms adds
    /// one level to the tree, not k.
    Chain(Box<Expr>, Vec<(BinaryOp, Expr)>),
    /// A function applied to its arguments, `name(a, b, …)`.
    Call {
        /// The function's name as written.
        name: String,
        /// Where the name is, in bytes of the expression's text.
        name_span: Range<usize>,
        /// The arguments.
        args: Vec<Expr>,
    },
}

/// An expression node and the bytes of the expression's text it was parsed from.
#[derive(Debug, Clone, PartialEq)]
pub struct Expr {
    /// The node.
    pub kind: ExprKind,
    /// Byte range in the expression's text.
    pub span: Range<usize>,
    /// Height of the tree below this node (a leaf has height 1); bounded by the parser so that
    /// every recursive walk of the tree stays shallow.
    pub height: usize,
}

impl Expr {
    /// The node's operands and arguments, in order.
    pub fn children(&self) -> Vec<&Expr> {
        match &self.kind {
            ExprKind::Number(_) | ExprKind::Name(_) => Vec::new(),
            ExprKind::Neg(a) => vec![a],
            ExprKind::Binary(_, a, b) => vec![a, b],
            ExprKind::Chain(first, rest) => std::iter::once(&**first)
                .chain(rest.iter().map(|(_, e)| e))
                .collect(),
            ExprKind::Call { args, .. } => args.iter().collect(),
        }
    }

    /// A node with its height computed from its children.
    pub fn new(kind: ExprKind, span: Range<usize>) -> Self {
        let below = match &kind {
            ExprKind::Number(_) | ExprKind::Name(_) => 0,
            ExprKind::Neg(a) => a.height,
            ExprKind::Binary(_, a, b) => a.height.max(b.height),
            ExprKind::Chain(first, rest) => rest
                .iter()
                .map(|(_, e)| e.height)
                .fold(first.height, usize::max),
            ExprKind::Call { args, .. } => args.iter().map(|a| a.height).max().unwrap_or(0),
        };
        Self {
            kind,
            span,
            height: below + 1,
        }
    }
}
