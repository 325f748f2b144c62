//! Truncated Taylor polynomials ("jets") usable as a [`num_dual::DualNum`] scalar.
//!
//! A [`Jet<T, N>`] holds the Taylor coefficients of a(t) = Σ_{k=0}^{deg} a_k t^k with room
//! for `N` coefficients. Arithmetic and the elementary functions propagate the coefficients
//! with the recurrences of Griewank & Walther, *Evaluating Derivatives* (2nd ed., ch. 13).
//! That lets model code generic over `S: DualNum<Primitive = f64> + Copy` run on truncated
//! Taylor polynomials without changes.
//!
//! * **Working degree.** `deg` is the number of *known* coefficients minus one. Binary
//!   operations return `deg = max(a.deg, b.deg)`. Unary functions keep the degree. Stored
//!   coefficients above `deg` are always zero, and no operation reads them.
//! * **Cost.** Every loop stops at the working degree, so an operation costs O(deg²)
//!   coefficient operations, however large `N` is.
//! * **Coefficients.** `T` is `f64` or a num-dual type such as [`num_dual::Dual64`]. The
//!   extra dual level then carries derivatives of all Taylor coefficients, e.g. with respect
//!   to an initial value or a parameter.
//! * **No panics.** Arguments out of range are clamped or give `None`. Values outside a
//!   function's domain give NaN coefficients, as `f64` does.

use num_dual::{DualNum, DualStruct, Mappable};
use num_traits::{FromPrimitive, Inv, Num, One, Signed, Zero};
use std::cmp::Ordering;
use std::f64::consts::{LN_2, LN_10};
use std::fmt;
use std::iter::{Product, Sum};
use std::ops::{
    Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Rem, RemAssign, Sub, SubAssign,
};

/// A truncated Taylor polynomial a(t) = Σ_{k=0}^{deg} a_k t^k (a "jet"), with room for `N`
/// coefficients.
///
/// Invariants: `deg < N`, and every coefficient above `deg` is zero. `N` must be at least 1;
/// `Jet<T, 0>` is rejected at compile time as soon as a jet is built.
///
/// Comparisons (`==`, `<`, …), [`Signed::abs`], [`Signed::signum`], [`Signed::is_positive`],
/// [`Signed::is_negative`], [`Zero::is_zero`] and [`One::is_one`] look only at the primal
/// value `a_0.re()`, as num-dual does. Generic code therefore takes the same branches it
/// would take on `f64`.
#[derive(Copy, Clone, Debug)]
pub struct Jet<T, const N: usize> {
    coeffs: [T; N],
    deg: usize,
}

/// Cauchy-product term Σ_j a_j b_{k−j}, summed over `lo ≤ j ≤ k` where both indices fall
/// inside the slices.
#[inline]
fn conv<T: DualNum<Primitive = f64> + Copy>(a: &[T], b: &[T], k: usize, lo: usize) -> T {
    let lo = lo.max((k + 1).saturating_sub(b.len()));
    a.iter()
        .enumerate()
        .take(k + 1)
        .skip(lo)
        .map(|(j, &aj)| aj * b[k - j])
        .sum()
}

/// Weighted Cauchy-product term Σ_j j·a_j b_{k−j}, summed over `lo ≤ j ≤ k` where both
/// indices fall inside the slices.
#[inline]
fn conv_weighted<T: DualNum<Primitive = f64> + Copy>(a: &[T], b: &[T], k: usize, lo: usize) -> T {
    let lo = lo.max((k + 1).saturating_sub(b.len()));
    a.iter()
        .enumerate()
        .take(k + 1)
        .skip(lo)
        .map(|(j, &aj)| aj * b[k - j] * j as f64)
        .sum()
}

impl<T: DualNum<Primitive = f64> + Copy, const N: usize> Jet<T, N> {
    /// The zero jet with working degree `deg` (clamped to `N − 1`).
    #[inline]
    fn zeroed(deg: usize) -> Self {
        const { assert!(N > 0, "a Jet needs room for at least one coefficient") };
        Self {
            coeffs: [T::zero(); N],
            deg: deg.min(N - 1),
        }
    }

    /// The constant jet a(t) = v, i.e. a_0 = v, with degree 0.
    #[inline]
    pub fn constant(v: T) -> Self {
        let mut jet = Self::zeroed(0);
        jet.coeffs[0] = v;
        jet
    }

    /// The independent variable t ↦ value + t, i.e. a_0 = value and a_1 = 1, with working
    /// degree `deg` clamped to `N − 1`.
    ///
    /// At working degree 0 (requested, or forced by `N = 1`) only a_0 is stored, so the
    /// result is the constant `value`.
    #[inline]
    pub fn variable(value: T, deg: usize) -> Self {
        let mut jet = Self::zeroed(deg);
        jet.coeffs[0] = value;
        if jet.deg >= 1 {
            jet.coeffs[1] = T::one();
        }
        jet
    }

