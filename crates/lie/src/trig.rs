//! sin and cos together, branch-free, so that loops over many angles vectorise.
//!
//! Cody–Waite reduction by π/2 and the minimax polynomials of fdlibm's `__kernel_sin` /
//! `__kernel_cos` on [−π/4, π/4], for |x| ≤ [`FAST_RANGE`] (8·10⁵, below 2¹⁹·π/2 where the
//! two-constant reduction stays accurate). The tests compare with the platform's
//! `f64::sin_cos` (glibc's `sin`/`cos`, themselves within an ulp of the correctly rounded
//! value): within 1 ulp on [−20, 20] (the measured worst is 0.9999), and within
//! 4·10⁻¹⁶·(1 + |x|/10⁵) absolute up to `FAST_RANGE`. On that range the result is the same on
//! every machine (no FMA, no libm). Larger and non-finite arguments fall back to
//! `f64::sin_cos`, whose bits are the platform's.

// fdlibm's constants are kept digit for digit as published, so they can be checked against it.
#![allow(clippy::excessive_precision)]

/// Largest |x| handled by the polynomial path.
pub const FAST_RANGE: f64 = 8.0e5;

const FRAC_2_PI: f64 = std::f64::consts::FRAC_2_PI;
// π/2 = PIO2_1 + PIO2_1T, PIO2_1 with 33 significant bits (fdlibm's e_rem_pio2.c).
const PIO2_1: f64 = 1.570_796_326_734_125_614_17;
const PIO2_1T: f64 = 6.077_100_506_506_192_249_32e-11;
// 1.5 · 2⁵²: adding and subtracting it rounds to the nearest integer (ties to even).
const ROUNDER: f64 = 6_755_399_441_055_744.0;

const S1: f64 = -1.666_666_666_666_663_243_48e-01;
const S2: f64 = 8.333_333_333_322_489_461_24e-03;
const S3: f64 = -1.984_126_982_985_794_931_34e-04;
const S4: f64 = 2.755_731_370_707_006_767_89e-06;
const S5: f64 = -2.505_076_025_340_686_341_95e-08;
const S6: f64 = 1.589_690_995_211_550_102_21e-10;
const C1: f64 = 4.166_666_666_666_660_190_37e-02;
const C2: f64 = -1.388_888_888_887_410_957_49e-03;
const C3: f64 = 2.480_158_728_947_672_941_78e-05;
const C4: f64 = -2.755_731_435_139_066_330_35e-07;
const C5: f64 = 2.087_572_321_298_174_827_90e-09;
const C6: f64 = -1.135_964_755_778_819_482_65e-11;

/// (sin x, cos x) by the polynomial path; valid for |x| ≤ [`FAST_RANGE`].
#[inline(always)]
fn sin_cos_reduced(x: f64) -> (f64, f64) {
    let shifted = x * FRAC_2_PI + ROUNDER;
    let n = shifted - ROUNDER;
    // The low bits of the shifted mantissa are n mod 4 (two's complement for negative n).
    let quadrant = shifted.to_bits() & 3;
    let r = (x - n * PIO2_1) - n * PIO2_1T;
    let (s, c) = sin_cos_kernel(r);
    // Rotate by the quadrant: q = 1 → (c, −s), 2 → (−s, −c), 3 → (−c, s), without branches.
    let swap = quadrant & 1 == 1;
    let (sv, cv) = if swap { (c, s) } else { (s, c) };
    let neg_s = quadrant & 2 != 0;
    let neg_c = (quadrant + 1) & 2 != 0;
    (if neg_s { -sv } else { sv }, if neg_c { -cv } else { cv })
}

/// fdlibm's kernels: (sin r, cos r) for |r| ≤ π/4.
#[inline(always)]
fn sin_cos_kernel(r: f64) -> (f64, f64) {
    let z = r * r;
    let s = r + r * z * (S1 + z * (S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)))));
    let w = z * z;
    let poly = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let one_minus = 1.0 - hz;
    let c = one_minus + (((1.0 - one_minus) - hz) + z * poly);
    (s, c)
}

/// Largest |x| whose reduction gives n = 0: |x|·(2/π) rounds to at most 0.5, a tie the
/// rounder breaks to even (0). There the reduced path computes r = x exactly and leaves the
/// quadrant alone, so the kernel alone gives the same bits. (A ±45° pitch joint lies within.)
const KERNEL_RANGE: f64 = std::f64::consts::FRAC_PI_4;

/// (sin x, cos x): the polynomial path for |x| ≤ [`FAST_RANGE`], `f64::sin_cos` otherwise.
#[inline(always)]
#[must_use]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() <= FAST_RANGE {
        sin_cos_reduced(x)
    } else {
        x.sin_cos()
    }
}

