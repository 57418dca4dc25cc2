//! `ln`, `exp` and `pow` on the lanes, and the same functions on one `f64`: the lane
//! version and the scalar one give the same bits, so a kernel that evaluates a law on the
//! lanes and the scalar code that evaluates it one point at a time agree exactly.
//!
//! The reductions and polynomials are fdlibm's (`e_log.c`, `e_exp.c`, Sun Microsystems
//! 1993), written with `+ - * /` only (no fused multiply-add, whose baseline x86-64 form
//! is a call into the C library) and with selects in place of fdlibm's branches, so that
//! every instruction set gives the same bits. Errors against the correctly rounded result
//! (test `errors_against_the_standard_library`, measured against `std`'s `ln`/`exp`, which
//! are within about half an ulp): `ln` and `exp` within 1 ulp over their whole ranges,
//! `pow(x, y) = exp(y ln x)` within `1 + |y ln x|` ulp (the rounding of `y ln x` is
//! magnified by `|y ln x|`): 10 ulp for the Johnson–Cook laws' `ε^n` down to `ε = 1e-12`.
//!
//! fdlibm's notice, which its derivatives keep: "Copyright (C) 1993 by Sun Microsystems,
//! Inc. All rights reserved. Developed at SunPro, a Sun Microsystems, Inc. business.
//! Permission to use, copy, modify, and distribute this software is freely granted,
//! provided that this notice is preserved."

use crate::lanes::F64x;

/// `ln 2` split in a high part with 32 trailing zero bits (so `k · LN2_HI` is exact for
/// `|k| < 2^21`) and the rest (fdlibm's `ln2_hi`, `ln2_lo`, given by their bits).
const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
const INV_LN2: f64 = std::f64::consts::LOG2_E;
/// `1.5 · 2^52`: adding and subtracting it rounds to the nearest integer (ties to even).
const ROUND: f64 = 6_755_399_441_055_744.0;
/// `2^52`: `2^52 + i` holds the integer `0 <= i < 2^52` in its low mantissa bits.
const TWO_52: f64 = 4_503_599_627_370_496.0;

/// fdlibm's `Lg1 .. Lg7` (by their bits): `ln(1 + f) = f − f²/2 + s (f²/2 + R(s²))`,
/// `s = f / (2 + f)`.
const LG: [f64; 7] = [
    f64::from_bits(0x3fe5_5555_5555_5593),
    f64::from_bits(0x3fd9_9999_9997_fa04),
    f64::from_bits(0x3fd2_4924_9422_9359),
    f64::from_bits(0x3fcc_71c5_1d8e_78af),
    f64::from_bits(0x3fc7_4664_96cb_03de),
    f64::from_bits(0x3fc3_9a09_d078_c69f),
    f64::from_bits(0x3fc2_f112_df3e_5244),
];

/// fdlibm's `P1 .. P5` (by their bits): `exp(r) = 1 + 2r / (2 − c)`, `c = r − r² P(r²)`.
const P: [f64; 5] = [
    f64::from_bits(0x3fc5_5555_5555_553e),
    f64::from_bits(0xbf66_c16c_16be_bd93),
    f64::from_bits(0x3f11_566a_af25_de2c),
    f64::from_bits(0xbebb_bd41_c5d2_6bf1),
    f64::from_bits(0x3e66_3769_72be_a4d0),
];

impl<const N: usize> F64x<N> {
    /// Each lane's bits through `f`.
    #[inline(always)]
    fn bits(self, mut f: impl FnMut(u64) -> u64) -> Self {
        self.map(|x| f64::from_bits(f(x.to_bits())))
    }

    /// `2^k` for integral lanes `k` in `[−1022, 1023]`.
    #[inline(always)]
    fn exp2_int(k: Self) -> Self {
        (k + (1023.0 + TWO_52)).bits(|b| b << 52)
    }

