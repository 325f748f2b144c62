//! Recording a model into a [`Graph`]: the scalar [`Var`] and [`record`].
//!
//! A model written generically over `S: DualNum<Primitive = f64> + Copy` runs on [`Var`]
//! values. Each `Var` carries its primal value at the recording point, the graph node that
//! computes it (or none, for a constant), and the recording it belongs to; every operation
//! appends its node to that recording's [`Builder`] (which merges repeated nodes and folds
//! constants), so that running the model once gives the graph of the whole computation.
//!
//! - **Primal values.** A `Var`'s value is the one [`crate::eval()`] of the finished graph
//!   gives at the recording point, bit for bit: it is computed from the node the builder
//!   returned, by the same `f64` operations (an integer power is the builder's products, a
//!   folded `a + 0` is `a`, …). Values of constants are computed by `f64`'s own functions.
//! - **Branches.** A comparison (`PartialEq`/`PartialOrd` with a `Var` or an `f64`),
//!   `is_zero`, `is_one`, `is_positive`, `is_negative`, `signum` and `abs_sub` answer from the
//!   primal values, and record a [`Guard`]: the sign of a − b (or of a) at the recording
//!   point. The graph computes the model wherever the guards hold. `abs` is a node
//!   ([`Fun::Abs`]), decided at each point, and needs no guard.
//! - **Raw reads.** Any other read of a value by the model — [`DualStruct::re`],
//!   [`Var::value`] — marks the recording [`Recording::reads_values`]: the graph is then only
//!   known to be right at the recording point, and the caller records again at each new point.
//!   Formatting (`Display`, `Debug`) is not a read.
//! - **No graph rule.** `%` and the spherical Bessel functions `sph_j0/j1/j2` of a recorded
//!   value have no graph operation: the recording fails with
//!   [`GraphError::Unrecordable`]. On constants they are computed in `f64` as usual.
//! - **Nesting.** Recordings form a stack per thread: a model may record another model while
//!   it is being recorded (each `Var` finds its own recording on the stack, so values of an
//!   outer recording may still be used inside an inner model). Combining values of two
//!   different recordings, or a value of a recording that is no longer active, fails the
//!   recordings involved (or, if none of them is active, the innermost one) with
//!   [`GraphError::Unrecordable`]; the result of such an operation is a poisoned value that
//!   fails every recording it later meets. A panic in the model pops its recording.

use std::cell::RefCell;
use std::cmp::Ordering;
use std::f64::consts::{LN_2, LN_10};
use std::fmt;
use std::iter::{Product, Sum};
use std::ops::{
    Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Rem, RemAssign, Sub, SubAssign,
};
use std::sync::atomic::{self, AtomicU64};

use num_dual::{DualNum, DualStruct, Mappable};
use num_traits::{FromPrimitive, Inv, Num, One, Signed, Zero};

use crate::error::{GraphError, Result};
use crate::eval::apply;
use crate::graph::{Builder, Graph};
use crate::guard::{Guard, Side};
use crate::op::{Fun, Id, Op};

/// The recording id of a constant (no recording has it).
const NO_RECORDING: u64 = 0;
/// The recording id of a poisoned value (the result of a failed operation).
const POISON: u64 = u64::MAX;

/// The id the next recording gets (unique across threads, so that a value carried to another
/// thread is never taken for one of that thread's recordings).
static NEXT_RECORDING: AtomicU64 = AtomicU64::new(1);

/// What went wrong, as [`GraphError::Unrecordable`] reports it.
const MIXED: &str = "values of two different recordings were combined";
const STALE: &str = "a value of a recording that is not active on this thread was used";
const POISONED: &str = "a value produced by a failed operation was used";
const FOREIGN_OUTPUT: &str = "an output is a value of another recording";

/// One recording in progress.
#[derive(Debug)]
struct Frame {
    id: u64,
    builder: Builder,
    /// The primal value of each node built so far (the graph's values at (x0, p0)).
    values: Vec<f64>,
    x0: Vec<f64>,
    p0: Vec<f64>,
    /// The first reason the recording failed.
    failure: Option<&'static str>,
    reads_values: bool,
}

impl Frame {
    /// Marks the recording failed (the first reason is kept).
    fn fail(&mut self, why: &'static str) {
        self.failure.get_or_insert(why);
    }