/// (sin, cos) of `N` angles at once; the polynomial path vectorises when every |x| is within
/// [`FAST_RANGE`] (otherwise each out-of-range lane takes `f64::sin_cos`).
#[inline(always)]
#[must_use]
pub fn sin_cos_lanes<const N: usize>(x: &[f64; N]) -> ([f64; N], [f64; N]) {
    let mut s = [0.0; N];
    let mut c = [0.0; N];
    // (A NaN fails both comparisons: it takes the `f64::sin_cos` fallback.)
    let (mut all_in_kernel_range, mut all_in_range) = (true, true);
    for i in 0..N {
        all_in_kernel_range &= x[i].abs() <= KERNEL_RANGE;
        all_in_range &= x[i].abs() <= FAST_RANGE;
    }
    if all_in_kernel_range {
        for i in 0..N {
            (s[i], c[i]) = sin_cos_kernel(x[i]);
        }
    } else if all_in_range {
        for i in 0..N {
            (s[i], c[i]) = sin_cos_reduced(x[i]);
        }
    } else {
        for i in 0..N {
            (s[i], c[i]) = sin_cos(x[i]);
        }
    }
    (s, c)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ulps(a: f64, b: f64) -> f64 {
        let scale = b.abs().max(f64::MIN_POSITIVE);
        (a - b).abs() / (scale * f64::EPSILON)
    }

    #[test]
    fn agrees_with_libm_within_an_ulp() {
        let mut worst_s = 0.0_f64;
        let mut worst_c = 0.0_f64;
        let mut worst_abs = 0.0_f64;
        let mut x = -20.0;
        while x < 20.0 {
            let (s, c) = sin_cos(x);
            let (es, ec) = x.sin_cos();
            worst_abs = worst_abs.max((s - es).abs()).max((c - ec).abs());
            if es.abs() > 1e-3 {
                worst_s = worst_s.max(ulps(s, es));
            }
            if ec.abs() > 1e-3 {
                worst_c = worst_c.max(ulps(c, ec));
            }
            x += 0.000_731;
        }
        println!(
            "sin_cos vs f64::sin_cos on [-20, 20]: sin {worst_s} ulp, cos {worst_c} ulp, abs {worst_abs:e}"
        );
        assert!(worst_abs <= 2.3e-16, "abs {worst_abs:e}");
        assert!(
            worst_s <= 1.0 && worst_c <= 1.0,
            "ulps: sin {worst_s}, cos {worst_c}"
        );
        for &x in &[
            0.0,
            -0.0,
            1e-300,
            1e-9,
            std::f64::consts::FRAC_PI_2,
            std::f64::consts::PI,
            1e3,
            7.9e5,
            -7.9e5,
            1e6,
            1e300,
        ] {
            let (s, c) = sin_cos(x);
            let (es, ec) = x.sin_cos();
            assert!(
                (s - es).abs() <= 4e-16 * (1.0 + x.abs() / 1e5)
                    && (c - ec).abs() <= 4e-16 * (1.0 + x.abs() / 1e5),
                "x = {x}: {s} {c} vs {es} {ec}"
            );
        }
        assert!(sin_cos(f64::NAN).0.is_nan());
        assert!(sin_cos(f64::INFINITY).1.is_nan());
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
    }

    #[test]
    fn lanes_equal_scalar_bitwise() {
        let x = [0.1, -2.5, 3.0, 1e6, -0.7, 4.2, -3.0, 0.0];
        let (s, c) = sin_cos_lanes(&x);
        for i in 0..8 {
            assert_eq!((s[i], c[i]), sin_cos(x[i]));
        }
    }

    /// Within ±π/4 the lanes take the kernel alone; it must give the reduced path's bits,
    /// up to and across the range's ends (where the reduction starts to pick n = ±1).
    #[test]
    fn kernel_only_lanes_equal_the_reduced_path() {
        let edge = KERNEL_RANGE;
        let mut xs = vec![0.0, -0.0, 1e-300, -1e-300, edge, -edge];
        let (mut up, mut down) = (edge, edge);
        for _ in 0..64 {
            up = f64::from_bits(up.to_bits() + 1);
            down = f64::from_bits(down.to_bits() - 1);
            xs.extend([up, -up, down, -down]);
        }
        xs.extend((0..4000).map(|i| -edge + 2.0 * edge * f64::from(i) / 3999.0));
        for x in xs {
            let (s, c) = sin_cos_lanes(&[x; 8]);
            let expected = sin_cos(x);
            assert_eq!(
                (s[0].to_bits(), c[0].to_bits()),
                (expected.0.to_bits(), expected.1.to_bits()),
                "x = {x:e}"
            );
        }
        assert!(sin_cos_lanes(&[f64::NAN; 8]).0[0].is_nan());
    }
}
