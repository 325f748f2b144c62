//! A recording scalar: model code run once on [`Trace`] values writes its operations to a tape
//! of elementary Taylor operations, which [`crate::sweep`] then propagates coefficient by
//! coefficient.
//!
//! A `Trace` carries the primal value v (an `f64`) and the index of the tape node that
//! computed it; constants have no node. Every operation appends one node whose rule gives its
//! Taylor coefficients v_k, k ≥ 1, from the coefficients of its operands; the primal value
//! v_0 is the one computed while recording (with the `f64` functions, so it is bit for bit the
//! value every other path computes). Comparisons, `abs` and `signum` look at the primal value,
//! as on jets and duals, so the tape is the branch the model takes at the recorded point.
//!
//! Every node also keeps its [`Primal`] rule, the `f64` function of earlier values that gave
//! its primal value, so that a recording can be replayed at another point
//! ([`Tape::replay_into`]) instead of running the model again: the replayed values are those a
//! recording there would have, bit for bit, because the recording computes them by the same
//! rules. A replay is only sound when the operations do not depend on the point, so a
//! recording in which the model looked at a value — a comparison, `abs`, `re()`, … — is marked
//! [`Tape::value_read`] and is never replayed.
//!
//! Functions without a rule here (the spherical Bessel functions) mark the tape unusable; the
//! caller then falls back to the Picard path. The tape lives in a thread-local recorder that
//! one recording at a time owns (see [`record`]).

use num_dual::{DualNum, DualStruct, Mappable};
use num_traits::{FromPrimitive, Inv, Num, One, Signed, Zero};
use std::cell::{Cell, RefCell};
use std::cmp::Ordering;
use std::collections::hash_map::Entry;
use std::f64::consts::LN_2;
use std::fmt;
use std::hash::BuildHasherDefault;
use std::iter::{Product, Sum};
use std::ops::{
    Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Rem, RemAssign, Sub, SubAssign,
};

use crate::f64_fn::{self, Binary, Pair, Unary};
use crate::taylor::TAYLOR_MAX_ORDER;
use crate::word_hash::WordMap;

/// The node index of a constant (no node).
const CONST: u32 = u32::MAX;

/// One tape operation: the rule for the Taylor coefficients v_k, k ≥ 1, of its node from
/// those of earlier nodes (operands are node indices). Coefficient 0 is the recorded value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Op {
    /// The state xᵢ: its coefficients come from the flow, x_{k} = f_{k−1}/k.
    Var(usize),
    /// v_k = a_k (a ± constant, or a with a corrected primal value).
    Copy(u32),
    /// v_k = c·a_k.
    Scale(u32, f64),
    /// v_k = a_k / c.
    Quot(u32, f64),
    /// v_k = a_k + b_k.
    Add(u32, u32),
    /// v_k = a_k − b_k.
    Sub(u32, u32),
    /// v_k = Σ_{j=0}^{k} a_j b_{k−j}.
    Mul(u32, u32),
    /// v_k = (a_k − Σ_{j=1}^{k} b_j v_{k−j}) / b_0.
    Div(u32, u32),
    /// v_k = −(Σ_{j=1}^{k} b_j v_{k−j}) / b_0.
    Recip(u32),
    /// v_k = (u_k − Σ_{j=1}^{k−1} v_j v_{k−j}) / (2 v_0).
    Sqrt(u32),
    /// v = u^a: v_k = (1/(k u_0)) Σ_{j=0}^{k−1} (a(k−j) − j) u_{k−j} v_j.
    PowF(u32, f64),
    /// v = ln u: v_k = (u_k − (1/k) Σ_{j=1}^{k−1} j v_j u_{k−j}) / u_0.
    Ln(u32),
    /// v' = s·u'·q: v_k = (s/k) Σ_{j=1}^{k} j u_j q_{k−j}. The node q may come later on the
    /// tape (q = v itself for exp, q = the partner for sin/cos): only q_0..q_{k−1} are read.
    Integral {
        /// The argument u.
        u: u32,
        /// The derivative factor q = f'(u)/s.
        q: u32,
        /// The constant factor s.
        s: f64,
    },
}

