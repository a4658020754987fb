//! What this machine's memory hierarchy alone does to the cost per sub-grain-step from 10³
//! to 10⁵ sub-grains (issue 6, item 3): a stand-in for one step that does next to no
//! arithmetic but touches as many bytes per sub-grain as the step does.
//!
//! `A` arrays of `n` f64 (one value per sub-grain each; the wide box's step reads or writes
//! some 40 per-sub-grain arrays of 8 bytes, plus its pair list and contact memories) are
//! swept in turn, each sweep reading two arrays and writing a third, as the step's stages
//! do; the time per element of one "step" (every array swept once) is printed for each n.
//!
//! ```text
//! cargo run --release --example stream_bound -- [arrays] [n,n,...]
//! ```
//! (defaults: 36 arrays; n = 1000, 10000, 100000). Fastest of 5 samples of ≈ 0.3 s each.

use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arrays: usize = args.get(1).map(|a| a.parse().expect("arrays: a positive integer")).unwrap_or(36);
    let sizes: Vec<usize> = args
        .get(2)
        .map(|s| s.split(',').map(|v| v.parse().expect("n: positive integers, comma separated")).collect())
        .unwrap_or(vec![1000, 10_000, 100_000]);
    assert!(arrays >= 3, "arrays: at least 3");
    println!("arrays {arrays} × n f64 ({} bytes per element and step)", arrays * 8);
    println!("{:>8} {:>10} {:>12} {:>10}", "n", "MB", "ns/element", "GB/s");
    let mut first = None;
    for &n in &sizes {
        let mut a: Vec<Vec<f64>> = (0..arrays).map(|k| (0..n).map(|i| (i + k) as f64 * 1e-3).collect()).collect();
        // One "step": arrays/3 sweeps, each z = x + c·y over three of the arrays.
        let step = |a: &mut Vec<Vec<f64>>| {
            for t in 0..arrays / 3 {
                let (lo, hi) = a.split_at_mut(3 * t + 2);
                let z = &mut hi[0];
                let (x, y) = (&lo[3 * t], &lo[3 * t + 1]);
                for ((z, &x), &y) in z.iter_mut().zip(x).zip(y) {
                    *z = x + 1e-9 * y;
                }
            }
        };
        let steps = (3e8 / (n * arrays) as f64).ceil() as usize;
        let mut best = f64::INFINITY;
        for _ in 0..5 {
            let t0 = Instant::now();
            for _ in 0..steps {
                step(&mut a);
            }
            best = best.min(t0.elapsed().as_secs_f64() / steps as f64);
        }
        let ns = best * 1e9 / n as f64;
        let gbs = (arrays / 3 * 3 * 8 * n) as f64 / best / 1e9;
        let ratio = first.map(|f: f64| format!("  ×{:.2}", ns / f)).unwrap_or_default();
        first.get_or_insert(ns);
        println!("{n:>8} {:>10.1} {ns:>12.3} {gbs:>10.1}{ratio}", (arrays * 8 * n) as f64 / 1e6);
        // Keep the sums alive.
        assert!(a.iter().all(|v| v[n / 2].is_finite()));
    }
}
