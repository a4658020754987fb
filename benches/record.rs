//! Cost of recording (divan): the 200-monomer Table I scene, settled, stepped with the run
//! loop's drift observer, without and with the rerun recorder at the default stride (events
//! and layers included, the file written and closed in every sample).
//!
//! cargo bench --bench record

use grain_ratchet::observe::Observer;
use grain_ratchet::observe::drift::Drift;
use grain_ratchet::{Scene, World};

fn main() {
    divan::main();
}

const STEPS: u64 = 300_000;

/// Settled for 50 000 steps; the drift's measurement window starts there and outlasts the
/// timed steps (a window that had already started would leave the drift idle).
fn settled() -> World {
    let mut s = Scene::load("table1-1-monomers").expect("preset");
    s.run.transient = Some(50_000.0 * s.run.dt);
    s.run.duration = (50_000 + STEPS + 1000) as f64 * s.run.dt;
    let mut w = World::new(&s).expect("valid preset");
    w.run(50_000).expect("settles");
    w
}

/// As `ratchet run` steps: the drift observer, then the others after it.
fn run(mut w: World, extra: &mut [&mut dyn Observer]) -> World {
    w.track_contacts = extra.iter().any(|o| o.wants_contacts());
    let mut drift = Drift::new(&w);
    drift.observe(&w);
    for o in extra.iter_mut() {
        o.observe_after(&w, &drift);
    }
    for _ in 0..STEPS {
        w.step().unwrap();
        drift.observe(&w);
        for o in extra.iter_mut() {
            o.observe_after(&w, &drift);
        }
    }
    w
}

#[divan::bench(sample_count = 7)]
fn plain(bencher: divan::Bencher) {
    let w = settled();
    bencher.counter(divan::counter::ItemsCount::new(STEPS)).with_inputs(|| w.clone()).bench_local_values(|w| run(w, &mut []));
}

#[cfg(feature = "rerun")]
#[divan::bench(sample_count = 7)]
fn recorded(bencher: divan::Bencher) {
    use grain_ratchet::record::rerun::RerunSink;
    use grain_ratchet::record::{RecordOptions, Recorder};
    let w = settled();
    let dir = std::env::temp_dir().join(format!("grain-ratchet-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bench.rrd");
    bencher.counter(divan::counter::ItemsCount::new(STEPS)).with_inputs(|| w.clone()).bench_local_values(|w| {
        let mut rec = Recorder::new(RerunSink::new(&path), RecordOptions::default());
        let w = run(w, &mut [&mut rec]);
        rec.finish().unwrap();
        w
    });
    std::fs::remove_dir_all(&dir).ok();
}
