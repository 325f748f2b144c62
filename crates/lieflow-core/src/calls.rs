//! A recording of a computation as the scalar calls it makes (a + b, a·s, sin a, uⁿ, …), which
//! [`Calls::eval`] makes again on any other [`Scalar`], by that scalar's own methods.
//!
//! Model code is generic over its scalar S, and so is num-dual's `Dual<S>`: the operations
//! `Dual<S>` performs on its parts are calls of S, in an order that does not depend on S. A
//! recording on [`CallTrace`] of a computation on S, evaluated again on `Dual<T>`, therefore
//! makes on T exactly the calls that the same computation run on `Dual<T>` makes. That is what
//! compiling level by level needs ([`crate::levels`]): the calls of L_f^k h on S, evaluated on
//! `Dual<S>` at x + ε f(x), give L_f^{k+1} h, and each level records the calls of the one before
//! instead of the 2ᵏ parts of k nested duals.
//!
//! A recording keeps each distinct call once (the same call of the same operands gives the same
//! value on every scalar). Of constants it folds sums and differences (also with a number),
//! products of finite ones (also with a finite number) and quotients by a finite number whose
//! reciprocal is finite: on duals these are the same operations on the real parts, with zero dual
//! parts; quotients of two constant scalars and functions of constants stay calls (a quotient of
//! duals multiplies by the divisor's reciprocal, uⁿ of a dual takes u^{n−3}·u·u·u, and √ at 0 has
//! an infinite derivative, which the dual parts must show). It folds the exact zeros of the dual
//! parts of constants as [`crate::trace::Purpose::Compile`] does: 0·a and a·0 to 0 when a is
//! finite, 0/a to 0 when a is finite and nonzero, a ± 0 to a (up to the sign of a zero). On another
//! scalar a folded product is a product of that scalar's zero with a's value there, exact only when
//! its parts pass the checks of that scalar's rule: [`Calls::eval`] makes those products again
//! (their values are dropped), so that their checks are recorded too.
//!
//! A model that looks at a value (a comparison, `abs`, `atan2`, `re()`, …), or calls a function
//! without a rule here, fails the recording: the caller then records the nested duals directly.

use num_dual::{DualNum, DualStruct, Mappable};
use num_traits::{FromPrimitive, Inv, Num, One, Signed, Zero};
use std::cell::{Cell, RefCell};
use std::cmp::Ordering;
use std::collections::hash_map::Entry;
use std::fmt;
use std::iter::{Product, Sum};
use std::ops::{
    Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Rem, RemAssign, Sub, SubAssign,
};

use crate::Scalar;
use crate::trace::{Arith, ZeroFactor};
use crate::word_hash::WordMap;

/// The value index of a constant (no call).
const CONST: u32 = u32::MAX;

/// An operand of a call: the value of an earlier call, or a constant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Arg {
    /// The value of call i.
    Value(u32),
    /// A constant.
    Const(f64),
}

impl Arg {
    /// The operand as a merge key compares it: a value by its index, a constant by its bits
    /// (−0 and +0 apart).
    fn key(self) -> (u64, u64) {
        match self {
            Arg::Value(i) => (u64::from(i), 0),
            Arg::Const(c) => (u64::MAX, c.to_bits()),
        }
    }
}

/// A method of one argument, applied by each scalar's own method of that name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Function {
    Recip,
    Sqrt,
    Cbrt,
    Exp,
    Exp2,
    ExpM1,
    Ln,
    Log2,
    Log10,
    Ln1p,
    Sin,
    Cos,
    Tan,
    Asin,
    Acos,
    Atan,
    Sinh,
    Cosh,
    Tanh,
    Asinh,
    Acosh,
    Atanh,
}

