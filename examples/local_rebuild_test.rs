//! How often a strip-local version of the neighbour list's rebuild test would have kept a list
//! that the global test rebuilds (a measurement for docs/PERFORMANCE.md, item 3; the core does
//! not use such a test).
//!
//! At every step whose global test asks for a rebuild, the positions that step predicts are
//! checked against the local test: every sub-grain within r_g of its build position in x and
//! above its floor (as the global test (2) requires), and for every pair of neighbouring strips
//! of the box (4 r_g wide, by build position) the displacements of their sub-grains in a box of
//! diagonal at most the skin. (Two sub-grains in contact now were then less than 3 r_g apart
//! at the build, so in the same or neighbouring strips, and closed in by at most the skin:
//! listed.) Counts only the first step of each would-be rebuild.
//!
//! cargo run --release --example local_rebuild_test -- [STEPS] [N,N,...]   (wide-N monomer piles)
use grain_ratchet::World;
use grain_ratchet::sim::integrate;

fn main() {
    let mut args = std::env::args().skip(1);
    let steps: u64 = args.next().map(|s| s.parse().expect("STEPS")).unwrap_or(3000);
    let sizes: Vec<usize> = args
        .next()
        .map(|s| s.split(',').map(|v| v.parse().expect("N")).collect())
        .unwrap_or_else(|| vec![1000, 20000, 100000]);
    for n in sizes {
        let scene = grain_ratchet::perf::wide_scene(n).unwrap();
        let mut w = World::new(&scene).unwrap();
        // Settled as `ratchet bench` does by default (100 time units).
        w.run((100.0 / w.dt).round() as u64).unwrap();
        let (width, r_g) = (w.width(), w.model.r_g);
        let strips = ((width / (4.0 * r_g)).floor() as usize).max(1);
        let (mut builds, mut kept) = (0u64, 0u64);
        for _ in 0..steps {
            let before = w.neighbors.builds;
            let mut next = w.clone();
            next.step().unwrap();
            if next.neighbors.builds > before {
                builds += 1;
                let mut p = w.clone();
                integrate::verlet_predict_monomers(&mut p.grains, &mut p.subs, p.dt);
                let nl = &p.neighbors;
                let (xr, yr, floor, frame_ref) = nl.reference();
                let frame = p.drive.at((p.step + 1) as f64 * p.dt).y;
                let mut bb = vec![[f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY]; strips];
                let mut ok = true;
                for k in 0..p.subs.len() {
                    let (dx, dy) = (p.subs.x[k] - xr[k], p.subs.y[k] - yr[k]);
                    ok &= dx.abs() <= r_g && p.subs.y[k] - floor[k] >= frame - frame_ref;
                    let si = ((xr[k].rem_euclid(width) / width * strips as f64) as usize).min(strips - 1);
                    let b = &mut bb[si];
                    *b = [b[0].min(dx), b[1].max(dx), b[2].min(dy), b[3].max(dy)];
                }
                for si in 0..strips {
                    let (a, b) = (bb[si], bb[(si + 1) % strips]);
                    let (wx, wy) = (a[1].max(b[1]) - a[0].min(b[0]), a[3].max(b[3]) - a[2].min(b[2]));
                    ok &= !(wx.is_finite() && wy.is_finite()) || wx * wx + wy * wy <= nl.skin * nl.skin;
                }
                kept += ok as u64;
            }
            w = next;
        }
        println!(
            "wide-{n}: {builds} rebuilds in {steps} steps ({:.1} steps per build); the local test ({strips} strips) would have kept {kept} of them ({:.0}%)",
            steps as f64 / builds.max(1) as f64,
            100.0 * kept as f64 / builds.max(1) as f64
        );
    }
}
