//! A model file compiled straight into the runtime graph: [`ExprModel::to_system`].
//!
//! The three tapes of a model — f, g (column-major) and h, see [`ExprModel::tapes`] — are
//! translated instruction by instruction into **one** [`Builder`], so that what they share
//! (the defs each tape computes for itself, the states, repeated sub-expressions) becomes one
//! node, and the result is a [`System`]: the engine's runtime form, whose Lie derivatives are
//! Taylor propagations on the graph. Nothing is traced and nothing is recorded at a point:
//! the tapes have no branches, so the graph holds everywhere (it has no guards).
//!
//! The translation is one-to-one:
//!
//! | tape instruction | graph |
//! |---|---|
//! | `Const(c)`, `State(i)` | `constant(c)`, `input(i)` |
//! | `Neg`, `Add`, `Sub`, `Mul`, `Div` | `neg`, `add`, `sub`, `mul`, `div` |
//! | `PowI(a, n)`, `PowF(a, c)` | `powi(a, n)`, `powf(a, c)` |
//! | `ExpScaled(b, ln c)` (cᵇ) | exp(b · ln c) |
//! | `Pow(a, b)` (aᵇ) | exp(b · ln a) |
//! | `Unary(f, a)` | the [`Fun`] of the same name; `log10(a)` is ln(a) / ln 10 |
//! | `Atan2(y, x)` | `atan2(y, x)` |
//!
//! Every function of the grammar has an exact form: all but `log10` are a graph [`Fun`], and
//! `log10` (which the graph has no function for) is ln(a)/ln 10.
//!
//! **Values.** Each graph node computes the same `f64` operation as its instruction, so f, g
//! and h are the tapes' values bit for bit (up to the sign of a zero), with two exceptions:
//! `log10(a)`, ln(a)/ln 10 against `f64::log10` (a unit or two in the last place), and a
//! variable power aᵇ, exp(b ln a) — how the tape computes it on dual numbers — against
//! `f64::powf` on plain numbers (a rounding error of about |b ln a|·ε). An integer power is a
//! product by binary exponentiation in the graph, the products `f64::powi` computes (bit for
//! bit in the tests); the tape's `powf` for integer exponents beyond
//! [`MAX_POWI`](crate::tape::MAX_POWI) becomes such a product too (the graph has no integer
//! `powf`), whose rounding grows like n·ε: aⁿ for n = 10⁵ and a near 1 (the only case where it
//! is neither 0, 1 nor infinite) is within about 1e-11 of `powf`'s. The builder's identities
//! (a·0 = 0, a − a = 0, …) hold for finite a: where the tape computes a non-finite
//! intermediate that such an identity removes (`0*(1/x)` at x = 0), the graph is finite and
//! the tape is not. Derivatives are those of the same functions, by Taylor propagation on the
//! graph instead of dual numbers on the tape.
//!
//! **Parameters.** The compiler folds a model's parameters into constants (with the values of
//! the file or of [`ExprModel::parse_with`]'s overrides), and the graph keeps them folded: it
//! has no parameters, and the system's [`System::params`] is empty. To change a parameter,
//! compile the file again with other overrides and translate that model.

use std::sync::Arc;

use lieflow_core::graph::{Builder, Fun, Id};
use lieflow_core::{ControlAffine, LieError, Result, System};

use crate::ExprModel;
use crate::function::Unary;
use crate::tape::{Instr, Tape};

impl ExprModel {
    /// The model as a runtime [`System`]: its three tapes translated into one graph (see the
    /// [module docs](crate::graph) for the translation), with the model's [`Signature`]
    /// (names and domain) and no parameters (they are constants of the graph).
    ///
    /// ```
    /// use lieflow_expr::ExprModel;
    ///
    /// # fn main() -> Result<(), Box<dyn std::error::Error>> {
    /// let model = ExprModel::parse(
    ///     r#"
    ///     name = "pendulum"
    ///     states = ["theta", "omega"]
    ///     inputs = ["tau"]
    ///     params = { k = 2.0 }
    ///     f = ["omega", "-k*sin(theta)"]
    ///     g = [["0", "1"]]
    ///     h = ["theta"]
    ///     "#,
    ///     "pendulum.toml",
    /// )?;
    /// let system = model.to_system()?;
    /// // L_f² h = −k sin θ.
    /// let l = system.lie_derivatives(&[0.3, 0.1], 2)?;
    /// assert!((l[(2, 0)] + 2.0 * 0.3f64.sin()).abs() < 1e-15);
    /// # Ok(())
    /// # }
    /// ```
    ///
    /// [`Signature`]: lieflow_core::Signature
    pub fn to_system(&self) -> Result<System> {
        let signature = self.signature().clone();
        let mut builder = Builder::new(signature.n(), 0);
        let [f, g, h] = self.tapes().map(|tape| tape.build(&mut builder));
        let (f, g, h) = (f?, g?, h?);
        System::from_graph(signature, Arc::new(builder.finish()), f, g, h, Vec::new())
    }
}

