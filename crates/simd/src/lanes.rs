//! [`F64x`]: `N` lanes of `f64` with element-wise operations, and [`Mask`], `N` lanes of
//! `bool`.
//!
//! Every method is `#[inline(always)]`, so that it is compiled inside the caller's
//! instruction set (see [`crate::dispatch`]), where the compiler turns the lane loops into
//! vector instructions.

use std::ops::{
    Add, AddAssign, BitAnd, BitAndAssign, BitOr, BitOrAssign, Div, DivAssign, Mul, MulAssign, Neg,
    Not, Sub, SubAssign,
};

/// `N` lanes of `f64`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(transparent)]
pub struct F64x<const N: usize>(pub [f64; N]);

/// Four lanes: one AVX2 register.
pub type F64x4 = F64x<4>;
/// Eight lanes: one AVX-512 register, two AVX2 ones.
pub type F64x8 = F64x<8>;

/// `N` lanes of `bool`, the result of a lane comparison. Each lane is held as a vector
/// comparison gives it, all 64 bits set or none, so that comparisons, the logic between
/// masks and [`Mask::select`] stay in vector registers (a mask of `bool`s is packed to
/// bytes and widened again at every use).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(transparent)]
pub struct Mask<const N: usize>([u64; N]);

/// The lane of a set mask.
const SET: u64 = u64::MAX;

/// A lane of a mask from a `bool`.
#[inline(always)]
const fn lane_of(v: bool) -> u64 {
    if v { SET } else { 0 }
}

/// [`std::array::from_fn`], always inlined: the array `[f(0), f(1), ...]` (`M > 0`). The
/// standard one may be left a call, compiled for the baseline instruction set outside
/// [`crate::dispatch`], where a kernel builds arrays of lanes.
#[inline(always)]
pub fn from_fn<T: Copy, const M: usize>(mut f: impl FnMut(usize) -> T) -> [T; M] {
    assert!(M > 0, "from_fn builds a non-empty array");
    let mut r = [f(0); M];
    for (i, x) in r.iter_mut().enumerate().skip(1) {
        *x = f(i);
    }
    r
}

impl<const N: usize> F64x<N> {
    /// Every lane 0.
    pub const ZERO: Self = Self([0.0; N]);
    /// Every lane 1.
    pub const ONE: Self = Self([1.0; N]);

    /// Every lane `v`.
    #[inline(always)]
    pub const fn splat(v: f64) -> Self {
        Self([v; N])
    }

    /// The lanes `a`.
    #[inline(always)]
    pub const fn from_array(a: [f64; N]) -> Self {
        Self(a)
    }

