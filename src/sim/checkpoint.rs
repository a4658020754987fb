//! The world's part of a checkpoint, and per-part state hashes.
//!
//! A resumed run is bit-identical to an uninterrupted one only if everything that feeds the
//! next step comes back exactly. That is, besides the scene (which the checkpoint file
//! carries as TOML): the grains' full state (poses, velocities, the predicted velocities,
//! accelerations, force accumulators, periodic images), the sub-grains, the step counter,
//! Gear's higher derivatives, verlet_ec's contact memory (`pair_mem`, indexed by position in
//! the neighbour list, and `base_mem`), the neighbour list itself **in its order** with its
//! shifts and reference positions (the pair forces are summed in list order, so a list
//! rebuilt at resume would change the bits of the sums and, by the next rebuild, its
//! trigger), `near_base`, the backstop counter and the leak depth. Everything else in
//! [`World`] is derived from the scene (laws, profile, drive, flags) or is scratch that
//! every step rewrites before reading (remap, cell lists, `touch`, `backstop_hits`, the
//! per-step torques of `model.shear_at = "contact"`).
//!
//! A field added to `World` that carries state from one step to the next must be added to
//! [`World::save_state`] and [`World::load_state`]; `tests/reliability.rs` checks that a
//! restored world steps bit for bit like the original for every integrator.
//! Saving and restoring are outside `step()`: the hot path is untouched.

use super::World;
use super::contact_events::{BaseSlot, Mem};
use super::integrate::Gear5;
use crate::persist::{Dec, DecResult, Enc, fnv1a};
use crate::persist_fields;
use crate::scene::Scene;

persist_fields!(Mem { active, d, vn, damp });
// A slot's entries past `n` are leftovers of earlier steps (the base stage writes slots in
// place): written as zeros, so that the bytes (and the contact hash) are the state's alone.
impl crate::persist::Persist for BaseSlot {
    fn put(&self, e: &mut crate::persist::Enc) {
        let n = (self.n as usize).min(self.keys.len());
        let mut canon = BaseSlot { n: self.n, ..Default::default() };
        canon.keys[..n].copy_from_slice(&self.keys[..n]);
        canon.mem[..n].copy_from_slice(&self.mem[..n]);
        e.put(&canon.n);
        e.put(&canon.keys);
        e.put(&canon.mem);
    }
    fn get(d: &mut crate::persist::Dec) -> crate::persist::DecResult<Self> {
        Ok(BaseSlot { n: d.get()?, keys: d.get()?, mem: d.get()? })
    }
}
persist_fields!(Gear5 { b, c, d });

/// Hashes of the parts of the state, so that a failed determinism check names what diverged.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct PartHashes {
    pub step: u64,
    /// Grain poses and periodic images, sub-grain positions.
    pub positions: u64,
    /// Grain velocities and the velocities predicted for the last force evaluation.
    pub velocities: u64,
    /// Accelerations, force accumulators and Gear's higher derivatives.
    pub accelerations: u64,
    /// verlet_ec's contact memory (pairs and base), sub-grains near the base, backstops.
    pub contacts: u64,
    /// The neighbour list: pairs in order, shifts, reference positions.
    pub neighbours: u64,
    /// The seed and the initial placement it draws (the only use of the random generator).
    pub placement: u64,
}

impl PartHashes {
    /// The parts by name, in a fixed order.
    pub fn named(&self) -> [(&'static str, u64); 7] {
        [
            ("step", self.step),
            ("placement", self.placement),
            ("positions", self.positions),
            ("velocities", self.velocities),
            ("accelerations", self.accelerations),
            ("contacts", self.contacts),
            ("neighbours", self.neighbours),
        ]
    }

    /// The names of the parts that differ from `other` (empty if none).
    pub fn diverging(&self, other: &PartHashes) -> Vec<&'static str> {
        self.named().iter().zip(other.named()).filter(|(a, b)| a.1 != b.1).map(|(a, _)| a.0).collect()
    }
}

fn hash_of(f: impl FnOnce(&mut Enc)) -> u64 {
    let mut e = Enc::new();
    f(&mut e);
    fnv1a(&e.buf)
}

