//! The grains' sine and cosine: one polynomial, the same bits on every machine.
//!
//! `World::update_subgrains` places every sub-grain of a dimer or trimer from its grain's
//! orientation θ, once per step. libm's `sin_cos` (glibc's `__sincos_fma` on this machine)
//! was about a fifth of a Table I run (`perf record` of `ratchet table1 --duration 1000`,
//! docs/PERFORMANCE.md), grain by grain through a call. This evaluates the whole array at
//! once, branch-free (four grains per instruction with AVX2 + FMA):
//! - reduction by π/2 with a Cody–Waite split of π/2 into three parts (fdlibm's `rem_pio2`
//!   constants; the product q · PIO2_1 is exact for |q| < 2²⁰), FMA for each part;
//! - fdlibm's `__kernel_sin` and `__kernel_cos` polynomials on the reduced argument;
//! - the quadrant's swap and signs by bit masks.
//!
//! Error: at most 2 units in the last place against libm (tests below; `cargo run --release
//! --example sincos_cost` measures it over the settled dimer pile and 10⁷ random angles).
//! Beyond |θ| = [`REDUCED_UP_TO`] the reduction would lose bits, and such angles take
//! libm's value instead (the same decision on every machine, from θ alone).
//!
//! Both paths (AVX2 and baseline) make the same IEEE operations in the same order, with
//! `mul_add` a fused multiply–add on both (the baseline calls the C library's correctly
//! rounded `fma`), so the bits do not depend on the processor, nor on the C library's own
//! sine — which they did with libm, whose result may differ between its versions and
//! between its FMA and SSE2 variants.

// The constants as fdlibm prints them (more digits than an f64 holds, the same values).
#![allow(clippy::excessive_precision)]

const FRAC_2_PI: f64 = std::f64::consts::FRAC_2_PI;
// π/2 in three parts: PIO2_1 + PIO2_2 + PIO2_3 (fdlibm's rem_pio2 constants, 33 + 33 + 53 bits).
const PIO2_1: f64 = 1.570_796_326_734_125_614_17;
const PIO2_2: f64 = 6.077_100_506_303_965_976_60e-11;
const PIO2_3: f64 = 2.022_266_248_711_166_455_80e-21;
// fdlibm's __kernel_sin and __kernel_cos coefficients.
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
/// 1.5 · 2⁵²: adding and subtracting it rounds to an integer (ties to even), and the low
/// bits of the sum are that integer.
const MAGIC: f64 = 6_755_399_441_055_744.0;

/// |θ| up to which the three-part reduction is used: 2¹⁹ · π/2 (fdlibm's medium range),
/// where q < 2²⁰ and q · PIO2_1 is exact. A grain turning at one radian per time unit
/// reaches it after 8·10⁵ time units.
pub const REDUCED_UP_TO: f64 = 823_549.6;

/// (sin θ, cos θ) by the polynomial, for |θ| ≤ [`REDUCED_UP_TO`] (larger θ: see [`sin_cos`]).
#[inline(always)]
fn poly(x: f64) -> (f64, f64) {
    let t = x * FRAC_2_PI + MAGIC;
    let q = t - MAGIC;
    let quadrant = t.to_bits();
    let r = (-q).mul_add(PIO2_1, x);
    let r = (-q).mul_add(PIO2_2, r);
    let r = (-q).mul_add(PIO2_3, r);
    let z = r * r;
    let w = z * z;
    let sr = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let s = r + z * r * (S1 + z * sr);
    let cr = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let one_hz = 1.0 - hz;
    let c = one_hz + (((1.0 - one_hz) - hz) + z * cr);
    // Quadrant k: (sin, cos) = (s, c), (c, −s), (−s, −c), (−c, s); by masks, no branch.
    let swap = 0u64.wrapping_sub(quadrant & 1);
    let (sb, cb) = (s.to_bits(), c.to_bits());
    let a = (sb & !swap) | (cb & swap);
    let b = (cb & !swap) | (sb & swap);
    let sign_sin = (quadrant & 2) << 62;
    let sign_cos = (quadrant.wrapping_add(1) & 2) << 62;
    (f64::from_bits(a ^ sign_sin), f64::from_bits(b ^ sign_cos))
}

/// (sin θ, cos θ) of one angle: the same bits as [`sin_cos_all`] gives for it.
pub fn sin_cos(theta: f64) -> (f64, f64) {
    if theta.abs() <= REDUCED_UP_TO { poly(theta) } else { theta.sin_cos() }
}

#[inline(always)]
fn poly_all(theta: &[f64], sn: &mut [f64], cs: &mut [f64]) {
    let n = theta.len();
    let (sn, cs) = (&mut sn[..n], &mut cs[..n]);
    for k in 0..n {
        (sn[k], cs[k]) = poly(theta[k]);
    }
}