    /// Lane `i` from `f(i)`.
    #[inline(always)]
    pub fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        let mut r = [0.0; N];
        for (i, x) in r.iter_mut().enumerate() {
            *x = f(i);
        }
        Self(r)
    }

    /// `N` consecutive entries of `s` from `i`.
    #[inline(always)]
    pub fn load(s: &[f64], i: usize) -> Self {
        Self(s[i..i + N].try_into().unwrap())
    }

    /// Store the lanes into `s` from `i`.
    #[inline(always)]
    pub fn store(self, s: &mut [f64], i: usize) {
        s[i..i + N].copy_from_slice(&self.0);
    }

    /// The lanes as an array.
    #[inline(always)]
    pub const fn to_array(self) -> [f64; N] {
        self.0
    }

    /// The lanes as an array.
    #[inline(always)]
    pub const fn as_array(&self) -> &[f64; N] {
        &self.0
    }

    /// `f` of each lane.
    #[inline(always)]
    pub fn map(mut self, mut f: impl FnMut(f64) -> f64) -> Self {
        for x in &mut self.0 {
            *x = f(*x);
        }
        self
    }

    #[inline(always)]
    fn zip(mut self, o: Self, mut f: impl FnMut(f64, f64) -> f64) -> Self {
        for i in 0..N {
            self.0[i] = f(self.0[i], o.0[i]);
        }
        self
    }

    #[inline(always)]
    fn cmp(self, o: Self, mut f: impl FnMut(f64, f64) -> bool) -> Mask<N> {
        let mut m = [0; N];
        for (i, x) in m.iter_mut().enumerate() {
            *x = lane_of(f(self.0[i], o.0[i]));
        }
        Mask(m)
    }

    /// `self · a + b` with one rounding ([`f64::mul_add`]: one instruction under FMA).
    #[inline(always)]
    pub fn mul_add(self, a: Self, b: Self) -> Self {
        let mut r = self;
        for i in 0..N {
            r.0[i] = self.0[i].mul_add(a.0[i], b.0[i]);
        }
        r
    }

    /// Square root of each lane (correctly rounded).
    #[inline(always)]
    pub fn sqrt(self) -> Self {
        self.map(f64::sqrt)
    }

    /// Absolute value of each lane.
    #[inline(always)]
    pub fn abs(self) -> Self {
        self.map(f64::abs)
    }

    /// `1.0` for a lane `>= +0.0`, `-1.0` for one `<= -0.0` ([`f64::signum`]).
    #[inline(always)]
    pub fn signum(self) -> Self {
        self.map(|x| if x.is_nan() { x } else { 1.0f64.copysign(x) })
    }

    /// The smaller of the two lanes, `o`'s when they compare equal or one is NaN (the
    /// x86 `minpd` rule).
    #[inline(always)]
    pub fn min(self, o: Self) -> Self {
        self.zip(o, |a, b| if a < b { a } else { b })
    }

    /// The larger of the two lanes, `o`'s when they compare equal or one is NaN (the x86
    /// `maxpd` rule).
    #[inline(always)]
    pub fn max(self, o: Self) -> Self {
        self.zip(o, |a, b| if a > b { a } else { b })
    }

    /// The sum of the lanes, in lane order.
    #[inline(always)]
    pub fn reduce_add(self) -> f64 {
        self.0.iter().fold(0.0, |s, &x| s + x)
    }

    /// The largest lane (by [`F64x::max`]'s rule, in lane order).
    #[inline(always)]
    pub fn reduce_max(self) -> f64 {
        self.0[1..]
            .iter()
            .fold(self.0[0], |s, &x| if x > s { x } else { s })
    }

    /// Lanes `==`.
    #[inline(always)]
    pub fn simd_eq(self, o: impl Into<Self>) -> Mask<N> {
        self.cmp(o.into(), |a, b| a == b)
    }
    /// Lanes `!=` (true where either is NaN).
    #[inline(always)]
    pub fn simd_ne(self, o: impl Into<Self>) -> Mask<N> {
        self.cmp(o.into(), |a, b| a != b)
    }
    /// Lanes `<`.
    #[inline(always)]
    pub fn simd_lt(self, o: impl Into<Self>) -> Mask<N> {
        self.cmp(o.into(), |a, b| a < b)
    }
    /// Lanes `<=`.
    #[inline(always)]
    pub fn simd_le(self, o: impl Into<Self>) -> Mask<N> {
        self.cmp(o.into(), |a, b| a <= b)
    }
    /// Lanes `>`.
    #[inline(always)]
    pub fn simd_gt(self, o: impl Into<Self>) -> Mask<N> {
        self.cmp(o.into(), |a, b| a > b)
    }
    /// Lanes `>=`.
    #[inline(always)]
    pub fn simd_ge(self, o: impl Into<Self>) -> Mask<N> {
        self.cmp(o.into(), |a, b| a >= b)
    }
    /// Lanes that are NaN.
    #[inline(always)]
    pub fn is_nan(self) -> Mask<N> {
        self.cmp(self, |a, b| a != b)
    }
}

impl<const N: usize> Mask<N> {
    /// Every lane `v`.
    #[inline(always)]
    pub const fn splat(v: bool) -> Self {
        Self([lane_of(v); N])
    }

    /// The lanes `a`.
    #[inline(always)]
    pub fn from_array(a: [bool; N]) -> Self {
        Self::from_fn(|i| a[i])
    }

    /// Lane `i` from `f(i)`.
    #[inline(always)]
    pub fn from_fn(mut f: impl FnMut(usize) -> bool) -> Self {
        Self(from_fn(|i| lane_of(f(i))))
    }

    /// Whether lane `i` is set.
    #[inline(always)]
    pub fn lane(self, i: usize) -> bool {
        self.0[i] != 0
    }

    /// The lanes as `bool`s.
    #[inline(always)]
    pub fn to_array(self) -> [bool; N] {
        self.0.map(|m| m != 0)
    }

    /// `a`'s lane where the mask is set, `b`'s elsewhere (bit for bit, NaNs included).
    #[inline(always)]
    pub fn select(self, a: F64x<N>, b: F64x<N>) -> F64x<N> {
        let mut r = b;
        for i in 0..N {
            let m = self.0[i];
            r.0[i] = f64::from_bits((a.0[i].to_bits() & m) | (b.0[i].to_bits() & !m));
        }
        r
    }

    /// Bit `i` set where lane `i` is.
    #[inline(always)]
    pub fn to_bitmask(self) -> u32 {
        (0..N).fold(0, |m, i| m | (u32::from(self.lane(i)) << i))
    }

    /// Whether any lane is set.
    #[inline(always)]
    pub fn any(self) -> bool {
        self.to_bitmask() != 0
    }

    /// Whether every lane is set.
    #[inline(always)]
    pub fn all(self) -> bool {
        self.to_bitmask() == (1u32 << N) - 1
    }
}

impl<const N: usize> Default for F64x<N> {
    #[inline(always)]
    fn default() -> Self {
        Self::ZERO
    }
}

impl<const N: usize> From<f64> for F64x<N> {
    #[inline(always)]
    fn from(v: f64) -> Self {
        Self::splat(v)
    }
}

