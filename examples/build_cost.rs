//! Cost of one neighbour-list build (`NeighborList::build`) on a settled Table I pile, against
//! the whole step: how much of the `neigh` stage of `ratchet bench` the build itself is.
//!
//! cargo run --release --example build_cost -- [SCENE] [BUILDS]
use grain_ratchet::{Scene, World};
use std::time::Instant;

fn main() {
    let mut args = std::env::args().skip(1);
    let name = args.next().unwrap_or("table1-2-dimers".into());
    let builds: usize = args.next().map(|s| s.parse().expect("BUILDS")).unwrap_or(20000);
    let scene = Scene::load(&name).unwrap();
    let mut w = World::new(&scene).unwrap();
    w.run((100.0 / scene.run.dt) as u64).unwrap();
    let (x, y, grain) = (w.subs.x.clone(), w.subs.y.clone(), w.subs.grain.clone());
    let width = scene.container.width;
    let mut nl = w.neighbors.clone();
    let (lo, hi) = y.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    let c = nl.cutoff;
    println!("{name}: {} sub-grains, y from {lo:.2} to {hi:.2}, cutoff {c:.3}: {} x {} cells", x.len(), (width / c).floor(), ((hi - lo) / c).floor() + 1.0);
    for round in 0..3 {
        let t = Instant::now();
        for _ in 0..builds {
            assert!(nl.build(&x, &y, &grain, width));
        }
        let per = t.elapsed().as_secs_f64() / builds as f64;
        println!(
            "{name} round {round}: {:.2} µs per build, {:.1} ns per sub-grain, {} pairs listed",
            per * 1e6,
            per * 1e9 / x.len() as f64,
            nl.len()
        );
    }
}