    /// The jet with coefficients a_k = c\[k\] and degree `c.len() − 1`.
    ///
    /// Returns `None` if `c` is empty or has more than `N` entries.
    pub fn from_coeffs(c: &[T]) -> Option<Self> {
        let deg = c.len().checked_sub(1)?;
        if c.len() > N {
            return None;
        }
        let mut jet = Self::zeroed(deg);
        jet.coeffs[..c.len()].copy_from_slice(c);
        Some(jet)
    }

    /// The coefficient a_k. It is zero for `k > deg`, which includes `k ≥ N`.
    #[inline]
    pub fn coeff(&self, k: usize) -> T {
        self.coeffs().get(k).copied().unwrap_or_else(T::zero)
    }

    /// The known coefficients a_0, …, a_deg (`deg + 1` of them).
    #[inline]
    pub fn coeffs(&self) -> &[T] {
        &self.coeffs[..=self.deg]
    }

    /// The working degree: the number of known coefficients minus one.
    #[inline]
    pub fn degree(&self) -> usize {
        self.deg
    }

    /// Changes the working degree to `d`, clamped to `N − 1`.
    ///
    /// Raising the degree adds zero coefficients. Lowering it truncates: coefficients above
    /// `d` are set to zero.
    #[inline]
    pub fn with_degree(mut self, d: usize) -> Self {
        let d = d.min(N - 1);
        let hi = self.deg.max(d);
        for c in self
            .coeffs
            .iter_mut()
            .take(hi + 1)
            .skip(d.min(self.deg) + 1)
        {
            *c = T::zero();
        }
        self.deg = d;
        self
    }

    /// The capacity `N`: the largest number of coefficients a jet can hold.
    #[inline]
    pub const fn capacity() -> usize {
        N
    }

    /// The time derivative d/dt. Coefficient k is (k + 1)·a_{k+1}, and the degree becomes
    /// `deg − 1` (0 for a constant, whose derivative is zero).
    #[inline]
    pub fn derivative(&self) -> Self {
        let mut d = Self::zeroed(self.deg.saturating_sub(1));
        for (k, (dk, &a)) in d
            .coeffs
            .iter_mut()
            .zip(&self.coeffs[1..=self.deg])
            .enumerate()
        {
            *dk = a * (k + 1) as f64;
        }
        d
    }

    /// The antiderivative ∫_0^t a(s) ds + a0. Coefficient 0 is `a0` and coefficient k + 1 is
    /// a_k / (k + 1). The degree becomes `deg + 1`, clamped to `N − 1`; at full capacity the
    /// top coefficient is dropped.
    #[inline]
    pub fn integral(&self, a0: T) -> Self {
        let mut v = Self::zeroed(self.deg + 1);
        v.coeffs[0] = a0;
        for (k, (vk, &a)) in v.coeffs[1..=v.deg]
            .iter_mut()
            .zip(self.coeffs())
            .enumerate()
        {
            *vk = a / (k + 1) as f64;
        }
        v
    }

    /// Applies `f` to each known coefficient.
    #[inline]
    fn map_coeffs(mut self, f: impl Fn(T) -> T) -> Self {
        for c in &mut self.coeffs[..=self.deg] {
            *c = f(*c);
        }
        self
    }

    /// c = a + b: c_k = a_k + b_k.
    #[inline]
    fn add_ref(&self, other: &Self) -> Self {
        let mut c = self.with_degree(self.deg.max(other.deg));
        for (ck, &bk) in c.coeffs.iter_mut().zip(other.coeffs()) {
            *ck += bk;
        }
        c
    }

    /// c = a − b: c_k = a_k − b_k.
    #[inline]
    fn sub_ref(&self, other: &Self) -> Self {
        let mut c = self.with_degree(self.deg.max(other.deg));
        for (ck, &bk) in c.coeffs.iter_mut().zip(other.coeffs()) {
            *ck -= bk;
        }
        c
    }

    /// c = a·b: c_k = Σ_{j=0}^{k} a_j b_{k−j}.
    fn mul_ref(&self, other: &Self) -> Self {
        let (a, b) = (self.coeffs(), other.coeffs());
        let d = self.deg.max(other.deg);
        let mut c = Self::zeroed(d);
        for (k, ck) in c.coeffs.iter_mut().enumerate().take(d + 1) {
            *ck = conv(a, b, k, 0);
        }
        c
    }

    /// c = a/b: c_k = (a_k − Σ_{j=1}^{k} b_j c_{k−j}) / b_0.
    fn div_ref(&self, other: &Self) -> Self {
        let b = other.coeffs();
        let d = self.deg.max(other.deg);
        let mut c = Self::zeroed(d);
        for k in 0..=d {
            let s = conv(b, &c.coeffs[..k], k, 1);
            c.coeffs[k] = (self.coeff(k) - s) / b[0];
        }
        c
    }

    /// a % b = a − trunc(a_0/b_0)·b. The primal value is then adjusted by a rounding-level
    /// correction so that it equals `a_0.re() % b_0.re()` exactly.
    fn rem_ref(&self, other: &Self) -> Self {
        let (a0, b0) = (self.re(), other.re());
        let mut r = self.sub_ref(&other.mul_scalar((a0 / b0).trunc()));
        let correction = a0 % b0 - r.coeffs[0].re();
        r.coeffs[0] += correction;
        r
    }

