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
//!   coefficient operations, however large `N` is. One exception: the spherical Bessel
//!   functions with |x_0| < 2 compose a power series with the jet, which takes about
//!   deg³/6 products (about as much as their closed forms up to deg ≈ 24).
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
///
/// # Operators
///
/// `+`, `−`, `×` and `÷` between jets work for owned and borrowed operands in any mix. They
/// follow the Cauchy-product recurrences and return the larger of the two working degrees.
/// With an `f64` right-hand side, `+` and `−` shift a_0, while `×` and `÷` scale every
/// coefficient.
///
/// `a % b` is defined as a − trunc(a_0/b_0)·b. The quotient is locally constant, so the
/// remainder carries the derivatives of a − q·b. Its primal value is corrected to equal
/// `a_0.re() % b_0.re()` exactly. `a % s` with an `f64` s changes only a_0, the same way.
/// A divisor with primal value zero gives infinite or NaN coefficients and never panics.
#[derive(Copy, Clone, Debug)]
pub struct Jet<T, const N: usize> {
    coeffs: [T; N],
    deg: usize,
}

/// Cauchy-product term Σ_j a_j b_{k−j}, summed over `lo ≤ j ≤ k` where both indices fall
/// inside the slices.
///
/// A plain index loop (the hot loop of every jet operation): the sum starts with its first
/// term, as `f64`'s `Sum` does, and adds the others in increasing j.
#[inline(always)]
fn conv<T: DualNum<Primitive = f64> + Copy>(a: &[T], b: &[T], k: usize, lo: usize) -> T {
    let lo = lo.max((k + 1).saturating_sub(b.len()));
    let hi = k.min(a.len().wrapping_sub(1));
    if a.is_empty() || lo > hi {
        return T::zero();
    }
    let mut acc = a[lo] * b[k - lo];
    for j in lo + 1..=hi {
        acc += a[j] * b[k - j];
    }
    acc
}

/// Weighted Cauchy-product term Σ_j j·a_j b_{k−j}, summed over `lo ≤ j ≤ k` where both
/// indices fall inside the slices (a plain index loop, like [`conv`]).
#[inline(always)]
fn conv_weighted<T: DualNum<Primitive = f64> + Copy>(a: &[T], b: &[T], k: usize, lo: usize) -> T {
    let lo = lo.max((k + 1).saturating_sub(b.len()));
    let hi = k.min(a.len().wrapping_sub(1));
    if a.is_empty() || lo > hi {
        return T::zero();
    }
    let mut acc = a[lo] * b[k - lo] * lo as f64;
    for j in lo + 1..=hi {
        acc += a[j] * b[k - j] * j as f64;
    }
    acc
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

    /// The jet with coefficients f(a_k), of any coefficient type, with the same degree —
    /// e.g. a jet of duals from a jet of reals (`|a| Dual64::from_re(a)`).
    #[inline]
    pub fn map<U: DualNum<Primitive = f64> + Copy>(&self, f: impl Fn(T) -> U) -> Jet<U, N> {
        let mut out = Jet::<U, N>::zeroed(self.deg);
        for (o, &a) in out.coeffs.iter_mut().zip(self.coeffs()) {
            *o = f(a);
        }
        out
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
    #[inline]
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
    #[inline]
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
            *c /= s;
        }
        self
    }

    /// v = exp(s·u) with v_0 = `v0` and v_k = (s/k) Σ_{j=1}^{k} j u_j v_{k−j}.
    #[inline]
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
    #[inline]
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

    /// a·b when a_j = 0 for j < `lo` and b_0 = 0, so only c_k with k > `lo` can be nonzero:
    /// c_k = Σ_{j=lo}^{k} a_j b_{k−j}. Costs about (deg − lo)²/2 products.
    fn mul_shifted(&self, other: &Self, lo: usize) -> Self {
        let (a, b) = (self.coeffs(), other.coeffs());
        let d = self.deg.max(other.deg);
        let mut c = Self::zeroed(d);
        for (k, ck) in c.coeffs.iter_mut().enumerate().take(d + 1).skip(lo + 1) {
            *ck = conv(a, b, k, lo);
        }
        c
    }

    /// The power series part of j_n(x) = xⁿ G_n(x²), for |x_0| < 2. Here
    /// G_n(y) = Σ_i g_i yⁱ with g_0 = 1/(2n+1)!! and g_i/g_{i−1} = −1/(2i(2n+2i+1)).
    ///
    /// G_n is expanded around y_0 = x_0² as G_n(y) = Σ_{m=0}^{deg} a_m δ^m, where δ = y − y_0
    /// (δ_0 = 0, so δ^m starts at t^m) and a_m = G_n^{(m)}(y_0)/m! =
    /// g_m Σ_{l≥0} Π_{i=m+1}^{m+l} ρ_i y_0 with ρ_i = −1/(2(i−m)(2n+2i+1)). For |y_0| < 4,
    /// cutting the inner sum after K = 14 + NDERIV terms leaves a remainder below
    /// 4^K/(2K+1)! < 1e-22 relative. Nothing is divided by x, so the result stays accurate
    /// near x_0 = 0. The closed forms lose about (deg + n + 1)·log10(1/|x_0|) digits there.
    /// The powers δ^m cost about deg³/6 products in total.
    fn sph_series(&self, n: usize) -> Self {
        let d = self.deg;
        let y = self.mul_ref(self);
        let y0 = y.coeffs[0];
        let mut delta = y;
        delta.coeffs[0] = T::zero();
        let terms = 14 + T::NDERIV;
        let mut g = (1..=n).map(|l| (2 * l + 1) as f64).product::<f64>().recip();
        let mut power = Self::one().with_degree(d);
        let mut v = Self::zeroed(d);
        for m in 0..=d {
            if m > 0 {
                g *= -1.0 / (2 * m * (2 * n + 2 * m + 1)) as f64;
                power = power.mul_shifted(&delta, m - 1);
            }
            let mut s = T::one();
            for i in (m + 1..=m + terms).rev() {
                let rho = -1.0 / (2 * (i - m) * (2 * n + 2 * i + 1)) as f64;
                s = s * y0 * rho + 1.0;
            }
            let a = s * g;
            for (vk, &pk) in v.coeffs.iter_mut().zip(power.coeffs()).skip(m) {
                *vk += pk * a;
            }
        }
        v
    }
}