impl Function {
    /// φ(a) by S's method.
    fn apply<S: Scalar>(self, a: &S) -> S {
        match self {
            Function::Recip => a.recip(),
            Function::Sqrt => a.sqrt(),
            Function::Cbrt => a.cbrt(),
            Function::Exp => a.exp(),
            Function::Exp2 => a.exp2(),
            Function::ExpM1 => a.exp_m1(),
            Function::Ln => a.ln(),
            Function::Log2 => a.log2(),
            Function::Log10 => a.log10(),
            Function::Ln1p => a.ln_1p(),
            Function::Sin => a.sin(),
            Function::Cos => a.cos(),
            Function::Tan => a.tan(),
            Function::Asin => a.asin(),
            Function::Acos => a.acos(),
            Function::Atan => a.atan(),
            Function::Sinh => a.sinh(),
            Function::Cosh => a.cosh(),
            Function::Tanh => a.tanh(),
            Function::Asinh => a.asinh(),
            Function::Acosh => a.acosh(),
            Function::Atanh => a.atanh(),
        }
    }
}

/// One recorded call; its operands are earlier values or constants.
#[derive(Debug, Clone, Copy)]
enum Call {
    /// The state xᵢ.
    Var(usize),
    /// a ∘ b of two scalars, either of them a value or a constant.
    Arith(Arith, Arg, Arg),
    /// a ∘ s with a number s (`Mul<f64>`, …).
    Number(Arith, Arg, f64),
    /// −a.
    Neg(u32),
    /// aⁿ.
    Powi(Arg, i32),
    /// aˢ for a number s.
    Powf(Arg, f64),
    /// log_b a.
    Log(Arg, f64),
    /// φ(a).
    Function(Function, Arg),
    /// sin a of (sin a, cos a) = `sin_cos(a)`; the next call is [`Call::Cosine`].
    SinCos(Arg),
    /// cos a of the [`Call::SinCos`] just before.
    Cosine,
}

/// A call as merging compares them (operation, operands, numbers by their bits).
type CallKey = [u64; 5];

impl Call {
    /// The merge key, or `None` for calls that are never merged (states, and the cosine,
    /// which follows its sine).
    fn key(self) -> Option<CallKey> {
        let number = |s: f64| Arg::Const(s).key();
        let (tag, a, b) = match self {
            Call::Var(_) | Call::Cosine => return None,
            Call::Arith(o, a, b) => {
                let (a, b) = (a.key(), b.key());
                // a + b and a·b are exactly commutative: one order for both.
                let (a, b) = match o {
                    Arith::Add | Arith::Mul if b < a => (b, a),
                    _ => (a, b),
                };
                (o as u64, a, b)
            }
            Call::Number(o, a, s) => (4 + o as u64, a.key(), number(s)),
            Call::Neg(a) => (8, Arg::Value(a).key(), (0, 0)),
            Call::Powi(a, n) => (9, a.key(), (0, n as u64)),
            Call::Powf(a, s) => (10, a.key(), number(s)),
            Call::Log(a, s) => (11, a.key(), number(s)),
            Call::Function(phi, a) => (12 + phi as u64, a.key(), (0, 0)),
            Call::SinCos(a) => (64, a.key(), (0, 0)),
        };
        Some([tag, a.0, a.1, b.0, b.1])
    }

    /// The operands that are values.
    fn operands(self) -> [Option<u32>; 2] {
        let value = |a: Arg| match a {
            Arg::Value(i) => Some(i),
            Arg::Const(_) => None,
        };
        match self {
            Call::Var(_) | Call::Cosine => [None, None],
            Call::Arith(_, a, b) => [value(a), value(b)],
            Call::Neg(a) => [Some(a), None],
            Call::Number(_, a, _)
            | Call::Powi(a, _)
            | Call::Powf(a, _)
            | Call::Log(a, _)
            | Call::Function(_, a)
            | Call::SinCos(a) => [value(a), None],
        }
    }
}

/// The calls of one recording, its outputs, and the operands of its folded zeros.
#[derive(Debug, Default)]
pub(crate) struct Calls {
    /// The calls, each after its operands.
    calls: Vec<Call>,
    /// The outputs, in the order the recorded computation wrote them.
    outputs: Vec<Arg>,
    /// Per value, what the folded products with it as an operand need of it (indexed by
    /// value, and only as long as the last such value).
    zero_factors: Vec<Option<ZeroFactor>>,
}