    /// a + s: only a_0 changes.
    #[inline]
    fn add_scalar(mut self, s: f64) -> Self {
        self.coeffs[0] += s;
        self
    }

    /// a − s: only a_0 changes.
    #[inline]
    fn sub_scalar(mut self, s: f64) -> Self {
        self.coeffs[0] -= s;
        self
    }

    /// a·s: every coefficient is multiplied by s.
    #[inline]
    fn mul_scalar(self, s: f64) -> Self {
        self.map_coeffs(|c| c * s)
    }

    /// a/s: every coefficient is divided by s.
    #[inline]
    fn div_scalar(self, s: f64) -> Self {
        self.map_coeffs(|c| c / s)
    }

    /// a % s = a − trunc(a_0/s)·s: only a_0 changes, and it becomes exactly
    /// `a_0 + (a_0.re() % s − a_0.re())`.
    #[inline]
    fn rem_scalar(mut self, s: f64) -> Self {
        let a0 = self.re();
        self.coeffs[0] += a0 % s - a0;
        self
    }

    /// Divides coefficients 1..=deg by `s` and leaves a_0 alone.
    #[inline]
    fn div_tail(mut self, s: f64) -> Self {
        for c in &mut self.coeffs[1..=self.deg] {
            *c = *c / s;
        }
        self
    }

    /// v = exp(s·u) with v_0 = `v0` and v_k = (s/k) Σ_{j=1}^{k} j u_j v_{k−j}.
    fn exp_rec(&self, v0: T, s: f64) -> Self {
        let u = self.coeffs();
        let mut v = Self::zeroed(self.deg);
        v.coeffs[0] = v0;
        for k in 1..=self.deg {
            v.coeffs[k] = conv_weighted(u, &v.coeffs[..k], k, 1) * s / k as f64;
        }
        v
    }

    /// v = ln(u) with v_0 = `v0`, using `u0` for the constant coefficient of u:
    /// v_k = (u_k − (1/k) Σ_{j=1}^{k−1} j v_j u_{k−j}) / u0.
    fn ln_rec(&self, u0: T, v0: T) -> Self {
        let u = self.coeffs();
        let mut v = Self::zeroed(self.deg);
        v.coeffs[0] = v0;
        for k in 1..=self.deg {
            let s = conv_weighted(&v.coeffs[..k], u, k, 1) / k as f64;
            v.coeffs[k] = (u[k] - s) / u0;
        }
        v
    }

    /// (s, c) = (sin u, cos u) when `sign = −1`, or (sinh u, cosh u) when `sign = +1`:
    /// s_k = (1/k) Σ_{j=1}^{k} j u_j c_{k−j} and c_k = (sign/k) Σ_{j=1}^{k} j u_j s_{k−j}.
    fn sin_cos_rec(&self, s0: T, c0: T, sign: f64) -> (Self, Self) {
        let u = self.coeffs();
        let mut s = Self::zeroed(self.deg);
        let mut c = Self::zeroed(self.deg);
        s.coeffs[0] = s0;
        c.coeffs[0] = c0;
        for k in 1..=self.deg {
            let sk = conv_weighted(u, &c.coeffs[..k], k, 1) / k as f64;
            let ck = conv_weighted(u, &s.coeffs[..k], k, 1) * sign / k as f64;
            s.coeffs[k] = sk;
            c.coeffs[k] = ck;
        }
        (s, c)
    }

    /// v = tan u (`sign = +1`) or tanh u (`sign = −1`) with w = 1 + sign·v²:
    /// v_k = (1/k) Σ_{j=1}^{k} j u_j w_{k−j} and w_k = sign·Σ_{j=0}^{k} v_j v_{k−j} (+1 at k = 0).
    fn tan_rec(&self, v0: T, sign: f64) -> Self {
        let u = self.coeffs();
        let mut v = Self::zeroed(self.deg);
        let mut w = [T::zero(); N];
        v.coeffs[0] = v0;
        w[0] = v0 * v0 * sign + 1.0;
        for k in 1..=self.deg {
            v.coeffs[k] = conv_weighted(u, &w[..k], k, 1) / k as f64;
            if k < self.deg {
                let vk = &v.coeffs[..=k];
                w[k] = conv(vk, vk, k, 0) * sign;
            }
        }
        v
    }

    /// v = u^a with v_0 = `v0`:
    /// v_k = (1/(k u_0)) Σ_{j=0}^{k−1} (a(k−j) − j) u_{k−j} v_j.
    fn pow_rec(&self, v0: T, a: f64) -> Self {
        let u = self.coeffs();
        let mut v = Self::zeroed(self.deg);
        v.coeffs[0] = v0;
        for k in 1..=self.deg {
            let s: T = v.coeffs[..k]
                .iter()
                .enumerate()
                .map(|(j, &vj)| u[k - j] * vj * (a * (k - j) as f64 - j as f64))
                .sum();
            v.coeffs[k] = s / (u[0] * k as f64);
        }
        v
    }