    /// Computes the primal values of the nodes built since the last call, as
    /// [`crate::eval()`] computes them on `f64`.
    fn sync(&mut self) {
        while self.values.len() < self.builder.len() {
            let i = self.values.len();
            let values = &self.values;
            let v = |id: &Id| values[id.index()];
            let value = match self.builder.op(Id(i as u32)) {
                Op::Input(k) => self.x0[*k as usize],
                Op::Param(j) => self.p0[*j as usize],
                Op::Const(c) => *c,
                Op::Add(a, b) => v(a) + v(b),
                Op::Sub(a, b) => v(a) - v(b),
                Op::Mul(a, b) => v(a) * v(b),
                Op::Div(a, b) => v(a) / v(b),
                Op::Neg(a) => -v(a),
                Op::Powf(a, e) => v(a).powf(*e),
                Op::Unary(f, a) => apply(*f, v(a)),
                Op::Atan2(y, x) => v(y).atan2(v(x)),
                // A recording builds no solves.
                Op::Solve { .. } | Op::SolveOut(..) => f64::NAN,
            };
            self.values.push(value);
        }
    }

    /// The node of `v` in this recording (a constant becomes a node here).
    fn operand(&mut self, v: Var) -> Id {
        match v.node {
            Some(id) => id,
            None => self.builder.constant(v.val),
        }
    }

    /// The value of node `id`, just built.
    fn var(&mut self, id: Id) -> Var {
        self.sync();
        Var {
            val: self.values[id.index()],
            node: Some(id),
            rec: self.id,
        }
    }
}

thread_local! {
    /// The recordings in progress on this thread, innermost last.
    static STACK: RefCell<Vec<Frame>> = const { RefCell::new(Vec::new()) };
}

/// Runs `f` on the frame of the recording `rec`, if it is in progress on this thread.
fn with_frame<R>(rec: u64, f: impl FnOnce(&mut Frame) -> R) -> Option<R> {
    STACK.with_borrow_mut(|stack| stack.iter_mut().rev().find(|fr| fr.id == rec).map(f))
}

/// Fails the recordings `recs` that are in progress on this thread, or the innermost one if
/// none of them is.
fn fail(recs: [u64; 2], why: &'static str) {
    STACK.with_borrow_mut(|stack| {
        let mut any = false;
        for fr in stack.iter_mut().filter(|fr| recs.contains(&fr.id)) {
            fr.fail(why);
            any = true;
        }
        if !any && let Some(top) = stack.last_mut() {
            top.fail(why);
        }
    });
}

/// The number of recordings in progress on this thread (0 outside any model being recorded).
pub fn active_recordings() -> usize {
    STACK.with_borrow(Vec::len)
}

/// Removes its recording from the stack when dropped, also when the model panics.
struct Pop(u64);

impl Pop {
    /// Removes the recording from the stack and returns it.
    fn take(&self) -> Option<Frame> {
        STACK
            .try_with(|stack| {
                let mut stack = stack.try_borrow_mut().ok()?;
                let pos = stack.iter().rposition(|fr| fr.id == self.0)?;
                Some(stack.remove(pos))
            })
            .ok()
            .flatten()
    }
}

impl Drop for Pop {
    fn drop(&mut self) {
        drop(self.take());
    }
}

/// What a recording produced.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// The graph: the model's inputs and parameters, every operation it performed, and the
    /// guards of the branches it took.
    pub graph: Graph,
    /// The node of each output, in the order the model returned them (a constant output is a
    /// constant node).
    pub outputs: Vec<Id>,
    /// Whether the model read a value other than through a comparison (see the
    /// [module documentation](self)): the graph is then only known to be right at the
    /// recording point, and the caller should record again at each new point.
    pub reads_values: bool,
}

