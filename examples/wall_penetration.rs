//! How deep do sub-grain centres press into the base, and how close do two sub-grains get?
//! The paper's soft contact (k_g = 20) lets a grain that meets the base at the drive's peak
//! speed A ω compress by about A ω / √k_g, which passes r_g above A_d ≈ 0.6 at 69 Hz.
//!
//! cargo run --release --example wall_penetration -- SCENE AMPLITUDE STEPS [WALL_K]

use grain_ratchet::{Scene, World};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 4 {
        eprintln!("usage: wall_penetration SCENE AMPLITUDE STEPS [WALL_K]");
        std::process::exit(2);
    }
    let mut s = Scene::load(&args[1]).unwrap_or_else(|e| panic!("{e}"));
    s.drive.amplitude = args[2].parse().expect("amplitude");
    let steps: u64 = args[3].parse().expect("steps");
    if let Some(k) = args.get(4) {
        s.model.wall_k = Some(k.parse().expect("wall_k"));
    }
    let mut w = World::new(&s).unwrap_or_else(|e| panic!("{e}"));
    w.leak_depth = f64::INFINITY;
    let (mut deepest, mut closest, mut below) = (f64::INFINITY, f64::INFINITY, 0u64);
    for _ in 0..steps {
        w.step().unwrap_or_else(|e| panic!("{e}"));
        deepest = deepest.min(w.min_base_distance);
        below += (w.min_base_distance < 0.0) as u64;
        let (x, y, nl) = (&w.subs.x, &w.subs.y, &w.neighbors);
        for p in 0..nl.len() {
            let (i, j) = nl.pair(p);
            let d = ((x[i] - x[j] + nl.shift[p]).powi(2) + (y[i] - y[j]).powi(2)).sqrt();
            closest = closest.min(d);
        }
    }
    println!(
        "{} A_d={} wall_k={} steps={}: deepest centre {:+.4} (negative: below the surface), \
         steps with a centre below {:.2}%, closest pair {:.4}, backstop events {}",
        s.name,
        s.drive.amplitude,
        s.model.wall_k.unwrap_or(s.model.k),
        steps,
        deepest,
        100.0 * below as f64 / steps as f64,
        closest,
        w.backstops
    );
}
