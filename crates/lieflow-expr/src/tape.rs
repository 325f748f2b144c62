//! A flat tape of instructions: expressions compiled once, evaluated on any scalar.
//!
//! Instruction k writes register k from registers before it (static single assignment), so
//! evaluation is one pass over a vector, with no recursion and no string in sight. Operations
//! whose operands are all constants are folded when the tape is built.

use lieflow_core::Scalar;

use crate::function::{self, Binary, Unary};

/// One instruction; operands are indices of earlier registers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Instr {
    /// A constant.
    Const(f64),
    /// The state xᵢ.
    State(usize),
    /// −a.
    Neg(usize),
    /// a + b.
    Add(usize, usize),
    /// a − b.
    Sub(usize, usize),
    /// a · b.
    Mul(usize, usize),
    /// a / b.
    Div(usize, usize),
    /// aⁿ for a constant integer n.
    PowI(usize, i32),
    /// aᶜ for a constant real c.
    PowF(usize, f64),
    /// cᵇ = exp(b ln c) for a constant base c > 0 (`ln c` stored).
    ExpScaled(usize, f64),
    /// aᵇ = exp(b ln a).
    Pow(usize, usize),
    /// f(a).
    Unary(Unary, usize),
    /// atan2(a, b).
    Atan2(usize, usize),
}

/// A compiled list of expressions sharing one tape (so shared sub-expressions — the defs —
/// are computed once).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Tape {
    instrs: Vec<Instr>,
    outputs: Vec<usize>,
}

impl Tape {
    /// An empty tape.
    pub fn new() -> Self {
        Self::default()
    }

    /// Number of instructions.
    pub fn len(&self) -> usize {
        self.instrs.len()
    }

    /// Whether the tape has no instruction.
    pub fn is_empty(&self) -> bool {
        self.instrs.is_empty()
    }

    /// Number of outputs.
    pub fn outputs(&self) -> usize {
        self.outputs.len()
    }

    /// The instructions, in order: instruction k writes register k.
    pub fn instructions(&self) -> &[Instr] {
        &self.instrs
    }

    /// The register of each output, in order.
    pub fn output_registers(&self) -> &[usize] {
        &self.outputs
    }

    /// Marks register `r` as the next output.
    pub fn push_output(&mut self, r: usize) {
        self.outputs.push(r);
    }

    /// The constant in register `r`, if it holds one.
    fn constant(&self, r: usize) -> Option<f64> {
        match self.instrs.get(r) {
            Some(Instr::Const(c)) => Some(*c),
            _ => None,
        }
    }

    fn emit(&mut self, instr: Instr) -> usize {
        self.instrs.push(instr);
        self.instrs.len() - 1
    }

    /// Appends a constant.
    pub fn constant_register(&mut self, c: f64) -> usize {
        self.emit(Instr::Const(c))
    }

    /// Appends the state xᵢ.
    pub fn state(&mut self, i: usize) -> usize {
        self.emit(Instr::State(i))
    }

    /// Appends −a.
    pub fn neg(&mut self, a: usize) -> usize {
        match self.constant(a) {
            Some(c) => self.constant_register(-c),
            None => self.emit(Instr::Neg(a)),
        }
    }

    /// Appends a binary arithmetic operation (not `^`: see [`Tape::pow`]).
    pub fn arithmetic(&mut self, op: crate::ast::BinaryOp, a: usize, b: usize) -> usize {
        use crate::ast::BinaryOp::*;
        if let (Some(x), Some(y)) = (self.constant(a), self.constant(b)) {
            let v = match op {
                Add => x + y,
                Sub => x - y,
                Mul => x * y,
                Div => x / y,
                Pow => pow_f64(x, y),
            };
            return self.constant_register(v);
        }
        match op {
            Add => self.emit(Instr::Add(a, b)),
            Sub => self.emit(Instr::Sub(a, b)),
            Mul => self.emit(Instr::Mul(a, b)),
            Div => self.emit(Instr::Div(a, b)),
            Pow => self.pow(a, b),
        }
    }

    /// Appends aᵇ: an integer power when b is a constant integer (|b| ≤ [`MAX_POWI`]), a real
    /// power when b is another constant, exp(b ln c) for a constant base c > 0, exp(b ln a)
    /// otherwise.
    pub fn pow(&mut self, a: usize, b: usize) -> usize {
        match (self.constant(a), self.constant(b)) {
            (Some(x), Some(y)) => self.constant_register(pow_f64(x, y)),
            (_, Some(y)) if y.fract() == 0.0 && y.abs() <= f64::from(MAX_POWI) => {
                self.emit(Instr::PowI(a, y as i32))
            }
            (_, Some(y)) => self.emit(Instr::PowF(a, y)),
            (Some(x), None) if x > 0.0 => self.emit(Instr::ExpScaled(b, x.ln())),
            _ => self.emit(Instr::Pow(a, b)),
        }
    }