/// How a node's primal value v_0 follows from the point and earlier values: the `f64`
/// function the recording evaluated, kept so that the recording can be replayed elsewhere.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Primal {
    /// v_0 = xᵢ.
    Var(usize),
    /// v_0 = a_0 ∘ b_0 for one of the four arithmetic operations.
    Arith(Arith, Traced, Traced),
    /// v_0 = φ(a_0).
    Unary(&'static Unary, Traced),
    /// v_0 = φ(a_0, b_0).
    Binary(&'static Binary, Traced, Traced),
    /// v_0 = φ(a_0).0, where the next node is [`Primal::Partner`] (sin and cos from one call).
    Pair(&'static Pair, Traced),
    /// v_0 = φ(a_0).1 of the [`Primal::Pair`] node just before.
    Partner,
}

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
    /// a ∘ b, on any operands with arithmetic (two `f64`, two scalars, or a scalar and a
    /// number).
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

/// A primal value and the rule that computed it.
#[derive(Debug, Clone, Copy)]
struct Valued {
    rule: Primal,
    val: f64,
}

/// The operations of one recording and their primal values, node by node.
#[derive(Debug, Default)]
pub(crate) struct Tape {
    /// The rule of each node and its primal value (coefficient 0).
    pub(crate) nodes: Vec<(Op, f64)>,
    /// The rule of each node's primal value, if the recording keeps them.
    primal: Vec<Primal>,
    /// Whether the recording keeps the rules (only a recording to be replayed or compiled
    /// needs them).
    keeps_rules: bool,
    /// Whether products with an exact zero are folded ([`Purpose::Compile`]).
    folds_zeros: bool,
    /// Per node, what the folded products with it as an operand need of it (indexed by
    /// node, and only as long as the last such node).
    zero_factors: Vec<Option<ZeroFactor>>,
    /// The node of every distinct operation so far, in a [`Purpose::Compile`] recording,
    /// which records a repeated operation only once (see [`keep_rule`]).
    distinct: WordMap<RuleKey, u32>,
    /// The partner of the last pair, if that pair was merged with an earlier one.
    merged_partner: Option<u32>,
    /// Whether an operation without a rule was recorded.
    pub(crate) unsupported: bool,
    /// Whether the model looked at a value (a comparison, `abs`, `re()`, …): its operations
    /// may then differ at another point, and the tape is not replayed.
    pub(crate) value_read: bool,
}

impl Tape {
    /// Whether [`Tape::replay_into`] gives, at any point, the recording there: every node has
    /// a rule, the rules were kept, and the operations did not depend on the values.
    pub(crate) fn replayable(&self) -> bool {
        self.keeps_rules && !self.unsupported && !self.value_read
    }

    /// The primal rule of every node (empty unless the recording kept them).
    pub(crate) fn primal(&self) -> &[Primal] {
        &self.primal
    }

    /// The operands of the products with an exact zero that a [`Purpose::Compile`] recording
    /// folded, and what each fold needs of its operand.
    pub(crate) fn zero_factors(&self) -> impl Iterator<Item = (u32, ZeroFactor)> {
        (0..)
            .zip(&self.zero_factors)
            .filter_map(|(node, z)| Some((node, (*z)?)))
    }

    /// Writes into `nodes` this recording's nodes replayed at `x` (of the recorded dimension):
    /// the same operations, with the primal values the rules give at `x`. For a
    /// [`replayable`](Tape::replayable) tape recorded for [`Purpose::Replay`] those are the
    /// nodes of the recording at `x`, bit for bit.
    pub(crate) fn replay_into(&self, x: &[f64], nodes: &mut Vec<(Op, f64)>) {
        nodes.clear();
        // The second value of the last `Pair`, for its `Partner`.
        let mut partner = f64::NAN;
        for (&(op, _), &rule) in self.nodes.iter().zip(&self.primal) {
            let value = |t: Traced| match t {
                Traced::Node(i) => nodes[i as usize].1,
                Traced::Const(c) => c,
            };
            let v = match rule {
                Primal::Var(i) => x[i],
                Primal::Arith(o, a, b) => o.apply(value(a), value(b)),
                Primal::Unary(phi, a) => (phi.eval)(value(a)),
                Primal::Binary(phi, a, b) => (phi.eval)(value(a), value(b)),
                Primal::Pair(phi, a) => {
                    let (first, second) = (phi.eval)(value(a));
                    partner = second;
                    first
                }
                Primal::Partner => partner,
            };
            nodes.push((op, v));
        }
    }

    /// This recording's primal values recomputed from the traces `x`, by its primal rules, on
    /// the tape being recorded: for a [`replayable`](Tape::replayable) tape, the traces of its
    /// nodes' values (coefficient 0 of each node), each computed by the `f64` operation that
    /// computed it. The nodes' own Taylor rules are not recorded with them (a
    /// [`Purpose::Compile`] recording, which reads only the primal rules).
    pub(crate) fn replay_on(&self, x: &[Trace]) -> Vec<Trace> {
        let mut values: Vec<Trace> = Vec::with_capacity(self.primal.len());
        let mut partner = Trace::constant(f64::NAN);
        for &rule in &self.primal {
            let value = |t: Traced| match t {
                Traced::Node(i) => values[i as usize],
                Traced::Const(c) => Trace::constant(c),
            };
            let v = match rule {
                Primal::Var(i) => x[i],
                Primal::Arith(o, a, b) => o.apply(value(a), value(b)),
                Primal::Unary(phi, a) => value(a).applied(phi),
                Primal::Binary(phi, a, b) => value(a).applied2(phi, value(b)),
                Primal::Pair(phi, a) => {
                    let (first, second) = value(a).pair_values(phi);
                    partner = second;
                    first
                }
                Primal::Partner => partner,
            };
            values.push(v);
        }
        values
    }
}

thread_local! {
    /// The tape being recorded on this thread.
    static TAPE: RefCell<Tape> = const {
        RefCell::new(Tape {
            nodes: Vec::new(),
            primal: Vec::new(),
            keeps_rules: false,
            folds_zeros: false,
            zero_factors: Vec::new(),
            distinct: WordMap::with_hasher(BuildHasherDefault::new()),
            merged_partner: None,
            unsupported: false,
            value_read: false,
        })
    };
    /// Whether a recording is in progress on this thread.
    static RECORDING: Cell<bool> = const { Cell::new(false) };
}

/// Resets [`RECORDING`] when a recording ends, also if the model panics.
struct RecordingGuard;

impl Drop for RecordingGuard {
    fn drop(&mut self) {
        RECORDING.with(|r| r.set(false));
    }
}

/// What a recording is for, which decides what it keeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Purpose {
    /// Sweeping this point's Taylor coefficients: the tape's [`Op`]s only.
    Sweep,
    /// Replaying at other points ([`Tape::replay_into`]): the primal rules too, exactly.
    Replay,
    /// Compiling ([`crate::compiled`]): the primal rules, with every product with an exact
    /// zero (0·a, a·0, 0/a) recorded as the constant 0 and its operand a in
    /// [`Tape::zero_factors`], and a ± 0 as a (exact up to the sign of a zero). The product
    /// fold is exact only for a finite a (a finite nonzero divisor), which the compiled
    /// program checks. A repeated operation (the same rule on the same operands) is recorded
    /// once. The nested duals of a high order consist mostly of such operations (on the
    /// dual parts of constants, and the same model evaluated again at each level): folding
    /// and merging them as they are recorded keeps them, and all that follows from them, off
    /// the tape. The tape's [`Op`]s are then not a sweepable recording.
    Compile,
}

/// What the products with an exact zero that a [`Purpose::Compile`] recording folded need of
/// their operand a.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum ZeroFactor {
    /// a is finite (0·a and a·0 are then ±0).
    Factor,
    /// a is finite and nonzero (0/a is then ±0).
    Divisor,
}