/// Records `model` at the point `x0` (`x0.len()` inputs) with the parameters `p0`
/// (`p0.len()` parameters, [`Op::Param`] nodes, so that the graph can be evaluated with other
/// parameter values): the model receives the input values and the parameter values and
/// returns its outputs.
///
/// Recordings nest: `model` may itself call `record`. A panic in `model` propagates, with
/// the recording removed from this thread's stack.
///
/// # Errors
///
/// [`GraphError::Unrecordable`] if the model used an operation without a graph rule (`%`,
/// `sph_j0/j1/j2` of a recorded value), combined values of two recordings, or used or
/// returned a value of a recording that is not this one (and not an outer one still in
/// progress).
pub fn record<F>(x0: &[f64], p0: &[f64], model: F) -> Result<Recording>
where
    F: FnOnce(&[Var], &[Var]) -> Vec<Var>,
{
    let id = NEXT_RECORDING.fetch_add(1, atomic::Ordering::Relaxed);
    let mut frame = Frame {
        id,
        builder: Builder::new(x0.len(), p0.len()),
        values: Vec::new(),
        x0: x0.to_vec(),
        p0: p0.to_vec(),
        failure: None,
        reads_values: false,
    };
    let inputs: Vec<Var> = (0..x0.len())
        .map(|i| {
            let node = frame.builder.input(i);
            frame.var(node)
        })
        .collect();
    let params: Vec<Var> = (0..p0.len())
        .map(|j| {
            let node = frame.builder.param(j);
            frame.var(node)
        })
        .collect();
    STACK.with_borrow_mut(|stack| stack.push(frame));
    let pop = Pop(id);
    let outs = model(&inputs, &params);
    let Some(mut frame) = pop.take() else {
        return Err(GraphError::Unrecordable(
            "the recording was removed from the stack",
        ));
    };
    let mut outputs = Vec::with_capacity(outs.len());
    for v in &outs {
        match v.node {
            None => outputs.push(frame.builder.constant(v.val)),
            Some(node) if v.rec == id => outputs.push(node),
            Some(_) if v.rec == POISON => frame.fail(POISONED),
            Some(_) => frame.fail(FOREIGN_OUTPUT),
        }
    }
    if let Some(why) = frame.failure {
        return Err(GraphError::Unrecordable(why));
    }
    Ok(Recording {
        graph: frame.builder.finish(),
        outputs,
        reads_values: frame.reads_values,
    })
}

/// A recording scalar: a value computed by a model being [`record`]ed.
///
/// It carries its primal value at the recording point, the node that computes it in its
/// recording's graph (none for a constant, made a node when it meets a recorded value), and
/// the recording it belongs to. It implements [`DualNum<Primitive = f64>`](DualNum), so any
/// model generic over `S: DualNum<Primitive = f64> + Copy` runs on it; see the
/// [module documentation](self) for what each operation records.
#[derive(Clone, Copy)]
pub struct Var {
    /// The primal value at the recording point.
    val: f64,
    /// The node, or `None` for a constant.
    node: Option<Id>,
    /// The recording ([`NO_RECORDING`] for a constant, [`POISON`] for a failed result).
    rec: u64,
}

impl Var {
    /// The constant `c` (belonging to no recording).
    #[inline]
    pub const fn constant(c: f64) -> Self {
        Self {
            val: c,
            node: None,
            rec: NO_RECORDING,
        }
    }

    /// The primal value at the recording point. For a recorded value this is a raw read of
    /// the value: it marks the recording [`Recording::reads_values`].
    #[inline]
    pub fn value(&self) -> f64 {
        self.read()
    }

    /// The node that computes this value in its recording's graph (`None` for a constant).
    #[inline]
    pub fn node(&self) -> Option<Id> {
        self.node
    }

    /// Whether this value is a constant (no node, no recording).
    #[inline]
    pub fn is_constant(&self) -> bool {
        self.node.is_none()
    }

    /// A poisoned value with the primal value `val`.
    fn poison(val: f64) -> Self {
        Self {
            val,
            node: Some(Id(u32::MAX)),
            rec: POISON,
        }
    }