    /// Appends f(a).
    pub fn unary(&mut self, f: Unary, a: usize) -> usize {
        match self.constant(a) {
            Some(c) => self.constant_register(f.apply(c)),
            None => self.emit(Instr::Unary(f, a)),
        }
    }

    /// Appends a function of two arguments.
    pub fn binary(&mut self, f: Binary, a: usize, b: usize) -> usize {
        match f {
            Binary::Pow => self.pow(a, b),
            Binary::Atan2 => match (self.constant(a), self.constant(b)) {
                (Some(y), Some(x)) => self.constant_register(y.atan2(x)),
                _ => self.emit(Instr::Atan2(a, b)),
            },
        }
    }

    /// Evaluates every output at `x`: `out[k]` is output k. `out` must have
    /// [`Tape::outputs`] entries and `x` at least as many as the largest state index + 1 (the
    /// model checks both when it builds the tape).
    pub fn eval<S: Scalar>(&self, x: &[S], out: &mut [S]) {
        let registers = self.registers(x);
        for (o, &r) in out.iter_mut().zip(&self.outputs) {
            *o = registers[r];
        }
    }

    /// Every register's value at `x`, in order.
    pub fn registers<S: Scalar>(&self, x: &[S]) -> Vec<S> {
        let mut r: Vec<S> = Vec::with_capacity(self.instrs.len());
        for instr in &self.instrs {
            let v = match *instr {
                Instr::Const(c) => S::from(c),
                Instr::State(i) => x[i],
                Instr::Neg(a) => -r[a],
                Instr::Add(a, b) => r[a] + r[b],
                Instr::Sub(a, b) => r[a] - r[b],
                Instr::Mul(a, b) => r[a] * r[b],
                Instr::Div(a, b) => r[a] / r[b],
                Instr::PowI(a, n) => r[a].powi(n),
                Instr::PowF(a, c) => r[a].powf(c),
                Instr::ExpScaled(b, ln_c) => (r[b] * ln_c).exp(),
                Instr::Pow(a, b) => function::pow(r[a], r[b]),
                Instr::Unary(f, a) => f.apply(r[a]),
                Instr::Atan2(a, b) => function::atan2(r[a], r[b]),
            };
            r.push(v);
        }
        r
    }

    /// The tapes one after the other: the outputs of the first, then of the second, ….
    pub fn concat(tapes: &[Tape]) -> Tape {
        let mut all = Tape::new();
        for t in tapes {
            let o = all.instrs.len();
            all.instrs.extend(t.instrs.iter().map(|instr| match *instr {
                Instr::Const(c) => Instr::Const(c),
                Instr::State(i) => Instr::State(i),
                Instr::Neg(a) => Instr::Neg(a + o),
                Instr::Add(a, b) => Instr::Add(a + o, b + o),
                Instr::Sub(a, b) => Instr::Sub(a + o, b + o),
                Instr::Mul(a, b) => Instr::Mul(a + o, b + o),
                Instr::Div(a, b) => Instr::Div(a + o, b + o),
                Instr::PowI(a, n) => Instr::PowI(a + o, n),
                Instr::PowF(a, c) => Instr::PowF(a + o, c),
                Instr::ExpScaled(b, l) => Instr::ExpScaled(b + o, l),
                Instr::Pow(a, b) => Instr::Pow(a + o, b + o),
                Instr::Unary(f, a) => Instr::Unary(f, a + o),
                Instr::Atan2(a, b) => Instr::Atan2(a + o, b + o),
            }));
            all.outputs.extend(t.outputs.iter().map(|r| r + o));
        }
        all
    }

    /// The register of output k.
    pub fn output_register(&self, k: usize) -> Option<usize> {
        self.outputs.get(k).copied()
    }
}

/// The largest |n| evaluated by `powi`; larger integer exponents go to `powf` (same value on
/// `f64`, where |a|ⁿ is 0, 1 or infinite anyway). num-dual's `powi` on a dual number computes
/// `n − 3` (and `n − 3` again per nested level) in `i32`, which overflows near `i32::MIN`:
/// `y ^ -2147483647` panicked before this bound.
pub const MAX_POWI: i32 = 1 << 16;

/// aᵇ on plain numbers, as the tape evaluates it (an integer exponent by `powi`).
fn pow_f64(a: f64, b: f64) -> f64 {
    if b.fract() == 0.0 && b.abs() <= f64::from(i32::MAX) {
        a.powi(b as i32)
    } else {
        a.powf(b)
    }
}
