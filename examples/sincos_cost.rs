//! What the grains' sin/cos costs in a rotating scene, and what a polynomial one would save
//! (issue 6, a lead for items 1 and 6; not used by the core, which calls libm's `sin_cos`).
//!
//! `World::update_subgrains` places every sub-grain of a dimer or trimer from its grain's
//! pose with one `f64::sin_cos` per grain and step (glibc's `__sincos_fma` here): a
//! `perf record -e cpu-clock` of `ratchet bench --scenes table1-2-dimers --wide ''` puts it at
//! about a quarter of the dimer step (docs/PERFORMANCE.md). This times, on the orientations of
//! the settled 100-dimer pile:
//! - libm's `sin_cos`, grain by grain, as the core calls it;
//! - a Cody–Waite reduction by π/2 (three FMA parts) and fdlibm's kernel polynomials, over
//!   the whole array at once (AVX2 + FMA where the machine has them), branch-free;
//!
//! and the polynomial's largest error against libm, in units in the last place, over the
//! pile's orientations and 10⁷ pseudo-random angles in [−R, R].
//!
//! ```text
//! cargo run --release --example sincos_cost -- [R] [settle steps]
//! ```
//! (defaults: R = 10⁴ rad, 20 000 steps.) Fastest of 7 interleaved samples of 10⁵ sweeps.
//!
//! Using it in the core would change the last bits of every rotating scene (and so, through
//! the chaos of a pile, its trajectories and its golden recording), which is why it is a lead
//! measured here and not a change made.

// The constants as fdlibm prints them (more digits than an f64 holds, the same values).
#![allow(clippy::excessive_precision)]

use grain_ratchet::{Scene, World};
use std::time::Instant;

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

#[inline(always)]
fn poly_sin_cos(x: f64) -> (f64, f64) {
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

#[inline(always)]
fn poly_all(theta: &[f64], sn: &mut [f64], cs: &mut [f64]) {
    let n = theta.len();
    let (sn, cs) = (&mut sn[..n], &mut cs[..n]);
    for k in 0..n {
        let (s, c) = poly_sin_cos(theta[k]);
        sn[k] = s;
        cs[k] = c;
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn poly_all_avx2(theta: &[f64], sn: &mut [f64], cs: &mut [f64]) {
    poly_all(theta, sn, cs)
}

fn poly_dispatch(theta: &[f64], sn: &mut [f64], cs: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma") {
        // SAFETY: the features were just detected.
        return unsafe { poly_all_avx2(theta, sn, cs) };
    }
    poly_all(theta, sn, cs)
}

fn libm_all(theta: &[f64], sn: &mut [f64], cs: &mut [f64]) {
    for ((&x, s), c) in theta.iter().zip(sn.iter_mut()).zip(cs.iter_mut()) {
        (*s, *c) = x.sin_cos();
    }
}

/// |a − b| in units in the last place of b.
fn ulps(a: f64, b: f64) -> f64 {
    if a == b {
        return 0.0;
    }
    let ulp = f64::from_bits(b.abs().to_bits() + 1) - b.abs();
    ((a - b) / ulp).abs()
}

fn main() {
    let mut args = std::env::args().skip(1);
    let range: f64 = args.next().map(|s| s.parse().expect("R: a positive number")).unwrap_or(1e4);
    let settle: u64 = args.next().map(|s| s.parse().expect("settle steps: a count")).unwrap_or(20_000);
    let mut w = World::new(&Scene::load("table1-2-dimers").unwrap()).unwrap();
    w.run(settle).unwrap();
    let theta = w.grains.theta.clone();
    let n = theta.len();
    let spread = theta.iter().fold(0.0f64, |m, t| m.max(t.abs()));
    println!("table1-2-dimers after {settle} steps: {n} grains, |θ| up to {spread:.1} rad");
    let (mut s1, mut c1, mut s2, mut c2) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let sweeps = 100_000;
    let (mut best_libm, mut best_poly) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..7 {
        let t = Instant::now();
        for _ in 0..sweeps {
            libm_all(std::hint::black_box(&theta), &mut s1, &mut c1);
        }
        best_libm = best_libm.min(t.elapsed().as_secs_f64());
        let t = Instant::now();
        for _ in 0..sweeps {
            poly_dispatch(std::hint::black_box(&theta), &mut s2, &mut c2);
        }
        best_poly = best_poly.min(t.elapsed().as_secs_f64());
    }
    let per = |s: f64| s * 1e9 / (sweeps * n) as f64;
    println!("ns per grain: libm sin_cos {:.2}, polynomial {:.2} ({:.1}× faster)", per(best_libm), per(best_poly), best_libm / best_poly);
    println!("µs per step of the {n} grains: libm {:.3}, polynomial {:.3}", per(best_libm) * n as f64 / 1e3, per(best_poly) * n as f64 / 1e3);
    let pile = (0..n).fold(0.0f64, |m, k| m.max(ulps(s2[k], s1[k])).max(ulps(c2[k], c1[k])));
    let same = (0..n).filter(|&k| s1[k] == s2[k] && c1[k] == c2[k]).count();
    println!("pile: largest error {pile:.2} ulp; {same} of {n} grains get libm's bits exactly");
    // A fixed-seed xorshift over [−R, R].
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let (mut worst, mut at, mut differ) = (0.0f64, 0.0, 0u64);
    let samples = 10_000_000u64;
    for _ in 0..samples {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        let x = ((state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0) * range;
        let (s, c) = poly_sin_cos(x);
        let (sl, cl) = x.sin_cos();
        let e = ulps(s, sl).max(ulps(c, cl));
        if e > worst {
            (worst, at) = (e, x);
        }
        differ += u64::from(s != sl || c != cl);
    }
    println!(
        "{samples} angles in [−{range}, {range}]: largest error {worst:.2} ulp (at {at:.6}); {:.2}% differ from libm in some bit",
        100.0 * differ as f64 / samples as f64
    );
}
