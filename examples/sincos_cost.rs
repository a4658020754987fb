//! What the grains' sin/cos costs in a rotating scene: libm's against the core's polynomial
//! (`sim::trig`, which the core calls since 2026-12-17; issue 6, items 1 and 6).
//!
//! `World::update_subgrains` places every sub-grain of a dimer or trimer from its grain's
//! pose with one sine and cosine per grain and step. With libm's `f64::sin_cos` (glibc's
//! `__sincos_fma` here), a `perf record -e cpu-clock` of `ratchet bench --scenes
//! table1-2-dimers --wide ''` put it at about a quarter of the dimer step
//! (docs/PERFORMANCE.md). This times, on the orientations of the settled 100-dimer pile:
//! - libm's `sin_cos`, grain by grain, as the core called it;
//! - `sim::trig::sin_cos_all`: a Cody–Waite reduction by π/2 (three FMA parts) and fdlibm's
//!   kernel polynomials, over the whole array at once (AVX2 + FMA where the machine has
//!   them), branch-free;
//!
//! and the polynomial's largest error against libm, in units in the last place, over the
//! pile's orientations and 10⁷ pseudo-random angles in [−R, R].
//!
//! ```text
//! cargo run --release --example sincos_cost -- [R] [settle steps]
//! ```
//! (defaults: R = 10⁴ rad, 20 000 steps.) Fastest of 7 interleaved samples of 10⁵ sweeps.

use grain_ratchet::sim::trig::{sin_cos, sin_cos_all};
use grain_ratchet::{Scene, World};
use std::time::Instant;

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
            sin_cos_all(std::hint::black_box(&theta), &mut s2, &mut c2);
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
        let (s, c) = sin_cos(x);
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