impl Calls {
    /// The number of outputs.
    pub(crate) fn outputs(&self) -> usize {
        self.outputs.len()
    }

    /// The number of calls.
    #[cfg(test)]
    pub(crate) fn len(&self) -> usize {
        self.calls.len()
    }

    /// The outputs at `inputs` (one per state), computed by T's own methods, into `out` (one
    /// per output). The folded zeros' products are made again on T, their values dropped, so
    /// that a recording on T records their checks.
    pub(crate) fn eval<T: Scalar>(&self, inputs: &[T], out: &mut [T]) {
        let live = self.live();
        let mut values: Vec<T> = Vec::with_capacity(self.calls.len());
        let mut cosine = T::zero();
        let arg = |values: &[T], a: Arg| match a {
            Arg::Value(i) => values[i as usize],
            Arg::Const(c) => T::from(c),
        };
        for (&call, &live) in self.calls.iter().zip(&live) {
            let v = |a: Arg| arg(&values, a);
            let value = if !live {
                T::zero()
            } else {
                match call {
                    Call::Var(i) => inputs[i],
                    Call::Arith(o, a, b) => o.apply(v(a), v(b)),
                    Call::Number(o, a, s) => o.apply(v(a), s),
                    Call::Neg(a) => -values[a as usize],
                    Call::Powi(a, n) => v(a).powi(n),
                    Call::Powf(a, s) => v(a).powf(s),
                    Call::Log(a, s) => v(a).log(s),
                    Call::Function(phi, a) => phi.apply(&v(a)),
                    Call::SinCos(a) => {
                        let (s, c) = v(a).sin_cos();
                        cosine = c;
                        s
                    }
                    Call::Cosine => cosine,
                }
            };
            values.push(value);
        }
        for (i, need) in self.zero_factors.iter().enumerate() {
            let Some(need) = need else { continue };
            let a = values[i];
            let _ = T::zero() * a;
            if *need == ZeroFactor::Divisor {
                let _ = T::zero() / a;
            }
        }
        for (o, &a) in out.iter_mut().zip(&self.outputs) {
            *o = arg(&values, a);
        }
    }

    /// Which values the outputs and the folded zeros' operands need.
    fn live(&self) -> Vec<bool> {
        let mut live = vec![false; self.calls.len()];
        for a in &self.outputs {
            if let Arg::Value(i) = *a {
                live[i as usize] = true;
            }
        }
        for (i, need) in self.zero_factors.iter().enumerate() {
            live[i] |= need.is_some();
        }
        for i in (0..self.calls.len()).rev() {
            if !live[i] {
                continue;
            }
            let call = self.calls[i];
            if let Call::Cosine = call {
                live[i - 1] = true;
            }
            for a in call.operands().into_iter().flatten() {
                live[a as usize] = true;
            }
        }
        live
    }
}

/// A recording in progress: its calls so far, and what only the recording needs.
#[derive(Default)]
struct Recorder {
    /// The calls so far (their outputs are set when the recording ends).
    calls: Calls,
    /// The value of every distinct call so far.
    distinct: WordMap<CallKey, u32>,
    /// Whether the computation looked at a value or called a function without a rule here.
    failed: bool,
}