macro_rules! binary {
    ($tr:ident, $f:ident, $tra:ident, $fa:ident, $op:tt) => {
        impl<const N: usize> $tr for F64x<N> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                self.zip(o, |a, b| a $op b)
            }
        }
        impl<const N: usize> $tr<f64> for F64x<N> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: f64) -> Self {
                self.map(|a| a $op o)
            }
        }
        impl<const N: usize> $tr<F64x<N>> for f64 {
            type Output = F64x<N>;
            #[inline(always)]
            fn $f(self, o: F64x<N>) -> F64x<N> {
                o.map(|b| self $op b)
            }
        }
        impl<const N: usize> $tra for F64x<N> {
            #[inline(always)]
            fn $fa(&mut self, o: Self) {
                *self = *self $op o;
            }
        }
        impl<const N: usize> $tra<f64> for F64x<N> {
            #[inline(always)]
            fn $fa(&mut self, o: f64) {
                *self = *self $op o;
            }
        }
    };
}
binary!(Add, add, AddAssign, add_assign, +);
binary!(Sub, sub, SubAssign, sub_assign, -);
binary!(Mul, mul, MulAssign, mul_assign, *);
binary!(Div, div, DivAssign, div_assign, /);

impl<const N: usize> Neg for F64x<N> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self.map(|a| -a)
    }
}

impl<const N: usize> BitAnd for Mask<N> {
    type Output = Self;
    #[inline(always)]
    fn bitand(self, o: Self) -> Self {
        let mut r = self;
        for i in 0..N {
            r.0[i] &= o.0[i];
        }
        r
    }
}

impl<const N: usize> BitOr for Mask<N> {
    type Output = Self;
    #[inline(always)]
    fn bitor(self, o: Self) -> Self {
        let mut r = self;
        for i in 0..N {
            r.0[i] |= o.0[i];
        }
        r
    }
}

impl<const N: usize> BitAndAssign for Mask<N> {
    #[inline(always)]
    fn bitand_assign(&mut self, o: Self) {
        *self = *self & o;
    }
}

impl<const N: usize> BitOrAssign for Mask<N> {
    #[inline(always)]
    fn bitor_assign(&mut self, o: Self) {
        *self = *self | o;
    }
}

impl<const N: usize> Not for Mask<N> {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        let mut r = self;
        for m in &mut r.0 {
            *m = !*m;
        }
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn min_max_follow_the_x86_rule_and_signum_the_scalar_one() {
        let a = F64x4::from_array([1.0, -0.0, f64::NAN, 2.0]);
        let b = F64x4::from_array([2.0, 0.0, 3.0, f64::NAN]);
        let min = a.min(b).to_array();
        assert_eq!(min[0], 1.0);
        assert!(
            min[1] == 0.0 && min[1].is_sign_positive(),
            "equal: the second"
        );
        assert_eq!(min[2], 3.0, "NaN first: the second");
        assert!(min[3].is_nan(), "NaN second: the second");
        assert_eq!(a.max(b).to_array()[0], 2.0);
        let s = F64x4::from_array([3.0, -0.0, 0.0, -7.0])
            .signum()
            .to_array();
        assert_eq!(
            s.map(f64::to_bits),
            [1.0f64, -1.0, 1.0, -1.0].map(f64::to_bits)
        );
    }

    #[test]
    fn masks_select_and_count_lanes() {
        let x = F64x4::from_array([1.0, -2.0, 3.0, -4.0]);
        let pos = x.simd_gt(0.0);
        assert_eq!(pos.to_bitmask(), 0b0101);
        assert!(pos.any() && !pos.all() && (pos | !pos).all());
        assert!(!(pos & !pos).any());
        assert_eq!(pos.select(x, -x).to_array(), [1.0, 2.0, 3.0, 4.0]);
        assert_eq!(x.reduce_add(), -2.0);
        assert_eq!(x.reduce_max(), 3.0);
        // Lanes as `bool`s and back; a select moves bits, signed zeros and NaN payloads too.
        let m = Mask::from_array([true, false, false, true]);
        assert_eq!(m.to_array(), [true, false, false, true]);
        assert!(m.lane(0) && !m.lane(1) && m == Mask::from_fn(|i| i % 3 == 0));
        let nan = f64::from_bits(0x7ff8_dead_beef_0001);
        let a = F64x4::from_array([-0.0, 1.0, 2.0, nan]);
        let b = F64x4::from_array([0.0, -0.0, nan, 3.0]);
        let r = m.select(a, b).to_array().map(f64::to_bits);
        assert_eq!(
            r,
            [
                (-0.0f64).to_bits(),
                (-0.0f64).to_bits(),
                nan.to_bits(),
                nan.to_bits()
            ]
        );
    }

    #[test]
    fn mul_add_rounds_once() {
        // (1 + 2⁻³⁰)² = 1 + 2⁻²⁹ + 2⁻⁶⁰: the 2⁻⁶⁰ survives only a fused multiply-add.
        let e = 2f64.powi(-30);
        let a = F64x4::splat(1.0 + e);
        let r = a.mul_add(a, F64x4::splat(-1.0 - 2.0 * e)).to_array();
        assert_eq!(r, [2f64.powi(-60); 4]);
    }
}
