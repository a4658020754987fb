//! State hashes of scenes after a number of steps, and the time per step: for checking that
//! an optimisation of the core leaves results bit-identical (compare the output of two
//! builds) and for counting instructions per step under valgrind.
//!
//! cargo run --release --example state_hashes -- [STEPS] [SCENE,SCENE,...]   (presets, .toml files, wide-N)
use grain_ratchet::{Scene, World};
use std::time::Instant;

fn main() {
    let mut args = std::env::args().skip(1);
    let steps: u64 = args.next().map(|s| s.parse().expect("STEPS")).unwrap_or(20_000);
    let names: Vec<String> = args.next().map(|s| s.split(',').map(String::from).collect()).unwrap_or_else(|| {
        let mut v: Vec<String> = grain_ratchet::scene::preset_names().iter().map(|s| s.to_string()).collect();
        for (k, integ) in ["verlet", "gear5"].iter().enumerate() {
            v.push(format!("table1-{}:{integ}", k + 1));
        }
        v.push("contact:table1-5-mono-di".into());
        v.push("benches/lammps/flat-200-monomers.toml".into());
        v.push("benches/lammps/flat-100-dimers.toml".into());
        v
    });
    for name in names {
        let (base, mut s) = match name.split_once(':') {
            Some(("contact", b)) => {
                let mut s = Scene::load(b).unwrap();
                s.model.shear_at = grain_ratchet::model::ShearAt::Contact;
                s.model.inertia = grain_ratchet::model::Inertia::Disks;
                (name.clone(), s)
            }
            Some((b, integ)) => {
                let b = match b { "table1-1" => "table1-1-monomers", _ => "table1-2-dimers" };
                let mut s = Scene::load(b).unwrap();
                s.run.integrator = match integ {
                    "verlet" => grain_ratchet::scene::IntegratorKind::Verlet,
                    _ => grain_ratchet::scene::IntegratorKind::Gear5,
                };
                s.run.dt = 0.002;
                (name.clone(), s)
            }
            None => (name.clone(), grain_ratchet::perf::bench_scene(&name).unwrap()),
        };
        s.run.seed = 3;
        let mut w = World::new(&s).unwrap();
        // SETTLE=N: N steps before the timed ones (the hash is of the state after both).
        let settle: u64 = std::env::var("SETTLE").ok().and_then(|v| v.parse().ok()).unwrap_or(0);
        w.run(settle).unwrap();
        let t = Instant::now();
        w.run(steps).unwrap();
        let el = t.elapsed().as_secs_f64();
        println!("{base:<28} {:016x}  {:.3} µs/step  builds {}", w.state_hash(), el / steps as f64 * 1e6, w.neighbors.builds);
    }
}
