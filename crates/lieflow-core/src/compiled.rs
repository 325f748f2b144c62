//! Straight-line `f64` programs compiled from the runtime graph, run at many points at once.
//!
//! A derivative table of a [`System`](crate::System) is a graph ([`lieflow_graph`]) whose nodes
//! are `f64` operations. [`Program::compile_graph`] turns the nodes a table needs into a
//! short program:
//!
//! - **constants are folded** (the system's parameters among them), and 1·a → a, a/1 → a;
//! - **repeated operations are merged** (value numbering): the same operation on the same
//!   operands is computed once, a + b and b + a (exactly equal in IEEE arithmetic) too;
//! - **what no result needs is dropped**;
//! - **products and sums are fused into the sums** that alone read them: a·b + c, a·b + c·e
//!   and t₀ + t₁ + t₂ as one instruction each ([`fused`]), with the same roundings;
//! - values that are no longer needed free their **slot** for later ones, so the working set
//!   stays small.
//!
//! [`Program::run`] then executes the program on `L` points at once, one operation over all
//! lanes, so the dispatch of an operation is paid once per `L` points. An operation reads and
//! writes its slots in place, a few lanes at a time (a loop the compiler vectorizes in
//! registers, compiled for each instruction set and run in the best one the processor has,
//! chosen when the program is compiled: AVX2 or SSE2 on x86-64), and the checks below are
//! arithmetic, not branches.
//!
//! **What equals what.** Every result is computed by the `f64` operations of the graph, in
//! its order, so it equals (`==`) the graph's value at that point; the only difference a
//! folded program can show is the sign of a zero. The inputs, and the values the caller asks
//! to be finite (f(x), g(x) and h(x), say), become **checks**: a lane where a check fails or
//! a result is not finite is reported as not computed, and the caller recomputes that point
//! the ordinary way, with its ordinary error.

use std::cell::RefCell;

use pulp::{Arch, Simd, WithSimd};

use crate::f64_fn::{self, Arith, Binary, Pair, Unary};
use crate::word_hash::WordMap;

mod fused;
mod rust_source;

use fused::{Shape, Term};

/// An operand after folding: a value of the program (by its index) or a constant (by its
/// bits, so that −0 and +0 stay apart).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
enum Val {
    /// Value `i` of the program.
    Node(u32),
    /// A constant, as `f64::to_bits`.
    Const(u64),
}

impl Val {
    fn constant(c: f64) -> Self {
        Val::Const(c.to_bits())
    }

    /// The constant's value, if this is one.
    fn as_const(self) -> Option<f64> {
        match self {
            Val::Const(bits) => Some(f64::from_bits(bits)),
            Val::Node(_) => None,
        }
    }

    /// The value's index, if this is a value of the program.
    fn node(self) -> Option<u32> {
        match self {
            Val::Node(i) => Some(i),
            Val::Const(_) => None,
        }
    }
}