/// [`ExprModel::to_system`].
impl TryFrom<&ExprModel> for System {
    type Error = LieError;

    fn try_from(model: &ExprModel) -> Result<Self> {
        model.to_system()
    }
}

impl Tape {
    /// Appends this tape to a graph under construction and returns the nodes of its outputs,
    /// in order. State i is the builder's input i; the tape's registers must read earlier
    /// registers and states below [`Builder::n_inputs`] (a model's tapes do), else the error
    /// names the first that does not.
    pub fn build(&self, builder: &mut Builder) -> Result<Vec<Id>> {
        let nodes = self.build_registers(builder)?;
        self.output_registers()
            .iter()
            .map(|&o| {
                nodes.get(o).copied().ok_or(LieError::IndexOutOfRange {
                    what: "tape output register",
                    index: o,
                    count: nodes.len(),
                })
            })
            .collect()
    }

    /// [`Tape::build`], returning the node of every register (register k is node `[k]`).
    pub fn build_registers(&self, builder: &mut Builder) -> Result<Vec<Id>> {
        let instrs = self.instructions();
        let mut nodes: Vec<Id> = Vec::with_capacity(instrs.len());
        for (k, instr) in instrs.iter().enumerate() {
            let r = |a: usize| {
                nodes.get(a).copied().ok_or(LieError::IndexOutOfRange {
                    what: "tape register (an operand must be an earlier register)",
                    index: a,
                    count: k,
                })
            };
            let node = match *instr {
                Instr::Const(c) => builder.constant(c),
                Instr::State(i) => {
                    if i >= builder.n_inputs() {
                        return Err(LieError::IndexOutOfRange {
                            what: "state",
                            index: i,
                            count: builder.n_inputs(),
                        });
                    }
                    builder.input(i)
                }
                Instr::Neg(a) => builder.neg(r(a)?),
                Instr::Add(a, b) => builder.add(r(a)?, r(b)?),
                Instr::Sub(a, b) => builder.sub(r(a)?, r(b)?),
                Instr::Mul(a, b) => builder.mul(r(a)?, r(b)?),
                Instr::Div(a, b) => builder.div(r(a)?, r(b)?),
                Instr::PowI(a, n) => builder.powi(r(a)?, n),
                Instr::PowF(a, c) => builder.powf(r(a)?, c),
                Instr::ExpScaled(b, ln_c) => {
                    let ln_c = builder.constant(ln_c);
                    let exponent = builder.mul(r(b)?, ln_c);
                    builder.unary(Fun::Exp, exponent)
                }
                Instr::Pow(a, b) => {
                    let ln_a = builder.unary(Fun::Ln, r(a)?);
                    let exponent = builder.mul(ln_a, r(b)?);
                    builder.unary(Fun::Exp, exponent)
                }
                Instr::Unary(f, a) => unary(builder, f, r(a)?),
                Instr::Atan2(y, x) => builder.atan2(r(y)?, r(x)?),
            };
            nodes.push(node);
        }
        Ok(nodes)
    }
}

/// f(a) in the graph: the [`Fun`] of the same name, or an exact expression through them.
fn unary(builder: &mut Builder, f: Unary, a: Id) -> Id {
    let fun = match f {
        Unary::Sin => Fun::Sin,
        Unary::Cos => Fun::Cos,
        Unary::Tan => Fun::Tan,
        Unary::Asin => Fun::Asin,
        Unary::Acos => Fun::Acos,
        Unary::Atan => Fun::Atan,
        Unary::Sinh => Fun::Sinh,
        Unary::Cosh => Fun::Cosh,
        Unary::Tanh => Fun::Tanh,
        Unary::Exp => Fun::Exp,
        Unary::Ln => Fun::Ln,
        Unary::Sqrt => Fun::Sqrt,
        // Both take the branch +a at a = 0 (derivative +1), on values and on Taylor series.
        Unary::Abs => Fun::Abs,
        Unary::Log10 => {
            let ln_a = builder.unary(Fun::Ln, a);
            let ln_10 = builder.constant(std::f64::consts::LN_10);
            return builder.div(ln_a, ln_10);
        }
    };
    builder.unary(fun, a)
}