/// Records `body` on fresh traces of the states `x` (nodes 0..n are the states, [`Op::Var`])
/// into `tape`, whose buffers are reused (`states` is a buffer for the traces of x), keeping
/// what `purpose` needs. Returns `false` if a recording is already in progress on this thread
/// — a model that calls the engine on `f64` inside its own `eval` — (then `body` is not run)
/// or if the body used an operation without a rule.
pub(crate) fn record(
    tape: &mut Tape,
    states: &mut Vec<Trace>,
    x: &[f64],
    purpose: Purpose,
    body: impl FnOnce(&[Trace]),
) -> bool {
    if RECORDING.with(|r| r.replace(true)) {
        return false;
    }
    let _guard = RecordingGuard;
    tape.nodes.clear();
    tape.primal.clear();
    tape.zero_factors.clear();
    tape.distinct.clear();
    tape.merged_partner = None;
    tape.keeps_rules = purpose != Purpose::Sweep;
    tape.folds_zeros = purpose == Purpose::Compile;
    tape.unsupported = false;
    tape.value_read = false;
    TAPE.with(|t| std::mem::swap(&mut *t.borrow_mut(), tape));
    states.clear();
    states.extend(x.iter().enumerate().map(|(i, &val)| {
        let rule = Primal::Var(i);
        Trace::push(Op::Var(i), Valued { rule, val })
    }));
    body(states);
    TAPE.with(|t| std::mem::swap(&mut *t.borrow_mut(), tape));
    !tape.unsupported
}

/// Appends the rule of the node just pushed, `node`, to the tape being recorded, out of line
/// (see [`Trace::push_with`]), and returns the node. A [`Purpose::Compile`] recording drops
/// the node instead if an earlier one has the same rule, and returns that one.
#[cold]
#[inline(never)]
fn keep_rule(rule: Primal, node: u32) -> u32 {
    TAPE.with_borrow_mut(|t| {
        if t.folds_zeros
            && let Some(earlier) = t.earlier(rule, node)
        {
            t.nodes.pop();
            return earlier;
        }
        t.primal.push(rule);
        node
    })
}

/// An operand as [`RuleKey`] compares it: a node, or [`CONST`] and a constant's bits.
type KeyOperand = (u32, u64);

/// A primal rule as merging compares them: the operation (functions by address) and the
/// operands (constants by their bits, so that −0 and +0 stay apart).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum RuleKey {
    Arith(u8, KeyOperand, KeyOperand),
    Unary(usize, KeyOperand),
    Binary(usize, KeyOperand, KeyOperand),
    Pair(usize, KeyOperand),
}

impl Tape {
    /// The earlier node computed by `rule`, if there is one; otherwise `node` (just pushed)
    /// becomes the node of `rule`. The partner of a merged pair is the earlier pair's.
    fn earlier(&mut self, rule: Primal, node: u32) -> Option<u32> {
        let operand = |t: Traced| match t {
            Traced::Node(i) => (i, 0),
            Traced::Const(c) => (CONST, c.to_bits()),
        };
        let key = match rule {
            Primal::Var(_) => return None,
            Primal::Partner => return self.merged_partner.take(),
            Primal::Arith(o, a, b) => {
                let (a, b) = (operand(a), operand(b));
                // a + b and a·b are exactly commutative: one order for both.
                let (a, b) = match o {
                    Arith::Add | Arith::Mul if b < a => (b, a),
                    _ => (a, b),
                };
                RuleKey::Arith(o as u8, a, b)
            }
            Primal::Unary(phi, a) => RuleKey::Unary(phi.id(), operand(a)),
            Primal::Binary(phi, a, b) => RuleKey::Binary(phi.id(), operand(a), operand(b)),
            Primal::Pair(phi, a) => RuleKey::Pair(phi.id(), operand(a)),
        };
        match self.distinct.entry(key) {
            Entry::Occupied(e) => {
                let earlier = *e.get();
                if let RuleKey::Pair(..) = key {
                    self.merged_partner = Some(earlier + 1);
                }
                Some(earlier)
            }
            Entry::Vacant(e) => {
                e.insert(node);
                None
            }
        }
    }
}

/// A recorded number: its primal value and the tape node that computed it.
#[derive(Clone, Copy)]
pub(crate) struct Trace {
    /// The primal value.
    pub(crate) val: f64,
    node: u32,
}

/// What the sweep needs of a traced result: a tape node, or a constant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Traced {
    /// Computed by this node.
    Node(u32),
    /// A constant (all coefficients above the first are zero).
    Const(f64),
}

impl Trace {
    /// A constant: no node.
    #[inline]
    const fn constant(val: f64) -> Self {
        Self { val, node: CONST }
    }

    /// Appends `op` with the primal value `v` to the tape.
    #[inline]
    fn push(op: Op, v: Valued) -> Self {
        Self::push_with(|_| op, v)
    }