    /// The reason an operation on a value of the recording `rec` could not find it.
    fn lost(rec: u64) -> &'static str {
        if rec == POISON { POISONED } else { STALE }
    }

    /// The primal value read by the model: marks the recording as reading values.
    fn read(self) -> f64 {
        if self.node.is_some() {
            with_frame(self.rec, |fr| fr.reads_values = true);
        }
        self.val
    }

    /// φ(a): `fold` for a constant, `build` on the node otherwise.
    #[inline]
    fn unary(
        self,
        fold: impl FnOnce(f64) -> f64,
        build: impl FnOnce(&mut Builder, Id) -> Id,
    ) -> Self {
        if self.node.is_none() {
            return Self::constant(fold(self.val));
        }
        let rec = self.rec;
        with_frame(rec, |fr| {
            let a = fr.operand(self);
            let id = build(&mut fr.builder, a);
            fr.var(id)
        })
        .unwrap_or_else(|| {
            fail([rec, rec], Self::lost(rec));
            Self::poison(fold(self.val))
        })
    }

    /// a ∘ b: `fold` for two constants, `build` on the nodes otherwise.
    #[inline]
    fn binary(
        self,
        b: Self,
        fold: impl FnOnce(f64, f64) -> f64,
        build: impl FnOnce(&mut Builder, Id, Id) -> Id,
    ) -> Self {
        let a = self;
        let rec = match (a.node, b.node) {
            (None, None) => return Self::constant(fold(a.val, b.val)),
            (Some(_), Some(_)) if a.rec != b.rec => {
                let why = if a.rec == POISON || b.rec == POISON {
                    POISONED
                } else {
                    MIXED
                };
                fail([a.rec, b.rec], why);
                return Self::poison(fold(a.val, b.val));
            }
            (Some(_), _) => a.rec,
            (None, Some(_)) => b.rec,
        };
        with_frame(rec, |fr| {
            let x = fr.operand(a);
            let y = fr.operand(b);
            let id = build(&mut fr.builder, x, y);
            fr.var(id)
        })
        .unwrap_or_else(|| {
            fail([rec, rec], Self::lost(rec));
            Self::poison(fold(a.val, b.val))
        })
    }

    /// φ(a) for a function of the graph; `fold` is `f64`'s, for a constant.
    #[inline]
    fn fun(self, fun: Fun, fold: fn(f64) -> f64) -> Self {
        self.unary(fold, |b, u| b.unary(fun, u))
    }

    /// An operation without a graph rule: fails the recording of a recorded value, computes
    /// `fold` on a constant.
    fn unrecordable(self, why: &'static str, fold: impl FnOnce(f64) -> f64) -> Self {
        if self.node.is_none() {
            return Self::constant(fold(self.val));
        }
        fail([self.rec, self.rec], why);
        Self::poison(fold(self.val))
    }

    /// Records the guard sign(d) = sign(d₀) of a branch (nothing for a constant, or a node the
    /// builder folded to a constant); a NaN d₀ has no side, and marks the recording as
    /// reading values instead.
    fn guard_sign(d: Self) {
        let Some(node) = d.node else { return };
        let found = with_frame(d.rec, |fr| {
            if fr.builder.constant_value(node).is_some() {
                return;
            }
            match Side::of(d.val) {
                Some(side) => fr.builder.guard(Guard { node, side }),
                None => fr.reads_values = true,
            }
        });
        if found.is_none() {
            fail([d.rec, d.rec], Self::lost(d.rec));
        }
    }

    /// Records the guard of a comparison of a with b: the sign of a − b.
    fn guard_cmp(a: Self, b: Self) {
        if a.node.is_none() && b.node.is_none() {
            return;
        }
        Self::guard_sign(a.sub_v(b));
    }

    /// a + b.
    #[inline]
    fn add_v(self, b: Self) -> Self {
        self.binary(b, |x, y| x + y, Builder::add)
    }

    /// a − b.
    #[inline]
    fn sub_v(self, b: Self) -> Self {
        self.binary(b, |x, y| x - y, Builder::sub)
    }

    /// a·b.
    #[inline]
    fn mul_v(self, b: Self) -> Self {
        self.binary(b, |x, y| x * y, Builder::mul)
    }

    /// a/b.
    #[inline]
    fn div_v(self, b: Self) -> Self {
        self.binary(b, |x, y| x / y, Builder::div)
    }

    /// a % b: no graph rule unless both are constants.
    fn rem_v(self, b: Self) -> Self {
        match (self.node, b.node) {
            (None, None) => Self::constant(self.val % b.val),
            (None, Some(_)) => b.unrecordable("a % b has no graph rule", |_| self.val % b.val),
            (Some(_), _) => {
                if b.node.is_some() && b.rec != self.rec {
                    fail([self.rec, b.rec], MIXED);
                }
                self.unrecordable("a % b has no graph rule", |a| a % b.val)
            }
        }
    }
}