/// Below this |x_0| the spherical Bessel functions use [`Jet::sph_series`] instead of their
/// closed forms, which divide by x.
const SPH_SERIES_RADIUS: f64 = 2.0;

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
        crate::scalar::parse_f64(src, radix).map(Self::from)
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

/// Conversions go through `f64` (`f64::from_*`) and give the constant jet.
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

    /// uᵃ: 1 for a = 0, [`DualNum::powi`] for integer a (within `i32`), and otherwise v_0 = u_0ᵃ,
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
        for (k, &uk) in u.iter().enumerate().skip(1) {
            let s = conv(&v.coeffs[..k], &v.coeffs[..k], k, 1);
            v.coeffs[k] = (uk - s) / two_v0;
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

    /// j₀(x) = sin x / x for |x_0| ≥ 2. For |x_0| < 2 it uses the Maclaurin series
    /// Σ_i (−1)ⁱ x²ⁱ/(2i+1)! composed with the jet (see the module notes on cost), which is
    /// exact at x_0 = 0 and avoids the cancellation of sin x / x near 0.
    fn sph_j0(&self) -> Self {
        if self.re().abs() < SPH_SERIES_RADIUS {
            self.sph_series(0)
        } else {
            self.sin() / self
        }
    }

    /// j₁(x) = (sin x − x cos x)/x² for |x_0| ≥ 2. For |x_0| < 2 it uses
    /// x·Σ_i (−1)ⁱ x²ⁱ / (2ⁱ i! (2i+3)!!) instead, which is finite at x_0 = 0, where the
    /// formula gives NaN.
    fn sph_j1(&self) -> Self {
        if self.re().abs() < SPH_SERIES_RADIUS {
            self * self.sph_series(1)
        } else {
            let (s, c) = self.sin_cos();
            (s - self * c) / (self * self)
        }
    }

    /// j₂(x) = ((3/x² − 1) sin x − 3 cos x / x)/x for |x_0| ≥ 2. For |x_0| < 2 it uses
    /// x²·Σ_i (−1)ⁱ x²ⁱ / (2ⁱ i! (2i+5)!!) instead, which is finite at x_0 = 0, where the
    /// formula gives NaN.
    fn sph_j2(&self) -> Self {
        if self.re().abs() < SPH_SERIES_RADIUS {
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

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::{Dual3_64, Dual64, first_derivative};
    use proptest::prelude::*;
    use std::f64::consts::FRAC_PI_2;

    const DEG: usize = 10;
    type J = Jet<f64, 12>;
    type JD = Jet<Dual64, 12>;
    type F = fn(J) -> J;

    /// u(t) = u0 + t + 0.3t² − 0.2t³ at working degree `DEG`.
    fn poly(u0: f64) -> J {
        J::from_coeffs(&[u0, 1.0, 0.3, -0.2])
            .unwrap()
            .with_degree(DEG)
    }

    /// The same polynomial with a dual initial value u0 + ε.
    fn poly_dual(u0: f64) -> JD {
        let c = [Dual64::new(u0, 1.0), 1.0.into(), 0.3.into(), (-0.2).into()];
        JD::from_coeffs(&c).unwrap().with_degree(DEG)
    }

    fn one() -> J {
        J::one().with_degree(DEG)
    }

    fn norm(a: &J) -> f64 {
        a.coeffs().iter().fold(0.0, |m, c| m.max(c.abs()))
    }

    /// ‖a − b‖∞ / ‖b‖∞.
    fn rel_err(a: &J, b: &J) -> f64 {
        norm(&(a - b)) / norm(b).max(f64::MIN_POSITIVE)
    }

    #[track_caller]
    fn assert_close(a: J, b: J, tol: f64, what: &str) {
        assert_eq!(a.degree(), b.degree(), "{what}: degree");
        let err = rel_err(&a, &b);
        assert!(
            err <= tol,
            "{what}: relative error {err:e}\n  got  {a}\n  want {b}"
        );
    }

    /// Coefficient-wise relative comparison against known values.
    #[track_caller]
    fn assert_coeffs(a: &J, want: &[f64], tol: f64, what: &str) {
        for (k, &w) in want.iter().enumerate() {
            let got = a.coeff(k);
            let err = (got - w).abs() / w.abs().max(f64::MIN_POSITIVE);
            assert!(
                err <= tol,
                "{what}: coefficient {k}: got {got:e}, want {w:e} ({err:e})"
            );
        }
    }

    fn factorial(k: usize) -> f64 {
        (1..=k).map(|i| i as f64).product()
    }

    /// Identities between jet functions, each checked at initial values where both sides are
    /// well conditioned. Near a singularity of f∘u (a root of u for ln or powers, sin u ≈ 1 for
    /// asin, …) the Taylor coefficients grow geometrically. Rounding then grows with them,
    /// which is a property of the data, not of the recurrences.
    #[test]
    fn identities() {
        type Case = (&'static str, &'static [f64], F, F);
        const GENERIC: &[f64] = &[0.7, 1.3];
        let cases: [Case; 44] = [
            ("exp(ln u)", GENERIC, |u| u.ln().exp(), |u| u),
            ("ln(exp u)", &[0.3, 0.7, 1.3], |u| u.exp().ln(), |u| u),
            (
                "sin² + cos²",
                &[0.3, 0.7, 1.3],
                |u| u.sin() * u.sin() + u.cos() * u.cos(),
                |_| one(),
            ),
            (
                "sin_cos",
                GENERIC,
                |u| u.sin_cos().0 + u.sin_cos().1 * 2.0,
                |u| u.sin() + u.cos() * 2.0,
            ),
            ("tan", &[0.3, 0.7, 1.3], |u| u.tan(), |u| u.sin() / u.cos()),
            ("asin(sin u)", &[0.3, 0.7], |u| u.sin().asin(), |u| u),
            ("acos(cos u)", GENERIC, |u| u.cos().acos(), |u| u),
            ("atan(tan u)", &[0.3, 0.7], |u| u.tan().atan(), |u| u),
            ("sqrt²", &[0.3, 0.7, 1.3], |u| u.sqrt() * u.sqrt(), |u| u),
            (
                "atan2(sin u, cos u)",
                &[0.3, 0.7, 2.5, -2.5, -0.8],
                |u| u.sin().atan2(u.cos()),
                |u| u,
            ),
            (
                "atan2(3 sin u, 3 cos u)",
                GENERIC,
                |u| (u.sin() * 3.0).atan2(u.cos() * 3.0),
                |u| u,
            ),
            (
                "cosh² − sinh²",
                &[0.3, 0.7, 1.3],
                |u| u.cosh() * u.cosh() - u.sinh() * u.sinh(),
                |_| one(),
            ),
            (
                "tanh",
                &[0.3, 0.7, 1.3],
                |u| u.tanh(),
                |u| u.sinh() / u.cosh(),
            ),
            (
                "asinh(sinh u)",
                &[0.3, 0.7, 1.3],
                |u| u.sinh().asinh(),
                |u| u,
            ),
            ("acosh(cosh u)", GENERIC, |u| u.cosh().acosh(), |u| u),
            (
                "atanh(tanh u)",
                &[0.3, 0.7, 1.3],
                |u| u.tanh().atanh(),
                |u| u,
            ),
            ("exp2", &[0.3, 0.7, 1.3], |u| u.exp2(), |u| (u * LN_2).exp()),
            (
                "exp_m1",
                &[0.3, 0.7, 1.3],
                |u| u.exp_m1() + 1.0,
                |u| u.exp(),
            ),
            ("ln_1p", &[0.3, 0.7, 1.3], |u| u.ln_1p(), |u| (u + 1.0).ln()),
            ("log", GENERIC, |u| u.log(3.0), |u| u.ln() / 3f64.ln()),
            ("log2", GENERIC, |u| u.log2(), |u| u.ln() / LN_2),
            ("log10", GENERIC, |u| u.log10(), |u| u.ln() / LN_10),
            ("recip", GENERIC, |u| u.recip() * u, |_| one()),
            ("inv", GENERIC, |u| u.inv(), |u| u.recip()),
            (
                "powi(5)",
                &[0.3, 0.7, 1.3],
                |u| u.powi(5),
                |u| u * u * u * u * u,
            ),
            ("powi(−3)", GENERIC, |u| u.powi(-3) * u * u * u, |_| one()),
            ("powi(0)", GENERIC, |u| u.powi(0), |_| one()),
            ("powf(3)", GENERIC, |u| u.powf(3.0), |u| u * u * u),
            ("powf(0)", GENERIC, |u| u.powf(0.0), |_| one()),
            (
                "u^2.5·u^−2.5",
                GENERIC,
                |u| u.powf(2.5) * u.powf(-2.5),
                |_| one(),
            ),
            (
                "u^−1.7·u^1.7",
                GENERIC,
                |u| u.powf(-1.7) * u.powf(1.7),
                |_| one(),
            ),
            (
                "u^0.001·u^−0.001",
                GENERIC,
                |u| u.powf(1e-3) * u.powf(-1e-3),
                |_| one(),
            ),
            ("u^0.5 = √u", GENERIC, |u| u.powf(0.5), |u| u.sqrt()),
            (
                "u^2.5 = exp(2.5 ln u)",
                GENERIC,
                |u| u.powf(2.5),
                |u| (u.ln() * 2.5).exp(),
            ),
            (
                "cbrt³",
                &[0.7, 1.3, -3.0, -1.2],
                |u| u.cbrt() * u.cbrt() * u.cbrt(),
                |u| u,
            ),
            (
                "cbrt(u³)",
                &[0.7, 1.3, -3.0, -1.2],
                |u| u.powi(3).cbrt(),
                |u| u,
            ),
            (
                "cbrt = u^(1/3)",
                GENERIC,
                |u| u.cbrt(),
                |u| u.powf(1.0 / 3.0),
            ),
            (
                "powd",
                GENERIC,
                |u| u.powd(u.sin()),
                |u| (u.ln() * u.sin()).exp(),
            ),
            (
                "mul_add",
                GENERIC,
                |u| u.mul_add(u.sin(), u.cos()),
                |u| u * u.sin() + u.cos(),
            ),
            (
                "abs",
                &[0.7, -0.7],
                |u| u.abs(),
                |u| if u.re() < 0.0 { -u } else { u },
            ),
            (
                "sph_j0·u",
                &[0.0, 0.3, 0.7, 1.3, 2.5],
                |u| u.sph_j0() * u,
                |u| u.sin(),
            ),
            (
                "sph_j1·u²",
                &[0.0, 0.3, 0.7, 1.3, 2.5],
                |u| u.sph_j1() * u * u,
                |u| u.sin() - u * u.cos(),
            ),
            (
                "sph_j2·u = 3 sph_j1 − u sph_j0",
                &[0.0, 0.3, 0.7, 1.3, 2.5],
                |u| u.sph_j2() * u,
                |u| u.sph_j1() * 3.0 - u * u.sph_j0(),
            ),
            (
                "sph_j2·u³",
                &[0.0, 0.3, 0.7, 1.3, 2.5],
                |u| u.sph_j2() * u * u * u,
                |u| (-(u * u) + 3.0) * u.sin() - u * u.cos() * 3.0,
            ),
        ];
        for (name, u0s, lhs, rhs) in cases {
            for &u0 in u0s {
                let u = poly(u0);
                assert_close(lhs(u), rhs(u), 1e-13, &format!("{name} at u0 = {u0}"));
            }
        }
    }

    /// Independent reference for j_n: xⁿ Σ_{i<60} g_i x²ⁱ evaluated by Horner at full degree.
    fn sph_reference(x: J, n: usize) -> J {
        let y = x * x;
        let mut p = one();
        for i in (1..60usize).rev() {
            p = p * y * (-1.0 / (2 * i * (2 * n + 2 * i + 1)) as f64) + 1.0;
        }
        let g0 = (1..=n).map(|l| (2 * l + 1) as f64).product::<f64>().recip();
        (0..n).fold(p * g0, |v, _| v * x)
    }

    /// The spherical Bessel functions are accurate in forward error on both sides of the
    /// switch between power series (|x_0| < 2) and closed form, near 0 included.
    #[test]
    fn sph_bessel_forward_accuracy() {
        type Case = (usize, F);
        let cases: [Case; 3] = [
            (0, |u| u.sph_j0()),
            (1, |u| u.sph_j1()),
            (2, |u| u.sph_j2()),
        ];
        for (n, f) in cases {
            for u0 in [0.0, 1e-8, 0.01, -0.3, 1.0, 1.999, 2.001, -2.5, 4.0] {
                let u = poly(u0);
                let what = format!("j{n} at u0 = {u0}");
                assert_close(f(u), sph_reference(u, n), 2e-14, &what);
            }
        }
    }

    /// f(u)' = f'(u)·u', coefficient by coefficient.
    #[test]
    fn chain_rule_consistency() {
        let cases: [(&str, f64, F, F); 30] = [
            ("exp", 0.7, |u| u.exp(), |u| u.exp()),
            ("exp2", 0.7, |u| u.exp2(), |u| u.exp2() * LN_2),
            ("exp_m1", 0.7, |u| u.exp_m1(), |u| u.exp()),
            ("ln", 1.3, |u| u.ln(), |u| u.recip()),
            ("log", 1.3, |u| u.log(5.0), |u| (u * 5f64.ln()).recip()),
            ("log2", 1.3, |u| u.log2(), |u| (u * LN_2).recip()),
            ("log10", 1.3, |u| u.log10(), |u| (u * LN_10).recip()),
            ("ln_1p", 0.4, |u| u.ln_1p(), |u| (u + 1.0).recip()),
            ("sin", 0.7, |u| u.sin(), |u| u.cos()),
            ("cos", 0.7, |u| u.cos(), |u| -u.sin()),
            ("tan", 0.7, |u| u.tan(), |u| u.tan() * u.tan() + 1.0),
            (
                "asin",
                0.3,
                |u| u.asin(),
                |u| (-(u * u) + 1.0).sqrt().recip(),
            ),
            (
                "acos",
                0.3,
                |u| u.acos(),
                |u| -(-(u * u) + 1.0).sqrt().recip(),
            ),
            ("atan", 0.7, |u| u.atan(), |u| (u * u + 1.0).recip()),
            ("sinh", 0.7, |u| u.sinh(), |u| u.cosh()),
            ("cosh", 0.7, |u| u.cosh(), |u| u.sinh()),
            ("tanh", 0.7, |u| u.tanh(), |u| -(u.tanh() * u.tanh()) + 1.0),
            (
                "asinh",
                0.7,
                |u| u.asinh(),
                |u| (u * u + 1.0).sqrt().recip(),
            ),
            (
                "acosh",
                1.7,
                |u| u.acosh(),
                |u| (u * u - 1.0).sqrt().recip(),
            ),
            ("atanh", 0.3, |u| u.atanh(), |u| (-(u * u) + 1.0).recip()),
            ("sqrt", 1.3, |u| u.sqrt(), |u| u.sqrt().recip() * 0.5),
            ("cbrt", -1.3, |u| u.cbrt(), |u| u.cbrt() / (u * 3.0)),
            ("powf", 1.3, |u| u.powf(2.7), |u| u.powf(1.7) * 2.7),
            ("powi", -1.3, |u| u.powi(7), |u| u.powi(6) * 7.0),
            ("powi<0", -1.3, |u| u.powi(-2), |u| u.powi(-3) * -2.0),
            ("recip", 1.3, |u| u.recip(), |u| -(u * u).recip()),
            ("sph_j0", 1.3, |u| u.sph_j0(), |u| -u.sph_j1()),
            (
                "sph_j1",
                1.3,
                |u| u.sph_j1(),
                |u| u.sph_j0() - u.sph_j1() * 2.0 / u,
            ),
            (
                "sph_j2",
                1.3,
                |u| u.sph_j2(),
                |u| u.sph_j1() - u.sph_j2() * 3.0 / u,
            ),
            (
                "atan2(u, 2)",
                0.7,
                |u| u.atan2(J::from(2.0)),
                |u| (u * u + 4.0).recip() * 2.0,
            ),
        ];
        for (name, u0, f, df) in cases {
            let u = poly(u0);
            let lhs = f(u).derivative();
            let rhs = df(u.with_degree(DEG - 1)) * u.derivative();
            assert_close(lhs, rhs, 1e-13, name);
        }
    }

    #[test]
    fn first_four_coefficients_match_dual3() {
        type D = fn(Dual3_64) -> Dual3_64;
        let cases: [(&str, f64, D, F); 5] = [
            ("exp", 0.7, |x| x.exp(), |u| u.exp()),
            ("sin", 0.7, |x| x.sin(), |u| u.sin()),
            ("ln", 1.3, |x| x.ln(), |u| u.ln()),
            ("sqrt", 1.3, |x| x.sqrt(), |u| u.sqrt()),
            ("atan", 0.6, |x| x.atan(), |u| u.atan()),
        ];
        for (name, u0, fd, fj) in cases {
            let d = fd(Dual3_64::new(u0, 1.0, 0.0, 0.0));
            let want = [d.re, d.v1, d.v2 / 2.0, d.v3 / 6.0];
            assert_coeffs(&fj(J::variable(u0, DEG)), &want, 1e-14, name);
        }
    }

    #[test]
    fn closed_form_coefficients() {
        let u0: f64 = 0.7;
        let x = J::variable(u0, DEG);
        let k_all = 0..=DEG;
        let exp: Vec<f64> = k_all.clone().map(|k| u0.exp() / factorial(k)).collect();
        assert_coeffs(&x.exp(), &exp, 1e-14, "exp");
        let sin: Vec<f64> = k_all
            .clone()
            .map(|k| (u0 + k as f64 * FRAC_PI_2).sin() / factorial(k))
            .collect();
        assert_coeffs(&x.sin(), &sin, 1e-14, "sin");
        let cos: Vec<f64> = k_all
            .clone()
            .map(|k| (u0 + k as f64 * FRAC_PI_2).cos() / factorial(k))
            .collect();
        assert_coeffs(&x.cos(), &cos, 1e-14, "cos");
        // binomial series: √(u0 + t) = Σ binom(1/2, k) u0^(1/2 − k) t^k
        let mut sqrt = vec![u0.sqrt()];
        for k in 1..=DEG {
            sqrt.push(sqrt[k - 1] * (0.5 - (k - 1) as f64) / (k as f64 * u0));
        }
        assert_coeffs(&x.sqrt(), &sqrt, 1e-13, "sqrt");
        let recip: Vec<f64> = k_all
            .clone()
            .map(|k| (-1f64).powi(k as i32) / u0.powi(k as i32 + 1))
            .collect();
        assert_coeffs(&x.recip(), &recip, 1e-13, "recip");
        let ln: Vec<f64> = k_all
            .map(|k| match k {
                0 => u0.ln(),
                _ => (-1f64).powi(k as i32 + 1) / (k as f64 * u0.powi(k as i32)),
            })
            .collect();
        assert_coeffs(&x.ln(), &ln, 1e-13, "ln");
    }

    /// For u = (u0 + ε) + t + 0.3t² − 0.2t³ on `Jet<Dual64, _>`, the ε part of each Taylor
    /// coefficient is its derivative with respect to u0. Since ∂u/∂u0 = 1, these derivatives
    /// are exactly the coefficients of f'(u). They are also checked against central differences
    /// of the `f64` jet (h = 1e-6).
    #[test]
    fn dual_coefficients_are_initial_value_derivatives() {
        type DF = fn(JD) -> JD;
        let cases: [(&str, f64, DF, F, F); 8] = [
            ("exp", 0.7, |u| u.exp(), |u| u.exp(), |u| u.exp()),
            ("sin", 0.7, |u| u.sin(), |u| u.sin(), |u| u.cos()),
            ("ln", 1.3, |u| u.ln(), |u| u.ln(), |u| u.recip()),
            (
                "sqrt",
                1.3,
                |u| u.sqrt(),
                |u| u.sqrt(),
                |u| u.sqrt().recip() * 0.5,
            ),
            (
                "atan",
                0.7,
                |u| u.atan(),
                |u| u.atan(),
                |u| (u * u + 1.0).recip(),
            ),
            (
                "tanh",
                0.7,
                |u| u.tanh(),
                |u| u.tanh(),
                |u| -(u.tanh() * u.tanh()) + 1.0,
            ),
            (
                "powf",
                1.3,
                |u| u.powf(2.5),
                |u| u.powf(2.5),
                |u| u.powf(1.5) * 2.5,
            ),
            (
                "sph_j1",
                1.3,
                |u| u.sph_j1(),
                |u| u.sph_j1(),
                |u| u.sph_j0() - u.sph_j1() * 2.0 / u,
            ),
        ];
        let h = 1e-6;
        for (name, u0, fd, fj, dfj) in cases {
            let jd = fd(poly_dual(u0));
            assert_eq!(jd.degree(), DEG);
            let (mid, exact) = (fj(poly(u0)), dfj(poly(u0)));
            let (plus, minus) = (fj(poly(u0 + h)), fj(poly(u0 - h)));
            let central = (plus - minus) / (2.0 * h);
            let (re, eps) = (
                jd.coeffs().iter().map(|c| c.re),
                jd.coeffs().iter().map(|c| c.eps),
            );
            let re = J::from_coeffs(&re.collect::<Vec<_>>()).unwrap();
            let eps = J::from_coeffs(&eps.collect::<Vec<_>>()).unwrap();
            assert_close(re, mid, 1e-15, &format!("{name}: primal part"));
            assert_close(eps, exact, 1e-13, &format!("{name}: ε part vs f'(u)"));
            assert_close(
                eps,
                central,
                1e-7,
                &format!("{name}: ε part vs central difference"),
            );
        }
    }

    /// At x_0 = 0 the spherical Bessel functions use exactly truncated Maclaurin series, also
    /// when x_0 is a nonzero nilpotent dual number.
    #[test]
    fn sph_bessel_at_zero() {
        let x = J::variable(0.0, 11);
        let j0: Vec<f64> = (0..=11)
            .map(|k| match k % 2 {
                0 => (-1f64).powi(k as i32 / 2) / factorial(k + 1),
                _ => 0.0,
            })
            .collect();
        let got = x.sph_j0();
        for (k, &w) in j0.iter().enumerate() {
            assert!((got.coeff(k) - w).abs() <= 1e-16, "j0 coefficient {k}");
        }
        let u = poly(0.0);
        let (s, c) = u.sin_cos();
        assert_close(u.sph_j0() * u, s, 1e-13, "j0(u)·u at 0");
        assert_close(u.sph_j1() * u * u, s - u * c, 1e-13, "j1(u)·u² at 0");
        let j2 = (-(u * u) + 3.0) * s - u * c * 3.0;
        assert_close(u.sph_j2() * u * u * u, j2, 1e-13, "j2(u)·u³ at 0");
        // Nilpotent initial value ε: the dual part of coefficient k is (k + 1)·c_{k+1}.
        type JD3 = Jet<Dual3_64, 12>;
        type Fns = (F, fn(JD) -> JD, fn(JD3) -> JD3);
        let fs: [Fns; 3] = [
            (|u| u.sph_j0(), |u| u.sph_j0(), |u| u.sph_j0()),
            (|u| u.sph_j1(), |u| u.sph_j1(), |u| u.sph_j1()),
            (|u| u.sph_j2(), |u| u.sph_j2(), |u| u.sph_j2()),
        ];
        for (n, (f, fd, fd3)) in fs.into_iter().enumerate() {
            let reference = f(J::variable(0.0, 11));
            let d = fd(JD::variable(Dual64::new(0.0, 1.0), 8));
            let d3 = fd3(JD3::variable(Dual3_64::new(0.0, 1.0, 0.0, 0.0), 8));
            for k in 0..=8 {
                let r = |m: usize| {
                    reference.coeff(k + m) * ((k + 1)..=(k + m)).product::<usize>() as f64
                };
                let close = |a: f64, b: f64| (a - b).abs() <= 1e-15;
                assert!(
                    close(d.coeff(k).re, r(0)) && close(d.coeff(k).eps, r(1)),
                    "j{n} k={k}"
                );
                let c = d3.coeff(k);
                assert!(close(c.re, r(0)) && close(c.v1, r(1)), "j{n} k={k} (Dual3)");
                assert!(
                    close(c.v2, r(2)) && close(c.v3, r(3)),
                    "j{n} k={k} (Dual3, higher)"
                );
            }
        }
    }

    #[test]
    fn degree_semantics() {
        let x = J::variable(0.5, 4);
        assert_eq!((J::constant(3.0) * x).degree(), 4);
        assert_eq!((x * J::from(3.0)).degree(), 4);
        assert_eq!((x + J::constant(1.0)).degree(), 4);
        assert_eq!((x + poly(0.2)).degree(), DEG);
        assert_eq!(x.exp().degree(), 4);
        assert_eq!(x.atan2(J::constant(1.0)).degree(), 4);
        assert_eq!(J::constant(0.5).asin().degree(), 0);
        assert!(J::from_coeffs(&[]).is_none());
        assert!(J::from_coeffs(&[1.0; 13]).is_none());
        assert_eq!(J::from_coeffs(&[1.0; 12]).unwrap().degree(), 11);
        assert_eq!(x.with_degree(100).degree(), 11);
        assert_eq!(J::variable(1.0, 100).degree(), 11);
        assert_eq!(J::variable(1.0, 0), J::constant(1.0));
        assert_eq!(J::variable(1.0, 0).coeff(1), 0.0);
        assert_eq!(Jet::<f64, 1>::variable(2.0, 5).coeffs(), &[2.0]);
        assert_eq!(J::capacity(), 12);
        assert_eq!(x.coeffs(), &[0.5, 1.0, 0.0, 0.0, 0.0]);
        assert_eq!(x.coeff(1), 1.0);
        assert_eq!(x.coeff(7), 0.0);
        assert_eq!(x.coeff(usize::MAX), 0.0);
        // truncation clears the dropped coefficients
        let p = poly(1.0).with_degree(2);
        assert_eq!(
            p.coeffs,
            [1.0, 1.0, 0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
        );
        // derivative and integral
        let q = J::from_coeffs(&[1.0, 2.0, 3.0]).unwrap();
        assert_eq!(q.derivative().coeffs(), &[2.0, 6.0]);
        assert_eq!(q.integral(5.0).coeffs(), &[5.0, 1.0, 1.0, 1.0]);
        assert_eq!(J::constant(4.0).derivative().coeffs(), &[0.0]);
        let full = J::from_coeffs(&[1.0; 12]).unwrap();
        assert_eq!(full.integral(0.0).degree(), 11);
        assert_eq!(full.integral(0.0).coeff(11), 1.0 / 11.0);
        assert_eq!(<J as DualNum>::NDERIV, 11);
        assert_eq!(<JD as DualNum>::NDERIV, 12);
    }

    /// Operations read only coefficients up to each operand's working degree: garbage stored
    /// above it (which the invariant forbids) does not leak into the result.
    #[test]
    fn operations_never_touch_coefficients_above_degree() {
        let d = 4;
        let clean = poly(0.6).with_degree(d);
        let mut dirty = clean;
        for c in &mut dirty.coeffs[d + 1..] {
            *c = f64::NAN;
        }
        let other = poly(0.9).with_degree(6);
        let unary: [F; 23] = [
            |u| u.exp(),
            |u| u.exp2(),
            |u| u.exp_m1(),
            |u| u.ln(),
            |u| u.ln_1p(),
            |u| u.log10(),
            |u| u.sin(),
            |u| u.cos(),
            |u| u.tan(),
            |u| u.asin(),
            |u| u.acos(),
            |u| u.atan(),
            |u| u.sinh(),
            |u| u.tanh(),
            |u| u.asinh(),
            |u| u.atanh(),
            |u| u.sqrt(),
            |u| u.cbrt(),
            |u| u.powf(1.5),
            |u| u.powi(-3),
            |u| u.recip(),
            |u| u.sph_j0(),
            |u| u.sph_j2(),
        ];
        for (i, f) in unary.into_iter().enumerate() {
            let (a, b) = (f(dirty), f(clean));
            assert_eq!(a.degree(), d, "function {i}");
            assert_eq!(a.coeffs(), b.coeffs(), "function {i}");
            assert!(b.coeffs[d + 1..].iter().all(|c| *c == 0.0), "function {i}");
        }
        let binary: [fn(J, J) -> J; 6] = [
            |a, b| a + b,
            |a, b| a - b,
            |a, b| a * b,
            |a, b| a / b,
            |a, b| b / a,
            |a, b| a.atan2(b),
        ];
        for (i, f) in binary.into_iter().enumerate() {
            let (a, b) = (f(dirty, other), f(clean, other));
            assert_eq!(a.degree(), 6, "binary {i}");
            assert_eq!(a.coeffs(), b.coeffs(), "binary {i}");
            assert!(b.coeffs[7..].iter().all(|c| *c == 0.0), "binary {i}");
        }
    }

    #[test]
    fn rem_is_locally_constant_quotient() {
        let a = J::from_coeffs(&[7.5, 1.0, 2.0]).unwrap();
        let b = J::from_coeffs(&[2.0, 0.5]).unwrap();
        let r = a % b;
        assert_eq!(r.coeffs(), &[1.5, -0.5, 2.0]);
        assert_eq!((a % 2.0).coeffs(), &[1.5, 1.0, 2.0]);
        assert_eq!((-a % 2.0).re(), -1.5);
        let mut m = a;
        m %= b;
        m %= 1.0;
        assert_eq!(m.coeffs(), &[0.5, -0.5, 2.0]);
        // the primal value is exactly what f64 computes
        assert_eq!((J::constant(0.3) % J::constant(0.1)).re(), 0.3 % 0.1);
        // division by zero gives NaN, not a panic
        assert!((a % J::zero()).re().is_nan());
        assert!((a % 0.0).re().is_nan());
    }

    #[test]
    fn display() {
        let a = J::from_coeffs(&[1.0, 2.0, 3.0]).unwrap();
        assert_eq!(a.to_string(), "1 + 2t + 3t^2");
        let b = J::from_coeffs(&[-1.0, -2.0, 0.5]).unwrap();
        assert_eq!(b.to_string(), "-1 - 2t + 0.5t^2");
        assert_eq!(J::constant(4.0).to_string(), "4");
        let d = JD::variable(Dual64::new(1.0, 1.0), 1);
        assert_eq!(d.to_string(), "(1 + 1ε) + (1 + 0ε)t");
    }

    #[test]
    fn scalar_traits() {
        let x = poly(0.7);
        let y = poly(-0.2);
        assert!(x > y && y < 0.0 && x > 0.5 && x == 0.7 && x != y);
        assert_eq!(x.partial_cmp(&x), Some(Ordering::Equal));
        assert!(x.is_positive() && y.is_negative());
        assert_close(y.abs(), -y, 0.0, "abs");
        assert_close(x.abs(), x, 0.0, "abs");
        assert_eq!(
            y.signum().coeffs(),
            &[-1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
        );
        assert_eq!(x.abs_sub(&y).coeffs(), (x - y).coeffs());
        assert!(y.abs_sub(&x).is_zero());
        assert!(J::zero().is_zero() && J::one().is_one());
        assert_eq!(J::from_str_radix("2.5", 10).unwrap(), 2.5);
        assert_eq!(J::from_str_radix("101", 2).unwrap(), 5.0);
        assert!(J::from_str_radix("1", 1).is_err());
        assert!(J::from_str_radix("1", 99).is_err());
        assert_eq!(J::from_i32(-3).unwrap(), -3.0);
        assert_eq!(J::from_u128(7).unwrap(), 7.0);
        assert_eq!(J::from_f32(0.5).unwrap(), 0.5);
        assert_eq!(J::from_f64(0.25).unwrap().coeffs(), &[0.25]);
        let v = [x, y, x];
        assert_close(v.iter().sum(), x + y + x, 0.0, "sum");
        assert_close(v.into_iter().sum(), x + y + x, 0.0, "sum");
        assert_close(v.iter().product(), x * y * x, 0.0, "product");
        assert_close(v.into_iter().product(), x * y * x, 0.0, "product");
        let mut z = x;
        z += y;
        z -= x;
        z *= x;
        z /= x;
        z += 1.0;
        z -= 1.0;
        z *= 2.0;
        z /= 2.0;
        assert_close(z, y, 1e-15, "assign ops");
        assert_close(Add::add(&x, &y), x + y, 0.0, "&a + &b");
        assert_close(Sub::sub(&x, y), x - y, 0.0, "&a - b");
        assert_close(Mul::mul(x, &y), x * y, 0.0, "a * &b");
        assert_close(Div::div(&x, &y), x / y, 0.0, "&a / &b");
        assert_close(Rem::rem(&x, &y), x % y, 0.0, "&a % &b");
        assert_close(-&x, -x, 0.0, "ref neg");
        assert_close(x.scale(&2.0), x * 2.0, 0.0, "scale");
        assert_eq!(J::from_re(3.0), J::from_inner(&3.0));
        assert_eq!(x.re(), 0.7);
        assert_eq!(x.map_dual(|j| j.degree()), DEG);
    }

    #[test]
    fn domain_errors_give_nan_without_panicking() {
        let x = poly(-1.0);
        assert!(x.ln().re().is_nan());
        assert!(x.sqrt().coeffs().iter().all(|c| c.is_nan()));
        assert!(x.powf(0.5).re().is_nan());
        assert!(poly(2.0).asin().re().is_nan());
        assert!(poly(0.0).recip().re().is_infinite());
        assert_eq!(
            poly(0.0).powi(3).coeffs(),
            (poly(0.0) * poly(0.0) * poly(0.0)).coeffs()
        );
        assert!(poly(0.0).powi(-1).re().is_infinite());
    }

    /// Model code generic over the scalar type evaluates unchanged on jets.
    fn logistic<S: DualNum<Primitive = f64> + Copy>(x: S) -> S {
        x * (-x + 1.0)
    }

    #[test]
    fn taylor_integration_of_generic_model() {
        // ẋ = x(1 − x), x(0) = 1/2 has x(t) = 1/(1 + e^{−t}).
        let mut x = J::constant(0.5);
        for _ in 0..DEG {
            x = logistic(x).integral(0.5);
        }
        let exact = (-J::variable(0.0, DEG)).exp() + 1.0;
        assert_close(x, exact.recip(), 1e-15, "logistic");
        // num-dual's own drivers accept jets as the inner type
        let (f, df) = first_derivative(|v| v.sin(), J::variable(0.7, 5));
        assert_close(f, J::variable(0.7, 5).sin(), 0.0, "first_derivative value");
        assert_close(df, J::variable(0.7, 5).cos(), 1e-15, "first_derivative");
    }

    /// Jets nest: with x = (x0 + s) + t on `Jet<Jet<f64, 5>, 5>`, exp(x) has the mixed
    /// coefficients e^{x0}/(k! l!) of t^k s^l.
    #[test]
    fn nested_jets() {
        type Inner = Jet<f64, 5>;
        let x = Jet::<Inner, 5>::variable(Inner::variable(0.3, 4), 4);
        let e = x.exp();
        assert_eq!(<Jet<Inner, 5> as DualNum>::NDERIV, 8);
        for k in 0..=4 {
            for l in 0..=4 {
                let want = 0.3f64.exp() / (factorial(k) * factorial(l));
                let got = e.coeff(k).coeff(l);
                assert!(
                    (got - want).abs() <= 1e-15 * want,
                    "t^{k} s^{l}: {got} vs {want}"
                );
            }
        }
    }

    /// Random jets at working degree `deg` with a_0 ∈ [0.5, 2] and |a_k| ≤ 2 for k ≥ 1.
    fn arb_jet(deg: usize) -> impl Strategy<Value = J> {
        (0.5..2.0f64, prop::collection::vec(-2.0..2.0f64, deg)).prop_map(|(a0, rest)| {
            let c: Vec<f64> = std::iter::once(a0).chain(rest).collect();
            J::from_coeffs(&c).unwrap()
        })
    }

    /// ‖w‖∞·‖1/w‖∞: how much the division and power recurrences amplify rounding. It is
    /// large when w(t) has a root close to t = 0.
    fn kappa(w: &J) -> f64 {
        norm(w) * norm(&w.recip())
    }

    proptest! {
        #[test]
        fn prop_mul_div_roundtrip(u in arb_jet(6), w in arb_jet(6)) {
            let err = rel_err(&((u * w) / w), &u);
            prop_assert!(err <= 1e-11, "{err:e}");
        }

        #[test]
        fn prop_exp_of_sum(u in arb_jet(DEG), w in arb_jet(DEG)) {
            let err = rel_err(&(u + w).exp(), &(u.exp() * w.exp()));
            prop_assert!(err <= 1e-11, "{err:e}");
        }

        #[test]
        fn prop_pow_roundtrip(u in arb_jet(6)) {
            let err = rel_err(&u.powf(2.5).powf(0.4), &u);
            prop_assert!(err <= 1e-11, "{err:e}");
        }

        /// At degree 10 a random w can have a root near 0 (κ up to ~1e5), so the round trips
        /// are checked against the conditioning rather than a fixed bound.
        #[test]
        fn prop_roundtrips_at_degree_10(u in arb_jet(DEG), w in arb_jet(DEG)) {
            let err = rel_err(&((u * w) / w), &u);
            prop_assert!(err <= 1e-13 * kappa(&w), "{err:e}, κ = {:e}", kappa(&w));
            let err = rel_err(&u.powf(2.5).powf(0.4), &u);
            prop_assert!(err <= 1e-13 * kappa(&u), "{err:e}, κ = {:e}", kappa(&u));
        }
    }
}