    /// uⁿ by binary exponentiation of jet products (exact wherever the products are, u_0 = 0
    /// included); u⁰ is 1 at the working degree.
    fn pow_u32(&self, mut n: u32) -> Self {
        let mut acc = Self::one().with_degree(self.deg);
        let mut base = *self;
        while n > 0 {
            if n & 1 == 1 {
                acc = acc.mul_ref(&base);
            }
            n >>= 1;
            if n > 0 {
                base = base.mul_ref(&base);
            }
        }
        acc
    }

    /// v = f(u) computed from its derivative: v = v_0 + ∫ u'(t)·q(t) dt with q = f'(u).
    /// `dfdu` receives u at degree `deg − 1`.
    fn through_derivative(&self, v0: T, dfdu: impl FnOnce(Self) -> Self) -> Self {
        match self.deg.checked_sub(1) {
            None => Self::constant(v0),
            Some(d) => self
                .derivative()
                .mul_ref(&dfdu(self.with_degree(d)))
                .integral(v0),
        }
    }

    /// G_n(u²), where j_n(x) = xⁿ G_n(x²) and G_n(y) = Σ_i g_i yⁱ has g_0 = 1/(2n+1)!! and
    /// g_i/g_{i−1} = −1/(2i(2n+2i+1)). Used when u_0.re() = 0.
    ///
    /// With u_0 nilpotent, y = u² lies in the square of the ideal generated by t and the dual
    /// parts of `T`, where at most `T::NDERIV` dual factors can be nonzero together. The series
    /// therefore ends at i = (deg + NDERIV)/2. The i-th Horner step is needed only up to
    /// degree min(deg, deg + NDERIV − 2i), so the cost is about deg³/12 coefficient products.
    fn sph_series(&self, n: usize) -> Self {
        let d = self.deg;
        let y = self.mul_ref(self);
        let m = (d + T::NDERIV) / 2;
        let mut p = Self::one();
        for i in (1..=m).rev() {
            let e = d.min(d + T::NDERIV + 2 - 2 * i);
            let ratio = -1.0 / (2 * i * (2 * n + 2 * i + 1)) as f64;
            p = p
                .with_degree(e)
                .mul_ref(&y.with_degree(e))
                .mul_scalar(ratio)
                .add_scalar(1.0);
        }
        let g0 = (1..=n).map(|l| (2 * l + 1) as f64).product::<f64>().recip();
        p.with_degree(d).mul_scalar(g0)
    }
}

/// Implements a binary operator for all owned/borrowed combinations, plus its assignment
/// form.
macro_rules! impl_binop {
    ($Op:ident, $op:ident, $OpAssign:ident, $op_assign:ident, $inner:ident) => {
        impl<T: DualNum<Primitive = f64> + Copy, const N: usize> $Op for Jet<T, N> {
            type Output = Self;
            #[inline]
            fn $op(self, rhs: Self) -> Self {
                self.$inner(&rhs)
            }
        }

        impl<'a, T: DualNum<Primitive = f64> + Copy, const N: usize> $Op<&'a Jet<T, N>>
            for Jet<T, N>
        {
            type Output = Self;
            #[inline]
            fn $op(self, rhs: &'a Self) -> Self {
                self.$inner(rhs)
            }
        }

        impl<T: DualNum<Primitive = f64> + Copy, const N: usize> $Op<Jet<T, N>> for &Jet<T, N> {
            type Output = Jet<T, N>;
            #[inline]
            fn $op(self, rhs: Jet<T, N>) -> Jet<T, N> {
                self.$inner(&rhs)
            }
        }

        impl<'a, T: DualNum<Primitive = f64> + Copy, const N: usize> $Op<&'a Jet<T, N>>
            for &Jet<T, N>
        {
            type Output = Jet<T, N>;
            #[inline]
            fn $op(self, rhs: &'a Jet<T, N>) -> Jet<T, N> {
                self.$inner(rhs)
            }
        }

        impl<T: DualNum<Primitive = f64> + Copy, const N: usize> $OpAssign for Jet<T, N> {
            #[inline]
            fn $op_assign(&mut self, rhs: Self) {
                *self = self.$inner(&rhs);
            }
        }
    };
}

impl_binop!(Add, add, AddAssign, add_assign, add_ref);
impl_binop!(Sub, sub, SubAssign, sub_assign, sub_ref);
impl_binop!(Mul, mul, MulAssign, mul_assign, mul_ref);
impl_binop!(Div, div, DivAssign, div_assign, div_ref);
impl_binop!(Rem, rem, RemAssign, rem_assign, rem_ref);

/// Implements an operator with an `f64` right-hand side, plus its assignment form.
macro_rules! impl_scalar_op {
    ($Op:ident, $op:ident, $OpAssign:ident, $op_assign:ident, $inner:ident) => {
        impl<T: DualNum<Primitive = f64> + Copy, const N: usize> $Op<f64> for Jet<T, N> {
            type Output = Self;
            #[inline]
            fn $op(self, rhs: f64) -> Self {
                self.$inner(rhs)
            }
        }

        impl<T: DualNum<Primitive = f64> + Copy, const N: usize> $OpAssign<f64> for Jet<T, N> {
            #[inline]
            fn $op_assign(&mut self, rhs: f64) {
                *self = self.$inner(rhs);
            }
        }
    };
}