    /// Appends the operation `make(index of the new node)` with the primal value `v`.
    #[inline]
    fn push_with(make: impl FnOnce(u32) -> Op, v: Valued) -> Self {
        // The rule goes in a second access, only for a recording that keeps the rules: a
        // first access as short as a plain push stays inlined into the model's code.
        let (node, keeps_rules) = TAPE.with_borrow_mut(|t| {
            let node = Self::next_node(t, 0);
            t.nodes.push((make(node), v.val));
            (node, t.keeps_rules)
        });
        let node = if keeps_rules {
            keep_rule(v.rule, node)
        } else {
            node
        };
        Self { val: v.val, node }
    }

    /// φ(a_0) and its rule.
    #[inline]
    fn apply(self, phi: &'static Unary) -> Valued {
        Valued {
            rule: Primal::Unary(phi, self.traced()),
            val: (phi.eval)(self.val),
        }
    }

    /// φ(a) as a value only: its primal rule, with no Taylor rule of its own (see
    /// [`Tape::replay_on`]).
    fn applied(self, phi: &'static Unary) -> Self {
        let v = self.apply(phi);
        if self.is_const() {
            Self::constant(v.val)
        } else {
            Self::push(Op::Copy(self.node), v)
        }
    }

    /// φ(a, b) as a value only (see [`Trace::applied`]).
    fn applied2(self, phi: &'static Binary, b: Self) -> Self {
        let v = self.apply2(phi, b);
        match (self.is_const(), b.is_const()) {
            (true, true) => Self::constant(v.val),
            (false, _) => Self::push(Op::Copy(self.node), v),
            (true, false) => Self::push(Op::Copy(b.node), v),
        }
    }

    /// φ(a) = (p, r) as values only, the two nodes adjacent as [`Trace::pair`] records them
    /// (see [`Trace::applied`]).
    fn pair_values(self, phi: &'static Pair) -> (Self, Self) {
        let (p0, r0) = (phi.eval)(self.val);
        if self.is_const() {
            return (Self::constant(p0), Self::constant(r0));
        }
        let rule = Primal::Pair(phi, self.traced());
        let p = Self::push(Op::Copy(self.node), Valued { rule, val: p0 });
        let rule = Primal::Partner;
        let r = Self::push(Op::Copy(self.node), Valued { rule, val: r0 });
        (p, r)
    }

    /// φ(a_0, b_0) and its rule.
    #[inline]
    fn apply2(self, phi: &'static Binary, b: Self) -> Valued {
        Valued {
            rule: Primal::Binary(phi, self.traced(), b.traced()),
            val: (phi.eval)(self.val, b.val),
        }
    }

    /// a_0 ∘ b_0 and its rule.
    #[inline]
    fn arith(self, o: Arith, b: Self) -> Valued {
        Valued {
            rule: Primal::Arith(o, self.traced(), b.traced()),
            val: o.apply(self.val, b.val),
        }
    }

    /// a_0 ∘ s and its rule.
    #[inline]
    fn arith_f(self, o: Arith, s: f64) -> Valued {
        self.arith(o, Self::constant(s))
    }

    /// a_0 read by the model: the tape is marked [`Tape::value_read`].
    #[inline]
    fn read(self) -> f64 {
        TAPE.with_borrow_mut(|t| t.value_read = true);
        self.val
    }

    /// The index the node `offset` places after the end of the tape will have, or [`CONST`]
    /// (and the tape marked unusable) if it does not fit in a `u32`.
    #[inline]
    fn next_node(t: &mut Tape, offset: usize) -> u32 {
        match u32::try_from(t.nodes.len() + offset) {
            Ok(node) if node != CONST => node,
            _ => {
                t.unsupported = true;
                CONST
            }
        }
    }

    /// Marks the tape unusable and returns the constant `val`.
    fn unsupported(val: f64) -> Self {
        TAPE.with_borrow_mut(|t| t.unsupported = true);
        Self::constant(val)
    }

    /// Whether this value is a constant.
    #[inline]
    fn is_const(self) -> bool {
        self.node == CONST
    }

    /// The node or constant this value is.
    pub(crate) fn traced(self) -> Traced {
        if self.is_const() {
            Traced::Const(self.val)
        } else {
            Traced::Node(self.node)
        }
    }

    /// The same coefficients k ≥ 1 with the primal value `v`.
    #[inline]
    fn with_val(self, v: Valued) -> Self {
        if self.is_const() {
            Self::constant(v.val)
        } else {
            Self::push(Op::Copy(self.node), v)
        }
    }

    /// c·a, primal value `v`.
    #[inline]
    fn scaled(self, c: f64, v: Valued) -> Self {
        if self.is_const() {
            Self::constant(v.val)
        } else {
            Self::push(Op::Scale(self.node, c), v)
        }
    }

    /// v with v' = s·u'·q(u) and the primal value `v`: `q` builds the derivative factor from
    /// u, recorded before v (so it only needs u). Constants give the constant v_0.
    fn through(self, v: Valued, s: f64, q: impl FnOnce(Self) -> Self) -> Self {
        if self.is_const() {
            return Self::constant(v.val);
        }
        let q = q(self);
        if q.is_const() {
            // v' = s q u' with a constant q: v_k = s q u_k.
            return self.scaled(s * q.val, v);
        }
        Self::push(
            Op::Integral {
                u: self.node,
                q: q.node,
                s,
            },
            v,
        )
    }

    /// v = φ(u) with v' = s·u'·v (exp-like: q = v itself).
    fn self_integral(self, phi: &'static Unary, s: f64) -> Self {
        let v = self.apply(phi);
        if self.is_const() {
            return Self::constant(v.val);
        }
        let u = self.node;
        Self::push_with(|q| Op::Integral { u, q, s }, v)
    }