fn check_len(what: &str, got: usize, want: usize) -> DecResult<()> {
    if got == want { Ok(()) } else { Err(format!("{what} has {got} entries, the scene has {want}")) }
}

impl World {
    /// Per-part hashes of the dynamical state (see [`PartHashes`]).
    pub fn part_hashes(&self) -> PartHashes {
        let (g, s, nl) = (&self.grains, &self.subs, &self.neighbors);
        let [pvx, pvy, fx, fy] = self.grain_mirrors();
        PartHashes {
            step: self.step,
            positions: hash_of(|e| {
                e.put(&g.x);
                e.put(&g.y);
                e.put(&g.theta);
                e.put(&g.image);
                e.put(&s.x);
                e.put(&s.y);
            }),
            velocities: hash_of(|e| {
                e.put(&g.vx);
                e.put(&g.vy);
                e.put(&g.omega);
                e.put(&*pvx);
                e.put(&*pvy);
                e.put(&g.pomega);
            }),
            accelerations: hash_of(|e| {
                e.put(&g.ax);
                e.put(&g.ay);
                e.put(&g.alpha);
                e.put(&*fx);
                e.put(&*fy);
                e.put(&g.torque);
                e.put(&self.gear);
            }),
            contacts: hash_of(|e| {
                e.put(&self.pair_mem);
                e.put(&self.base_mem_by_sub());
                e.put(&self.near_base);
                e.put(&self.backstops);
            }),
            neighbours: hash_of(|e| {
                e.put(&nl.i);
                e.put(&nl.j);
                e.put(&nl.shift);
                e.put(&nl.x_ref);
                e.put(&nl.y_ref);
                e.put(&nl.floor);
                e.put(&nl.frame_ref);
            }),
            placement: hash_of(|e| {
                e.put(&self.scene.run.seed);
                for p in super::init::place(&self.scene) {
                    e.put(&(p.species, p.n, p.x, p.y));
                    e.put(&p.theta);
                }
            }),
        }
    }

    /// Write everything that feeds the next step (module docs).
    pub fn save_state(&self, e: &mut Enc) {
        let (g, s, nl) = (&self.grains, &self.subs, &self.neighbors);
        let [pvx, pvy, fx, fy] = self.grain_mirrors();
        e.put(&self.step);
        for v in [
            &g.x, &g.y, &g.theta, &g.vx, &g.vy, &g.omega, &*pvx, &*pvy, &g.pomega, &g.ax, &g.ay, &g.alpha, &*fx, &*fy,
            &g.torque,
        ] {
            e.put(v);
        }
        e.put(&g.image);
        for v in [&s.x, &s.y, &s.vx, &s.vy, &s.fx, &s.fy, &s.rx, &s.ry, &s.jx, &s.jy] {
            e.put(v);
        }
        e.put(&(nl.cutoff, nl.skin, nl.builds));
        e.put(&nl.i);
        e.put(&nl.j);
        e.put(&nl.shift);
        e.put(&nl.x_ref);
        e.put(&nl.y_ref);
        e.put(&nl.floor);
        e.put(&nl.frame_ref);
        e.put(&self.near_base);
        e.put(&self.gear);
        e.put(&self.pair_mem);
        e.put(&self.base_mem_by_sub());
        e.put(&self.impulses);
        e.put(&(self.min_base_distance, self.deepest_sub, self.leak_depth, self.backstops));
    }