impl_scalar_op!(Add, add, AddAssign, add_assign, add_scalar);
impl_scalar_op!(Sub, sub, SubAssign, sub_assign, sub_scalar);
impl_scalar_op!(Mul, mul, MulAssign, mul_assign, mul_scalar);
impl_scalar_op!(Div, div, DivAssign, div_assign, div_scalar);
impl_scalar_op!(Rem, rem, RemAssign, rem_assign, rem_scalar);

impl<T: DualNum<Primitive = f64> + Copy, const N: usize> Neg for Jet<T, N> {
    type Output = Self;
    /// −a: every coefficient is negated.
    #[inline]
    fn neg(self) -> Self {
        self.map_coeffs(|c| -c)
    }
}

impl<T: DualNum<Primitive = f64> + Copy, const N: usize> Neg for &Jet<T, N> {
    type Output = Jet<T, N>;
    /// −a: every coefficient is negated.
    #[inline]
    fn neg(self) -> Jet<T, N> {
        -*self
    }
}

impl<T: DualNum<Primitive = f64> + Copy, const N: usize> Zero for Jet<T, N> {
    /// The constant 0.
    #[inline]
    fn zero() -> Self {
        Self::constant(T::zero())
    }

    /// Whether the primal value is zero (num-dual convention; higher coefficients are not
    /// inspected).
    #[inline]
    fn is_zero(&self) -> bool {
        self.coeffs[0].is_zero()
    }
}

impl<T: DualNum<Primitive = f64> + Copy, const N: usize> One for Jet<T, N> {
    /// The constant 1.
    #[inline]
    fn one() -> Self {
        Self::constant(T::one())
    }

    /// Whether the primal value is one (num-dual convention; higher coefficients are not
    /// inspected).
    #[inline]
    fn is_one(&self) -> bool {
        self.coeffs[0].is_one()
    }
}

impl<T: DualNum<Primitive = f64> + Copy, const N: usize> Num for Jet<T, N> {
    type FromStrRadixErr = <f64 as Num>::FromStrRadixErr;

    /// Parses an `f64` with [`Num::from_str_radix`] and returns the constant jet. Radices
    /// outside `2..=36`, which would make the `f64` parser panic, return an error instead.
    fn from_str_radix(src: &str, radix: u32) -> Result<Self, Self::FromStrRadixErr> {
        let (src, radix) = if (2..=36).contains(&radix) {
            (src, radix)
        } else {
            ("unsupported radix", 10)
        };
        <f64 as Num>::from_str_radix(src, radix).map(Self::from)
    }
}

impl<T: DualNum<Primitive = f64> + Copy, const N: usize> Signed for Jet<T, N> {
    /// |a| = a if a_0 ≥ 0, otherwise −a (decided on the primal value).
    #[inline]
    fn abs(&self) -> Self {
        if self.re() >= 0.0 { *self } else { -*self }
    }

    /// a − b if a_0 > b_0, otherwise zero (at the common working degree).
    #[inline]
    fn abs_sub(&self, other: &Self) -> Self {
        if self.re() > other.re() {
            self - other
        } else {
            Self::zero().with_degree(self.deg.max(other.deg))
        }
    }

    /// The constant jet sign(a_0), computed with `T::signum`, at the working degree; all
    /// higher coefficients are zero.
    #[inline]
    fn signum(&self) -> Self {
        Self::constant(self.coeffs[0].signum()).with_degree(self.deg)
    }

    /// Whether a_0 is positive.
    #[inline]
    fn is_positive(&self) -> bool {
        self.coeffs[0].is_positive()
    }

    /// Whether a_0 is negative.
    #[inline]
    fn is_negative(&self) -> bool {
        self.coeffs[0].is_negative()
    }
}

impl<T: DualNum<Primitive = f64> + Copy, const N: usize> Inv for Jet<T, N> {
    type Output = Self;
    /// 1/a, see [`DualNum::recip`].
    #[inline]
    fn inv(self) -> Self {
        self.recip()
    }
}

impl<T: DualNum<Primitive = f64> + Copy, const N: usize> Sum for Jet<T, N> {
    /// Σ of the jets (0 for an empty iterator).
    #[inline]
    fn sum<I: Iterator<Item = Self>>(iter: I) -> Self {
        iter.fold(Self::zero(), |acc, x| acc + x)
    }
}

impl<'a, T: DualNum<Primitive = f64> + Copy, const N: usize> Sum<&'a Jet<T, N>> for Jet<T, N> {
    /// Σ of the jets (0 for an empty iterator).
    #[inline]
    fn sum<I: Iterator<Item = &'a Self>>(iter: I) -> Self {
        iter.fold(Self::zero(), |acc, x| acc + x)
    }
}

impl<T: DualNum<Primitive = f64> + Copy, const N: usize> Product for Jet<T, N> {
    /// Π of the jets (1 for an empty iterator).
    #[inline]
    fn product<I: Iterator<Item = Self>>(iter: I) -> Self {
        iter.fold(Self::one(), |acc, x| acc * x)
    }
}