thread_local! {
    /// The recording in progress on this thread.
    static RECORDER: RefCell<Recorder> = RefCell::new(Recorder::default());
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

/// Records the calls `body` makes on the states x (values 0..n are [`Call::Var`]) to write its
/// `outputs` values. `None` if the body looked at a value or called a function without a rule
/// here, or if a recording is already in progress on this thread (a model that runs the engine
/// inside its own `eval`; the body is then not run).
pub(crate) fn record(
    x: &[f64],
    outputs: usize,
    body: impl FnOnce(&[CallTrace], &mut [CallTrace]),
) -> Option<Calls> {
    if RECORDING.with(|r| r.replace(true)) {
        return None;
    }
    let _guard = RecordingGuard;
    RECORDER.with_borrow_mut(|r| *r = Recorder::default());
    let states: Vec<CallTrace> = (0..)
        .zip(x)
        .map(|(i, &val)| CallTrace::call(Call::Var(i), val))
        .collect();
    let mut out = vec![CallTrace::zero(); outputs];
    body(&states, &mut out);
    let Recorder {
        mut calls, failed, ..
    } = RECORDER.with_borrow_mut(std::mem::take);
    calls.outputs = out.iter().map(|o| o.arg()).collect();
    (!failed).then_some(calls)
}

/// A recorded number: its value at the recording point and the call that computed it.
#[derive(Clone, Copy)]
pub(crate) struct CallTrace {
    /// The value at the recording point.
    val: f64,
    /// The index of its call, or [`CONST`].
    value: u32,
}

impl CallTrace {
    /// A constant.
    #[inline]
    const fn constant(val: f64) -> Self {
        Self { val, value: CONST }
    }

    /// Whether this is a constant.
    #[inline]
    fn is_const(self) -> bool {
        self.value == CONST
    }

    /// The operand this is.
    fn arg(self) -> Arg {
        if self.is_const() {
            Arg::Const(self.val)
        } else {
            Arg::Value(self.value)
        }
    }

    /// The value of `call` (recorded unless an earlier call is the same), `val` at the
    /// recording point. A [`Call::SinCos`] is followed by its [`Call::Cosine`].
    fn call(call: Call, val: f64) -> Self {
        let value = RECORDER.with_borrow_mut(|r| {
            // Two indices, for a sine and its cosine, and neither of them `CONST`.
            let Some(next) = u32::try_from(r.calls.calls.len())
                .ok()
                .filter(|&i| i < CONST - 1)
            else {
                r.failed = true;
                return CONST;
            };
            if let Some(key) = call.key() {
                match r.distinct.entry(key) {
                    Entry::Occupied(e) => return *e.get(),
                    Entry::Vacant(e) => {
                        e.insert(next);
                    }
                }
            }
            r.calls.calls.push(call);
            if let Call::SinCos(_) = call {
                r.calls.calls.push(Call::Cosine);
            }
            next
        });
        Self { val, value }
    }

    /// Fails the recording (a value read, or a function without a rule here) and returns the
    /// constant `val`, so that the model runs on as on `f64`.
    fn fail(val: f64) -> Self {
        RECORDER.with_borrow_mut(|r| r.failed = true);
        Self::constant(val)
    }

    /// The value at the recording point, read by the model: the recording fails.
    fn read(self) -> f64 {
        RECORDER.with_borrow_mut(|r| r.failed = true);
        self.val
    }

    /// The constant 0 for a product with an exact zero, with `need` kept for this value.
    fn folded_zero(self, need: ZeroFactor) -> Self {
        RECORDER.with_borrow_mut(|r| {
            let zero_factors = &mut r.calls.zero_factors;
            let i = self.value as usize;
            if zero_factors.len() <= i {
                zero_factors.resize(i + 1, None);
            }
            zero_factors[i] = zero_factors[i].max(Some(need));
        });
        Self::constant(0.0)
    }

    /// a ∘ b of two scalars. Of two constants, a sum, a difference and a product of finite
    /// ones are folded: on duals they are the same operation on the real parts, with zero
    /// dual parts. A quotient is not (the quotient of duals multiplies by the divisor's
    /// reciprocal).
    fn arith(self, o: Arith, b: Self) -> Self {
        let val = o.apply(self.val, b.val);
        let zero = |t: Self| t.is_const() && t.val == 0.0;
        let finite = self.val.is_finite() && b.val.is_finite();
        match (o, self.is_const(), b.is_const()) {
            (Arith::Add | Arith::Sub, true, true) => return Self::constant(val),
            (Arith::Mul, true, true) if finite => return Self::constant(val),
            (_, true, true) => {}
            (Arith::Add, true, false) if zero(self) => return b,
            (Arith::Add | Arith::Sub, false, true) if zero(b) => return self,
            (Arith::Mul, true, false) if zero(self) => return b.folded_zero(ZeroFactor::Factor),
            (Arith::Mul, false, true) if zero(b) => return self.folded_zero(ZeroFactor::Factor),
            (Arith::Div, true, false) if zero(self) => {
                return b.folded_zero(ZeroFactor::Divisor);
            }
            _ => {}
        }
        Self::call(Call::Arith(o, self.arg(), b.arg()), val)
    }

    /// a ∘ s with a number s. Of a constant a, folded where on duals the dual parts stay
    /// exact zeros: a ± s always, a·s for a finite s, a/s for an s whose reciprocal is finite
    /// too.
    fn number(self, o: Arith, s: f64) -> Self {
        let val = o.apply(self.val, s);
        if self.is_const() {
            let folds = match o {
                Arith::Add | Arith::Sub => true,
                Arith::Mul => s.is_finite(),
                Arith::Div => s.is_finite() && s.recip().is_finite(),
            };
            return if folds {
                Self::constant(val)
            } else {
                Self::call(Call::Number(o, self.arg(), s), val)
            };
        }
        match o {
            Arith::Add | Arith::Sub if s == 0.0 => self,
            Arith::Mul if s == 0.0 => self.folded_zero(ZeroFactor::Factor),
            _ => Self::call(Call::Number(o, self.arg(), s), val),
        }
    }

    /// A function of one operand, `val` at the recording point, recorded also for a constant
    /// operand: on duals the real part may be computed otherwise (uⁿ as u^{n−3}·u·u·u, say),
    /// and a derivative may be infinite there (√u at 0), which the dual parts must show.
    fn unary(self, call: impl FnOnce(Arg) -> Call, val: f64) -> Self {
        Self::call(call(self.arg()), val)
    }

    /// φ(a).
    fn function(self, phi: Function) -> Self {
        self.unary(|a| Call::Function(phi, a), phi.apply(&self.val))
    }
}

/// Implements a binary operator on call traces (owned and borrowed right-hand sides, and
/// `f64`), plus the assignment forms.
macro_rules! impl_call_op {
    ($Op:ident, $op:ident, $OpAssign:ident, $op_assign:ident, $arith:expr) => {
        impl $Op for CallTrace {
            type Output = Self;
            #[inline]
            fn $op(self, rhs: Self) -> Self {
                self.arith($arith, rhs)
            }
        }

        impl<'a> $Op<&'a CallTrace> for CallTrace {
            type Output = Self;
            #[inline]
            fn $op(self, rhs: &'a Self) -> Self {
                self.arith($arith, *rhs)
            }
        }

        impl $Op<f64> for CallTrace {
            type Output = Self;
            #[inline]
            fn $op(self, rhs: f64) -> Self {
                self.number($arith, rhs)
            }
        }

        impl $OpAssign for CallTrace {
            #[inline]
            fn $op_assign(&mut self, rhs: Self) {
                *self = self.arith($arith, rhs);
            }
        }

        impl $OpAssign<f64> for CallTrace {
            #[inline]
            fn $op_assign(&mut self, rhs: f64) {
                *self = self.number($arith, rhs);
            }
        }
    };
}

impl_call_op!(Add, add, AddAssign, add_assign, Arith::Add);
impl_call_op!(Sub, sub, SubAssign, sub_assign, Arith::Sub);
impl_call_op!(Mul, mul, MulAssign, mul_assign, Arith::Mul);
impl_call_op!(Div, div, DivAssign, div_assign, Arith::Div);

/// The remainder has no rule here (it reads the values): the recording fails.
impl Rem for CallTrace {
    type Output = Self;
    fn rem(self, rhs: Self) -> Self {
        Self::fail(self.val % rhs.val)
    }
}

impl<'a> Rem<&'a CallTrace> for CallTrace {
    type Output = Self;
    fn rem(self, rhs: &'a Self) -> Self {
        self % *rhs
    }
}

impl Rem<f64> for CallTrace {
    type Output = Self;
    fn rem(self, rhs: f64) -> Self {
        Self::fail(self.val % rhs)
    }
}

impl RemAssign for CallTrace {
    fn rem_assign(&mut self, rhs: Self) {
        *self = *self % rhs;
    }
}

impl RemAssign<f64> for CallTrace {
    fn rem_assign(&mut self, rhs: f64) {
        *self = *self % rhs;
    }
}

impl Neg for CallTrace {
    type Output = Self;
    /// −a.
    fn neg(self) -> Self {
        if self.is_const() {
            Self::constant(-self.val)
        } else {
            Self::call(Call::Neg(self.value), -self.val)
        }
    }
}

impl Zero for CallTrace {
    /// The constant 0.
    fn zero() -> Self {
        Self::constant(0.0)
    }

    /// Whether the value is zero (a value read).
    fn is_zero(&self) -> bool {
        self.read() == 0.0
    }
}

impl One for CallTrace {
    /// The constant 1.
    fn one() -> Self {
        Self::constant(1.0)
    }

    /// Whether the value is one (a value read).
    fn is_one(&self) -> bool {
        self.read() == 1.0
    }
}

impl Num for CallTrace {
    type FromStrRadixErr = <f64 as Num>::FromStrRadixErr;

    /// Parses an `f64` (radices outside `2..=36` are an error) and returns the constant.
    fn from_str_radix(src: &str, radix: u32) -> Result<Self, Self::FromStrRadixErr> {
        crate::scalar::parse_f64(src, radix).map(Self::constant)
    }
}

/// Every function here decides on the value: the recording fails.
impl Signed for CallTrace {
    fn abs(&self) -> Self {
        Self::fail(self.val.abs())
    }

    fn abs_sub(&self, other: &Self) -> Self {
        Self::fail(Signed::abs_sub(&self.val, &other.val))
    }

    fn signum(&self) -> Self {
        Self::fail(Signed::signum(&self.val))
    }

    fn is_positive(&self) -> bool {
        Signed::is_positive(&self.read())
    }

    fn is_negative(&self) -> bool {
        Signed::is_negative(&self.read())
    }
}

impl Inv for CallTrace {
    type Output = Self;
    /// 1/a.
    fn inv(self) -> Self {
        self.recip()
    }
}

impl Sum for CallTrace {
    /// Σ of the values, left to right from 0.
    fn sum<I: Iterator<Item = Self>>(iter: I) -> Self {
        iter.fold(Self::zero(), |acc, x| acc + x)
    }
}

impl Product for CallTrace {
    /// Π of the values, left to right from 1.
    fn product<I: Iterator<Item = Self>>(iter: I) -> Self {
        iter.fold(Self::one(), |acc, x| acc * x)
    }
}

/// Conversions go through `f64` and give constants.
impl FromPrimitive for CallTrace {
    fn from_i64(n: i64) -> Option<Self> {
        f64::from_i64(n).map(Self::constant)
    }

    fn from_u64(n: u64) -> Option<Self> {
        f64::from_u64(n).map(Self::constant)
    }

    fn from_f64(n: f64) -> Option<Self> {
        Some(Self::constant(n))
    }
}

impl From<f64> for CallTrace {
    /// The constant `v`.
    fn from(v: f64) -> Self {
        Self::constant(v)
    }
}

impl DualStruct for CallTrace {
    type Real = f64;
    type Inner = f64;

    /// The value (a value read).
    fn re(&self) -> f64 {
        self.read()
    }

    /// The constant `inner`.
    fn from_inner(inner: &f64) -> Self {
        Self::constant(*inner)
    }
}

impl Mappable<Self> for CallTrace {
    type Output<O> = O;

    /// Applies `f` to the value itself.
    fn map_dual<M: Fn(Self) -> O, O>(self, f: M) -> O {
        f(self)
    }
}

/// Comparisons and formatting read the values.
impl PartialEq for CallTrace {
    fn eq(&self, other: &Self) -> bool {
        self.read() == other.read()
    }
}

impl PartialEq<f64> for CallTrace {
    fn eq(&self, other: &f64) -> bool {
        self.read() == *other
    }
}

impl PartialOrd for CallTrace {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        self.read().partial_cmp(&other.read())
    }
}

