//! Sine and cosine of `K` angles at once, without a libm call per lane.
//!
//! One call per joint and lane to libm's `sin_cos` was about 40 % of the
//! batched ABA (callgrind), since libm has no vector form. Here every lane
//! runs the same branch-free arithmetic, which the compiler turns into
//! vector instructions:
//!
//! 1. **Reduction** to `r = x - k pi/2`, `|r| <= pi/4` (plus rounding), with
//!    `k` the nearest integer to `x 2/pi`: found by adding `1.5 * 2^52`,
//!    which leaves `k` in the low bits of the sum (so the quadrant `k mod 4`
//!    needs no float-to-integer conversion). `pi/2` is split into three
//!    parts (fdlibm's `pio2_1`, `pio2_2` and `pio2_2t`: 33, 33 and 53
//!    significant bits), each subtracted with a fused multiply-add; for
//!    `|x| <= 1e5` (so `|k| < 2^17`) the first step `x - k P1` is exact and
//!    `r`, rounded twice and with no low-order tail carried on, has an error
//!    of about one unit in its last place.
//! 2. **Kernels** on `[-pi/4, pi/4]`: fdlibm's minimax polynomials
//!    (`__kernel_sin`, degree 13 odd, and `__kernel_cos`, degree 14 even;
//!    Sun Microsystems' fdlibm 5.3, `k_sin.c` and `k_cos.c`, whose
//!    coefficients these are), each below one unit in the last place there,
//!    with `1 - r^2/2` compensated as in FreeBSD msun's `k_cos.c`.
//! 3. **Quadrant**: `(sin, cos)` of `x` is `(s, c)`, `(c, -s)`, `(-s, -c)` or
//!    `(-c, s)` of `r` for `k mod 4 = 0, 1, 2, 3`.
//!
//! Lanes with `|x| > 1e5`, infinite or NaN go to libm, one at a time.
//!
//! The result is within one unit in the last place of glibc's `sin_cos` on
//! a dense sweep of `[-40, 40]` rad (tested), and within two up to
//! `|x| = 1e5` (an independent check with exact arithmetic found 2-ulp
//! differences near `x = 2397` and `x = -49483`, 1.6 ulp from the exact
//! value, since `r` carries no tail). It is the same on every machine and
//! for every batch width, since each lane performs the same correctly
//! rounded operations.

// The constants are written with fdlibm's published digits, more than a
// double holds; each rounds to the intended double.
#![allow(clippy::excessive_precision)]

use super::lane::Lane;
use std::f64::consts::FRAC_2_PI;

/// `1.5 * 2^52`: adding it rounds a double of magnitude below `2^51` to an
/// integer, kept in the sum's low mantissa bits.
const ROUND: f64 = 6_755_399_441_055_744.0;
/// `pi/2 = P1 + P2 + P3` to about 1e-37 (fdlibm's `pio2_1`, `pio2_2`,
/// `pio2_2t`).
const P1: f64 = 1.570_796_326_734_125_614_17e+00;
const P2: f64 = 6.077_100_506_303_965_976_60e-11;
const P3: f64 = 2.022_266_248_795_950_631_54e-21;
/// Above this magnitude `x - k P1` is no longer exact (`k P1` needs more
/// than 53 bits).
const LIMIT: f64 = 1.0e5;

/// `sin r ~ r + r^3 (S1 + r^2 S2 + ... + r^10 S6)` on `[-pi/4, pi/4]` (fdlibm).
const S1: f64 = -1.666_666_666_666_663_243_48e-01;
const S2: f64 = 8.333_333_333_322_489_461_24e-03;
const S3: f64 = -1.984_126_982_985_794_931_34e-04;
const S4: f64 = 2.755_731_370_707_006_767_89e-06;
const S5: f64 = -2.505_076_025_340_686_341_95e-08;
const S6: f64 = 1.589_690_995_211_550_102_21e-10;
/// `cos r ~ 1 - r^2/2 + r^4 (C1 + r^2 C2 + ... + r^10 C6)` (fdlibm).
const C1: f64 = 4.166_666_666_666_660_190_37e-02;
const C2: f64 = -1.388_888_888_887_410_957_49e-03;
const C3: f64 = 2.480_158_728_947_672_941_78e-05;
const C4: f64 = -2.755_731_435_139_066_330_35e-07;
const C5: f64 = 2.087_572_321_298_174_827_90e-09;
const C6: f64 = -1.135_964_755_778_819_482_65e-11;

/// Whether `x` is finite and within the reduction's range (false for NaN).
#[inline(always)]
fn within(x: f64) -> bool {
    x.abs() <= LIMIT
}