/// Implements a binary operator on [`Var`] (with a `Var`, a `&Var` or an `f64` on the right,
/// and an `f64` on the left), plus the assignment forms.
macro_rules! impl_var_op {
    ($Op:ident, $op:ident, $OpAssign:ident, $op_assign:ident, $inner:ident) => {
        impl $Op for Var {
            type Output = Self;
            #[inline]
            fn $op(self, rhs: Self) -> Self {
                self.$inner(rhs)
            }
        }

        impl<'a> $Op<&'a Var> for Var {
            type Output = Self;
            #[inline]
            fn $op(self, rhs: &'a Self) -> Self {
                self.$inner(*rhs)
            }
        }

        impl $Op<f64> for Var {
            type Output = Self;
            #[inline]
            fn $op(self, rhs: f64) -> Self {
                self.$inner(Var::constant(rhs))
            }
        }

        impl $Op<Var> for f64 {
            type Output = Var;
            #[inline]
            fn $op(self, rhs: Var) -> Var {
                Var::constant(self).$inner(rhs)
            }
        }

        impl $OpAssign for Var {
            #[inline]
            fn $op_assign(&mut self, rhs: Self) {
                *self = self.$inner(rhs);
            }
        }

        impl $OpAssign<f64> for Var {
            #[inline]
            fn $op_assign(&mut self, rhs: f64) {
                *self = self.$inner(Var::constant(rhs));
            }
        }
    };
}

impl_var_op!(Add, add, AddAssign, add_assign, add_v);
impl_var_op!(Sub, sub, SubAssign, sub_assign, sub_v);
impl_var_op!(Mul, mul, MulAssign, mul_assign, mul_v);
impl_var_op!(Div, div, DivAssign, div_assign, div_v);
impl_var_op!(Rem, rem, RemAssign, rem_assign, rem_v);

impl Neg for Var {
    type Output = Self;
    /// −a.
    #[inline]
    fn neg(self) -> Self {
        self.unary(|v| -v, Builder::neg)
    }
}

impl Zero for Var {
    /// The constant 0.
    #[inline]
    fn zero() -> Self {
        Self::constant(0.0)
    }

    /// Whether the primal value is zero (a guard on the sign of a).
    #[inline]
    fn is_zero(&self) -> bool {
        Self::guard_sign(*self);
        self.val == 0.0
    }
}

impl One for Var {
    /// The constant 1.
    #[inline]
    fn one() -> Self {
        Self::constant(1.0)
    }

    /// Whether the primal value is one (a guard on the sign of a − 1).
    #[inline]
    fn is_one(&self) -> bool {
        Self::guard_cmp(*self, Self::one());
        self.val == 1.0
    }
}

impl Num for Var {
    type FromStrRadixErr = <f64 as Num>::FromStrRadixErr;

    /// Parses an `f64` (radices outside `2..=36` are an error) and returns the constant.
    fn from_str_radix(src: &str, radix: u32) -> std::result::Result<Self, Self::FromStrRadixErr> {
        let (src, radix) = if (2..=36).contains(&radix) {
            (src, radix)
        } else {
            ("unsupported radix", 10)
        };
        <f64 as Num>::from_str_radix(src, radix).map(Self::constant)
    }
}

impl Signed for Var {
    /// |a|: a [`Fun::Abs`] node, decided at each point (no guard).
    #[inline]
    fn abs(&self) -> Self {
        self.fun(Fun::Abs, f64::abs)
    }

    /// a − b if a₀ > b₀, otherwise zero (a guard on the sign of a − b).
    #[inline]
    fn abs_sub(&self, other: &Self) -> Self {
        Self::guard_cmp(*self, *other);
        if self.val <= other.val {
            Self::zero()
        } else {
            *self - *other
        }
    }

    /// The constant sign(a₀) (a guard on the sign of a).
    #[inline]
    fn signum(&self) -> Self {
        Self::guard_sign(*self);
        Self::constant(self.val.signum())
    }

    /// Whether a₀ is positive, as for `f64` (+0 included; a guard on the sign of a).
    #[inline]
    fn is_positive(&self) -> bool {
        Self::guard_sign(*self);
        Signed::is_positive(&self.val)
    }

    /// Whether a₀ is negative, as for `f64` (−0 included; a guard on the sign of a).
    #[inline]
    fn is_negative(&self) -> bool {
        Self::guard_sign(*self);
        Signed::is_negative(&self.val)
    }
}

impl Inv for Var {
    type Output = Self;
    /// 1/a.
    #[inline]
    fn inv(self) -> Self {
        self.recip()
    }
}

impl Sum for Var {
    /// Σ of the values, left to right from 0.
    fn sum<I: Iterator<Item = Self>>(iter: I) -> Self {
        iter.fold(Self::zero(), |acc, x| acc + x)
    }
}