impl PartialOrd<f64> for CallTrace {
    fn partial_cmp(&self, other: &f64) -> Option<Ordering> {
        self.read().partial_cmp(other)
    }
}

impl fmt::Display for CallTrace {
    /// The value (a value read).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.read())
    }
}

impl fmt::Debug for CallTrace {
    /// The value and the call.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("CallTrace")
            .field("val", &self.val)
            .field("value", &self.value)
            .finish()
    }
}

impl DualNum for CallTrace {
    type Primitive = f64;

    /// A call trace carries no derivative (the dual levels above it do).
    const NDERIV: usize = 0;

    type InnerDual = f64;

    /// The constant `re`.
    fn from_re(re: f64) -> Self {
        Self::constant(re)
    }

    /// `scale` has no rule here: on `Dual<T>` it multiplies by a T, not by a number, and
    /// that T cannot be made from an `f64` for every scalar. The recording fails.
    fn scale(self, factor: &f64) -> Self {
        Self::fail(self.val * factor)
    }

    fn recip(&self) -> Self {
        self.function(Function::Recip)
    }

    fn powi(&self, n: i32) -> Self {
        self.unary(|a| Call::Powi(a, n), self.val.powi(n))
    }

    fn powf(&self, s: f64) -> Self {
        self.unary(|a| Call::Powf(a, s), DualNum::powf(&self.val, s))
    }