/// `(sin x, cos x)` lane by lane (see the module's documentation for the
/// method and its accuracy).
#[inline(always)]
pub fn sin_cos<const K: usize>(x: Lane<K>) -> (Lane<K>, Lane<K>) {
    let mut s = [0.0; K];
    let mut c = [0.0; K];
    let mut outside = false;
    for l in 0..K {
        let xl = x.0[l];
        outside |= !within(xl);
        let shifted = xl.mul_add(FRAC_2_PI, ROUND);
        let quadrant = shifted.to_bits() & 3;
        let k = shifted - ROUND;
        let r = (-k).mul_add(P1, xl);
        let r = (-k).mul_add(P2, r);
        let r = (-k).mul_add(P3, r);
        let z = r * r;
        let ps = S6.mul_add(z, S5).mul_add(z, S4).mul_add(z, S3).mul_add(z, S2);
        // `sin r` has the sign of `r` on the interval, zeros included.
        let sin_r = (z * r).mul_add(ps.mul_add(z, S1), r).copysign(r);
        let pc = C6.mul_add(z, C5).mul_add(z, C4).mul_add(z, C3).mul_add(z, C2).mul_add(z, C1);
        let hz = 0.5 * z;
        let w = 1.0 - hz;
        let cos_r = w + (z * z).mul_add(pc, (1.0 - w) - hz);
        let odd = quadrant & 1 == 1;
        let (a, b) = if odd { (cos_r, sin_r) } else { (sin_r, cos_r) };
        s[l] = if quadrant & 2 == 2 { -a } else { a };
        c[l] = if (quadrant + 1) & 2 == 2 { -b } else { b };
    }
    if outside {
        for l in 0..K {
            if !within(x.0[l]) {
                (s[l], c[l]) = x.0[l].sin_cos();
            }
        }
    }
    (Lane(s), Lane(c))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in units in the last place (of the larger magnitude).
    fn ulps(a: f64, b: f64) -> f64 {
        if a == b {
            return 0.0;
        }
        let scale = a.abs().max(b.abs());
        let ulp = f64::from_bits(scale.to_bits() + 1) - scale;
        (a - b).abs() / ulp
    }

    fn check(xs: &[f64]) -> (f64, f64) {
        let (mut worst_s, mut worst_c) = (0.0_f64, 0.0_f64);
        for chunk in xs.chunks(4) {
            let mut lane = [0.0; 4];
            lane[..chunk.len()].copy_from_slice(chunk);
            let (s, c) = sin_cos(Lane(lane));
            for (l, &x) in chunk.iter().enumerate() {
                let (es, ec) = x.sin_cos();
                worst_s = worst_s.max(ulps(s.0[l], es));
                worst_c = worst_c.max(ulps(c.0[l], ec));
            }
        }
        (worst_s, worst_c)
    }

    #[test]
    fn within_one_ulp_of_libm_over_joint_ranges() {
        // A deterministic dense sweep of [-40, 40] rad plus small angles.
        let mut xs: Vec<f64> = (0..200_001).map(|i| -40.0 + 80.0 * i as f64 / 200_000.0).collect();
        xs.extend((0..2000).map(|i| 1e-9 * i as f64 - 1e-6));
        xs.extend((-64..=64).map(|k| k as f64 * std::f64::consts::FRAC_PI_2));
        let (s, c) = check(&xs);
        assert!(s <= 1.0 && c <= 1.0, "sin {s} ulps, cos {c} ulps");
    }

    #[test]
    fn large_and_special_arguments_follow_libm() {
        let xs = [0.0, -0.0, 1e5, -1e5, 1e5 + 1.0, 3e7, -1e300, f64::INFINITY, f64::NAN, f64::MIN_POSITIVE];
        for chunk in xs.chunks(4) {
            let mut lane = [0.5; 4];
            lane[..chunk.len()].copy_from_slice(chunk);
            let (s, c) = sin_cos(Lane(lane));
            for (l, &x) in chunk.iter().enumerate() {
                let (es, ec) = x.sin_cos();
                if x.is_nan() || x.is_infinite() {
                    assert!(s.0[l].is_nan() && c.0[l].is_nan(), "{x}");
                } else {
                    assert!(
                        ulps(s.0[l], es) <= 2.0 && ulps(c.0[l], ec) <= 2.0,
                        "{x}: {:?} vs {:?}",
                        (s.0[l], c.0[l]),
                        (es, ec)
                    );
                }
            }
        }
        // The sign of zero and cos 0 = 1 exactly.
        let (s, c) = sin_cos(Lane([0.0, -0.0]));
        assert!(s.0[0] == 0.0 && s.0[0].is_sign_positive() && s.0[1].is_sign_negative());
        assert_eq!(c.0, [1.0, 1.0]);
    }
}
