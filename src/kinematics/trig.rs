//! Sine and cosine together, inlined, for the inner loops of kinematics.
//!
//! `f64::sin_cos` calls the C library, whose general routine (any argument, up to 1e308) took
//! 40 % of a seeded inverse-kinematics solve on the 7-link arm, seven calls an iteration. The
//! angles there are sums of a few joint angles, so a short reduction suffices: Cody–Waite with
//! π/2 in three parts, then fdlibm's minimax kernels on [−π/4, π/4]. Accurate to about 1 ulp
//! (the tests compare with the C library's), branch-free but for a fallback to it past `1e5`.

use std::f64::consts::FRAC_2_PI;

/// Beyond this the three-part reduction loses accuracy; the C library takes over. Below it, an
/// argument within about 1e-12 of a multiple of π/2 (not met as a sum of a few joint angles)
/// may lose a few ulps of the tiny result, never more than about 1e-28 absolutely.
const FAST_LIMIT: f64 = 1e5;

/// π/2 in three parts: the first two of 33 bits, so that their products with a quotient below
/// 2^20 are exact (fdlibm's `pio2_1`, `pio2_2`, `pio2_2t`, bit for bit).
const PIO2_1: f64 = f64::from_bits(0x3FF9_21FB_5440_0000);
const PIO2_2: f64 = f64::from_bits(0x3DD0_B461_1A60_0000);
const PIO2_2T: f64 = f64::from_bits(0x3BA3_198A_2E03_7073);

/// Adding and subtracting this rounds a double below 2^51 to the nearest integer.
const ROUNDER: f64 = 1.5 / f64::EPSILON;

/// `(sin x, cos x)`, within about an ulp of the correctly rounded values; NaN for NaN and
/// infinities, as `f64::sin_cos`.
#[inline]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    if !in_fast_range(x) {
        return x.sin_cos();
    }
    let ([sin], [cos]) = reduced_lanes(&[x]);
    (sin, cos)
}

/// [`sin_cos`] of each of `angles`: the sines, then the cosines, bit for bit the same.
///
/// The kinematics of an `N`-link arm needs `N` of them at once. They are computed in pairs,
/// each pair lane by lane without branches (the quadrant's swap and signs are bit masks), so
/// that the compiler puts a pair in two-lane vector instructions.
#[inline]
pub(crate) fn sin_cos_each<const N: usize>(angles: &[f64; N]) -> ([f64; N], [f64; N]) {
    let mut sines = [0.0; N];
    let mut cosines = [0.0; N];
    if !angles.iter().all(|x| in_fast_range(*x)) {
        for (k, x) in angles.iter().enumerate() {
            (sines[k], cosines[k]) = sin_cos(*x);
        }
        return (sines, cosines);
    }
    for pair in 0..N / 2 {
        let k = 2 * pair;
        let ([sin_0, sin_1], [cos_0, cos_1]) = reduced_lanes(&[angles[k], angles[k + 1]]);
        (sines[k], sines[k + 1]) = (sin_0, sin_1);
        (cosines[k], cosines[k + 1]) = (cos_0, cos_1);
    }
    if N % 2 == 1 {
        let ([sin], [cos]) = reduced_lanes(&[angles[N - 1]]);
        sines[N - 1] = sin;
        cosines[N - 1] = cos;
    }
    (sines, cosines)
}

/// Whether `x` is in the range of the fast reduction (NaN is not).
#[inline]
fn in_fast_range(x: f64) -> bool {
    x.abs() < FAST_LIMIT
}

