//! How often a skewed window's block lists would be rebuilt by a motion test relative to
//! their sub-grains' common motion (issue 6, item 3; docs/PERFORMANCE.md, twenty-second
//! session): a lead, not in the core.
//!
//! ```text
//! cargo run --release --example coherent_motion
//! ```
//! A list built with skin s holds every pair closer than r_g + s, and stays complete while
//! no sub-grain has moved s/2 since its build. The pair distances do not change when every
//! sub-grain moves by the same vector c, so the test may as well ask |d − c| < s/2 for any c
//! common to the list's sub-grains at that step. Here, on the settled 10⁵ pile of
//! `settled_scaling` (its cache: `CACHE=/root/.cache/grain-ratchet/settled`, made by
//! `settled_scaling` with that variable set), groups of 128 sub-grains consecutive in x (a
//! block list's two blocks) are followed by the plain step for 200 steps from six starts, and
//! the mean number of steps until the first sub-grain of a group reaches s/2 = 0.125 is
//! printed for the plain test (c = 0), for c the centre of the group's displacements at that
//! step, and for c that centre one step earlier (what a kernel could use); and until the
//! plain test and the common-motion test (the displacements in a box of diagonal at most s,
//! test (2) of `NeighborList::needs_rebuild`, which the windows now use) both fail (floors
//! not followed here).

use grain_ratchet::World;
use grain_ratchet::perf::wide_scene;
use grain_ratchet::persist::Dec;

fn main() {
    let n = 100000;
    let scene = wide_scene(n).unwrap();
    let dir = std::env::var("CACHE").unwrap_or_else(|_| "/root/.cache/grain-ratchet/settled".into());
    let bytes = std::fs::read(format!("{dir}/wide-{n}-settled-20000.bin")).expect("the settled 10^5 pile cached by settled_scaling (CACHE=dir)");
    let mut w = World::load_state(&scene, &mut Dec::new(&bytes)).unwrap();
    w.skew_allowed = false;
    // Groups of 128 consecutive sub-grains in x order.
    let mut idx: Vec<usize> = (0..n).collect();
    idx.sort_by(|&a, &b| w.subs.x[a].total_cmp(&w.subs.x[b]));
    let lim = 0.125f64;
    for start in 0..6 {
        let (x0, y0) = (w.subs.x.clone(), w.subs.y.clone());
        let ng = n / 128;
        let mut hit_abs = vec![0u32; ng];
        let mut hit_rel = vec![0u32; ng];
        let mut hit_prev = vec![0u32; ng];
        let mut hit_box = vec![0u32; ng];
        let mut cprev = vec![(0.0f64, 0.0f64); ng];
        for s in 1..=200u32 {
            w.run(1).unwrap();
            for g in 0..ng {
                let m = &idx[g * 128..(g + 1) * 128];
                let d: Vec<(f64, f64)> = m.iter().map(|&k| (w.subs.x[k] - x0[k], w.subs.y[k] - y0[k])).collect();
                let (mut lx, mut hx, mut ly, mut hy) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
                for &(a, b) in &d { lx = lx.min(a); hx = hx.max(a); ly = ly.min(b); hy = hy.max(b); }
                let c = (0.5 * (lx + hx), 0.5 * (ly + hy));
                let mx = |c: (f64, f64)| d.iter().map(|&(a, b)| ((a - c.0).powi(2) + (b - c.1).powi(2)).sqrt()).fold(0.0, f64::max);
                if hit_abs[g] == 0 && mx((0.0, 0.0)) >= lim { hit_abs[g] = s; }
                if hit_rel[g] == 0 && mx(c) >= lim { hit_rel[g] = s; }
                if hit_prev[g] == 0 && mx(cprev[g]) >= lim { hit_prev[g] = s; }
                if hit_box[g] == 0 && mx((0.0, 0.0)) >= lim && (hx - lx).powi(2) + (hy - ly).powi(2) > (2.0 * lim).powi(2) { hit_box[g] = s; }
                cprev[g] = c;
            }
        }
        let mean = |v: &Vec<u32>| v.iter().map(|&s| if s == 0 { 201.0 } else { s as f64 }).sum::<f64>() / v.len() as f64;
        println!(
            "start {start}: mean steps until a group's sub-grain reaches skin/2 = {lim}: plain test {:.1}, against the centre now {:.1}, against the centre one step earlier {:.1}, plain or common-motion test {:.1} (200.0: not within 200 steps)",
            mean(&hit_abs),
            mean(&hit_rel),
            mean(&hit_prev),
            mean(&hit_box)
        );
        w.run(97).unwrap();
    }
}
