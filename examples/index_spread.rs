//! How far apart in index the sub-grains of a listed pair drift over a long run of a wide
//! monomer pile (a measurement for docs/PERFORMANCE.md, item 3). A skewed step over blocks of
//! B consecutive sub-grains needs a wavefront as steep as the largest block distance of a
//! listed pair (1 while every pair is within one block boundary); the core numbers a large
//! scene's sub-grains in x order at the drop only.
//!
//! At each checkpoint time, over the pairs listed then (the periodic seam's excluded: those
//! join the first and last blocks by design): the largest index distance, its 99.9th
//! percentile, and the largest block distance for blocks of 64 and 256.
//!
//! cargo run --release --example index_spread -- [N] [T,T,...]   (wide-N pile; times in time units)
use grain_ratchet::World;

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().map(|s| s.parse().expect("N: a positive integer")).unwrap_or(10_000);
    let times: Vec<f64> = args
        .next()
        .map(|s| s.split(',').map(|v| v.parse().expect("T: numbers, comma separated")).collect())
        .unwrap_or_else(|| vec![100.0, 500.0, 2000.0]);
    let scene = grain_ratchet::perf::wide_scene(n).unwrap();
    let mut w = World::new(&scene).unwrap();
    println!("wide-{n}: time, pairs, largest index distance, 99.9th percentile, largest block distance (B = 64, 256)");
    let mut t_done = 0.0;
    for t in times {
        let steps = ((t - t_done) / w.dt).round() as u64;
        w.run(steps).unwrap();
        t_done = t;
        let nl = &w.neighbors;
        let mut d: Vec<usize> = Vec::with_capacity(nl.len());
        let (mut b64, mut b256) = (0, 0);
        for p in 0..nl.len() {
            let (i, j) = nl.pair(p);
            let (lo, hi) = (i.min(j), i.max(j));
            // Across the seam: the far ends of the index range.
            if hi - lo > n / 2 {
                continue;
            }
            d.push(hi - lo);
            b64 = b64.max(hi / 64 - lo / 64);
            b256 = b256.max(hi / 256 - lo / 256);
        }
        d.sort_unstable();
        let q = d[((d.len() as f64 * 0.999) as usize).min(d.len() - 1)];
        println!("{t:>8} {:>8} {:>6} {q:>6} {b64:>4} {b256:>4}", d.len(), d.last().unwrap());
    }
}
