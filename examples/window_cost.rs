//! What a time-skewed window's start and end cost (issue 6, item 3; docs/PERFORMANCE.md,
//! twenty-second session): renumbering, the saved state, splitting and joining the lists, the
//! global rebuild at its end; everything but its wavefronts (`World::skew_seconds`).
//!
//! ```text
//! CACHE=/root/.cache/grain-ratchet/settled cargo run --release --example window_cost -- [windows] [steps]
//! ```
//! On the settled 10⁵ pile that `settled_scaling` caches with the same `CACHE` (default
//! 100 windows of 20 steps, each one `run` call), prints the start and end per window in ns
//! per sub-grain, and what that is per sub-grain-step in samples of 448 steps (the bench's
//! 10⁵ samples until the twenty-third session, one drive period: one window) and of 1792
//! (the bench's and `settled_scaling`'s: as many windows as the world's `skew_window` cuts
//! them into, one at the default of 2048 steps, two at 1024, the default until the
//! twenty-sixth session); and the start and end by phase
//! (`World::skew_phase_seconds`).

use grain_ratchet::World;
use grain_ratchet::perf::wide_scene;
use grain_ratchet::persist::Dec;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let windows: u32 = args.first().map_or(100, |a| a.parse().ok().filter(|&v| v >= 1).expect("windows ≥ 1"));
    let steps: u64 = args.get(1).map_or(20, |a| a.parse().ok().filter(|&v| v >= 16).expect("steps per window ≥ 16 (a wavefront)"));
    let n = 100_000;
    let scene = wide_scene(n).expect("scene");
    let dir = std::env::var("CACHE").unwrap_or_else(|_| "/root/.cache/grain-ratchet/settled".into());
    let bytes = std::fs::read(format!("{dir}/wide-{n}-settled-20000.bin")).expect("the settled 10^5 pile cached by settled_scaling (CACHE=dir)");
    let mut w = World::load_state(&scene, &mut Dec::new(&bytes)).expect("a cached state of this scene");
    for _ in 0..windows {
        w.run(steps).expect("run");
    }
    let (all, waves) = w.skew_seconds();
    let (taken, fell_back) = w.skew_windows();
    assert!(taken == windows as u64 && fell_back == 0, "{taken} windows taken, {fell_back} fell back");
    let per = (all - waves) * 1e9 / windows as f64 / n as f64;
    let per_sample = 1792u64.div_ceil(w.skew_window.max(1));
    let phases: Vec<String> = w.skew_phase_seconds().iter().map(|(k, v)| format!("{k} {:.1}", v * 1e9 / windows as f64 / n as f64)).collect();
    println!("by phase, ns per sub-grain per window: {}", phases.join(", "));
    println!(
        "{windows} windows of {steps} steps: start and end {per:.1} ns per sub-grain per window; {:.2} ns per sub-grain-step in samples of 448 steps (one window), {:.2} in 1792 ({per_sample} with windows of at most {} steps)",
        per / 448.0,
        per_sample as f64 * per / 1792.0,
        w.skew_window
    );
}