impl<'a, T: DualNum<Primitive = f64> + Copy, const N: usize> Product<&'a Jet<T, N>> for Jet<T, N> {
    /// Π of the jets (1 for an empty iterator).
    #[inline]
    fn product<I: Iterator<Item = &'a Self>>(iter: I) -> Self {
        iter.fold(Self::one(), |acc, x| acc * x)
    }
}

impl<T: DualNum<Primitive = f64> + Copy, const N: usize> FromPrimitive for Jet<T, N> {
    #[inline]
    fn from_i64(n: i64) -> Option<Self> {
        f64::from_i64(n).map(Self::from)
    }

    #[inline]
    fn from_u64(n: u64) -> Option<Self> {
        f64::from_u64(n).map(Self::from)
    }

    #[inline]
    fn from_i128(n: i128) -> Option<Self> {
        f64::from_i128(n).map(Self::from)
    }

    #[inline]
    fn from_u128(n: u128) -> Option<Self> {
        f64::from_u128(n).map(Self::from)
    }

    #[inline]
    fn from_f32(n: f32) -> Option<Self> {
        f64::from_f32(n).map(Self::from)
    }

    #[inline]
    fn from_f64(n: f64) -> Option<Self> {
        Some(Self::from(n))
    }
}

impl<T: DualNum<Primitive = f64> + Copy, const N: usize> From<f64> for Jet<T, N> {
    /// The constant jet with value `v`.
    #[inline]
    fn from(v: f64) -> Self {
        Self::constant(T::from(v))
    }
}

impl<T: DualNum<Primitive = f64> + Copy, const N: usize> DualStruct for Jet<T, N> {
    type Real = f64;
    type Inner = T;

    /// The primal value a_0.re().
    #[inline]
    fn re(&self) -> f64 {
        self.coeffs[0].re()
    }

    /// The constant jet with value `inner`.
    #[inline]
    fn from_inner(inner: &T) -> Self {
        Self::constant(*inner)
    }
}

impl<T: DualNum<Primitive = f64> + Copy, const N: usize> Mappable<Self> for Jet<T, N> {
    type Output<O> = O;

    /// Applies `f` to the jet itself.
    #[inline]
    fn map_dual<M: Fn(Self) -> O, O>(self, f: M) -> O {
        f(self)
    }
}

impl<T: DualNum<Primitive = f64> + Copy, const N: usize> PartialEq for Jet<T, N> {
    /// Compares the primal values a_0.re().
    #[inline]
    fn eq(&self, other: &Self) -> bool {
        self.re() == other.re()
    }
}

impl<T: DualNum<Primitive = f64> + Copy, const N: usize> PartialEq<f64> for Jet<T, N> {
    /// Compares the primal value a_0.re() with `other`.
    #[inline]
    fn eq(&self, other: &f64) -> bool {
        self.re() == *other
    }
}

impl<T: DualNum<Primitive = f64> + Copy, const N: usize> PartialOrd for Jet<T, N> {
    /// Orders by the primal values a_0.re().
    #[inline]
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        self.re().partial_cmp(&other.re())
    }
}

impl<T: DualNum<Primitive = f64> + Copy, const N: usize> PartialOrd<f64> for Jet<T, N> {
    /// Orders the primal value a_0.re() against `other`.
    #[inline]
    fn partial_cmp(&self, other: &f64) -> Option<Ordering> {
        self.re().partial_cmp(other)
    }
}

impl<T: DualNum<Primitive = f64> + Copy, const N: usize> fmt::Display for Jet<T, N> {
    /// Writes the polynomial as `a_0 + a_1t + a_2t^2 + …` up to the working degree, e.g.
    /// `1 - 2t + 3t^2`. Coefficients that are themselves dual numbers go in parentheses.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (k, c) in self.coeffs().iter().enumerate() {
            if T::NDERIV == 0 {
                let v = c.re();
                match (k, v < 0.0) {
                    (0, _) => write!(f, "{v}")?,
                    (_, true) => write!(f, " - {}", -v)?,
                    (_, false) => write!(f, " + {v}")?,
                }
            } else if k == 0 {
                write!(f, "({c})")?;
            } else {
                write!(f, " + ({c})")?;
            }
            match k {
                0 => {}
                1 => f.write_str("t")?,
                _ => write!(f, "t^{k}")?,
            }
        }
        Ok(())
    }
}

impl<T: DualNum<Primitive = f64> + Copy, const N: usize> DualNum for Jet<T, N> {
    type Primitive = f64;

    /// The dual level of `T` plus the N − 1 Taylor orders of the jet.
    const NDERIV: usize = T::NDERIV + N - 1;

    type InnerDual = T;

    /// The constant jet with value `re`.
    #[inline]
    fn from_re(re: T) -> Self {
        Self::constant(re)
    }

    /// Every known coefficient times `factor`.
    #[inline]
    fn scale(self, factor: &T) -> Self {
        self.map_coeffs(|c| c * *factor)
    }

    /// c = 1/b: c_0 = 1/b_0, c_k = −(Σ_{j=1}^{k} b_j c_{k−j}) / b_0.
    #[inline]
    fn recip(&self) -> Self {
        Self::one().div_ref(self)
    }