/// How one value of the program is computed.
#[derive(Debug, Clone, Copy)]
enum Def {
    /// Input xᵢ.
    Var(usize),
    /// a ∘ b.
    Arith(Arith, Val, Val),
    /// φ(a).
    Unary(&'static Unary, Val),
    /// φ(a, b).
    Binary(&'static Binary, Val, Val),
    /// φ(a).0; the value after it is its [`Def::Partner`].
    Pair(&'static Pair, Val),
    /// φ(a).1 of the [`Def::Pair`] value just before.
    Partner,
}

impl Def {
    /// The values it reads.
    fn operands(&self) -> [Option<u32>; 2] {
        match self {
            Def::Var(_) | Def::Partner => [None, None],
            Def::Arith(_, a, b) | Def::Binary(_, a, b) => [a.node(), b.node()],
            Def::Unary(_, a) | Def::Pair(_, a) => [a.node(), None],
        }
    }
}

/// What makes two values the same computation: the operation (functions by their
/// [id](crate::f64_fn::F64Fn::id)) and the operands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Key {
    Var(usize),
    Arith(u8, Val, Val),
    Unary(usize, Val),
    Binary(usize, Val, Val),
    Pair(usize, Val),
}

/// Where a program instruction reads or writes: a slot, `[f64; L]` per slot.
type Slot = u32;

/// One instruction, on all lanes at once.
#[derive(Debug, Clone, Copy)]
enum Instr {
    /// dst = xᵢ.
    Load(usize, Slot),
    /// dst = a ∘ b.
    Arith(Arith, Slot, Slot, Slot),
    /// dst = a ∘ c.
    ArithConst(Arith, Slot, f64, Slot),
    /// dst = c ∘ b.
    ConstArith(Arith, f64, Slot, Slot),
    /// dst = a·b + c, a product fused into the sum that reads it ([`fused`]).
    MulAdd(Slot, Slot, Slot, Slot),
    /// dst = a·k + c, a product by a constant fused into the sum that reads it.
    MulConstAdd(Slot, f64, Slot, Slot),
    /// dst = a·b + c·e, two products fused into the sum that reads them.
    Dot([Slot; 4], Slot),
    /// dst = t₀ + t₁ + t₂, summed from the left: term k is the product of slots 2k and
    /// 2k + 1 where `products[k]`, else the value of slot 2k.
    Three([bool; 3], [Slot; 6], Slot),
    /// dst = φ(a).
    Unary(&'static Unary, Slot, Slot),
    /// dst = φ(a, b), operands slots or constants.
    Binary(&'static Binary, Operand, Operand, Slot),
    /// (dst, partner) = φ(a).
    Pair(&'static Pair, Slot, Slot, Slot),
    /// A lane fails where the slot's value is not finite.
    Check(Slot),
}

/// An instruction operand or a program result: a slot or a constant.
#[derive(Debug, Clone, Copy)]
enum Operand {
    Slot(Slot),
    Const(f64),
}

/// A compiled computation: n inputs, a list of instructions over slots, and where each result
/// is (see the module notes).
#[derive(Debug, Clone)]
pub(crate) struct Program {
    inputs: usize,
    instrs: Vec<Instr>,
    slots: usize,
    results: Vec<Operand>,
    /// The vector instructions the program runs in, those of the processor it was compiled on
    /// (detected then): on x86-64, AVX2 where the processor has it, else SSE2. The results do
    /// not depend on them: sums, differences, products and quotients are rounded alike in every
    /// instruction set, no product and sum are rounded as one (no fused multiply-add), and the
    /// functions (`sin`, …) are the same calls.
    arch: Arch,
}

/// The value numbering of [`Program::compile`]: the values so far, and the index of each
/// distinct computation.
#[derive(Default)]
struct Numbering {
    defs: Vec<Def>,
    /// Whether each value must be finite at a point for the point to count as computed (an
    /// input, or a value the caller checks).
    checks: Vec<bool>,
    known: WordMap<Key, u32>,
}

impl Numbering {
    /// The value computed by `def` (an earlier one if the same computation exists).
    fn value(&mut self, def: Def) -> Val {
        let key = match def {
            Def::Var(i) => Key::Var(i),
            Def::Arith(o, a, b) => {
                // a + b and a·b are exactly commutative: one order for both.
                let (a, b) = match o {
                    Arith::Add | Arith::Mul if b < a => (b, a),
                    _ => (a, b),
                };
                Key::Arith(o as u8, a, b)
            }
            Def::Unary(phi, a) => Key::Unary(phi.id(), a),
            Def::Binary(phi, a, b) => Key::Binary(phi.id(), a, b),
            Def::Pair(phi, a) => Key::Pair(phi.id(), a),
            Def::Partner => return self.push(def),
        };
        if let Some(&i) = self.known.get(&key) {
            return Val::Node(i);
        }
        let v = self.push(def);
        if let Val::Node(i) = v {
            self.known.insert(key, i);
        }
        v
    }

    fn push(&mut self, def: Def) -> Val {
        let i = self.defs.len() as u32;
        self.defs.push(def);
        self.checks.push(false);
        Val::Node(i)
    }

    /// Requires the value `v` finite (nothing for constants, which folding never drops
    /// unchecked).
    fn require_finite(&mut self, v: Val) {
        if let Val::Node(i) = v {
            self.checks[i as usize] = true;
        }
    }

    /// a ∘ b, folded where the result is known.
    fn arith(&mut self, o: Arith, a: Val, b: Val) -> Val {
        let is = |v: Val, c: f64| v.as_const().is_some_and(|x| x == c);
        match (a.as_const(), b.as_const()) {
            (Some(x), Some(y)) => return Val::constant(o.apply(x, y)),
            _ => match o {
                Arith::Mul if is(a, 1.0) => return b,
                Arith::Mul | Arith::Div if is(b, 1.0) => return a,
                _ => {}
            },
        }
        self.value(Def::Arith(o, a, b))
    }

    /// φ(a) for a function of one argument, folded for a constant.
    fn unary(&mut self, phi: &'static Unary, a: Val) -> Val {
        match a.as_const() {
            Some(c) => Val::constant((phi.eval)(c)),
            None => self.value(Def::Unary(phi, a)),
        }
    }

    /// φ(a, b) for a function of two arguments, folded for constants.
    fn binary(&mut self, phi: &'static Binary, a: Val, b: Val) -> Val {
        match (a.as_const(), b.as_const()) {
            (Some(x), Some(y)) => Val::constant((phi.eval)(x, y)),
            _ => self.value(Def::Binary(phi, a, b)),
        }
    }

    /// Both values of φ(a) = (φ₀(a), φ₁(a)) from one call, folded for a constant: the pair
    /// and its partner (the value after an earlier equal pair, or a new one).
    fn pair(&mut self, phi: &'static Pair, a: Val) -> (Val, Val) {
        if let Some(c) = a.as_const() {
            let (first, second) = (phi.eval)(c);
            return (Val::constant(first), Val::constant(second));
        }
        let before = self.defs.len();
        let first = self.value(Def::Pair(phi, a));
        let second = match first {
            // An earlier pair: its partner is the value after it.
            Val::Node(i) if (i as usize) < before => Val::Node(i + 1),
            _ => self.push(Def::Partner),
        };
        (first, second)
    }
}

impl Program {
    /// Compiles a program of the runtime graph ([`lieflow_graph::Program`]): its first
    /// `results` outputs are the results, the outputs after them values that must be finite
    /// at a point for it to count as computed (f, g and h, as the single-point functions of
    /// [`crate::System`] check them, and every input, read or not), and `params` the values
    /// of its parameters (folded in as constants). Each node becomes the `f64` operation [`lieflow_graph::eval()`] applies
    /// to it, in the graph's order, so every result equals (`==`, up to the sign of a zero)
    /// the graph's value at that point: −a is (−1)·a, sin u and cos u of the same u are one
    /// `sin_cos` call (whose halves are `f64::sin` and `f64::cos`), uᵉ is `powf`.
    ///
    /// `None` for a graph with a linear solve: its pivots are chosen at each point by the
    /// values, which a straight-line program cannot do, so such a table goes point by point.
    pub(crate) fn compile_graph(
        program: &lieflow_graph::Program,
        params: &[f64],
        results: usize,
    ) -> Option<Self> {
        use lieflow_graph::{Fun, Op};
        let graph = program.graph();
        let mut numbering = Numbering::default();
        let mut map: Vec<Val> = Vec::with_capacity(graph.len());
        for op in graph.nodes() {
            let at = |id: &lieflow_graph::Id| map[id.index()];
            let v = match op {
                Op::Input(i) => numbering.value(Def::Var(*i as usize)),
                Op::Param(j) => Val::constant(*params.get(*j as usize)?),
                Op::Const(c) => Val::constant(*c),
                Op::Add(a, b) => numbering.arith(Arith::Add, at(a), at(b)),
                Op::Sub(a, b) => numbering.arith(Arith::Sub, at(a), at(b)),
                Op::Mul(a, b) => numbering.arith(Arith::Mul, at(a), at(b)),
                Op::Div(a, b) => numbering.arith(Arith::Div, at(a), at(b)),
                // (−1)·a is −a exactly.
                Op::Neg(a) => numbering.arith(Arith::Mul, at(a), Val::constant(-1.0)),
                Op::Powf(a, e) => numbering.binary(&f64_fn::POWF, at(a), Val::constant(*e)),
                Op::Atan2(y, x) => numbering.binary(&f64_fn::ATAN2, at(y), at(x)),
                Op::Unary(fun, a) => {
                    let a = at(a);
                    match fun {
                        Fun::Sin => numbering.pair(&f64_fn::SIN_COS, a).0,
                        Fun::Cos => numbering.pair(&f64_fn::SIN_COS, a).1,
                        Fun::Sinh => numbering.pair(&f64_fn::SINH_COSH, a).0,
                        Fun::Cosh => numbering.pair(&f64_fn::SINH_COSH, a).1,
                        Fun::Sqrt => numbering.unary(&f64_fn::SQRT, a),
                        Fun::Cbrt => numbering.unary(&f64_fn::CBRT, a),
                        Fun::Exp => numbering.unary(&f64_fn::EXP, a),
                        Fun::ExpM1 => numbering.unary(&f64_fn::EXP_M1, a),
                        Fun::Ln => numbering.unary(&f64_fn::LN, a),
                        Fun::Ln1p => numbering.unary(&f64_fn::LN_1P, a),
                        Fun::Tan => numbering.unary(&f64_fn::TAN, a),
                        Fun::Asin => numbering.unary(&f64_fn::ASIN, a),
                        Fun::Acos => numbering.unary(&f64_fn::ACOS, a),
                        Fun::Atan => numbering.unary(&f64_fn::ATAN, a),
                        Fun::Tanh => numbering.unary(&f64_fn::TANH, a),
                        Fun::Asinh => numbering.unary(&f64_fn::ASINH, a),
                        Fun::Acosh => numbering.unary(&f64_fn::ACOSH, a),
                        Fun::Atanh => numbering.unary(&f64_fn::ATANH, a),
                        Fun::Abs => numbering.unary(&f64_fn::ABS, a),
                    }
                }
                Op::Solve { .. } | Op::SolveOut(..) => return None,
            };
            map.push(v);
        }
        let outputs: Vec<Val> = program.outputs().iter().map(|id| map[id.index()]).collect();
        let (results, checked) = outputs.split_at(results.min(outputs.len()));
        for &v in checked {
            numbering.require_finite(v);
        }
        // Every input is checked, also one that no result reads: a point is computed only
        // where the single-point functions, which check the whole point, compute it.
        for i in 0..graph.n_inputs() {
            let input = numbering.value(Def::Var(i));
            numbering.require_finite(input);
        }
        Some(Self::emit(graph.n_inputs(), &numbering, results))
    }

    /// The instructions of the values `results` need, and of the checks, with slots reused
    /// after a value's last use.
    fn emit(inputs: usize, numbering: &Numbering, results: &[Val]) -> Self {
        let Numbering { defs, checks, .. } = numbering;
        let count = defs.len();
        // Liveness, backwards: what the results and the checks need. A partner needs its pair.
        let mut live = vec![false; count];
        for v in results {
            if let Val::Node(i) = v {
                live[*i as usize] = true;
            }
        }
        for i in (0..count).rev() {
            live[i] |= checks[i];
            if !live[i] {
                continue;
            }
            if let Def::Partner = defs[i] {
                live[i - 1] = true;
            }
            for j in defs[i].operands().into_iter().flatten() {
                live[j as usize] = true;
            }
        }
        // Values finite wherever the checks and results are, backwards: a sum, difference or
        // product of a value that is not finite is not finite (∞·0 is NaN), nor is a quotient
        // of one (but a/∞ = 0). Their own finiteness check is redundant.
        let mut finite_by_use = vec![false; count];
        let mut is_result = finite_by_use.clone();
        for v in results {
            if let Val::Node(i) = v {
                is_result[*i as usize] = true;
            }
        }
        for i in (0..count).rev() {
            if !(is_result[i] || finite_by_use[i] || checks[i]) {
                continue;
            }
            if let Def::Arith(o, a, b) = defs[i] {
                let dividend_only = matches!(o, Arith::Div);
                for (v, implied) in [(a, true), (b, !dividend_only)] {
                    if let (Val::Node(j), true) = (v, implied) {
                        finite_by_use[j as usize] = true;
                    }
                }
            }
        }
        // Products read by one sum alone are fused into it: the reads of every value by the
        // live values, the checks and the results.
        let mut uses = vec![0u32; count];
        for i in (0..count).filter(|&i| live[i]) {
            uses[i] += u32::from(checks[i]);
            for j in defs[i].operands().into_iter().flatten() {
                uses[j as usize] += 1;
            }
        }
        for v in results {
            if let Val::Node(i) = v {
                uses[*i as usize] += 1;
            }
        }
        let shapes = fused::shapes(defs, &live, &uses);
        // The last instruction reading each value (results are read at the end).
        let mut last_use = vec![None; count];
        for i in (0..count).filter(|&i| live[i]) {
            for j in shapes[i].operands().into_iter().flatten() {
                last_use[j as usize] = Some(i);
            }
        }
        for v in results {
            if let Val::Node(i) = v {
                last_use[*i as usize] = Some(usize::MAX);
            }
        }
        let mut slot_of = vec![Slot::MAX; count];
        let mut free: Vec<Slot> = Vec::new();
        let mut slots = 0;
        let mut alloc = |free: &mut Vec<Slot>| {
            free.pop().unwrap_or_else(|| {
                slots += 1;
                slots - 1
            })
        };
        let mut instrs = Vec::new();
        let operand = |slot_of: &[Slot], v: Val| match v {
            Val::Node(j) => Operand::Slot(slot_of[j as usize]),
            Val::Const(bits) => Operand::Const(f64::from_bits(bits)),
        };
        for i in (0..count).filter(|&i| live[i]) {
            let none = Val::Const(0);
            let [a, b, c, e] = match shapes[i] {
                Shape::Def(Def::Arith(_, a, b) | Def::Binary(_, a, b)) => [a, b, none, none],
                Shape::Def(Def::Unary(_, a) | Def::Pair(_, a)) => [a, none, none, none],
                Shape::MulAdd(a, b, c) => [a, b, c, none],
                Shape::Dot(a, b, c, e) => [a, b, c, e],
                Shape::Def(Def::Var(_) | Def::Partner) | Shape::Three(_) | Shape::Fused => {
                    [none; 4]
                }
            }
            .map(|v| operand(&slot_of, v));
            let three = match shapes[i] {
                Shape::Three(terms) => Some(three(terms, |v| slot(operand(&slot_of, v)))),
                _ => None,
            };
            // The slots of operands read for the last time are free for the result (every
            // instruction reads all its operands before it writes).
            for j in shapes[i].operands().into_iter().flatten() {
                let j = j as usize;
                if last_use[j] == Some(i) && slot_of[j] != Slot::MAX {
                    free.push(slot_of[j]);
                    slot_of[j] = Slot::MAX;
                }
            }
            let def = match shapes[i] {
                // Computed by the sum that reads it.
                Shape::Fused => continue,
                Shape::Def(def) => Some(def),
                fused => {
                    let dst = alloc(&mut free);
                    slot_of[i] = dst;
                    instrs.push(match (fused, b, three) {
                        (Shape::MulAdd(..), Operand::Slot(b), _) => {
                            Instr::MulAdd(slot(a), b, slot(c), dst)
                        }
                        (Shape::MulAdd(..), Operand::Const(k), _) => {
                            Instr::MulConstAdd(slot(a), k, slot(c), dst)
                        }
                        (Shape::Dot(..), ..) => Instr::Dot([a, b, c, e].map(slot), dst),
                        (_, _, Some((products, operands))) => Instr::Three(products, operands, dst),
                        _ => unreachable!("every fused shape has its instruction"),
                    });
                    None
                }
            };
            match def {
                None => {}
                // Written by its pair.
                Some(Def::Partner) => {}
                Some(Def::Pair(phi, _)) => {
                    let first = alloc(&mut free);
                    let second = alloc(&mut free);
                    slot_of[i] = first;
                    if live[i + 1] {
                        slot_of[i + 1] = second;
                    } else {
                        free.push(second);
                    }
                    instrs.push(Instr::Pair(phi, slot(a), first, second));
                }
                Some(def) => {
                    let dst = alloc(&mut free);
                    slot_of[i] = dst;
                    instrs.push(Self::instr(def, a, b, dst));
                }
            }
            if checks[i] && !finite_by_use[i] {
                instrs.push(Instr::Check(slot_of[i]));
            }
            // A value nothing reads (only checked, or an unread pair half) frees its slot.
            if last_use[i].is_none() && slot_of[i] != Slot::MAX {
                free.push(slot_of[i]);
                slot_of[i] = Slot::MAX;
            }
        }
        let results = results.iter().map(|&v| operand(&slot_of, v)).collect();
        Self {
            inputs,
            instrs,
            slots: slots as usize,
            results,
            arch: Arch::new(),
        }
    }

    /// The instruction computing `def`, whose operands are `a` and `b`, into `dst`.
    fn instr(def: Def, a: Operand, b: Operand, dst: Slot) -> Instr {
        match def {
            Def::Var(i) => Instr::Load(i, dst),
            Def::Arith(o, ..) => match (a, b) {
                (Operand::Slot(a), Operand::Slot(b)) => Instr::Arith(o, a, b, dst),
                (Operand::Slot(a), Operand::Const(c)) => Instr::ArithConst(o, a, c, dst),
                (Operand::Const(c), Operand::Slot(b)) => Instr::ConstArith(o, c, b, dst),
                (Operand::Const(_), Operand::Const(_)) => {
                    unreachable!("constant arithmetic is folded")
                }
            },
            Def::Unary(phi, _) => Instr::Unary(phi, slot(a), dst),
            Def::Binary(phi, ..) => Instr::Binary(phi, a, b, dst),
            Def::Pair(..) | Def::Partner => unreachable!("pairs are emitted by the caller"),
        }
    }

    /// The number of results.
    pub(crate) fn results(&self) -> usize {
        self.results.len()
    }

    /// The number of instructions, checks included.
    pub(crate) fn instructions(&self) -> usize {
        self.instrs.len()
    }

    /// [`Program::execute`], compiled for the vector instructions of the processor (see
    /// [`Program::arch`]).
    fn run<const L: usize, const W: usize>(
        &self,
        xs: &[f64],
        slots: &mut Vec<[f64; L]>,
        out: &mut [f64],
    ) -> [bool; L] {
        self.arch.dispatch(Group::<L, W> {
            program: self,
            xs,
            slots,
            out,
        })
    }

    /// Runs the program at the `L` points `xs` (n values each, one after the other) and writes
    /// each point's results to its block of `out` (`results()` values per point). Returns,
    /// per lane, whether the point was computed: its inputs, checks and results are finite.
    /// `slots` is scratch space, reused between calls. Each instruction works on `W` lanes at
    /// a time, few enough for registers. Always inlined, so that [`Program::run`] compiles it
    /// for the vector instructions of the machine it runs on.
    #[inline(always)]
    fn execute<const L: usize, const W: usize>(
        &self,
        xs: &[f64],
        slots: &mut Vec<[f64; L]>,
        out: &mut [f64],
    ) -> [bool; L] {
        const { assert!(W > 0 && L.is_multiple_of(W)) };
        let n = self.inputs;
        // Every slot is written before it is read: no need to clear the scratch.
        slots.resize(self.slots, [0.0; L]);
        let slots = slots.as_mut_slice();
        // NaN in a lane once a check fails there (see `poison_where`).
        let mut poison = [0.0; L];
        for instr in &self.instrs {
            match *instr {
                Instr::Load(i, d) => slots[d as usize] = std::array::from_fn(|l| xs[l * n + i]),
                Instr::Arith(o, a, b, d) => match o {
                    Arith::Add => zip::<L, W>(slots, a, b, d, |x, y| x + y),
                    Arith::Sub => zip::<L, W>(slots, a, b, d, |x, y| x - y),
                    Arith::Mul => zip::<L, W>(slots, a, b, d, |x, y| x * y),
                    Arith::Div => zip::<L, W>(slots, a, b, d, |x, y| x / y),
                },
                Instr::ArithConst(o, a, c, d) => match o {
                    Arith::Add => map::<L, W>(slots, a, d, |x| x + c),
                    Arith::Sub => map::<L, W>(slots, a, d, |x| x - c),
                    Arith::Mul => map::<L, W>(slots, a, d, |x| x * c),
                    Arith::Div => map::<L, W>(slots, a, d, |x| x / c),
                },
                Instr::ConstArith(o, c, b, d) => match o {
                    Arith::Add => map::<L, W>(slots, b, d, |y| c + y),
                    Arith::Sub => map::<L, W>(slots, b, d, |y| c - y),
                    Arith::Mul => map::<L, W>(slots, b, d, |y| c * y),
                    Arith::Div => map::<L, W>(slots, b, d, |y| c / y),
                },
                Instr::MulAdd(a, b, c, d) => zip3::<L, W>(slots, [a, b, c], d, |x, y, z| x * y + z),
                Instr::MulConstAdd(a, k, c, d) => zip::<L, W>(slots, a, c, d, |x, z| x * k + z),
                Instr::Dot(operands, d) => zip4::<L, W>(slots, operands, d),
                Instr::Three(products, operands, d) => match products {
                    [false, false, false] => sum3::<L, W, false, false, false>(slots, operands, d),
                    [false, false, true] => sum3::<L, W, false, false, true>(slots, operands, d),
                    [true, false, false] => sum3::<L, W, true, false, false>(slots, operands, d),
                    [true, false, true] => sum3::<L, W, true, false, true>(slots, operands, d),
                    [true, true, false] => sum3::<L, W, true, true, false>(slots, operands, d),
                    [true, true, true] => sum3::<L, W, true, true, true>(slots, operands, d),
                    [false, true, _] => unreachable!("a fused pair's product comes first"),
                },
                Instr::Unary(phi, a, d) => map::<L, W>(slots, a, d, phi.eval),
                Instr::Binary(phi, a, b, d) => {
                    let get = |v: Operand, l: usize| match v {
                        Operand::Slot(s) => slots[s as usize][l],
                        Operand::Const(c) => c,
                    };
                    let v: [f64; L] = std::array::from_fn(|l| (phi.eval)(get(a, l), get(b, l)));
                    slots[d as usize] = v;
                }
                Instr::Pair(phi, a, d, e) => {
                    let pairs = slots[a as usize].map(phi.eval);
                    slots[d as usize] = pairs.map(|p| p.0);
                    slots[e as usize] = pairs.map(|p| p.1);
                }
                Instr::Check(s) => poison_unless_finite(&mut poison, &slots[s as usize]),
            }
        }
        for result in &self.results {
            match *result {
                Operand::Slot(s) => poison_unless_finite(&mut poison, &slots[s as usize]),
                Operand::Const(c) => poison_unless_finite(&mut poison, &[c; L]),
            }
        }
        // W points at a time, result by result: a result's W values go to their places in the
        // W points' blocks, which stay in the L1 cache, with no test per value. Lane by lane
        // with a test per value, this took a third of the robot's L_f^0..8 h per point.
        let width = self.results.len();
        if width > 0 {
            for (w, block) in out.chunks_exact_mut(W * width).take(L / W).enumerate() {
                for (r, result) in self.results.iter().enumerate() {
                    let lanes: [f64; W] = match *result {
                        Operand::Slot(s) => part(&slots[s as usize], w * W),
                        Operand::Const(c) => [c; W],
                    };
                    for (point, v) in block.chunks_exact_mut(width).zip(lanes) {
                        point[r] = v;
                    }
                }
            }
        }
        poison.map(|p| p == 0.0)
    }
}

/// One run of a program on `L` points ([`Program::execute`]), as the operation that
/// [`Arch::dispatch`] compiles once per instruction set and calls in the one the processor has.
struct Group<'a, const L: usize, const W: usize> {
    program: &'a Program,
    xs: &'a [f64],
    slots: &'a mut Vec<[f64; L]>,
    out: &'a mut [f64],
}

impl<const L: usize, const W: usize> WithSimd for Group<'_, L, W> {
    type Output = [bool; L];

    #[inline(always)]
    fn with_simd<S: Simd>(self, _: S) -> [bool; L] {
        self.program.execute::<L, W>(self.xs, self.slots, self.out)
    }
}

/// Makes `poison` NaN in the lanes where `v` is not finite, and leaves it alone elsewhere:
/// v·0 is ±0 for a finite v and NaN for ±∞ and NaN. A lane's poison is thus 0 while every
/// check holds there, and NaN ever after — a test without branches, over all lanes at once.
#[inline(always)]
fn poison_unless_finite<const L: usize>(poison: &mut [f64; L], v: &[f64; L]) {
    for (p, v) in poison.iter_mut().zip(v) {
        *p += v * 0.0;
    }
}

/// `W` lanes of slot `s` from lane `c` on.
#[inline(always)]
fn part<const L: usize, const W: usize>(s: &[f64; L], c: usize) -> [f64; W] {
    std::array::from_fn(|l| s[c + l])
}

/// dst = φ(a) lane by lane, `W` lanes at a time (each read before it is written, so `dst`
/// may be `a`).
#[inline(always)]
fn map<const L: usize, const W: usize>(
    slots: &mut [[f64; L]],
    a: Slot,
    dst: Slot,
    phi: impl Fn(f64) -> f64,
) {
    for c in (0..L).step_by(W) {
        let x: [f64; W] = part(&slots[a as usize], c);
        slots[dst as usize][c..c + W].copy_from_slice(&x.map(&phi));
    }
}

/// dst = φ(a, b) lane by lane, `W` lanes at a time (`dst` may be `a` or `b`).
#[inline(always)]
fn zip<const L: usize, const W: usize>(
    slots: &mut [[f64; L]],
    a: Slot,
    b: Slot,
    dst: Slot,
    phi: impl Fn(f64, f64) -> f64,
) {
    for c in (0..L).step_by(W) {
        let x: [f64; W] = part(&slots[a as usize], c);
        let y: [f64; W] = part(&slots[b as usize], c);
        let v: [f64; W] = std::array::from_fn(|l| phi(x[l], y[l]));
        slots[dst as usize][c..c + W].copy_from_slice(&v);
    }
}

/// dst = φ(a, b, c) lane by lane, `W` lanes at a time (`dst` may be any of them).
#[inline(always)]
fn zip3<const L: usize, const W: usize>(
    slots: &mut [[f64; L]],
    [a, b, c]: [Slot; 3],
    dst: Slot,
    phi: impl Fn(f64, f64, f64) -> f64,
) {
    for at in (0..L).step_by(W) {
        let x: [f64; W] = part(&slots[a as usize], at);
        let y: [f64; W] = part(&slots[b as usize], at);
        let z: [f64; W] = part(&slots[c as usize], at);
        let v: [f64; W] = std::array::from_fn(|l| phi(x[l], y[l], z[l]));
        slots[dst as usize][at..at + W].copy_from_slice(&v);
    }
}

/// dst = a·b + c·e lane by lane, `W` lanes at a time (`dst` may be any of them).
#[inline(always)]
fn zip4<const L: usize, const W: usize>(
    slots: &mut [[f64; L]],
    [a, b, c, e]: [Slot; 4],
    dst: Slot,
) {
    for at in (0..L).step_by(W) {
        let x: [f64; W] = part(&slots[a as usize], at);
        let y: [f64; W] = part(&slots[b as usize], at);
        let z: [f64; W] = part(&slots[c as usize], at);
        let w: [f64; W] = part(&slots[e as usize], at);
        let v: [f64; W] = std::array::from_fn(|l| x[l] * y[l] + z[l] * w[l]);
        slots[dst as usize][at..at + W].copy_from_slice(&v);
    }
}

/// dst = t₀ + t₁ + t₂ lane by lane, summed from the left, `W` lanes at a time: term k is the
/// product of slots 2k and 2k + 1 of `operands` where `Pk`, else slot 2k (`dst` may be any
/// of them).
#[inline(always)]
fn sum3<const L: usize, const W: usize, const P0: bool, const P1: bool, const P2: bool>(
    slots: &mut [[f64; L]],
    operands: [Slot; 6],
    dst: Slot,
) {
    let [a0, b0, a1, b1, a2, b2] = operands.map(|s| s as usize);
    for at in (0..L).step_by(W) {
        let (x0, x1, x2): ([f64; W], [f64; W], [f64; W]) = (
            part(&slots[a0], at),
            part(&slots[a1], at),
            part(&slots[a2], at),
        );
        let y0: [f64; W] = if P0 { part(&slots[b0], at) } else { [0.0; W] };
        let y1: [f64; W] = if P1 { part(&slots[b1], at) } else { [0.0; W] };
        let y2: [f64; W] = if P2 { part(&slots[b2], at) } else { [0.0; W] };
        let v: [f64; W] = std::array::from_fn(|l| {
            let t0 = if P0 { x0[l] * y0[l] } else { x0[l] };
            let t1 = if P1 { x1[l] * y1[l] } else { x1[l] };
            let t2 = if P2 { x2[l] * y2[l] } else { x2[l] };
            t0 + t1 + t2
        });
        slots[dst as usize][at..at + W].copy_from_slice(&v);
    }
}

/// The instruction form of the terms of a [`Shape::Three`], slots by `slot`: which terms are
/// products, and the slots of term k at 2k (and 2k + 1 for a product).
fn three(terms: [Term; 3], slot: impl Fn(Val) -> Slot) -> ([bool; 3], [Slot; 6]) {
    let mut operands = [0; 6];
    let products = std::array::from_fn(|k| match terms[k] {
        Term::Value(v) => {
            operands[2 * k] = slot(v);
            false
        }
        Term::Product(a, b) => {
            operands[2 * k] = slot(a);
            operands[2 * k + 1] = slot(b);
            true
        }
    });
    (products, operands)
}

/// The slot of an operand that folding guarantees is not a constant (the argument of a
/// function: a function of a constant is folded; the factors of a fused product but the
/// second of a [`Instr::MulConstAdd`], and the other term of its sum).
fn slot(v: Operand) -> Slot {
    match v {
        Operand::Slot(s) => s,
        Operand::Const(_) => unreachable!("a function of a constant is folded"),
    }
}

/// Points a program runs on at once. An instruction's dispatch is paid once per group: against
/// 32 lanes, 64 halved the mispredicted jumps of a binary running the robot's L_f^1..8 h
/// (106 instructions) and cut its machine instructions by 8 % (callgrind).
const LANES: usize = 64;

/// Points a [long](LONG_PROGRAM) program runs on at once. An instruction costs about 4 ns plus
/// 0.5 ns per lane, so more lanes amortize more of its dispatch: against 32 lanes, 128 ran
/// the robot's dynamics 1.3–1.5 times as fast (L_f^0..4 h, 1 071 instructions, and L_f^0..8 h,
/// 27 586), and 256 were no faster. Programs of some hundred instructions ran 5–10 % slower on
/// 128 lanes than on 32 in the bench.
const WIDE_LANES: usize = 128;

/// The fewest instructions of a program that runs on [`WIDE_LANES`].
const LONG_PROGRAM: usize = 512;

/// Lanes an instruction computes at a time: 8 `f64` fill four SSE registers.
const REGISTER_LANES: usize = 8;

/// The slots of the programs run on a thread, kept between batches: [`WIDE_LANES`] and
/// [`LANES`] lanes for the groups of a batch, [`REGISTER_LANES`] for a short group after them,
/// and one for a last point alone (and for a batch of one point, which then allocates
/// nothing).
#[derive(Default)]
struct Slots {
    wide: Vec<[f64; WIDE_LANES]>,
    groups: Vec<[f64; LANES]>,
    short: Vec<[f64; REGISTER_LANES]>,
    one: Vec<[f64; 1]>,
    /// The points of a padded group, and its results.
    padded: (Vec<f64>, Vec<f64>),
}

thread_local! {
    static SLOTS: RefCell<Slots> = RefCell::new(Slots::default());
}

/// Runs `program` at every point of `points` (n values per point, one after the other) into
/// `out` (`results()` values per point), [`LANES`] points at a time. A point the program
/// reports as not computed goes to `single`, the ordinary computation at one point, whose
/// error is returned.
pub(crate) fn run_batch<E>(
    program: &Program,
    n: usize,
    points: &[f64],
    out: &mut [f64],
    single: impl FnMut(&[f64], &mut [f64]) -> Result<(), E>,
) -> Result<(), E> {
    if n == 0 || points.is_empty() {
        // No states: no point (the caller has checked the batch).
        return Ok(());
    }
    // Borrowed in place: moving the slots out and back (two copies of `Slots`) was a sixth of
    // a one-point call. A fallback to `single` that runs a batch of its own finds them
    // borrowed, and runs on fresh slots.
    SLOTS.with(|slots| match slots.try_borrow_mut() {
        Ok(mut slots) => run_groups(program, n, points, out, &mut slots, single),
        Err(_) => run_groups(program, n, points, out, &mut Slots::default(), single),
    })
}

/// [`run_batch`] with the thread's `slots`.
fn run_groups<E>(
    program: &Program,
    n: usize,
    points: &[f64],
    out: &mut [f64],
    slots: &mut Slots,
    mut single: impl FnMut(&[f64], &mut [f64]) -> Result<(), E>,
) -> Result<(), E> {
    let width = program.results();
    // Indices rather than chunks of `out`: a table may have no entries (width 0), and its
    // points are still checked.
    let count = points.len() / n;
    let mut p = 0;
    if program.instrs.len() >= LONG_PROGRAM {
        p = run_whole::<WIDE_LANES, _>(program, n, points, out, &mut slots.wide, &mut single)?;
    }
    let (xs, o) = (&points[p * n..], &mut out[p * width..]);
    p += run_whole::<LANES, _>(program, n, xs, o, &mut slots.groups, &mut single)?;
    // The points after the last group run as one padded group of REGISTER_LANES or LANES,
    // since one costs about as much as a few points alone (the robot's L_f^0..8 h: 0.5 µs at
    // one point, 1 µs for 8, 2 µs for 32 on 32 lanes). Only a last point alone runs alone.
    let (xs, o) = (&points[p * n..], &mut out[p * width..]);
    let single = &mut single;
    match count - p {
        0 => Ok(()),
        1 => {
            // One lane has nothing to vectorize: no dispatch.
            let computed = program.execute::<1, 1>(xs, &mut slots.one, o);
            recompute(&computed, n, width, xs, o, single)
        }
        short if short <= REGISTER_LANES => {
            let lanes = &mut slots.short;
            run_padded::<REGISTER_LANES, _>(program, n, xs, o, lanes, &mut slots.padded, single)
        }
        _ => {
            let lanes = &mut slots.groups;
            run_padded::<LANES, _>(program, n, xs, o, lanes, &mut slots.padded, single)
        }
    }
}

/// Runs `program` in groups of `L` lanes at the whole groups of `L` points at the start of
/// `points`, with `lanes` as its slots. Returns how many points that was.
fn run_whole<const L: usize, E>(
    program: &Program,
    n: usize,
    points: &[f64],
    out: &mut [f64],
    lanes: &mut Vec<[f64; L]>,
    single: &mut impl FnMut(&[f64], &mut [f64]) -> Result<(), E>,
) -> Result<usize, E> {
    let width = program.results();
    let groups = points.len() / n / L;
    for g in 0..groups {
        let xs = &points[g * n * L..(g + 1) * n * L];
        let o = &mut out[g * width * L..(g + 1) * width * L];
        let computed = program.run::<L, REGISTER_LANES>(xs, lanes, o);
        recompute(&computed, n, width, xs, o, single)?;
    }
    Ok(groups * L)
}

/// Runs `program` at the fewer than `L` points `xs` as one group of `L` lanes, the last point
/// repeated in the lanes after them (whose results are dropped), with `padded` as the
/// buffers of the group's points and results.
fn run_padded<const L: usize, E>(
    program: &Program,
    n: usize,
    xs: &[f64],
    out: &mut [f64],
    lanes: &mut Vec<[f64; L]>,
    padded: &mut (Vec<f64>, Vec<f64>),
    single: &mut impl FnMut(&[f64], &mut [f64]) -> Result<(), E>,
) -> Result<(), E> {
    let (width, count) = (program.results(), xs.len() / n);
    let (points, results) = padded;
    points.clear();
    points.extend_from_slice(xs);
    for _ in count..L {
        points.extend_from_within((count - 1) * n..count * n);
    }
    results.resize(L * width, 0.0);
    let computed = program.run::<L, REGISTER_LANES>(points, lanes, results);
    out.copy_from_slice(&results[..count * width]);
    recompute(&computed[..count], n, width, xs, out, single)
}

/// Recomputes with `single` the points of `xs` the program did not compute (`computed` per
/// point), into their blocks of `out`.
fn recompute<E>(
    computed: &[bool],
    n: usize,
    width: usize,
    xs: &[f64],
    out: &mut [f64],
    single: &mut impl FnMut(&[f64], &mut [f64]) -> Result<(), E>,
) -> Result<(), E> {
    for (l, _) in computed.iter().enumerate().filter(|(_, ok)| !**ok) {
        single(
            &xs[l * n..(l + 1) * n],
            &mut out[l * width..(l + 1) * width],
        )?;
    }
    Ok(())
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use lieflow_graph::record::{Var, record};
    use num_dual::DualNum;

    /// `body` — which returns its results and the values that must be finite — recorded at
    /// `x` into a graph and compiled.
    pub(crate) fn compile_at(
        x: &[f64],
        body: impl FnOnce(&[Var], &mut Vec<Var>, &mut Vec<Var>),
    ) -> Program {
        let recording = record(x, &[], |x, _| {
            let (mut results, mut checked) = (Vec::new(), Vec::new());
            body(x, &mut results, &mut checked);
            let count = results.len();
            results.extend(checked);
            results.push(Var::from(count as f64));
            results
        })
        .unwrap_or_else(|e| panic!("{e}"));
        assert!(!recording.reads_values && recording.graph.guards().is_empty());
        let (count, outputs) = recording
            .outputs
            .split_last()
            .unwrap_or_else(|| panic!("count"));
        let count = lieflow_graph::eval(&recording.graph, x, &[]).unwrap_or_else(|e| panic!("{e}"))
            [count.index()] as usize;
        let program = lieflow_graph::Program::new(&recording.graph, outputs)
            .unwrap_or_else(|e| panic!("{e}"));
        Program::compile_graph(&program, &[], count)
            .unwrap_or_else(|| panic!("a graph without a solve compiles"))
    }

    /// The points of `xs` (two states each) at which `program` falls back to the single-point
    /// computation, and what it wrote elsewhere.
    fn fallbacks(program: &Program, xs: &[f64]) -> (Vec<usize>, Vec<f64>) {
        let mut out = vec![0.0; xs.len() / 2 * program.results()];
        let mut fell_back = Vec::new();
        let result: Result<(), ()> = run_batch(program, 2, xs, &mut out, |x, _| {
            fell_back.push(xs.chunks(2).position(|p| p == x).unwrap_or(usize::MAX));
            Ok(())
        });
        assert_eq!(result, Ok(()));
        (fell_back, out)
    }

    /// A computation of some thousand operations on two states, generic over the scalar:
    /// sums, products, quotients and sines of x₀ and x₁, one result per 100 steps.
    fn long<S: crate::Scalar>(x: &[S], results: &mut Vec<S>) {
        let mut v = x[0];
        for i in 0..600 {
            let c = 1.0 + f64::from(i) * 1e-3;
            v = (v * c + x[1]).sin() / (x[0] * x[0] + c);
            if i % 100 == 99 {
                results.push(v);
            }
        }
    }

    /// A long program runs on wide groups, then groups of 64, a padded group and a last point
    /// alone, each point equal to the computation on `f64` there; a point where x₀ is not
    /// finite, in a wide group or after it, is left to the single-point computation.
    #[test]
    fn a_long_program_runs_on_wide_groups_with_the_f64_values() {
        let xs: Vec<f64> = (0..2 * 300).map(|i| (f64::from(i) * 0.37).sin()).collect();
        let program = compile_at(&xs[..2], |x, results, _| long(x, results));
        assert!(
            program.instrs.len() >= LONG_PROGRAM,
            "{}",
            program.instrs.len()
        );
        let f64_values: Vec<f64> = xs
            .chunks(2)
            .flat_map(|x| {
                let mut results = Vec::new();
                long(x, &mut results);
                results
            })
            .collect();
        // 128 + 64 + 0, 1, 8 or 9 points, and 2·128 + 44.
        for count in [192, 193, 200, 201, 300] {
            let (fell_back, out) = fallbacks(&program, &xs[..2 * count]);
            assert_eq!(fell_back, [], "{count} points");
            assert_eq!(out, f64_values[..6 * count], "{count} points");
        }
        let mut bad = xs.clone();
        for at in [5, 140, 299] {
            bad[2 * at] = f64::INFINITY;
        }
        let (fell_back, out) = fallbacks(&program, &bad);
        assert_eq!(fell_back, [5, 140, 299]);
        for (p, (o, v)) in out.chunks(6).zip(f64_values.chunks(6)).enumerate() {
            if ![5, 140, 299].contains(&p) {
                assert_eq!(o, v, "point {p}");
            }
        }
    }

    /// The instruction set the processor has (AVX2 here) runs a program to the same bits as
    /// the plain code, checks included: the dispatch decides how fast a program runs, not what
    /// it gives. The program has every kind of instruction, and some points fail a check.
    #[test]
    fn every_instruction_set_gives_the_same_bits() {
        let mut xs: Vec<f64> = (0..2 * LANES)
            .map(|i| (i as f64 * 0.61).cos() * 3.0)
            .collect();
        xs[2 * 7] = f64::NAN;
        xs[2 * 20 + 1] = f64::INFINITY;
        xs[2 * 33] = 0.0;
        let program = compile_at(&xs[..2], |x, results, checked| {
            let (s, c) = (x[0] * 0.5 - x[1]).sin_cos();
            results.push(s * x[1] + (Var::from(2.0) - c) / x[0]);
            results.push((x[0] * x[0] + 1.0).powf(2.5) + x[1].exp() * 3.0);
            results.push((x[0] / 3.0).sin() - 1.5);
            results.push(x[1] * x[1] + s * c);
            results.push(x[0] * x[1] + x[0] + s * x[0]);
            checked.push(x[1].recip());
        });
        let kinds: std::collections::HashSet<_> =
            program.instrs.iter().map(std::mem::discriminant).collect();
        // Fused sums (s·x₁ + …, eˣ¹·3 + …, x₁·x₁ + s·c, x₀x₁ + x₀ + s·x₀) among them.
        assert_eq!(kinds.len(), 12, "{:?}", program.instrs);
        let run = |simd: &dyn Fn(Group<'_, LANES, REGISTER_LANES>) -> [bool; LANES]| {
            let (mut slots, mut out) = (Vec::new(), vec![0.0; LANES * program.results()]);
            let group = Group {
                program: &program,
                xs: &xs,
                slots: &mut slots,
                out: &mut out,
            };
            let computed = simd(group);
            (
                out.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                computed,
            )
        };
        let plain = run(&|group| pulp::Scalar.vectorize(group));
        let failed: Vec<usize> = (0..LANES).filter(|&l| !plain.1[l]).collect();
        assert_eq!(failed, [7, 20, 33]);
        let arch = program.arch;
        assert_eq!(run(&|group| arch.dispatch(group)), plain, "{arch:?}");
    }

    /// A checked value whose only use is as a divisor keeps its check (a/∞ = 0 is finite),
    /// and one used as a factor may leave it to the result's (a·∞ is not finite).
    #[test]
    fn a_divisor_keeps_its_check_and_a_factor_leaves_it_to_the_result() {
        // e^1000 = ∞ at the second point; x₁/∞ = 0 and x₁·∞ = ∞.
        let xs = [0.5, 2.0, 1000.0, 2.0];
        for divide in [true, false] {
            let program = compile_at(&xs[..2], |x, results, checked| {
                let e = x[0].exp();
                results.push(if divide { x[1] / e } else { x[1] * e });
                checked.push(e);
            });
            let checks = program
                .instrs
                .iter()
                .filter(|i| matches!(i, Instr::Check(..)))
                .count();
            // The result implies x₁ (and for the product e); x₀ keeps its check, because
            // e^x₀ is finite also for x₀ = −∞.
            assert_eq!(checks, if divide { 2 } else { 1 }, "divide = {divide}");
            let (fell_back, out) = fallbacks(&program, &xs);
            assert_eq!(fell_back, [1], "divide = {divide}");
            let first = if divide {
                2.0 / 0.5f64.exp()
            } else {
                2.0 * 0.5f64.exp()
            };
            assert_eq!(out[0], first);
        }
    }
}