impl Product for Var {
    /// Π of the values, left to right from 1.
    fn product<I: Iterator<Item = Self>>(iter: I) -> Self {
        iter.fold(Self::one(), |acc, x| acc * x)
    }
}

/// Conversions go through `f64` and give constants.
impl FromPrimitive for Var {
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

impl From<f64> for Var {
    /// The constant `v`.
    #[inline]
    fn from(v: f64) -> Self {
        Self::constant(v)
    }
}

impl DualStruct for Var {
    type Real = f64;
    type Inner = f64;

    /// The primal value (a raw read: marks [`Recording::reads_values`]).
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

impl Mappable<Self> for Var {
    type Output<O> = O;

    /// Applies `f` to the value itself.
    #[inline]
    fn map_dual<M: Fn(Self) -> O, O>(self, f: M) -> O {
        f(self)
    }
}

/// Comparisons answer from the primal values and record a guard on the sign of a − b.
impl PartialEq for Var {
    #[inline]
    fn eq(&self, other: &Self) -> bool {
        Self::guard_cmp(*self, *other);
        self.val == other.val
    }
}

impl PartialEq<f64> for Var {
    #[inline]
    fn eq(&self, other: &f64) -> bool {
        Self::guard_cmp(*self, Self::constant(*other));
        self.val == *other
    }
}

impl PartialOrd for Var {
    #[inline]
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Self::guard_cmp(*self, *other);
        self.val.partial_cmp(&other.val)
    }
}

impl PartialOrd<f64> for Var {
    #[inline]
    fn partial_cmp(&self, other: &f64) -> Option<Ordering> {
        Self::guard_cmp(*self, Self::constant(*other));
        self.val.partial_cmp(other)
    }
}

impl fmt::Display for Var {
    /// The primal value (not a read).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(&self.val, f)
    }
}

impl fmt::Debug for Var {
    /// The primal value, the node and the recording (not a read).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Var")
            .field("val", &self.val)
            .field("node", &self.node)
            .field("recording", &self.rec)
            .finish()
    }
}

impl DualNum for Var {
    type Primitive = f64;

    /// A recorded value stands for a function, differentiable to any order later, so this is
    /// not a limit. num-dual reads `NDERIV` as the number of Newton steps of its implicit
    /// derivatives (each step records the model again, and the exact primal start makes each
    /// step at least double the number of exact orders), adds to it in nested duals
    /// (`Dual<Var>`: a huge value would overflow), and lieflow's code takes `NDERIV == 0` for
    /// a plain value. 31, the order limit of lieflow's compile-time Taylor engine, is safe on
    /// all three counts.
    const NDERIV: usize = 31;

    type InnerDual = f64;

    /// The constant `re`.
    #[inline]
    fn from_re(re: f64) -> Self {
        Self::constant(re)
    }

    /// a·factor.
    #[inline]
    fn scale(self, factor: &f64) -> Self {
        self * *factor
    }

    /// 1/a.
    #[inline]
    fn recip(&self) -> Self {
        self.unary(f64::recip, |b, u| {
            let one = b.constant(1.0);
            b.div(one, u)
        })
    }

    /// aⁿ as products ([`Builder::powi`]).
    #[inline]
    fn powi(&self, n: i32) -> Self {
        self.unary(|v| v.powi(n), |b, u| b.powi(u, n))
    }

    /// aᵉ ([`Builder::powf`]: products for an integer e).
    #[inline]
    fn powf(&self, e: f64) -> Self {
        self.unary(|v| v.powf(e), |b, u| b.powf(u, e))
    }

    /// aᵉ = exp(e·ln a).
    #[inline]
    fn powd(&self, e: Self) -> Self {
        (self.ln() * e).exp()
    }

    /// a·b + c (not fused: the graph has no fused operation).
    #[inline]
    fn mul_add(&self, b: Self, c: Self) -> Self {
        *self * b + c
    }

    /// √a.
    #[inline]
    fn sqrt(&self) -> Self {
        self.fun(Fun::Sqrt, f64::sqrt)
    }

    /// ∛a.
    #[inline]
    fn cbrt(&self) -> Self {
        self.fun(Fun::Cbrt, f64::cbrt)
    }

    /// eᵃ.
    #[inline]
    fn exp(&self) -> Self {
        self.fun(Fun::Exp, f64::exp)
    }