    /// uⁿ: 1 for n = 0 (at the working degree); binary exponentiation of products for n > 0
    /// (exact at u_0 = 0); recip(u^|n|) for n < 0.
    fn powi(&self, n: i32) -> Self {
        let p = self.pow_u32(n.unsigned_abs());
        if n < 0 { p.recip() } else { p }
    }

    /// uᵃ: 1 for a = 0, [`DualNum::powi`] for integer a, and otherwise v_0 = u_0ᵃ,
    /// v_k = (1/(k u_0)) Σ_{j=0}^{k−1} (a(k−j) − j) u_{k−j} v_j. At u_0 = 0 with non-integer
    /// a, the coefficients above the first are NaN or infinite.
    fn powf(&self, a: f64) -> Self {
        if a.fract() == 0.0 && a.abs() <= f64::from(i32::MAX) {
            self.powi(a as i32)
        } else {
            self.pow_rec(self.coeffs[0].powf(a), a)
        }
    }

    /// v = √u: v_0 = √u_0, v_k = (u_k − Σ_{j=1}^{k−1} v_j v_{k−j}) / (2 v_0).
    fn sqrt(&self) -> Self {
        let u = self.coeffs();
        let mut v = Self::zeroed(self.deg);
        v.coeffs[0] = u[0].sqrt();
        let two_v0 = v.coeffs[0] * 2.0;
        for k in 1..=self.deg {
            let s = conv(&v.coeffs[..k], &v.coeffs[..k], k, 1);
            v.coeffs[k] = (u[k] - s) / two_v0;
        }
        v
    }

    /// v = ∛u (real cube root, also for u_0 < 0): v_0 = u_0.cbrt() and the powf recurrence
    /// with a = 1/3.
    fn cbrt(&self) -> Self {
        self.pow_rec(self.coeffs[0].cbrt(), 1.0 / 3.0)
    }

    /// v = exp u: v_0 = exp u_0, v_k = (1/k) Σ_{j=1}^{k} j u_j v_{k−j}.
    fn exp(&self) -> Self {
        self.exp_rec(self.coeffs[0].exp(), 1.0)
    }

    /// v = 2ᵘ = exp(u ln 2): v_0 = exp2 u_0, v_k = (ln 2/k) Σ_{j=1}^{k} j u_j v_{k−j}.
    fn exp2(&self) -> Self {
        self.exp_rec(self.coeffs[0].exp2(), LN_2)
    }

    /// v = exp u − 1: v_0 = exp_m1 u_0, with the higher coefficients of exp u.
    fn exp_m1(&self) -> Self {
        let mut v = self.exp_rec(self.coeffs[0].exp(), 1.0);
        v.coeffs[0] = self.coeffs[0].exp_m1();
        v
    }

    /// v = ln u: v_0 = ln u_0, v_k = (u_k − (1/k) Σ_{j=1}^{k−1} j v_j u_{k−j}) / u_0.
    fn ln(&self) -> Self {
        self.ln_rec(self.coeffs[0], self.coeffs[0].ln())
    }

    /// log_b u: v_0 = log_b u_0, and v_k = (ln u)_k / ln b for k ≥ 1.
    fn log(&self, base: f64) -> Self {
        self.ln_rec(self.coeffs[0], self.coeffs[0].log(base))
            .div_tail(base.ln())
    }

    /// log₂ u: v_0 = log₂ u_0, and v_k = (ln u)_k / ln 2 for k ≥ 1.
    fn log2(&self) -> Self {
        self.ln_rec(self.coeffs[0], self.coeffs[0].log2())
            .div_tail(LN_2)
    }

    /// log₁₀ u: v_0 = log₁₀ u_0, and v_k = (ln u)_k / ln 10 for k ≥ 1.
    fn log10(&self) -> Self {
        self.ln_rec(self.coeffs[0], self.coeffs[0].log10())
            .div_tail(LN_10)
    }

    /// v = ln(1 + u): v_0 = ln_1p u_0, and the ln recurrence with 1 + u_0 in place of u_0.
    fn ln_1p(&self) -> Self {
        self.ln_rec(self.coeffs[0] + 1.0, self.coeffs[0].ln_1p())
    }

    /// sin u, from [`DualNum::sin_cos`].
    #[inline]
    fn sin(&self) -> Self {
        self.sin_cos().0
    }

    /// cos u, from [`DualNum::sin_cos`].
    #[inline]
    fn cos(&self) -> Self {
        self.sin_cos().1
    }

    /// v = tan u with w = 1 + v²: v_0 = tan u_0, v_k = (1/k) Σ_{j=1}^{k} j u_j w_{k−j},
    /// w_k = Σ_{j=0}^{k} v_j v_{k−j} (+1 at k = 0).
    fn tan(&self) -> Self {
        self.tan_rec(self.coeffs[0].tan(), 1.0)
    }

    /// (s, c) = (sin u, cos u): s_k = (1/k) Σ_{j=1}^{k} j u_j c_{k−j},
    /// c_k = −(1/k) Σ_{j=1}^{k} j u_j s_{k−j}.
    fn sin_cos(&self) -> (Self, Self) {
        let (s0, c0) = self.coeffs[0].sin_cos();
        self.sin_cos_rec(s0, c0, -1.0)
    }

