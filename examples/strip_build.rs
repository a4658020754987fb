//! What the local list builds of a time-skewed step would cost (issue 6, item 3): the pair
//! list of a wide pile built whole by the core's cell list (`NeighborList::build`, as a
//! rebuild does), against the same pairs built block by block (`sim::strip::block_pairs`,
//! blocks of `MOTION_BLOCK` sub-grains, each from its own block and the one before, plus the
//! seam's list), on the same positions. Builds only: no memory remap, no near-base list.
//!
//! ```text
//! cargo run --release --example strip_build -- [n,n,...] [steps]
//! ```
//! (defaults: n = 5000, 10000, 100000, large scenes numbered in x order; the pile is dropped
//! and run `steps` = 2000 steps first.) Prints ns per sub-grain per build, fastest of 7, and
//! whether the two lists hold the same pairs. Then runs 1000 steps more and counts how often
//! the world rebuilt its list (by its rebuild test) and how often each block's list would have
//! been rebuilt by a test of its own: once a sub-grain of its two blocks has moved skin/2
//! since that list's build (the seam's list: the last block's and block 0's). `steps/build`
//! is the mean over the lists.

use grain_ratchet::perf::wide_scene;
use grain_ratchet::sim::strip::{StripScratch, block_pairs};
use grain_ratchet::World;
use std::time::Instant;

const BLOCK: usize = 64;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let ns: Vec<usize> = args.first().map_or(vec![5000, 10000, 100000], |a| a.split(',').map(|v| v.parse().expect("n")).collect());
    let steps: u64 = args.get(1).map_or(2000, |a| a.parse().expect("steps"));
    println!(
        "{:>8} {:>10} {:>12} {:>12} {:>8} {:>11} {:>13} {:>13}",
        "subs", "pairs", "global ns", "blocks ns", "ratio", "same pairs", "world steps/b", "block steps/b"
    );
    for n in ns {
        let mut w = World::new(&wide_scene(n).expect("scene")).expect("world");
        w.run(steps).expect("run");
        let (x, y, grain) = (w.subs.x.clone(), w.subs.y.clone(), w.subs.grain.clone());
        let width = w.width();
        let mut nl = w.neighbors.clone();
        let reps = (2_000_000 / n).clamp(3, 200);
        let time = |f: &mut dyn FnMut()| {
            (0..7)
                .map(|_| {
                    let t = Instant::now();
                    for _ in 0..reps {
                        f();
                    }
                    t.elapsed().as_secs_f64() * 1e9 / (reps * n) as f64
                })
                .fold(f64::INFINITY, f64::min)
        };
        let global = time(&mut || {
            assert!(nl.build(&x, &y, &grain, width));
        });
        let cutoff = nl.cutoff;
        let nb = n.div_ceil(BLOCK);
        let blk = |k: usize| k * BLOCK..((k + 1) * BLOCK).min(n);
        let mut scratch = StripScratch::default();
        let (mut pi, mut pj, mut ps) = (Vec::new(), Vec::new(), Vec::new());
        let mut build_blocks = |pi: &mut Vec<u32>, pj: &mut Vec<u32>, ps: &mut Vec<f64>| {
            pi.clear();
            pj.clear();
            ps.clear();
            for k in 0..nb {
                let lower: &[std::ops::Range<usize>] = if k == 0 { &[] } else { &[blk(k - 1)] };
                block_pairs(&x, &y, blk(k), lower, true, width, cutoff, &mut scratch, pi, pj, ps);
            }
            block_pairs(&x, &y, blk(nb - 1), &[blk(0)], false, width, cutoff, &mut scratch, pi, pj, ps);
        };
        let blocks = time(&mut || build_blocks(&mut pi, &mut pj, &mut ps));
        let key = |i: &[u32], j: &[u32], s: &[f64]| {
            let mut v: Vec<(u32, u32, i64)> = i.iter().zip(j).zip(s).map(|((&a, &b), &c)| (a.min(b), a.max(b), (c / width).round() as i64 * if a < b { 1 } else { -1 })).collect();
            v.sort_unstable();
            v
        };
        let (gi, gj): (Vec<u32>, Vec<u32>) = (0..nl.len()).map(|p| nl.pair(p)).map(|(a, b)| (a as u32, b as u32)).unzip();
        let same = key(&gi, &gj, &nl.shift) == key(&pi, &pj, &ps);
        // The lists' own tests over 1000 more steps.
        let lim = 0.25 * nl.skin * nl.skin;
        let lists: Vec<Vec<usize>> = (0..=nb)
            .map(|k| match k {
                0 => blk(0).collect(),
                k if k == nb => blk(nb - 1).chain(blk(0)).collect(),
                k => blk(k - 1).chain(blk(k)).collect(),
            })
            .collect();
        let mut refs: Vec<Vec<(f64, f64)>> = lists.iter().map(|l| l.iter().map(|&k| (w.subs.x[k], w.subs.y[k])).collect()).collect();
        let (mut local_builds, before) = (0u64, w.neighbors.builds);
        let more = 1000;
        for _ in 0..more {
            w.step().expect("step");
            let (x, y) = (&w.subs.x, &w.subs.y);
            for (l, r) in lists.iter().zip(refs.iter_mut()) {
                let moved = l.iter().zip(r.iter()).any(|(&k, &(xr, yr))| (x[k] - xr).powi(2) + (y[k] - yr).powi(2) > lim);
                if moved {
                    local_builds += 1;
                    for (&k, v) in l.iter().zip(r.iter_mut()) {
                        *v = (x[k], y[k]);
                    }
                }
            }
        }
        let world_every = more as f64 / (w.neighbors.builds - before) as f64;
        let block_every = (more * (nb as u64 + 1)) as f64 / local_builds as f64;
        println!(
            "{n:>8} {:>10} {global:>12.2} {blocks:>12.2} {:>8.2} {same:>11} {world_every:>13.1} {block_every:>13.1}",
            nl.len(),
            blocks / global
        );
    }
}