    /// 2ᵃ = exp(a·ln 2).
    #[inline]
    fn exp2(&self) -> Self {
        self.unary(f64::exp2, |b, u| {
            let ln2 = b.constant(LN_2);
            let t = b.mul(u, ln2);
            b.unary(Fun::Exp, t)
        })
    }

    /// eᵃ − 1.
    #[inline]
    fn exp_m1(&self) -> Self {
        self.fun(Fun::ExpM1, f64::exp_m1)
    }

    /// ln a.
    #[inline]
    fn ln(&self) -> Self {
        self.fun(Fun::Ln, f64::ln)
    }

    /// log_base a = ln a / ln base.
    #[inline]
    fn log(&self, base: f64) -> Self {
        self.unary(
            |v| v.log(base),
            |b, u| {
                let l = b.unary(Fun::Ln, u);
                let c = b.constant(base.ln());
                b.div(l, c)
            },
        )
    }

    /// log₂ a = ln a / ln 2.
    #[inline]
    fn log2(&self) -> Self {
        self.unary(f64::log2, |b, u| {
            let l = b.unary(Fun::Ln, u);
            let c = b.constant(LN_2);
            b.div(l, c)
        })
    }

    /// log₁₀ a = ln a / ln 10.
    #[inline]
    fn log10(&self) -> Self {
        self.unary(f64::log10, |b, u| {
            let l = b.unary(Fun::Ln, u);
            let c = b.constant(LN_10);
            b.div(l, c)
        })
    }

    /// ln(1 + a).
    #[inline]
    fn ln_1p(&self) -> Self {
        self.fun(Fun::Ln1p, f64::ln_1p)
    }

    /// sin a.
    #[inline]
    fn sin(&self) -> Self {
        self.fun(Fun::Sin, f64::sin)
    }

    /// cos a.
    #[inline]
    fn cos(&self) -> Self {
        self.fun(Fun::Cos, f64::cos)
    }

    /// tan a.
    #[inline]
    fn tan(&self) -> Self {
        self.fun(Fun::Tan, f64::tan)
    }

    /// (sin a, cos a).
    #[inline]
    fn sin_cos(&self) -> (Self, Self) {
        (self.sin(), self.cos())
    }

    /// arcsin a.
    #[inline]
    fn asin(&self) -> Self {
        self.fun(Fun::Asin, f64::asin)
    }

    /// arccos a.
    #[inline]
    fn acos(&self) -> Self {
        self.fun(Fun::Acos, f64::acos)
    }

    /// arctan a.
    #[inline]
    fn atan(&self) -> Self {
        self.fun(Fun::Atan, f64::atan)
    }

    /// atan2(y, x) with y = `self`, x = `other`.
    #[inline]
    fn atan2(&self, other: Self) -> Self {
        self.binary(other, f64::atan2, Builder::atan2)
    }

    /// sinh a.
    #[inline]
    fn sinh(&self) -> Self {
        self.fun(Fun::Sinh, f64::sinh)
    }

    /// cosh a.
    #[inline]
    fn cosh(&self) -> Self {
        self.fun(Fun::Cosh, f64::cosh)
    }

    /// tanh a.
    #[inline]
    fn tanh(&self) -> Self {
        self.fun(Fun::Tanh, f64::tanh)
    }

    /// arsinh a.
    #[inline]
    fn asinh(&self) -> Self {
        self.fun(Fun::Asinh, f64::asinh)
    }

    /// arcosh a.
    #[inline]
    fn acosh(&self) -> Self {
        self.fun(Fun::Acosh, f64::acosh)
    }

    /// artanh a.
    #[inline]
    fn atanh(&self) -> Self {
        self.fun(Fun::Atanh, f64::atanh)
    }

    /// j₀ has no graph rule: fails the recording (computed on a constant).
    fn sph_j0(&self) -> Self {
        self.unrecordable("sph_j0 has no graph rule", |v| v.sph_j0())
    }

    /// j₁ has no graph rule: fails the recording (computed on a constant).
    fn sph_j1(&self) -> Self {
        self.unrecordable("sph_j1 has no graph rule", |v| v.sph_j1())
    }

    /// j₂ has no graph rule: fails the recording (computed on a constant).
    fn sph_j2(&self) -> Self {
        self.unrecordable("sph_j2 has no graph rule", |v| v.sph_j2())
    }
}