    /// asin u = asin u_0 + ∫ u' / √(1 − u²) dt.
    fn asin(&self) -> Self {
        self.through_derivative(self.coeffs[0].asin(), |u| {
            (Self::one() - u * u).sqrt().recip()
        })
    }

    /// acos u = acos u_0 − ∫ u' / √(1 − u²) dt.
    fn acos(&self) -> Self {
        self.through_derivative(self.coeffs[0].acos(), |u| {
            -(Self::one() - u * u).sqrt().recip()
        })
    }

    /// atan u = atan u_0 + ∫ u' / (1 + u²) dt.
    fn atan(&self) -> Self {
        self.through_derivative(self.coeffs[0].atan(), |u| (u * u + 1.0).recip())
    }

    /// v = atan2(y, x) with y = `self`: v_0 = atan2(y_0, x_0) and
    /// v' = (x y' − y x') / (x² + y²), at degree max(y.deg, x.deg).
    fn atan2(&self, other: Self) -> Self {
        let d = self.deg.max(other.deg);
        let v0 = self.coeffs[0].atan2(other.coeffs[0]);
        let Some(dl) = d.checked_sub(1) else {
            return Self::constant(v0);
        };
        let (y, x) = (self.with_degree(d), other.with_degree(d));
        let (yl, xl) = (y.with_degree(dl), x.with_degree(dl));
        let dv = (xl * y.derivative() - yl * x.derivative()) / (xl * xl + yl * yl);
        dv.integral(v0)
    }

    /// sinh u, from the joint sinh/cosh recurrence s_k = (1/k) Σ j u_j c_{k−j},
    /// c_k = (1/k) Σ j u_j s_{k−j}.
    fn sinh(&self) -> Self {
        let u0 = self.coeffs[0];
        self.sin_cos_rec(u0.sinh(), u0.cosh(), 1.0).0
    }

    /// cosh u, from the joint sinh/cosh recurrence (see [`DualNum::sinh`]).
    fn cosh(&self) -> Self {
        let u0 = self.coeffs[0];
        self.sin_cos_rec(u0.sinh(), u0.cosh(), 1.0).1
    }

    /// v = tanh u with w = 1 − v²: v_0 = tanh u_0, v_k = (1/k) Σ_{j=1}^{k} j u_j w_{k−j},
    /// w_k = −Σ_{j=0}^{k} v_j v_{k−j} (+1 at k = 0).
    fn tanh(&self) -> Self {
        self.tan_rec(self.coeffs[0].tanh(), -1.0)
    }

    /// asinh u = asinh u_0 + ∫ u' / √(u² + 1) dt.
    fn asinh(&self) -> Self {
        self.through_derivative(self.coeffs[0].asinh(), |u| (u * u + 1.0).sqrt().recip())
    }

    /// acosh u = acosh u_0 + ∫ u' / √(u² − 1) dt.
    fn acosh(&self) -> Self {
        self.through_derivative(self.coeffs[0].acosh(), |u| (u * u - 1.0).sqrt().recip())
    }

    /// atanh u = atanh u_0 + ∫ u' / (1 − u²) dt.
    fn atanh(&self) -> Self {
        self.through_derivative(self.coeffs[0].atanh(), |u| (Self::one() - u * u).recip())
    }

    /// j₀(x) = sin x / x. At x_0.re() = 0 it uses the Maclaurin series
    /// Σ_i (−1)ⁱ x²ⁱ/(2i+1)! composed with the jet, truncated exactly (about deg³/12
    /// products in that case only).
    fn sph_j0(&self) -> Self {
        if self.re() == 0.0 {
            self.sph_series(0)
        } else {
            self.sin() / self
        }
    }

    /// j₁(x) = (sin x − x cos x)/x². At x_0.re() = 0 (where the formula gives NaN) it uses
    /// x·Σ_i (−1)ⁱ x²ⁱ / (2ⁱ i! (2i+3)!!) instead.
    fn sph_j1(&self) -> Self {
        if self.re() == 0.0 {
            self * self.sph_series(1)
        } else {
            let (s, c) = self.sin_cos();
            (s - self * c) / (self * self)
        }
    }

    /// j₂(x) = ((3/x² − 1) sin x − 3 cos x / x)/x. At x_0.re() = 0 (where the formula gives
    /// NaN) it uses x²·Σ_i (−1)ⁱ x²ⁱ / (2ⁱ i! (2i+5)!!) instead.
    fn sph_j2(&self) -> Self {
        if self.re() == 0.0 {
            self * self * self.sph_series(2)
        } else {
            let (s, c) = self.sin_cos();
            let r = self.recip();
            ((r * r * 3.0 - 1.0) * s - c * r * 3.0) * r
        }
    }

    /// self·a + b (with jet products, not fused).
    #[inline]
    fn mul_add(&self, a: Self, b: Self) -> Self {
        self * a + b
    }

    /// uᵉ = exp(ln(u)·e).
    #[inline]
    fn powd(&self, e: Self) -> Self {
        (self.ln() * e).exp()
    }
}