    /// Natural logarithm of each lane, within 1 ulp: `−∞` at `±0`, NaN below 0, `+∞` at
    /// `+∞` (fdlibm's `e_log.c`).
    #[inline(always)]
    pub fn ln(self) -> Self {
        let x = self;
        // Subnormals scaled into the normal range.
        let sub = x.simd_lt(f64::MIN_POSITIVE);
        let xs = sub.select(x * 18_014_398_509_481_984.0, x);
        // x = 2^e m, m in [1, 2).
        let e = xs.bits(|b| (b >> 52) | TWO_52.to_bits()) - (TWO_52 + 1023.0);
        let e = e - sub.select(Self::splat(54.0), Self::ZERO);
        let m = xs.bits(|b| (b & 0x000f_ffff_ffff_ffff) | 1f64.to_bits());
        // m in [√2/2, √2).
        let high = m.simd_gt(std::f64::consts::SQRT_2);
        let m = high.select(m * 0.5, m);
        let k = e + high.select(Self::ONE, Self::ZERO);
        let f = m - 1.0;
        let s = f / (f + 2.0);
        let z = s * s;
        let w = z * z;
        let t1 = w * (w * (w * LG[5] + LG[3]) + LG[1]);
        let t2 = z * (w * (w * (w * LG[6] + LG[4]) + LG[2]) + LG[0]);
        let r = t2 + t1;
        let hfsq = f * f * 0.5;
        let y = k * LN2_HI - ((hfsq - (s * (hfsq + r) + k * LN2_LO)) - f);
        // Zero, negative, infinite and NaN lanes.
        let y = x.simd_eq(0.0).select(Self::splat(f64::NEG_INFINITY), y);
        let y = x.simd_lt(0.0).select(Self::splat(f64::NAN), y);
        let y = x.simd_eq(f64::INFINITY).select(x, y);
        x.is_nan().select(x, y)
    }

    /// `e` to the power of each lane, within 1 ulp (one more rounding in the subnormal
    /// range): `+∞` above 709.78, 0 below −745.13, NaN for NaN (fdlibm's `e_exp.c`).
    #[inline(always)]
    pub fn exp(self) -> Self {
        // Clamped where the result is 0 or +∞ anyway (NaN passes).
        let x = self.simd_gt(710.0).select(Self::splat(710.0), self);
        let x = x.simd_lt(-746.0).select(Self::splat(-746.0), x);
        // x = k ln 2 + r, |r| <= ln 2 / 2.
        let k = (x * INV_LN2 + ROUND) - ROUND;
        let hi = x - k * LN2_HI;
        let lo = k * LN2_LO;
        let r = hi - lo;
        let t = r * r;
        let c = r - t * (t * (t * (t * (t * P[4] + P[3]) + P[2]) + P[1]) + P[0]);
        let y = 1.0 - ((lo - (r * c) / (2.0 - c)) - hi);
        // y 2^k, in two factors where 2^k is outside the normal range.
        let big = k.simd_gt(1000.0);
        let small = k.simd_lt(-1000.0);
        let shift = big.select(
            Self::splat(512.0),
            small.select(Self::splat(-512.0), Self::ZERO),
        );
        let rest = big.select(
            Self::splat(2f64.powi(512)),
            small.select(Self::splat(2f64.powi(-512)), Self::ONE),
        );
        y * Self::exp2_int(k - shift) * rest
    }

    /// `x^y = exp(y ln x)` of each lane `x > 0` (`+0` gives `0` or `+∞` by the sign of
    /// `y`), within `1 + |y ln x|` ulp; NaN for `x < 0`.
    #[inline(always)]
    pub fn pow(self, y: Self) -> Self {
        (y * self.ln()).exp()
    }
}

/// [`F64x::ln`] of one number: the same bits as a lane.
#[inline(always)]
pub fn ln(x: f64) -> f64 {
    F64x::<1>([x]).ln().0[0]
}

/// [`F64x::exp`] of one number: the same bits as a lane.
#[inline(always)]
pub fn exp(x: f64) -> f64 {
    F64x::<1>([x]).exp().0[0]
}

