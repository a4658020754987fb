//! Same scene and seed → bit-identical state; another seed → another state.

use grain_ratchet::{Scene, World};

fn hash_after(name: &str, seed: u64, steps: u64) -> u64 {
    let mut s = Scene::load(name).unwrap();
    s.run.seed = seed;
    let mut w = World::new(&s).unwrap();
    w.run(steps).unwrap();
    w.state_hash()
}

#[test]
fn same_seed_same_state_other_seed_other_state() {
    for name in ["table1-5-mono-di", "table1-3-trimers"] {
        let a = hash_after(name, 7, 20_000);
        let b = hash_after(name, 7, 20_000);
        let c = hash_after(name, 8, 20_000);
        assert_eq!(a, b, "{name}: same seed, different state");
        assert_ne!(a, c, "{name}: different seeds, same state");
    }
}

#[test]
fn placement_has_no_overlaps_and_randomised_species_order() {
    let s = Scene::load("table1-5-mono-di").unwrap();
    let w = World::new(&s).unwrap();
    let sub = &w.subs;
    for a in 0..sub.len() {
        for b in a + 1..sub.len() {
            if sub.grain[a] == sub.grain[b] {
                continue;
            }
            let mut dx = (sub.x[a] - sub.x[b]).abs();
            dx = dx.min(s.container.width - dx);
            let d = (dx * dx + (sub.y[a] - sub.y[b]).powi(2)).sqrt();
            assert!(d >= s.model.r_g - 1e-12, "sub-grains {a} and {b} overlap: {d}");
        }
    }
    // Species are dropped interleaved, not in blocks: grains higher in the rain deposit came
    // later, and going up the pile the species change often. (The grains are numbered by
    // species after the drop, which is the same placement.)
    let g = &w.grains;
    assert!(g.species.windows(2).all(|p| p[0] <= p[1]), "not numbered by species");
    let mut up: Vec<usize> = (0..g.len()).collect();
    up.sort_by(|&a, &b| g.y[a].total_cmp(&g.y[b]));
    let switches = up.windows(2).filter(|p| g.species[p[0]] != g.species[p[1]]).count();
    assert!(switches > 20, "only {switches} species changes going up the drop");
}

/// The streaming loops run AVX2 copies where the processor has them (`sim::simd`): both
/// paths must give the same bits. (Without AVX2 both runs take the baseline path and the
/// test says so.)
#[test]
fn avx2_and_baseline_loops_give_the_same_bits() {
    use grain_ratchet::sim::simd;
    if !simd::available() {
        eprintln!("no AVX2 on this processor: only the baseline loops run");
    }
    for name in ["table1-1-monomers", "table1-5-mono-di", "table1-3-trimers"] {
        let mut hashes = Vec::new();
        for wide in [false, true] {
            simd::set(wide);
            hashes.push(hash_after(name, 3, 5_000));
        }
        simd::set(true);
        assert_eq!(hashes[0], hashes[1], "{name}: AVX2 and baseline loops differ");
    }
}

/// The pair filter reads the contact memories' active flags from a bit per pair
/// (`World::pair_active`): at every step, across rebuilds and after a checkpoint restore,
/// the bits are the memories' flags, on scenes with contacts starting and ending every step,
/// through both pair stages (shear at the centres and at the contact point).
#[test]
fn the_pair_filter_bits_follow_the_contact_memories() {
    // The last with the shear at the contact point: the other pair stage.
    for name in ["table1-5-mono-di", "table1-3-trimers", "benches/lammps/flat-200-monomers.toml", "contact:table1-5-mono-di"] {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(name);
        let mut scene = match name.strip_prefix("contact:") {
            Some(base) => Scene::load(base).unwrap(),
            None => Scene::load(if name.ends_with(".toml") { path.to_str().unwrap() } else { name }).unwrap(),
        };
        if name.starts_with("contact:") {
            scene.model.shear_at = grain_ratchet::model::ShearAt::Contact;
        }
        let mut w = World::new(&scene).unwrap();
        let (builds0, mut active_seen) = (w.neighbors.builds, 0usize);
        for _ in 0..3000 {
            w.step().unwrap();
            assert!(w.pair_active_in_sync(), "{name} at step {}", w.step);
            active_seen += w.pair_active.iter().map(|b| b.count_ones() as usize).sum::<usize>();
        }
        assert!(w.neighbors.builds > builds0 + 10, "{name}: too few rebuilds to test");
        assert!(active_seen > 0, "{name}: no contact");
        let mut e = grain_ratchet::persist::Enc::new();
        w.save_state(&mut e);
        let back = World::load_state(&scene, &mut grain_ratchet::persist::Dec::new(&e.buf)).unwrap();
        assert!(back.pair_active_in_sync(), "{name}: restored");
        assert_eq!(back.pair_active, w.pair_active, "{name}: restored");
    }
}