/// Sines and cosines of `L` angles in the fast range, lane by lane without branches.
#[expect(
    clippy::inline_always,
    reason = "inlined per lane count, a pair stays in registers: 3 % fewer instructions"
)]
#[inline(always)]
fn reduced_lanes<const L: usize>(angles: &[f64; L]) -> ([f64; L], [f64; L]) {
    let mut sines = [0.0; L];
    let mut cosines = [0.0; L];
    for k in 0..L {
        let x = angles[k];
        // The quadrant `n`, rounded to the nearest integer, sits in the low bits of `shifted`.
        let shifted = x * FRAC_2_PI + ROUNDER;
        let quadrant = shifted - ROUNDER;
        let r = ((x - quadrant * PIO2_1) - quadrant * PIO2_2) - quadrant * PIO2_2T;
        let (sin, cos) = (kernel_sin(r).to_bits(), kernel_cos(r).to_bits());
        let n = shifted.to_bits();
        // Odd quadrants swap sine and cosine (and negate the new cosine); quadrants 2 and 3
        // negate both.
        let swap = (n & 1).wrapping_neg();
        let flip = (n & 2) << 62;
        let minus_sin = sin ^ SIGN;
        sines[k] = f64::from_bits(((cos & swap) | (sin & !swap)) ^ flip);
        cosines[k] = f64::from_bits(((minus_sin & swap) | (cos & !swap)) ^ flip);
    }
    (sines, cosines)
}

/// The sign bit of a double.
const SIGN: u64 = 1 << 63;

/// `sin r` for `|r| ≤ π/4` (fdlibm's `__kernel_sin`).
#[inline]
#[allow(clippy::excessive_precision)] // fdlibm's coefficients as it prints them
fn kernel_sin(r: f64) -> f64 {
    const S1: f64 = -1.666_666_666_666_663_243_48e-1;
    const S2: f64 = 8.333_333_333_322_489_461_24e-3;
    const S3: f64 = -1.984_126_982_985_794_931_34e-4;
    const S4: f64 = 2.755_731_370_707_006_767_89e-6;
    const S5: f64 = -2.505_076_025_340_686_341_95e-8;
    const S6: f64 = 1.589_690_995_211_550_102_21e-10;
    let z = r * r;
    let tail = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)));
    r + z * r * (S1 + z * tail)
}