/// [`poly_all`] compiled for AVX2 and FMA (four angles per instruction).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn poly_all_wide(theta: &[f64], sn: &mut [f64], cs: &mut [f64]) {
    poly_all(theta, sn, cs)
}

/// `sn[k], cs[k] = sin_cos(theta[k])` for every k (`sn` and `cs` at least as long as `theta`).
pub fn sin_cos_all(theta: &[f64], sn: &mut [f64], cs: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    let wide = super::simd::avx2() && std::arch::is_x86_feature_detected!("fma");
    #[cfg(not(target_arch = "x86_64"))]
    let wide = false;
    if wide {
        // SAFETY: the processor has AVX2 and FMA (just asked).
        #[cfg(target_arch = "x86_64")]
        unsafe {
            poly_all_wide(theta, sn, cs)
        }
    } else {
        // (The baseline's `mul_add` is a call to the C library's `fma`: the same bits.)
        poly_all(theta, sn, cs);
    }
    // Out of the reduction's range (no grain of the presets gets near it): libm's value.
    for k in 0..theta.len() {
        if !(theta[k].abs() <= REDUCED_UP_TO) {
            (sn[k], cs[k]) = theta[k].sin_cos();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// |a − b| in units in the last place of b.
    fn ulps(a: f64, b: f64) -> f64 {
        if a == b {
            return 0.0;
        }
        let ulp = f64::from_bits(b.abs().to_bits() + 1) - b.abs();
        ((a - b) / ulp).abs()
    }

    fn angles() -> Vec<f64> {
        let mut out = vec![0.0, -0.0, 1e-300, -1e-20, 0.5, 1.0, 3.0, -7.5, 1e3, -1e5, REDUCED_UP_TO, -REDUCED_UP_TO, 1e6, -3e7];
        for k in -64i32..=64 {
            let at = k as f64 * std::f64::consts::FRAC_PI_4;
            out.extend([at, f64::from_bits(at.to_bits() + 1)]);
            if k != 0 {
                out.push(f64::from_bits(at.to_bits() - 1));
            }
        }
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..200_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            out.push(((state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0) * 2e4);
        }
        out
    }

    #[test]
    fn within_two_ulp_of_libm() {
        let th = angles();
        let (mut sn, mut cs) = (vec![0.0; th.len()], vec![0.0; th.len()]);
        sin_cos_all(&th, &mut sn, &mut cs);
        for (k, &x) in th.iter().enumerate() {
            let (s, c) = x.sin_cos();
            // Relative to the larger of the pair (the error of the reduction is absolute):
            // near a zero of one the other is ±1.
            let scale = s.abs().max(c.abs());
            let e = |a: f64, b: f64| ulps(a, b).min((a - b).abs() / (scale * f64::EPSILON / 2.0));
            assert!(e(sn[k], s) <= 2.0 && e(cs[k], c) <= 2.0, "θ = {x:e}: ({}, {}) against libm ({s}, {c})", sn[k], cs[k]);
            assert!((sn[k] * sn[k] + cs[k] * cs[k] - 1.0).abs() < 4.0 * f64::EPSILON, "θ = {x:e}");
        }
    }

    #[test]
    fn exact_where_the_values_are_exact() {
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        // (sin −0 comes out +0, where libm keeps the sign: no position depends on it.)
        assert_eq!(sin_cos(-0.0), (0.0, 1.0));
        assert_eq!(sin_cos(1e-300), (1e-300, 1.0));
        // Beyond the reduction's range: libm's bits.
        assert_eq!(sin_cos(3e7), 3e7f64.sin_cos());
    }

    #[test]
    fn not_a_number_stays_one() {
        let (mut sn, mut cs) = ([0.0; 2], [0.0; 2]);
        sin_cos_all(&[f64::NAN, f64::INFINITY], &mut sn, &mut cs);
        assert!(sn.iter().chain(&cs).all(|v| v.is_nan()));
    }

    #[test]
    fn every_path_gives_the_same_bits() {
        let th = angles();
        let n = th.len();
        let (mut s1, mut c1, mut s2, mut c2) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let was = crate::sim::simd::avx2();
        crate::sim::simd::set(false);
        sin_cos_all(&th, &mut s1, &mut c1);
        crate::sim::simd::set(true);
        sin_cos_all(&th, &mut s2, &mut c2);
        crate::sim::simd::set(was);
        for k in 0..n {
            let one = sin_cos(th[k]);
            assert_eq!((s1[k].to_bits(), c1[k].to_bits()), (s2[k].to_bits(), c2[k].to_bits()), "θ = {:e}", th[k]);
            assert_eq!((one.0.to_bits(), one.1.to_bits()), (s2[k].to_bits(), c2[k].to_bits()), "θ = {:e}", th[k]);
        }
    }
}