    /// The world of `scene` in the state [`World::save_state`] wrote. Lengths are checked
    /// against the scene, so a payload of another scene is an error, not a panic later.
    pub fn load_state(scene: &Scene, d: &mut Dec) -> DecResult<World> {
        let mut w = World::new(scene).map_err(|e| e.to_string())?;
        let (ng, ns) = (w.grains.len(), w.subs.len());
        w.step = d.get()?;
        let g = &mut w.grains;
        for v in [
            &mut g.x, &mut g.y, &mut g.theta, &mut g.vx, &mut g.vy, &mut g.omega, &mut g.pvx, &mut g.pvy,
            &mut g.pomega, &mut g.ax, &mut g.ay, &mut g.alpha, &mut g.fx, &mut g.fy, &mut g.torque,
        ] {
            d.into(v)?;
            check_len("a grain array", v.len(), ng)?;
        }
        d.into(&mut g.image)?;
        check_len("the periodic images", g.image.len(), ng)?;
        let s = &mut w.subs;
        for v in [
            &mut s.x, &mut s.y, &mut s.vx, &mut s.vy, &mut s.fx, &mut s.fy, &mut s.rx, &mut s.ry, &mut s.jx, &mut s.jy,
        ] {
            d.into(v)?;
            check_len("a sub-grain array", v.len(), ns)?;
        }
        let nl = &mut w.neighbors;
        (nl.cutoff, nl.skin, nl.builds) = d.get()?;
        d.into(&mut nl.i)?;
        d.into(&mut nl.j)?;
        d.into(&mut nl.shift)?;
        d.into(&mut nl.x_ref)?;
        d.into(&mut nl.y_ref)?;
        d.into(&mut nl.floor)?;
        nl.frame_ref = d.get()?;
        let pairs = nl.i.len();
        check_len("the neighbour list's j", nl.j.len(), pairs)?;
        check_len("the neighbour list's shifts", nl.shift.len(), pairs)?;
        check_len("the neighbour list's x", nl.x_ref.len(), ns)?;
        check_len("the neighbour list's y", nl.y_ref.len(), ns)?;
        check_len("the neighbour list's floors", nl.floor.len(), ns)?;
        if nl.i.iter().chain(&nl.j).any(|&k| k as usize >= ns) {
            return Err("a neighbour pair names a sub-grain beyond the scene's".into());
        }
        nl.seal();
        // The local rebuild test's blocks, from the restored reference as at its build.
        w.make_near_blocks();
        d.into(&mut w.near_base)?;
        if w.near_base.iter().any(|&k| k as usize >= ns) {
            return Err("near_base names a sub-grain beyond the scene's".into());
        }
        // In increasing order, each once, as rebuilds make it (the base slots are held in its
        // order and `World::relocate` finds a sub-grain's slot by binary search).
        if w.near_base.windows(2).any(|p| p[0] >= p[1]) {
            return Err("near_base is not in increasing order".into());
        }
        let gear: Option<Gear5> = d.get()?;
        if gear.is_some() != w.gear.is_some() {
            return Err("Gear derivatives for another integrator".into());
        }
        if let Some(gear) = &gear {
            for v in gear.b.iter().chain(&gear.c).chain(&gear.d) {
                check_len("a Gear derivative", v.len(), ng)?;
            }
        }
        w.gear = gear;
        d.into(&mut w.pair_mem)?;
        if !w.pair_mem.is_empty() {
            check_len("the pair contact memory", w.pair_mem.len(), pairs)?;
        }
        w.sync_pair_active();
        let mut by_sub: Vec<BaseSlot> = Vec::new();
        d.into(&mut by_sub)?;
        check_len("the base contact memory", by_sub.len(), ns)?;
        // Held in near-base order (`World::base_mem`); none for a sub-grain off that list.
        let mut listed = vec![false; ns];
        for &k in &w.near_base {
            listed[k as usize] = true;
        }
        if let Some(k) = (0..ns).find(|&k| !listed[k] && by_sub[k].n > 0) {
            return Err(format!("base contact memory for sub-grain {k}, which is not listed near the base"));
        }
        w.base_mem = w.near_base.iter().map(|&k| by_sub[k as usize]).collect();
        let nn = w.near_base.len();
        w.base_next.clear();
        w.base_next.resize(nn, Default::default());
        w.base_mem_n = w.base_mem.iter().map(|m| m.n).collect();
        w.base_next_n = vec![0; nn];
        d.into(&mut w.impulses)?;
        // Impulses pending between steps (not written by a run: the impulse stage clears them
        // within the step), listed for that stage as the force stages would have.
        w.kicked = (0..ns as u32).filter(|&k| !(w.subs.jx[k as usize] == 0.0 && w.subs.jy[k as usize] == 0.0)).collect();
        (w.min_base_distance, w.deepest_sub, w.leak_depth, w.backstops) = d.get()?;
        if w.deepest_sub as usize >= ns.max(1) {
            return Err("deepest_sub beyond the scene's sub-grains".into());
        }
        w.backstop_hits.clear();
        Ok(w)
    }
}