/// `cos r` for `|r| ≤ π/4` (fdlibm's `__kernel_cos`, in musl's arrangement).
#[inline]
#[allow(clippy::excessive_precision)] // fdlibm's coefficients as it prints them
fn kernel_cos(r: f64) -> f64 {
    const C1: f64 = 4.166_666_666_666_660_190_37e-2;
    const C2: f64 = -1.388_888_888_887_410_957_49e-3;
    const C3: f64 = 2.480_158_728_947_672_941_78e-5;
    const C4: f64 = -2.755_731_435_139_066_330_35e-7;
    const C5: f64 = 2.087_572_321_298_174_827_90e-9;
    const C6: f64 = -1.135_964_755_778_819_482_65e-11;
    let z = r * r;
    let w = z * z;
    let tail = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let half = 0.5 * z;
    let one_less = 1.0 - half;
    // `1 − z/2` rounded, then what the rounding lost added back.
    one_less + (((1.0 - one_less) - half) + z * tail)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

    /// The distance in units in the last place of the larger of the two.
    fn ulps(a: f64, b: f64) -> f64 {
        let unit = f64::EPSILON * a.abs().max(b.abs()).max(f64::MIN_POSITIVE);
        (a - b).abs() / unit
    }

    fn check(x: f64) -> (f64, f64) {
        let (sin, cos) = sin_cos(x);
        let (std_sin, std_cos) = x.sin_cos();
        // Near a zero the relative error is that of the reduced argument: bound it absolutely.
        let error = |ours: f64, theirs: f64| {
            if theirs.abs() < 1e-3 {
                (ours - theirs).abs() / (f64::EPSILON * 1e-3)
            } else {
                ulps(ours, theirs)
            }
        };
        (error(sin, std_sin), error(cos, std_cos))
    }

    #[test]
    fn agrees_with_the_c_library_to_about_an_ulp() {
        let mut state = 0x2545_F491_4F6C_DD1D_u64;
        let mut worst: f64 = 0.0;
        for i in 0..400_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let unit = (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0;
            // Joint-angle sums, then the whole fast range.
            let x = unit * [4.0 * PI, 40.0, FAST_LIMIT][i % 3];
            let (s, c) = check(x);
            worst = worst.max(s).max(c);
        }
        assert!(worst <= 1.5, "worst error {worst} ulp");
    }

    #[test]
    fn exact_at_quadrant_points_and_hard_cases() {
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        for k in -64..=64 {
            let x = f64::from(k) * FRAC_PI_2;
            let (s, c) = check(x);
            assert!(s <= 1.5 && c <= 1.5, "{x}: {s} {c}");
            for nudge in [x.next_up(), x.next_down()] {
                let (s, c) = check(nudge);
                assert!(s <= 1.5 && c <= 1.5, "{nudge}: {s} {c}");
            }
        }
        // Tiny, at the kernels' edge (±π/4 from a quadrant point), the end of the fast range.
        for x in [1e-300, 1e-8, FRAC_PI_4, 3.0 * FRAC_PI_4, 1e5 - 1.0] {
            let (s, c) = check(x);
            assert!(s <= 1.5 && c <= 1.5, "{x}: {s} {c}");
        }
    }

    #[test]
    fn a_set_with_a_library_angle_is_each_angle_alone_bit_for_bit() {
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let angles = [0.3, -2.9, 7.0, -0.0, 1e5, f64::NAN, 3.0 * FRAC_PI_2];
        let (sines, cosines) = sin_cos_each(&angles);
        for (k, x) in angles.iter().enumerate() {
            let (sin, cos) = sin_cos(*x);
            assert_eq!(bits(&[sines[k], cosines[k]]), bits(&[sin, cos]), "{x}");
        }
    }

    /// The one-angle version with branches that `reduced_lanes` replaced.
    fn branchy(x: f64) -> (f64, f64) {
        let quadrant = (x * FRAC_2_PI + ROUNDER) - ROUNDER;
        let r = ((x - quadrant * PIO2_1) - quadrant * PIO2_2) - quadrant * PIO2_2T;
        let (sin, cos) = (kernel_sin(r), kernel_cos(r));
        #[allow(clippy::cast_possible_truncation)]
        let n = quadrant as i64;
        let (sin, cos) = if n & 1 == 0 { (sin, cos) } else { (cos, -sin) };
        if n & 2 == 0 { (sin, cos) } else { (-sin, -cos) }
    }

    #[test]
    fn the_masks_are_the_branches_bit_for_bit() {
        let bits = |(s, c): (f64, f64)| (s.to_bits(), c.to_bits());
        let mut state = 0x1F83_D9AB_FB41_BD6B_u64;
        for i in 0..200_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let unit = (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0;
            // Every quadrant, negative ones included, then the whole fast range.
            let x = unit * [4.0 * PI, 100.0, FAST_LIMIT.next_down()][i % 3];
            assert_eq!(bits(sin_cos(x)), bits(branchy(x)), "{x}");
            // Four angles: two pairs; seven: three pairs and the odd one out.
            let four = [x, -x, 0.5 * x, x + 1.0];
            let (sines, cosines) = sin_cos_each(&four);
            let seven = [x, -x, 0.5 * x, x + 1.0, 2.0 * x, x - 3.0, -0.25 * x];
            let (sines_7, cosines_7) = sin_cos_each(&seven);
            // (Some of them past the fast range, which sends the whole set to the library.)
            let one = |x: f64| {
                bits(if in_fast_range(x) {
                    branchy(x)
                } else {
                    x.sin_cos()
                })
            };
            for k in 0..7 {
                assert_eq!(bits((sines_7[k], cosines_7[k])), one(seven[k]));
                if k < 4 {
                    assert_eq!(bits((sines[k], cosines[k])), one(four[k]));
                }
            }
        }
    }

    #[test]
    fn falls_back_beyond_the_fast_range() {
        for x in [1e5, -3.5e7, 1e300] {
            assert_eq!(sin_cos(x), x.sin_cos());
        }
        assert!(sin_cos(f64::NAN).0.is_nan() && sin_cos(f64::INFINITY).1.is_nan());
        assert!(sin_cos(f64::NEG_INFINITY).0.is_nan());
    }
}