    fn sqrt(&self) -> Self {
        self.function(Function::Sqrt)
    }

    fn cbrt(&self) -> Self {
        self.function(Function::Cbrt)
    }

    fn exp(&self) -> Self {
        self.function(Function::Exp)
    }

    fn exp2(&self) -> Self {
        self.function(Function::Exp2)
    }

    fn exp_m1(&self) -> Self {
        self.function(Function::ExpM1)
    }

    fn ln(&self) -> Self {
        self.function(Function::Ln)
    }

    fn log(&self, base: f64) -> Self {
        self.unary(|a| Call::Log(a, base), DualNum::log(&self.val, base))
    }

    fn log2(&self) -> Self {
        self.function(Function::Log2)
    }

    fn log10(&self) -> Self {
        self.function(Function::Log10)
    }

    fn ln_1p(&self) -> Self {
        self.function(Function::Ln1p)
    }

    fn sin(&self) -> Self {
        self.function(Function::Sin)
    }

    fn cos(&self) -> Self {
        self.function(Function::Cos)
    }

    fn tan(&self) -> Self {
        self.function(Function::Tan)
    }

    fn sin_cos(&self) -> (Self, Self) {
        let (s, c) = DualNum::sin_cos(&self.val);
        let sine = Self::call(Call::SinCos(self.arg()), s);
        let cosine = Self {
            val: c,
            value: sine.value.saturating_add(1),
        };
        (sine, cosine)
    }