    /// The pair (p, r) = φ(u) with p' = u'·r and r' = sign·u'·p: sin/cos (sign −1) or
    /// sinh/cosh (sign +1). The two nodes are adjacent.
    fn pair(self, phi: &'static Pair, sign: f64) -> (Self, Self) {
        let (p0, r0) = (phi.eval)(self.val);
        if self.is_const() {
            return (Self::constant(p0), Self::constant(r0));
        }
        let u = self.node;
        let r = TAPE.with_borrow_mut(|t| Self::next_node(t, 1));
        let rule = Primal::Pair(phi, self.traced());
        let p = Self::push(Op::Integral { u, q: r, s: 1.0 }, Valued { rule, val: p0 });
        let (rule, val) = (Primal::Partner, r0);
        let r = Self::push(
            Op::Integral {
                u,
                q: p.node,
                s: sign,
            },
            Valued { rule, val },
        );
        (p, r)
    }

    /// v = tan u (sign +1, w = 1 + v²) or tanh u (sign −1, w = 1 − v²), with v' = u'·w; w is
    /// recorded right after v (tan: the node v·v with primal value 1 + v_0²; tanh: −(v·v)
    /// with primal value 1 − v_0², one node later).
    fn tan_like(self, phi: &'static Unary, sign: f64) -> Self {
        let v0 = self.apply(phi);
        if self.is_const() {
            return Self::constant(v0.val);
        }
        let offset = if sign > 0.0 { 1 } else { 2 };
        let u = self.node;
        let q = TAPE.with_borrow_mut(|t| Self::next_node(t, offset));
        let v = Self::push(Op::Integral { u, q, s: 1.0 }, v0);
        if sign > 0.0 {
            Self::push(Op::Mul(v.node, v.node), v.apply(&f64_fn::ONE_PLUS_SQUARE));
        } else {
            let square = Self::push(Op::Mul(v.node, v.node), v.arith(Arith::Mul, v));
            square.scaled(-1.0, v.apply(&f64_fn::ONE_MINUS_SQUARE));
        }
        v
    }
}

/// Implements a binary operator on traces (owned and borrowed right-hand sides, and `f64`),
/// plus the assignment forms.
macro_rules! impl_trace_op {
    ($Op:ident, $op:ident, $OpAssign:ident, $op_assign:ident, $inner:ident, $inner_f:ident) => {
        impl $Op for Trace {
            type Output = Self;
            #[inline]
            fn $op(self, rhs: Self) -> Self {
                self.$inner(rhs)
            }
        }

        impl<'a> $Op<&'a Trace> for Trace {
            type Output = Self;
            #[inline]
            fn $op(self, rhs: &'a Self) -> Self {
                self.$inner(*rhs)
            }
        }

        impl $Op<f64> for Trace {
            type Output = Self;
            #[inline]
            fn $op(self, rhs: f64) -> Self {
                self.$inner_f(rhs)
            }
        }

        impl $OpAssign for Trace {
            #[inline]
            fn $op_assign(&mut self, rhs: Self) {
                *self = self.$inner(rhs);
            }
        }

        impl $OpAssign<f64> for Trace {
            #[inline]
            fn $op_assign(&mut self, rhs: f64) {
                *self = self.$inner_f(rhs);
            }
        }
    };
}

impl Trace {
    /// a + b.
    #[inline]
    fn add_t(self, b: Self) -> Self {
        let v = self.arith(Arith::Add, b);
        match (self.is_const(), b.is_const()) {
            (true, true) => Self::constant(v.val),
            (true, false) => b.plus_const(self.val, v),
            (false, true) => self.plus_const(b.val, v),
            (false, false) => Self::push(Op::Add(self.node, b.node), v),
        }
    }

    /// a − b.
    #[inline]
    fn sub_t(self, b: Self) -> Self {
        let v = self.arith(Arith::Sub, b);
        match (self.is_const(), b.is_const()) {
            (true, true) => Self::constant(v.val),
            (true, false) => b.scaled(-1.0, v),
            (false, true) => self.plus_const(b.val, v),
            (false, false) => Self::push(Op::Sub(self.node, b.node), v),
        }
    }

    /// a·b.
    #[inline]
    fn mul_t(self, b: Self) -> Self {
        let v = self.arith(Arith::Mul, b);
        match (self.is_const(), b.is_const()) {
            (true, true) => Self::constant(v.val),
            (true, false) => b.times_const(self.val, v),
            (false, true) => self.times_const(b.val, v),
            (false, false) => Self::push(Op::Mul(self.node, b.node), v),
        }
    }

    /// a/b.
    #[inline]
    fn div_t(self, b: Self) -> Self {
        let v = self.arith(Arith::Div, b);
        match (self.is_const(), b.is_const()) {
            (true, true) => Self::constant(v.val),
            (true, false) => {
                if self.val == 0.0
                    && let Some(zero) = b.folded_zero(ZeroFactor::Divisor)
                {
                    return zero;
                }
                let r = Self::push(Op::Recip(b.node), b.apply(&f64_fn::RECIP));
                r.scaled(self.val, v)
            }
            (false, true) => self.quot_f(b.val),
            (false, false) => Self::push(Op::Div(self.node, b.node), v),
        }
    }

    /// a % b = a − trunc(a_0/b_0)·b, with the primal value a_0 % b_0. The quotient is read
    /// from the values.
    fn rem_t(self, b: Self) -> Self {
        let q = (self.read() / b.read()).trunc();
        self.sub_t(b.mul_f(q))
            .with_val(self.apply2(&f64_fn::REM, b))
    }

    /// a + s.
    #[inline]
    fn add_f(self, s: f64) -> Self {
        self.plus_const(s, self.arith_f(Arith::Add, s))
    }

