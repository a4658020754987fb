//! Cost per sub-grain-step against N on settled wide piles (issue 6, item 3), every sample of
//! every row alternated with the others' in one process, so that a machine whose speed drifts
//! in spells (docs/PERFORMANCE.md, the Zen 3 VM) falls on all rows alike.
//!
//! ```text
//! cargo run --release --example settled_scaling -- [rows] [sub-grain-steps per sample] [samples]
//! ```
//! A row is `N` (the world's default: time-skewed windows from `SKEW_FROM` sub-grains),
//! `N:plain` (the plain step), `N:skew` (windows wherever the scene is order-free, from 4096
//! sub-grains), or tunings of the windows joined by `+`: `kK` (wavefronts of K steps), `sSKIN`
//! (block lists of that skin), `bB` (blocks of B sub-grains), `wW` (windows of at most W
//! steps), `c0` (no common-motion test for the block lists), e.g. `100000:b256+k16`;
//! defaults `1000,5000:plain,5000:skew,20000:plain,20000:skew,100000:plain,100000`,
//! 4·10⁷ sub-grain-steps per sample (rounded to whole runs of wrap periods of 256 steps that
//! are also whole drive periods, 1792 steps for the paper's drive, at least one, so that every
//! row has the same share of wrap steps and of the drive's phases), 5 samples. Each pile first runs
//! `SETTLE` steps from its drop by the plain step (default 20 000, the 100 time units of
//! `ratchet bench`'s `--settle`); with `CACHE=dir`, settled states are kept there as checkpoint
//! payloads and read back by later runs. A pile 2000 steps from its drop is still bouncing:
//! half the contacts of a settled one, and at 10⁵ sub-grains a third to a half cheaper per step,
//! so short settling understates a wide box's cost. `WARM=steps` runs that many untimed steps
//! before each timed sample (default 0): a sample's first window pays for its storage (page
//! faults), which a long run pays once. Prints per row the contacts and near-base
//! sub-grains per sub-grain (the same for settled piles at every N), then the fastest and the
//! median sample in ns per sub-grain-step, the median over the samples of the row's time over
//! the first row's in the same round (rows run one after the other, so a spell of the machine
//! falls on both of a round's samples: this ratio resolves differences the times alone do not),
//! the windows taken and undone, and the block-steps per block-list build in the samples'
//! windows (approximate where a window fell back). `benches/callgrind_cost.sh` runs it under
//! valgrind for counts that do not depend on the machine's speed.

use grain_ratchet::World;
use grain_ratchet::perf::{drive_period_steps, wide_scene};
use grain_ratchet::persist::{Dec, Enc};
use std::time::Instant;