    fn asin(&self) -> Self {
        self.function(Function::Asin)
    }

    fn acos(&self) -> Self {
        self.function(Function::Acos)
    }

    fn atan(&self) -> Self {
        self.function(Function::Atan)
    }

    /// atan2 decides on the values (as on the tape): the recording fails.
    fn atan2(&self, other: Self) -> Self {
        Self::fail(self.val.atan2(other.val))
    }

    fn sinh(&self) -> Self {
        self.function(Function::Sinh)
    }

    fn cosh(&self) -> Self {
        self.function(Function::Cosh)
    }

    fn tanh(&self) -> Self {
        self.function(Function::Tanh)
    }

    fn asinh(&self) -> Self {
        self.function(Function::Asinh)
    }

    fn acosh(&self) -> Self {
        self.function(Function::Acosh)
    }

    fn atanh(&self) -> Self {
        self.function(Function::Atanh)
    }

    /// j₀ has no rule here: the recording fails.
    fn sph_j0(&self) -> Self {
        Self::fail(self.val.sph_j0())
    }

    /// j₁ has no rule here: the recording fails.
    fn sph_j1(&self) -> Self {
        Self::fail(self.val.sph_j1())
    }

    /// j₂ has no rule here: the recording fails.
    fn sph_j2(&self) -> Self {
        Self::fail(self.val.sph_j2())
    }
}