    /// a − s.
    #[inline]
    fn sub_f(self, s: f64) -> Self {
        self.plus_const(s, self.arith_f(Arith::Sub, s))
    }

    /// a ± c with the primal value `v`: a itself if c is an exact zero and the recording folds
    /// such sums ([`Purpose::Compile`]; a ± 0 = a up to the sign of a zero).
    #[inline]
    fn plus_const(self, c: f64, v: Valued) -> Self {
        if c == 0.0 && !self.is_const() && Self::folds_zeros() {
            return self;
        }
        self.with_val(v)
    }

    /// a·s.
    #[inline]
    fn mul_f(self, s: f64) -> Self {
        self.times_const(s, self.arith_f(Arith::Mul, s))
    }

    /// a·c with the primal value `v` (a product with a constant): the constant 0 if c is an
    /// exact zero and the recording folds such products ([`Purpose::Compile`]).
    #[inline]
    fn times_const(self, c: f64, v: Valued) -> Self {
        if c == 0.0
            && let Some(zero) = self.folded_zero(ZeroFactor::Factor)
        {
            return zero;
        }
        self.scaled(c, v)
    }

    /// Whether the recording folds sums and products with an exact zero
    /// ([`Purpose::Compile`]).
    #[cold]
    fn folds_zeros() -> bool {
        TAPE.with_borrow(|t| t.folds_zeros)
    }

    /// The constant 0 for the product `zero` with a this value, if the recording folds such
    /// products: a is then kept in [`Tape::zero_factors`], for the compiled program to check.
    /// `None` for other recordings, and for a constant a (folded as a constant anyway).
    #[cold]
    fn folded_zero(self, zero: ZeroFactor) -> Option<Self> {
        if self.is_const() {
            return None;
        }
        TAPE.with_borrow_mut(|t| {
            t.folds_zeros.then(|| {
                let node = self.node as usize;
                if t.zero_factors.len() <= node {
                    t.zero_factors.resize(t.nodes.len(), None);
                }
                let need = &mut t.zero_factors[node];
                *need = (*need).max(Some(zero));
                Self::constant(0.0)
            })
        })
    }

    /// a/s.
    #[inline]
    fn quot_f(self, s: f64) -> Self {
        let v = self.arith_f(Arith::Div, s);
        if self.is_const() {
            Self::constant(v.val)
        } else {
            Self::push(Op::Quot(self.node, s), v)
        }
    }

    /// a % s: only the primal value changes, to a_0 % s.
    #[inline]
    fn rem_f(self, s: f64) -> Self {
        self.with_val(self.apply2(&f64_fn::REM, Self::constant(s)))
    }

    /// 1 − u² (a node with the coefficients of −u² and the primal value 1 − u_0²).
    fn one_minus_square(self) -> Self {
        self.mul_t(self)
            .scaled(-1.0, self.apply(&f64_fn::ONE_MINUS_SQUARE))
    }
}

impl_trace_op!(Add, add, AddAssign, add_assign, add_t, add_f);
impl_trace_op!(Sub, sub, SubAssign, sub_assign, sub_t, sub_f);
impl_trace_op!(Mul, mul, MulAssign, mul_assign, mul_t, mul_f);
impl_trace_op!(Div, div, DivAssign, div_assign, div_t, quot_f);
impl_trace_op!(Rem, rem, RemAssign, rem_assign, rem_t, rem_f);

impl Neg for Trace {
    type Output = Self;
    /// −a.
    #[inline]
    fn neg(self) -> Self {
        // (−1)·a is −a exactly.
        self.scaled(-1.0, self.arith_f(Arith::Mul, -1.0))
    }
}

impl Zero for Trace {
    /// The constant 0.
    #[inline]
    fn zero() -> Self {
        Self::constant(0.0)
    }

    /// Whether the primal value is zero (a value read).
    #[inline]
    fn is_zero(&self) -> bool {
        self.read() == 0.0
    }
}

impl One for Trace {
    /// The constant 1.
    #[inline]
    fn one() -> Self {
        Self::constant(1.0)
    }

    /// Whether the primal value is one (a value read).
    #[inline]
    fn is_one(&self) -> bool {
        self.read() == 1.0
    }
}

impl Num for Trace {
    type FromStrRadixErr = <f64 as Num>::FromStrRadixErr;

    /// Parses an `f64` (radices outside `2..=36` are an error) and returns the constant.
    fn from_str_radix(src: &str, radix: u32) -> Result<Self, Self::FromStrRadixErr> {
        crate::scalar::parse_f64(src, radix).map(Self::constant)
    }
}

/// Every function here decides on the primal value (a value read).
impl Signed for Trace {
    /// |a| = a if a_0 ≥ 0, otherwise −a.
    #[inline]
    fn abs(&self) -> Self {
        if self.read() >= 0.0 { *self } else { -*self }
    }

    /// a − b if a_0 > b_0, otherwise zero.
    #[inline]
    fn abs_sub(&self, other: &Self) -> Self {
        if self.read() > other.read() {
            *self - *other
        } else {
            Self::zero()
        }
    }

    /// The constant sign(a_0).
    #[inline]
    fn signum(&self) -> Self {
        Self::constant(Signed::signum(&self.read()))
    }

    /// Whether a_0 is positive.
    #[inline]
    fn is_positive(&self) -> bool {
        Signed::is_positive(&self.read())
    }

    /// Whether a_0 is negative.
    #[inline]
    fn is_negative(&self) -> bool {
        Signed::is_negative(&self.read())
    }
}

impl Inv for Trace {
    type Output = Self;
    /// 1/a.
    #[inline]
    fn inv(self) -> Self {
        self.recip()
    }
}

