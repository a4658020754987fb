//! Shared by the record_overhead and record_modes examples: the settled 200-monomer Table I
//! scene, and the loop that steps it as `ratchet run` does.

use grain_ratchet::observe::Observer;
use grain_ratchet::observe::drift::Drift;
use grain_ratchet::{Scene, World};

/// The 200-monomer Table I scene settled for 50 000 steps; the drift's measurement window
/// starts there and outlasts `steps` more.
pub fn settled(steps: u64) -> World {
    let mut s = Scene::load("table1-1-monomers").unwrap();
    s.run.transient = Some(50_000.0 * s.run.dt);
    s.run.duration = 50_000.0 * s.run.dt + (steps as f64 + 1000.0) * s.run.dt;
    let mut w = World::new(&s).unwrap();
    w.run(50_000).unwrap();
    w
}

/// `steps` steps as in `ratchet run`: the drift observer, its window starting now, and the
/// others after it (the recorder's event detector takes the drift's crossing check).
pub fn step_observed(w: &mut World, steps: u64, extra: &mut [&mut dyn Observer]) {
    w.track_contacts = extra.iter().any(|o| o.wants_contacts());
    let mut drift = Drift::new(w);
    drift.observe(w);
    for o in extra.iter_mut() {
        o.observe_after(w, &drift);
    }
    for _ in 0..steps {
        w.step().unwrap();
        drift.observe(w);
        for o in extra.iter_mut() {
            o.observe_after(w, &drift);
        }
    }
}
