//! Time `World::run` on wide piles with time-skewed windows on and off (issue 6, item 3):
//! ns per sub-grain-step, fastest of `samples` samples of `steps` steps from the same settled
//! state; the windows taken and fallen back; whether both ways end in the same state hash; and,
//! for the last skewed sample, the share of its windows' time spent in the wavefronts and the
//! block-steps per block-list build. Both columns are timed whatever the scene's default
//! (`World::skew_allowed` is set for each). The samples of the plain and the skewed runs
//! alternate (one of each in turn), so that a machine whose speed drifts falls on both alike.
//!
//! ```text
//! cargo run --release --example skew_run -- [n,n,...] [steps] [settle steps] [samples]
//! ```
//! (defaults: n = 1000, 10000, 100000; 1024 steps; 20 000 steps of settling, the 100 time units
//! of `ratchet bench`; 3 samples. Until the seventeenth session the default was 2000 steps: a
//! wide pile is then still bouncing, with half a settled pile's contacts, and at 10⁵
//! sub-grains both steps cost a third to a half less than on a settled pile,
//! `examples/settled_scaling.rs`.) With the environment variable `SKEW_ONLY` set, only the skewed samples are run (for a profile). With
//! `SKEW_KS=8,16` (say), one skewed row per number of steps per wavefront (`World::skew_k`),
//! their samples alternated with each other's and the plain ones; with `SKEW_SKINS=0.2,0.25`,
//! likewise one per skin of the block lists (`World::skew_skin`; every K with every skin).
//! Wide piles below 4096 sub-grains are not order-free: both columns are the plain step.

use grain_ratchet::World;
use grain_ratchet::perf::wide_scene;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let ns: Vec<usize> = args.first().map_or(vec![1000, 10000, 100000], |a| a.split(',').map(|v| v.parse().expect("n")).collect());
    let steps: u64 = args.get(1).map_or(1024, |a| a.parse().expect("steps"));
    let settle: u64 = args.get(2).map_or(20_000, |a| a.parse().expect("settle"));
    let samples: usize = args.get(3).map_or(3, |a| a.parse().expect("samples"));
    let ks: Option<Vec<usize>> = std::env::var("SKEW_KS")
        .ok()
        .map(|v| v.split(',').map(|k| k.trim().parse().ok().filter(|&k: &usize| k >= 1).expect("SKEW_KS: counts ≥ 1, comma-separated")).collect());
    let skins: Option<Vec<f64>> = std::env::var("SKEW_SKINS").ok().map(|v| {
        v.split(',').map(|k| k.trim().parse().ok().filter(|&k: &f64| k.is_finite() && k > 0.0).expect("SKEW_SKINS: skins > 0, comma-separated")).collect()
    });
    let skew_only = std::env::var_os("SKEW_ONLY").is_some();
    println!(
        "{:>8} {:>4} {:>6} {:>12} {:>12} {:>8} {:>8} {:>9} {:>8} {:>10} {:>10}",
        "subs", "K", "skin", "plain ns", "skewed ns", "ratio", "windows", "fell back", "same", "% in waves", "steps/build"
    );
    for n in ns {
        let mut w = World::new(&wide_scene(n).expect("scene")).expect("world");
        w.skew_allowed = false;
        w.run(settle).expect("settle");
        // The configurations: None the plain step, Some((k, skin)) skewed windows of k steps
        // per wavefront and block lists of that skin.
        let mut configs: Vec<Option<(usize, f64)>> = if skew_only { vec![] } else { vec![None] };
        for k in ks.clone().unwrap_or_else(|| vec![w.skew_k]) {
            for &skin in skins.as_deref().unwrap_or(&[w.skew_skin]) {
                configs.push(Some((k, skin)));
            }
        }
        let mut best = vec![f64::INFINITY; configs.len()];
        let mut last: Vec<Option<World>> = vec![None; configs.len()];
        for _ in 0..samples {
            for (c, cfg) in configs.iter().enumerate() {
                let mut v = w.clone();
                v.skew_allowed = cfg.is_some();
                if let Some((k, skin)) = *cfg {
                    v.skew_k = k;
                    v.skew_skin = skin;
                }
                let t = Instant::now();
                v.run(steps).expect("run");
                best[c] = best[c].min(t.elapsed().as_secs_f64() * 1e9 / (steps as f64 * n as f64));
                last[c] = Some(v);
            }
        }
        let (plain, p) = if skew_only { (f64::NAN, None) } else { (best[0], last[0].take()) };
        for (c, cfg) in configs.iter().enumerate() {
            let Some((k, skin)) = *cfg else { continue };
            let s = last[c].as_ref().expect("sampled");
            let (taken, fell) = s.skew_windows();
            // The last sample's windows: the share of their time in the wavefronts, and block
            // builds per block-step.
            let (all, waves) = s.skew_seconds();
            let per_build = (steps as f64 * (n / 64) as f64) / s.skew_builds() as f64;
            let same = p.as_ref().map_or("-".to_string(), |p| (p.state_hash() == s.state_hash()).to_string());
            println!(
                "{n:>8} {k:>4} {skin:>6.3} {plain:>12.2} {:>12.2} {:>8.2} {taken:>8} {fell:>9} {same:>8} {:>10.1} {:>10.2}",
                best[c],
                best[c] / plain,
                100.0 * waves / all,
                per_build
            );
        }
    }
}