impl Sum for Trace {
    /// Σ of the values, left to right from 0.
    fn sum<I: Iterator<Item = Self>>(iter: I) -> Self {
        iter.fold(Self::zero(), |acc, x| acc + x)
    }
}

impl Product for Trace {
    /// Π of the values, left to right from 1.
    fn product<I: Iterator<Item = Self>>(iter: I) -> Self {
        iter.fold(Self::one(), |acc, x| acc * x)
    }
}

/// Conversions go through `f64` and give constants.
impl FromPrimitive for Trace {
    #[inline]
    fn from_i64(n: i64) -> Option<Self> {
        f64::from_i64(n).map(Self::constant)
    }

    #[inline]
    fn from_u64(n: u64) -> Option<Self> {
        f64::from_u64(n).map(Self::constant)
    }

    #[inline]
    fn from_f64(n: f64) -> Option<Self> {
        Some(Self::constant(n))
    }
}

impl From<f64> for Trace {
    /// The constant `v`.
    #[inline]
    fn from(v: f64) -> Self {
        Self::constant(v)
    }
}

impl DualStruct for Trace {
    type Real = f64;
    type Inner = f64;

    /// The primal value (a value read).
    #[inline]
    fn re(&self) -> f64 {
        self.read()
    }

    /// The constant `inner`.
    #[inline]
    fn from_inner(inner: &f64) -> Self {
        Self::constant(*inner)
    }
}

impl Mappable<Self> for Trace {
    type Output<O> = O;

    /// Applies `f` to the value itself.
    #[inline]
    fn map_dual<M: Fn(Self) -> O, O>(self, f: M) -> O {
        f(self)
    }
}

/// Comparisons and formatting read the primal values.
impl PartialEq for Trace {
    /// Compares the primal values.
    #[inline]
    fn eq(&self, other: &Self) -> bool {
        self.read() == other.read()
    }
}

impl PartialEq<f64> for Trace {
    /// Compares the primal value with `other`.
    #[inline]
    fn eq(&self, other: &f64) -> bool {
        self.read() == *other
    }
}

impl PartialOrd for Trace {
    /// Orders by the primal values.
    #[inline]
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        self.read().partial_cmp(&other.read())
    }
}

impl PartialOrd<f64> for Trace {
    /// Orders the primal value against `other`.
    #[inline]
    fn partial_cmp(&self, other: &f64) -> Option<Ordering> {
        self.read().partial_cmp(other)
    }
}

impl fmt::Display for Trace {
    /// The primal value.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.read())
    }
}

impl fmt::Debug for Trace {
    /// The primal value and the node.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Trace")
            .field("val", &self.read())
            .field("node", &self.node)
            .finish()
    }
}

impl DualNum for Trace {
    type Primitive = f64;

    /// A trace stands for a Taylor series of any order the sweep is asked for.
    const NDERIV: usize = TAYLOR_MAX_ORDER;

    type InnerDual = f64;

    /// The constant `re`.
    #[inline]
    fn from_re(re: f64) -> Self {
        Self::constant(re)
    }

    /// a·factor.
    #[inline]
    fn scale(self, factor: &f64) -> Self {
        self.mul_f(*factor)
    }

    /// 1/b: [`Op::Recip`].
    #[inline]
    fn recip(&self) -> Self {
        if self.is_const() {
            Self::constant(self.val.recip())
        } else {
            Self::push(Op::Recip(self.node), self.apply(&f64_fn::RECIP))
        }
    }

    /// uⁿ by binary exponentiation of products (exact at u_0 = 0, like the jets);
    /// recip(u^|n|) for n < 0; the constant 1 for n = 0.
    fn powi(&self, n: i32) -> Self {
        if self.is_const() {
            return Self::constant(self.val.powi(n));
        }
        let mut m = n.unsigned_abs();
        let mut acc: Option<Self> = None;
        let mut base = *self;
        while m > 0 {
            if m & 1 == 1 {
                acc = Some(match acc {
                    Some(a) => a * base,
                    None => base,
                });
            }
            m >>= 1;
            if m > 0 {
                base = base * base;
            }
        }
        let p = acc.unwrap_or_else(Self::one);
        if n < 0 { p.recip() } else { p }
    }

    /// uᵃ: [`DualNum::powi`] for integer a (within `i32`), otherwise [`Op::PowF`] with
    /// v_0 = u_0ᵃ.
    fn powf(&self, a: f64) -> Self {
        if a.fract() == 0.0 && a.abs() <= f64::from(i32::MAX) {
            return self.powi(a as i32);
        }
        let v0 = self.apply2(&f64_fn::POWF, Self::constant(a));
        if self.is_const() {
            Self::constant(v0.val)
        } else {
            Self::push(Op::PowF(self.node, a), v0)
        }
    }

    /// √u: [`Op::Sqrt`].
    fn sqrt(&self) -> Self {
        let v0 = self.apply(&f64_fn::SQRT);
        if self.is_const() {
            Self::constant(v0.val)
        } else {
            Self::push(Op::Sqrt(self.node), v0)
        }
    }

    /// ∛u: [`Op::PowF`] with a = 1/3 and v_0 = u_0.cbrt().
    fn cbrt(&self) -> Self {
        let v0 = self.apply(&f64_fn::CBRT);
        if self.is_const() {
            Self::constant(v0.val)
        } else {
            Self::push(Op::PowF(self.node, 1.0 / 3.0), v0)
        }
    }

    /// exp u: v' = u'·v.
    fn exp(&self) -> Self {
        self.self_integral(&f64_fn::EXP, 1.0)
    }

    /// 2ᵘ: v' = ln 2·u'·v.
    fn exp2(&self) -> Self {
        self.self_integral(&f64_fn::EXP2, LN_2)
    }