/// A row's tunings of the windows (None: the world's default): steps per wavefront, block
/// skin, sub-grains per block, steps per window.
#[derive(Clone, Copy, Default)]
struct Tuning {
    k: Option<usize>,
    skin: Option<f64>,
    block: Option<usize>,
    window: Option<u64>,
    plain_test: bool,
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    // Each row: N, its way, and what a tuned row sets.
    let rows: Vec<(usize, &str, Tuning)> = args
        .first()
        .map_or("1000,5000:plain,5000:skew,20000:plain,20000:skew,100000:plain,100000", |a| a.as_str())
        .split(',')
        .map(|r| {
            let (n, way) = r.split_once(':').unwrap_or((r, "default"));
            let n: usize = n.trim().parse().ok().filter(|&n| n >= 2).expect("rows: N, N:plain or N:skew with N ≥ 2");
            fn bad<T>(way: &str) -> T {
                panic!("rows: the way is plain, skew, or tunings kK (K ≥ 1 steps), sSKIN (SKIN > 0), bB (B ≥ 1 sub-grains per block), wW (W ≥ 1 steps per window), c0 (no common-motion test) joined by +, not {way}")
            }
            let Tuning { mut k, mut skin, mut block, mut window, mut plain_test } = Tuning::default();
            if !matches!(way, "default" | "plain" | "skew") {
                for t in way.split('+') {
                    let v = &t[t.len().min(1)..];
                    match t.chars().next() {
                        Some('k') => k = Some(v.parse().ok().filter(|&k: &usize| k >= 1).unwrap_or_else(|| bad(way))),
                        Some('s') => skin = Some(v.parse().ok().filter(|&v: &f64| v > 0.0).unwrap_or_else(|| bad(way))),
                        Some('b') => block = Some(v.parse().ok().filter(|&b: &usize| b >= 1).unwrap_or_else(|| bad(way))),
                        Some('c') if v == "0" => plain_test = true,
                        Some('w') => window = Some(v.parse().ok().filter(|&w: &u64| w >= 1).unwrap_or_else(|| bad(way))),
                        _ => bad(way),
                    }
                }
            }
            (n, way, Tuning { k, skin, block, window, plain_test })
        })
        .collect();
    let work: f64 = args.get(1).map_or(4e7, |a| a.parse().ok().filter(|&v: &f64| v > 0.0).expect("sub-grain-steps per sample > 0"));
    let samples: usize = args.get(2).map_or(5, |a| a.parse().ok().filter(|&v| v >= 1).expect("samples ≥ 1"));
    let settle: u64 = std::env::var("SETTLE").map_or(20_000, |v| v.parse().expect("SETTLE: steps"));
    let cache = std::env::var("CACHE").ok();
    let warm: u64 = std::env::var("WARM").map_or(0, |v| v.parse().expect("WARM: steps"));
    // Each N settled (or read from the cache) once, with the world's own default for windows;
    // its rows are copies of it.
    let mut settled: Vec<(usize, World, bool)> = Vec::new();
    let mut worlds = Vec::new();
    for &(n, way, Tuning { k, skin, block, window, plain_test }) in &rows {
        if !settled.iter().any(|e| e.0 == n) {
            let scene = wide_scene(n).expect("scene");
            let path = cache.as_ref().map(|d| format!("{d}/wide-{n}-settled-{settle}.bin"));
            let cached = path.as_ref().and_then(|p| std::fs::read(p).ok());
            let (w, default) = match cached {
                Some(bytes) => {
                    let w = World::load_state(&scene, &mut Dec::new(&bytes)).expect("a cached state of this scene");
                    let d = w.skew_allowed;
                    (w, d)
                }
                None => {
                    let mut w = World::new(&scene).expect("world");
                    let d = w.skew_allowed;
                    w.skew_allowed = false;
                    w.run(settle).expect("settle");
                    if let Some(p) = &path {
                        let mut e = Enc::new();
                        w.save_state(&mut e);
                        std::fs::write(p, &e.buf).expect("write the cached state");
                    }
                    (w, d)
                }
            };
            eprintln!("settled wide-{n}");
            settled.push((n, w, default));
        }
        let (_, base, default) = settled.iter().find(|e| e.0 == n).expect("settled above");
        let mut w = base.clone();
        w.skew_allowed = match way {
            "plain" => false,
            "default" => *default,
            _ => true,
        };
        if let Some(k) = k {
            w.skew_k = k;
        }
        if let Some(skin) = skin {
            w.skew_skin = skin;
        }
        if let Some(b) = block {
            w.skew_block = b;
        }
        if let Some(l) = window {
            w.skew_window = l;
        }
        w.skew_common_motion = !plain_test;
        worlds.push(w);
    }
    // Each row's samples are whole runs of `unit` steps: whole wrap periods (256 steps) within
    // 2% of a period of a whole number of drive periods (1792 steps, 4.01 periods, for the
    // paper's drive at dt 0.005), so that every row has the same share of wrap steps and of
    // every phase of the drive (a wide pile's cost per step follows the phase by up to 30%).
    let units: Vec<u64> = worlds
        .iter()
        .map(|w| {
            let period = drive_period_steps(&w.scene);
            (1..=64u64)
                .map(|m| m * 256)
                .find(|&u| {
                    let k = (u as f64 / period).round();
                    k >= 1.0 && (u as f64 - k * period).abs() <= 0.02 * period
                })
                .unwrap_or(256)
        })
        .collect();
    let mut times = vec![Vec::new(); rows.len()];
    // Time-skewed windows taken and fallen back to the plain step, in the timed steps; and
    // the block-steps they took and their block lists' builds.
    let mut windows = vec![(0u64, 0u64); rows.len()];
    let mut builds = vec![(0u64, 0u64); rows.len()];
    for sample in 0..samples {
        for (r, &(n, way, ..)) in rows.iter().enumerate() {
            let unit = units[r];
            let steps = ((work / n as f64 / unit as f64).round() as u64).max(1) * unit;
            if sample == 0 {
                // (Read by benches/callgrind_cost.sh.)
                eprintln!("row {n}:{way}: {steps} steps per sample");
            }
            let mut v = worlds[r].clone();
            v.run(warm).expect("warm-up");
            let before = v.skew_windows();
            let b0 = v.skew_builds();
            let t = Instant::now();
            v.run(steps).expect("run");
            times[r].push(t.elapsed().as_secs_f64() * 1e9 / (steps as f64 * n as f64));
            let after = v.skew_windows();
            windows[r].0 += after.0 - before.0;
            windows[r].1 += after.1 - before.1;
            if after.0 > before.0 {
                builds[r].0 += steps * (n / v.skew_block) as u64;
                builds[r].1 += v.skew_builds() - b0;
            }
        }
    }
    println!(
        "{:>8} {:>14} {:>14} {:>14} {:>12} {:>12} {:>10} {:>9} {:>9} {:>12}",
        "subs", "way", "contacts/sub", "near/sub", "fastest ns", "median ns", "/row 1", "windows", "fell back", "steps/build"
    );
    // Each row's time over the first row's, round by round (before the times are sorted).
    let ratios: Vec<f64> = (0..rows.len())
        .map(|r| {
            let mut q: Vec<f64> = times[r].iter().zip(&times[0]).map(|(a, b)| a / b).collect();
            q.sort_by(f64::total_cmp);
            q[q.len() / 2]
        })
        .collect();
    for (r, &(n, way, ..)) in rows.iter().enumerate() {
        let w = &worlds[r];
        let t = &mut times[r];
        t.sort_by(f64::total_cmp);
        println!(
            "{n:>8} {way:>14} {:>14.3} {:>14.3} {:>12.2} {:>12.2} {:>10.4} {:>9} {:>9} {:>12}",
            w.pair_contacts() as f64 / n as f64,
            w.near_base_count() as f64 / n as f64,
            t[0],
            t[t.len() / 2],
            ratios[r],
            windows[r].0,
            windows[r].1,
            if builds[r].1 > 0 { format!("{:.1}", builds[r].0 as f64 / builds[r].1 as f64) } else { "-".into() }
        );
    }
}