/// [`F64x::pow`] of one number: the same bits as a lane.
#[inline(always)]
pub fn pow(x: f64, y: f64) -> f64 {
    F64x::<1>([x]).pow(F64x([y])).0[0]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::F64x4;

    /// Distance in units in the last place of `b` (the reference) between `a` and `b`.
    fn ulps(a: f64, b: f64) -> f64 {
        if a == b || (a.is_nan() && b.is_nan()) {
            return 0.0;
        }
        let ulp = if b == 0.0 {
            f64::from_bits(1)
        } else {
            let u = f64::from_bits(b.abs().to_bits() + 1) - b.abs();
            if u.is_finite() { u } else { f64::MAX }
        };
        (a - b).abs() / ulp
    }

    /// A seeded xorshift generator of uniform numbers in [0, 1).
    fn uniform(mut s: u64) -> impl FnMut() -> f64 {
        move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// The worst error (ulp) of `lanes` against `reference` at `samples` points `x(u)`,
    /// `u` uniform in [0, 1), four lanes at a time, divided by the error `allowed` at each
    /// point, with every lane checked against the scalar function `scalar` bit for bit.
    fn worst_of(
        samples: usize,
        x: impl Fn(f64) -> f64,
        lanes: impl Fn(F64x4) -> F64x4,
        scalar: impl Fn(f64) -> f64,
        reference: impl Fn(f64) -> f64,
        allowed: impl Fn(f64) -> f64,
    ) -> f64 {
        let mut u = uniform(0x9e37_79b9_7f4a_7c15);
        let mut w: f64 = 0.0;
        for _ in 0..samples / 4 {
            let v = F64x4::from_fn(|_| x(u()));
            let r = lanes(v);
            for i in 0..4 {
                let xi = v.0[i];
                assert_eq!(
                    r.0[i].to_bits(),
                    scalar(xi).to_bits(),
                    "lane and scalar at {xi:e}"
                );
                let e = ulps(r.0[i], reference(xi));
                assert!(
                    e < 1e3,
                    "{e} ulp at {xi:e}: {} against {}",
                    r.0[i],
                    reference(xi)
                );
                w = w.max(e / allowed(xi));
            }
        }
        w
    }

    /// [`worst_of`] in ulp.
    fn worst(
        samples: usize,
        x: impl Fn(f64) -> f64,
        lanes: impl Fn(F64x4) -> F64x4,
        scalar: impl Fn(f64) -> f64,
        reference: impl Fn(f64) -> f64,
    ) -> f64 {
        worst_of(samples, x, lanes, scalar, reference, |_| 1.0)
    }

    #[test]
    fn errors_against_the_standard_library() {
        let n = 400_000;
        let ln_wide = worst(
            n,
            |u| 10f64.powf(-300.0 + 600.0 * u),
            F64x4::ln,
            ln,
            f64::ln,
        );
        let ln_near_one = worst(n, |u| 0.5 + 1.5 * u, F64x4::ln, ln, f64::ln);
        let ln_sub = worst(n, |u| f64::MIN_POSITIVE * u, F64x4::ln, ln, f64::ln);
        let exp_wide = worst(n, |u| -745.0 + 1454.7 * u, F64x4::exp, exp, f64::exp);
        let exp_near = worst(n, |u| -2.0 + 4.0 * u, F64x4::exp, exp, f64::exp);
        let exp_sub = worst(n, |u| -745.0 + 37.0 * u, F64x4::exp, exp, f64::exp);
        eprintln!(
            "ln {ln_wide:.3} / {ln_near_one:.3} / {ln_sub:.3} ulp, \
             exp {exp_wide:.3} / {exp_near:.3} / {exp_sub:.3} ulp"
        );
        for e in [ln_wide, ln_near_one, ln_sub, exp_wide, exp_near] {
            assert!(e <= 1.0, "{e} ulp");
        }
        // Subnormal results: one more rounding, of a number below 2^-1022, at most an ulp
        // of the subnormal range.
        assert!(exp_sub <= 2.0, "{exp_sub} ulp");
        // pow over the Johnson–Cook laws' uses: ε^n (ε from 1e-12 to 3), T*^m (T* from 1e-9
        // to 1), (1e-12)^(n − 1); bound 1 + |y ln x| ulp, with a half-ulp margin for the
        // reference's own rounding.
        for y in [0.31, 1.2, 1.09, 0.634, -0.69, 0.2, 3.0] {
            for (lo, hi) in [(1e-12f64, 3.0f64), (1e-9, 1.0)] {
                let (a, b) = (lo.ln(), hi.ln());
                let x = |u: f64| (a + (b - a) * u).exp();
                let err = worst_of(
                    100_000,
                    x,
                    |v| v.pow(F64x4::splat(y)),
                    |v| pow(v, y),
                    |v| v.powf(y),
                    |v| 1.5 + (y * v.ln()).abs(),
                );
                eprintln!("pow(x, {y}) on [{lo:e}, {hi}]: {err:.3} of the bound");
                assert!(err <= 1.0, "pow(x, {y}): {err} of the bound");
            }
        }
    }

    #[test]
    fn special_values_follow_the_standard_library() {
        for x in [
            0.0,
            -0.0,
            -1.0,
            1.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ] {
            let (a, b) = (ln(x), x.ln());
            assert!(
                a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
                "ln({x})"
            );
        }
        for x in [
            0.0,
            -0.0,
            1e-300,
            709.78,
            709.8,
            -745.2,
            1e300,
            -1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ] {
            assert_eq!(exp(x), x.exp(), "exp({x})");
        }
        assert!(exp(f64::NAN).is_nan());
        assert_eq!(ln(1.0), 0.0);
        assert_eq!(exp(0.0), 1.0);
        assert_eq!(pow(1.0, 0.31), 1.0);
        assert_eq!(pow(0.0, 0.31), 0.0);
        assert_eq!(pow(0.0, -0.69), f64::INFINITY);
    }
}