    /// exp u − 1: the coefficients of exp u with v_0 = exp_m1 u_0.
    fn exp_m1(&self) -> Self {
        self.exp().with_val(self.apply(&f64_fn::EXP_M1))
    }

    /// ln u: [`Op::Ln`].
    fn ln(&self) -> Self {
        let v0 = self.apply(&f64_fn::LN);
        if self.is_const() {
            Self::constant(v0.val)
        } else {
            Self::push(Op::Ln(self.node), v0)
        }
    }

    /// log_b u = ln u / ln b, with v_0 = log_b u_0.
    fn log(&self, base: f64) -> Self {
        let v0 = self.apply2(&f64_fn::LOG, Self::constant(base));
        self.ln().quot_f(base.ln()).with_val(v0)
    }

    /// log₂ u = ln u / ln 2, with v_0 = log₂ u_0.
    fn log2(&self) -> Self {
        self.ln().quot_f(LN_2).with_val(self.apply(&f64_fn::LOG2))
    }

    /// log₁₀ u = ln u / ln 10, with v_0 = log₁₀ u_0.
    fn log10(&self) -> Self {
        self.ln()
            .quot_f(std::f64::consts::LN_10)
            .with_val(self.apply(&f64_fn::LOG10))
    }

    /// ln(1 + u): [`Op::Ln`] of 1 + u, with v_0 = ln_1p u_0.
    fn ln_1p(&self) -> Self {
        self.add_f(1.0).ln().with_val(self.apply(&f64_fn::LN_1P))
    }

    /// sin u, from [`DualNum::sin_cos`].
    fn sin(&self) -> Self {
        self.sin_cos().0
    }

    /// cos u, from [`DualNum::sin_cos`].
    fn cos(&self) -> Self {
        self.sin_cos().1
    }

    /// tan u: v' = u'·(1 + v²).
    fn tan(&self) -> Self {
        self.tan_like(&f64_fn::TAN, 1.0)
    }

    /// (sin u, cos u): s' = u' c, c' = −u' s.
    fn sin_cos(&self) -> (Self, Self) {
        self.pair(&f64_fn::SIN_COS, -1.0)
    }

    /// asin u: v' = u'·(1 − u²)^(−1/2).
    fn asin(&self) -> Self {
        self.through(self.apply(&f64_fn::ASIN), 1.0, |u| {
            u.one_minus_square().powf(-0.5)
        })
    }

    /// acos u: v' = −u'·(1 − u²)^(−1/2).
    fn acos(&self) -> Self {
        self.through(self.apply(&f64_fn::ACOS), -1.0, |u| {
            u.one_minus_square().powf(-0.5)
        })
    }

    /// atan u: v' = u'/(1 + u²).
    fn atan(&self) -> Self {
        self.through(self.apply(&f64_fn::ATAN), 1.0, |u| (u * u + 1.0).recip())
    }

    /// atan2(y, x) with y = `self`, v_0 = atan2(y_0, x_0): locally v = atan(y/x) + const
    /// (v' = r'/(1 + r²), r = y/x) where |x_0| ≥ |y_0|, and v = −atan(x/y) + const
    /// (v' = −r'/(1 + r²), r = x/y) otherwise, so that r stays bounded. The branch reads the
    /// values.
    fn atan2(&self, other: Self) -> Self {
        let v0 = self.apply2(&f64_fn::ATAN2, other);
        if self.is_const() && other.is_const() {
            return Self::constant(v0.val);
        }
        let (r, s) = if other.read().abs() >= self.read().abs() {
            (*self / other, 1.0)
        } else {
            (other / *self, -1.0)
        };
        r.through(v0, s, |r| (r * r + 1.0).recip())
    }

    /// sinh u, from the pair s' = u' c, c' = u' s.
    fn sinh(&self) -> Self {
        self.pair(&f64_fn::SINH_COSH, 1.0).0
    }

    /// cosh u, from the pair s' = u' c, c' = u' s.
    fn cosh(&self) -> Self {
        self.pair(&f64_fn::SINH_COSH, 1.0).1
    }

    /// tanh u: v' = u'·(1 − v²).
    fn tanh(&self) -> Self {
        self.tan_like(&f64_fn::TANH, -1.0)
    }

    /// asinh u: v' = u'·(u² + 1)^(−1/2).
    fn asinh(&self) -> Self {
        self.through(self.apply(&f64_fn::ASINH), 1.0, |u| {
            (u * u)
                .with_val(u.apply(&f64_fn::SQUARE_PLUS_ONE))
                .powf(-0.5)
        })
    }

    /// acosh u: v' = u'·(u² − 1)^(−1/2).
    fn acosh(&self) -> Self {
        self.through(self.apply(&f64_fn::ACOSH), 1.0, |u| {
            (u * u)
                .with_val(u.apply(&f64_fn::SQUARE_MINUS_ONE))
                .powf(-0.5)
        })
    }

    /// atanh u: v' = u'/(1 − u²).
    fn atanh(&self) -> Self {
        self.through(self.apply(&f64_fn::ATANH), 1.0, |u| {
            u.one_minus_square().recip()
        })
    }

    /// j₀ has no tape rule: the tape is marked unusable (the Picard path is used).
    fn sph_j0(&self) -> Self {
        Self::unsupported(self.val.sph_j0())
    }

    /// j₁ has no tape rule: the tape is marked unusable (the Picard path is used).
    fn sph_j1(&self) -> Self {
        Self::unsupported(self.val.sph_j1())
    }

    /// j₂ has no tape rule: the tape is marked unusable (the Picard path is used).
    fn sph_j2(&self) -> Self {
        Self::unsupported(self.val.sph_j2())
    }
}
