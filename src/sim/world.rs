//! The simulation state (struct of arrays) and `step()`, a short list of named stages:
//! predict → sub-grains → neighbours → pair forces → base forces → body forces → correct.

use std::borrow::Cow;

use super::contact_events::{self as ce, BaseSlot, Mem};
use super::bits;
use super::fixed;
use super::init;
use super::integrate;
use super::neighbors::NeighborList;
use super::simd::dispatch;
use crate::error::{Error, Result};
use crate::model::base::{Drive, DriveState, Profile};
use crate::model::force::ContactLaw;
use crate::model::grain;
use crate::model::params::{DragFrame, ModelParams, ShearAt, WallModel};
use crate::scene::{IntegratorKind, Scene};
use std::time::Instant;

mod skew;

/// Rigid grains: pose, velocity, acceleration and force accumulators, one entry per grain.
#[derive(Clone, Debug, Default)]
pub struct Grains {
    /// Sub-grains per grain.
    pub n: Vec<u8>,
    /// Species index (into `Scene::species`).
    pub species: Vec<u8>,
    /// Index of the first sub-grain; the sub-grains of a grain are contiguous.
    pub first: Vec<u32>,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub theta: Vec<f64>,
    pub vx: Vec<f64>,
    pub vy: Vec<f64>,
    pub omega: Vec<f64>,
    /// Velocities predicted for the force evaluation of the current step. Not kept by the
    /// lean monomer step (neither are `fx`, `fy`): read them with [`World::grain_mirrors`].
    pub pvx: Vec<f64>,
    pub pvy: Vec<f64>,
    pub pomega: Vec<f64>,
    /// Accelerations of the last force evaluation.
    pub ax: Vec<f64>,
    pub ay: Vec<f64>,
    pub alpha: Vec<f64>,
    pub fx: Vec<f64>,
    pub fy: Vec<f64>,
    pub torque: Vec<f64>,
    pub mass: Vec<f64>,
    pub inv_mass: Vec<f64>,
    /// Inverse moment of inertia (0 for a point-mass monomer).
    pub inv_inertia: Vec<f64>,
    /// Σ m a_k²: the point-mass inertia that the per-sub-grain drag acts on.
    pub point_inertia: Vec<f64>,
    /// Periodic images crossed: unwrapped x = x + image · Λ.
    pub image: Vec<i64>,
}

impl Grains {
    pub fn len(&self) -> usize {
        self.x.len()
    }
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }
    /// Unwrapped x of the centre of mass of grain g.
    pub fn x_unwrapped(&self, g: usize, width: f64) -> f64 {
        self.x[g] + self.image[g] as f64 * width
    }
    /// [`Grains::x_unwrapped`] of every grain in order (no per-grain index checks).
    pub fn x_unwrapped_all(&self, width: f64) -> impl ExactSizeIterator<Item = f64> + '_ {
        self.x.iter().zip(&self.image).map(move |(&x, &i)| x + i as f64 * width)
    }
}

/// Sub-grains: positions and velocities derived from their grain's pose, forces.
#[derive(Clone, Debug, Default)]
pub struct Subs {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub vx: Vec<f64>,
    pub vy: Vec<f64>,
    pub fx: Vec<f64>,
    pub fy: Vec<f64>,
    /// Arm vector from the grain's centre of mass.
    pub rx: Vec<f64>,
    pub ry: Vec<f64>,
    /// Signed distance along the axis from the centre of mass.
    pub arm: Vec<f64>,
    pub grain: Vec<u32>,
    /// Event-correction impulses of this step (verlet_ec only).
    pub jx: Vec<f64>,
    pub jy: Vec<f64>,
    /// Torque about the sub-grain centre from forces acting at contact points
    /// (`model.shear_at = "contact"` only).
    pub tq: Vec<f64>,
}

impl Subs {
    pub fn len(&self) -> usize {
        self.x.len()
    }
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }
}

/// Time spent per stage of `step()`, in nanoseconds (only counted when timing is on).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StageTimes {
    pub predict: u64,
    pub subgrains: u64,
    pub neighbours: u64,
    pub pairs: u64,
    pub base: u64,
    pub body: u64,
    pub correct: u64,
}

impl StageTimes {
    pub fn total(&self) -> u64 {
        self.predict + self.subgrains + self.neighbours + self.pairs + self.base + self.body + self.correct
    }
    pub fn named(&self) -> [(&'static str, u64); 7] {
        [
            ("predict", self.predict),
            ("subgrains", self.subgrains),
            ("neighbours", self.neighbours),
            ("pairs", self.pairs),
            ("base", self.base),
            ("body", self.body),
            ("correct", self.correct),
        ]
    }
}

/// How many active contacts of a sub-grain the memory look-up at a rebuild checks without a
/// loop (a sub-grain of equal disks in 2D touches at most 6).
const LOOKAHEAD: usize = 4;

/// Scratch of a rotating world's per-step passes between grains and sub-grains.
#[derive(Clone, Debug, Default)]
struct Poses {
    /// The grains of more than one sub-grain, in order, and their orientations (gathered).
    rot: Vec<u32>,
    theta: Vec<f64>,
    /// sin θ, cos θ of `rot`'s grains.
    sn_rot: Vec<f64>,
    cs_rot: Vec<f64>,
    /// The same per grain (0 for a monomer).
    sn: Vec<f64>,
    cs: Vec<f64>,
    /// Per sub-grain: whether its grain is a monomer (placed at the grain's centre).
    lone: Vec<bool>,
    /// The grains as runs of one species, (first grain, end, sub-grains per grain), when
    /// there are few of them and every grain has at most 3 sub-grains (a scene numbered by
    /// species, `init::place`): then the sines and cosines are taken run by run in place, and
    /// the sub-grains placed and the body forces summed grain by grain with loops of fixed
    /// length (`place_rows`, `body_rows`). Empty otherwise.
    runs: Vec<(usize, usize, usize)>,
}

impl Poses {
    fn new(g: &Grains, s: &Subs) -> Poses {
        let rot: Vec<u32> = (0..g.len() as u32).filter(|&k| g.n[k as usize] > 1).collect();
        let lone = s.grain.iter().map(|&k| g.n[k as usize] == 1).collect();
        let (nr, ng) = (rot.len(), g.len());
        let mut runs: Vec<(usize, usize, usize)> = Vec::new();
        for k in 0..ng {
            let n = g.n[k] as usize;
            match runs.last_mut() {
                Some(r) if r.2 == n => r.1 = k + 1,
                _ => runs.push((k, k + 1, n)),
            }
        }
        // Sub-grains in grain order, grain k's from first[k] (as `Subs` lays them out).
        let mut at = 0;
        let laid_out = (0..ng).all(|k| {
            let ok = g.first[k] as usize == at;
            at += g.n[k] as usize;
            ok
        }) && at == s.len();
        if !laid_out || runs.iter().any(|r| r.2 > 3) || runs.len() > 1 + ng / 16 {
            runs.clear();
        }
        Poses {
            runs,
            rot,
            theta: vec![0.0; nr],
            sn_rot: vec![0.0; nr],
            cs_rot: vec![0.0; nr],
            sn: vec![0.0; ng],
            cs: vec![0.0; ng],
            lone,
        }
    }
}

/// Active contacts of the old neighbour list, grouped by first sub-grain.
#[derive(Clone, Debug, Default)]
struct Remap {
    start: Vec<u32>,
    /// The old list's active pairs, in order.
    active: Vec<u32>,
    /// (second sub-grain, index in the old list) of the old list's active contacts.
    items: Vec<(u32, u32)>,
    /// The old list's contact memory while the new list finds its own in it.
    mem: Vec<Mem>,
}

/// Per-step contact bookkeeping, filled by the base stage only when asked for (events).
#[derive(Clone, Debug, Default)]
pub struct BaseTouch {
    /// Grains touching the base or a tip grain this step, one bit each (`sim::bits`).
    pub touching: Vec<u64>,
    /// (grain, sub-grain, tip index, normal speed into the tip, torque about the grain's
    /// centre) for every contact of a sub-grain with a tip grain or tip vertex this step.
    pub tips: Vec<TipContact>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TipContact {
    pub grain: u32,
    pub sub: u32,
    pub tip: i64,
    pub speed: f64,
    pub torque: f64,
}

/// The whole simulation state.
#[derive(Clone, Debug)]
pub struct World {
    pub scene: Scene,
    pub model: ModelParams,
    pub profile: Profile,
    pub drive: Drive,
    pair_law: ContactLaw,
    wall_law: ContactLaw,
    pub grains: Grains,
    pub subs: Subs,
    pub neighbors: NeighborList,
    /// Sub-grains that may reach the base before the next neighbour build.
    pub(crate) near_base: Vec<u32>,
    /// Steps taken.
    pub step: u64,
    pub dt: f64,
    /// Any grain with a rotational degree of freedom.
    rotating: bool,
    /// Higher derivatives of the Gear integrator (when selected).
    pub(crate) gear: Option<integrate::Gear5>,
    /// A scene of monomers only under Verlet, all of one mass: (m, 1/m). Its steps are lean:
    /// the grains' `pvx`, `pvy` (the same as the sub-grains' `vx`, `vy`) and `fx`, `fy`
    /// (recomputable from the sub-grains' forces) are not stored; [`World::grain_mirrors`]
    /// gives them.
    lean: Option<(f64, f64)>,
    /// The grains' `pvx`, `pvy`, `fx`, `fy` are not current (a lean step ran since they
    /// were last written): read them through [`World::grain_mirrors`].
    mirrors_stale: bool,
    /// A large lean scene (`neighbors::is_large`, shear at the centres): its contact forces
    /// and impulses are summed in fixed point (`sim::fixed`), so that they do not depend on
    /// the order the pairs are visited in.
    order_free: bool,
    /// A contact term outside the fixed-point range (`sim::fixed::LIMIT`) this step.
    fixed_overflow: bool,
    /// Tests: rebuild the lists at every step, whatever the rebuild test says.
    pub(crate) rebuild_every_step: bool,
    /// `run` may take time-skewed windows (`skew`) where the world allows: the same bits as
    /// the plain step (tested). Default on from `skew::SKEW_FROM` sub-grains, where it is the
    /// faster (docs/PERFORMANCE.md, twelfth session); off below.
    pub skew_allowed: bool,
    /// Steps per wavefront of a time-skewed window (default `skew::SKEW_K`; at least 1; the
    /// bits do not depend on it: tested). Public for `examples/skew_run.rs`, which compares
    /// values of it in one process.
    pub skew_k: usize,
    /// The skin of a time-skewed window's block lists (at least the world's own; default
    /// `skew::SKEW_SKIN`; the bits do not depend on it). Public for `examples/skew_run.rs`.
    pub skew_skin: f64,
    /// Sub-grains per block of a time-skewed window (default `skew::SKEW_BLOCK`; at least 1;
    /// the bits do not depend on it). Public for `examples/settled_scaling.rs`.
    pub skew_block: usize,
    /// Steps per time-skewed window, at most (default `skew::SKEW_WINDOW`; at least 1; the
    /// bits do not depend on it). Public for `examples/settled_scaling.rs`.
    pub skew_window: u64,
    /// Whether a time-skewed window keeps a block list whose plain motion test fails while
    /// the common-motion test holds (`skew::World::skew_kept`; default on; the bits do not
    /// depend on it). Public for `examples/settled_scaling.rs`.
    pub skew_common_motion: bool,
    /// A time-skewed window's state (scratch between windows).
    skew: skew::Skew,
    /// Block lists rebuilt inside time-skewed windows.
    skew_builds: u64,
    /// Tests: step monomers by the plain path (prediction, then the rebuild test's own pass;
    /// the grains' mirrors stored), to compare with the lean one.
    plain_monomer_step: bool,
    /// Contact-event correction (verlet_ec): memory of the last step's contacts.
    ec: bool,
    /// Shear evaluated and applied at the contact point (`model.shear_at = "contact"`).
    contact_point: bool,
    pub(crate) pair_mem: Vec<Mem>,
    /// Scratch of the dense pair stage (`pair_forces_ec` with `DENSE`): this step's
    /// memories as they are written, swapped with `pair_mem` after.
    pair_mem_next: Vec<Mem>,
    /// `pair_mem[p].active` as bit p (`sim::bits`; what the pair filter reads: a bit per pair
    /// instead of a 40-byte memory per pair, every step). Kept equal to the memories
    /// wherever they change (`sync_pair_active` after a rebuild or a restore). (A time-skewed
    /// window's block lists hold only the set bits' memories, one after another:
    /// `pair_forces_ec` with `DENSE`; `skew_join` spreads them out again.)
    pub pair_active: Vec<u64>,
    /// The base contacts of the last step: slot q for sub-grain `near_base[q]` (the
    /// near-base sub-grains' slots side by side, so that the base stage walks them in
    /// order; [`World::base_mem_by_sub`] gives them by sub-grain).
    pub(crate) base_mem: Vec<BaseSlot>,
    /// Scratch of the near-base list's rebuild (the slots carried to their new places, then
    /// swapped with `base_mem`), of `base_mem`'s length, every slot empty between steps. The
    /// base stage updates `base_mem` in place instead: this step's contacts are gathered on
    /// the stack, compared with the slot's, and the slot then rewritten with them (its first
    /// n contacts), so that a step reads and writes one slot per sub-grain instead of two,
    /// and a time-skewed wavefront's blocks hold half the slots (docs/PERFORMANCE.md,
    /// twenty-sixth session).
    pub(crate) base_next: Vec<BaseSlot>,
    /// `base_mem[q].n` and `base_next[q].n`, kept equal to them wherever they change (and
    /// swapped with them): the base stage asks most near-base sub-grains only whether they
    /// have any memory, and reading a byte array for that instead of the 200-byte slots
    /// keeps a wide box's base stage out of slots it does not use.
    pub(crate) base_mem_n: Vec<u8>,
    pub(crate) base_next_n: Vec<u8>,
    /// Scratch of the base slots' remap at a rebuild: the old slot of each sub-grain
    /// (`u32::MAX` for none, and all `u32::MAX` between rebuilds).
    slot_of: Vec<u32>,
    /// Some impulse was recorded this step.
    pub(crate) impulses: bool,
    /// The sub-grains given an impulse this step (with repeats, in no order): the impulse
    /// stage visits these instead of every sub-grain. Empty between steps.
    pub(crate) kicked: Vec<u32>,
    /// Steps that applied some impulse (a diagnostic; not saved in checkpoints).
    pub(crate) impulse_steps: u64,
    /// Scratch of the pair-memory remap at neighbour-list rebuilds.
    remap: Remap,
    /// Scratch of the pair stage: the pairs in contact or leaving contact this step.
    pair_hits: Vec<u32>,
    /// Scratch of the pair stage: one chunk of hits' terms (`sim::pair_kernel`).
    pair_chunk: Box<super::pair_kernel::PairChunk>,
    /// The chunk's forces quantised, for the fixed-point pair stage (`pair_forces_ec`).
    pair_quant: Box<super::pair_kernel::Quantized>,
    /// Scratch of the monomer prediction: its blocks' motions, for the local rebuild test.
    motion_blocks: Vec<super::neighbors::Motion>,
    /// Time per stage (when `timing` is on).
    pub timing: bool,
    pub times: StageTimes,
    /// Record base contacts for events.
    pub track_contacts: bool,
    pub touch: BaseTouch,
    /// Smallest signed distance of a sub-grain centre to the base seen in the last step,
    /// and the sub-grain it belongs to.
    pub min_base_distance: f64,
    pub deepest_sub: u32,
    /// Stop with a blow-up error when a sub-grain centre goes deeper than this inside the
    /// base (default r_g: its whole contact diameter inside the solid).
    pub leak_depth: f64,
    /// Sub-grains past the backstop depth this step: (sub-grain, normal x, normal y, s).
    pub(crate) backstop_hits: Vec<(u32, f64, f64, f64)>,
    /// Number of backstop events so far.
    pub backstops: u64,
    poses: Poses,
}

/// Steps between the wraps of an order-free world's grains into the box (see
/// `World::wraps_at`): 1.28 time units at the default dt, over which a grain strays at most a
/// fraction of a grain length outside [0, Λ) in the runs of the speed study.
pub(crate) const WRAP_EVERY: u64 = 256;

impl World {
    /// Build the initial state of a scene: validated, grains dropped by [`init::place`].
    pub fn new(scene: &Scene) -> Result<World> {
        scene.validate()?;
        Self::with_placement(scene, &init::place(scene))
    }

    /// Build a world with the grains placed by hand, at rest (tests and demos; the species
    /// of each `Placed` must index `scene.species`). Call [`World::set_velocity`] and then
    /// [`World::refresh`] to start with other velocities.
    pub fn with_placement(scene: &Scene, placed: &[init::Placed]) -> Result<World> {
        scene.validate()?;
        let model = scene.model.clone();
        let width = scene.container.width;
        let mut g = Grains::default();
        let mut s = Subs::default();
        for (gi, p) in placed.iter().enumerate() {
            let n = p.n;
            g.n.push(n as u8);
            g.species.push(p.species as u8);
            g.first.push(s.arm.len() as u32);
            g.x.push(p.x);
            g.y.push(p.y);
            g.theta.push(p.theta);
            let m = grain::mass(n, &model);
            let i = grain::inertia(n, &model);
            g.mass.push(m);
            g.inv_mass.push(1.0 / m);
            g.inv_inertia.push(if i > 0.0 { 1.0 / i } else { 0.0 });
            g.point_inertia.push(
                grain::inertia(n, &ModelParams { inertia: crate::model::Inertia::Point, ..model.clone() }),
            );
            for k in 0..n {
                s.arm.push(grain::arm(n, k, model.r_g));
                s.grain.push(gi as u32);
            }
        }
        let ng = g.x.len();
        let ns = s.arm.len();
        for v in [
            &mut g.vx, &mut g.vy, &mut g.omega, &mut g.pvx, &mut g.pvy, &mut g.pomega, &mut g.ax,
            &mut g.ay, &mut g.alpha, &mut g.fx, &mut g.fy, &mut g.torque,
        ] {
            v.resize(ng, 0.0);
        }
        g.image.resize(ng, 0);
        for v in [&mut s.x, &mut s.y, &mut s.vx, &mut s.vy, &mut s.fx, &mut s.fy, &mut s.rx, &mut s.ry, &mut s.jx, &mut s.jy, &mut s.tq] {
            v.resize(ns, 0.0);
        }
        // Monomers spin only when they have an inertia of their own and a torque to feel.
        let rotating = g.n.iter().any(|&n| n > 1)
            || (model.inertia == crate::model::Inertia::Disks && model.shear_at == ShearAt::Contact);
        let mut w = World {
            profile: Profile::new(&scene.base, width),
            drive: Drive::new(&scene.drive),
            pair_law: ContactLaw::pair(&model),
            wall_law: ContactLaw::wall(&model),
            neighbors: NeighborList::new(model.r_g, scene.run.skin()),
            near_base: Vec::new(),
            model,
            scene: scene.clone(),
            grains: g,
            subs: s,
            step: 0,
            dt: scene.run.dt,
            rotating,
            gear: (scene.run.integrator == IntegratorKind::Gear5).then(|| integrate::Gear5::new(ng)),
            lean: None,
            order_free: false,
            fixed_overflow: false,
            rebuild_every_step: false,
            skew_allowed: false,
            skew_k: skew::SKEW_K,
            skew_block: skew::SKEW_BLOCK,
            skew_window: skew::SKEW_WINDOW,
            skew_common_motion: true,
            skew_skin: skew::SKEW_SKIN,
            skew: skew::Skew::default(),
            skew_builds: 0,
            mirrors_stale: false,
            plain_monomer_step: false,
            ec: scene.run.integrator == IntegratorKind::VerletEc,
            contact_point: scene.model.shear_at == ShearAt::Contact,
            pair_mem: Vec::new(),
            pair_mem_next: Vec::new(),
            pair_active: Vec::new(),
            base_mem: Vec::new(),
            base_next: Vec::new(),
            base_mem_n: Vec::new(),
            base_next_n: Vec::new(),
            slot_of: vec![u32::MAX; ns],
            impulses: false,
            kicked: Vec::new(),
            impulse_steps: 0,
            remap: Remap::default(),
            pair_hits: Vec::new(),
            pair_chunk: Box::default(),
            pair_quant: Box::default(),
            motion_blocks: Vec::new(),
            timing: false,
            times: StageTimes::default(),
            track_contacts: false,
            touch: BaseTouch::default(),
            min_base_distance: f64::INFINITY,
            deepest_sub: 0,
            leak_depth: 0.0,
            backstop_hits: Vec::new(),
            backstops: 0,
            poses: Poses::default(),
        };
        w.poses = Poses::new(&w.grains, &w.subs);
        w.leak_depth = w.model.r_g;
        let g = &w.grains;
        let uniform = g.mass.iter().zip(&g.inv_mass).all(|(&m, &i)| m == g.mass[0] && i == g.inv_mass[0]);
        if w.gear.is_none() && !w.rotating && ns == ng && ng > 0 && uniform {
            w.lean = Some((g.mass[0], g.inv_mass[0]));
        }
        w.neighbors.by_column = super::neighbors::is_large(ns);
        w.order_free = w.lean.is_some() && w.neighbors.by_column && !w.contact_point;
        w.skew_allowed = ns >= skew::SKEW_FROM;
        w.refresh()?;
        Ok(w)
    }

    /// Set the velocity of grain g (call [`World::refresh`] afterwards).
    pub fn set_velocity(&mut self, g: usize, vx: f64, vy: f64, omega: f64) {
        self.grains.vx[g] = vx;
        self.grains.vy[g] = vy;
        self.grains.omega[g] = if self.grains.inv_inertia[g] > 0.0 { omega } else { 0.0 };
    }

    /// Move grain g to a new pose at rest, as a new grain (open-boundary scenes: a collected
    /// grain fed back in; call [`World::refresh`] afterwards). Its periodic image count and
    /// its sub-grains' base-contact memory are reset; the caller places it clear of others.
    pub fn relocate(&mut self, g: usize, x: f64, y: f64, theta: f64) {
        let gr = &mut self.grains;
        gr.x[g] = x.rem_euclid(self.scene.container.width);
        gr.y[g] = y;
        gr.theta[g] = if gr.n[g] > 1 { theta } else { 0.0 };
        gr.vx[g] = 0.0;
        gr.vy[g] = 0.0;
        gr.omega[g] = 0.0;
        gr.image[g] = 0;
        let f = gr.first[g] as usize;
        for k in f..f + gr.n[g] as usize {
            // Its slots, if it is listed near the base (the list is in increasing index
            // order: built so, and checked so when restored).
            let Ok(q) = self.near_base.binary_search(&(k as u32)) else { continue };
            self.base_mem[q] = BaseSlot::default();
            self.base_next[q] = BaseSlot::default();
            self.base_mem_n[q] = 0;
            self.base_next_n[q] = 0;
        }
    }

    /// Recompute everything derived from the grains' poses and velocities: sub-grains, the
    /// neighbour list and the accelerations a = F(x, v, t) / M at the current time.
    pub fn refresh(&mut self) -> Result<()> {
        if let Some(gear) = &mut self.gear {
            gear.reset();
        }
        let g = &mut self.grains;
        g.pvx.copy_from_slice(&g.vx);
        g.pvy.copy_from_slice(&g.vy);
        g.pomega.copy_from_slice(&g.omega);
        // Current again (and the forces below write fx, fy).
        self.mirrors_stale = false;
        self.update_subgrains();
        let wrap = self.wraps_at(self.step);
        self.rebuild_neighbors(self.drive_now().y, wrap, true)?;
        self.forces(self.time());
        if self.fixed_overflow {
            return Err(self.blow_up_fixed());
        }
        let g = &mut self.grains;
        for k in 0..g.len() {
            g.ax[k] = g.fx[k] * g.inv_mass[k];
            g.ay[k] = g.fy[k] * g.inv_mass[k];
            g.alpha[k] = g.torque[k] * g.inv_inertia[k];
        }
        if self.gear.is_some() {
            self.gear_start();
        }
        self.clear_impulses();
        Ok(())
    }

    fn clear_impulses(&mut self) {
        if self.impulses {
            for &k in &self.kicked {
                self.subs.jx[k as usize] = 0.0;
                self.subs.jy[k as usize] = 0.0;
            }
            self.kicked.clear();
            self.impulses = false;
        }
    }

    /// Apply the event-correction impulses to the grains' velocities (after the velocity
    /// update), then clear them.
    fn apply_impulses(&mut self) {
        let (g, s) = (&mut self.grains, &self.subs);
        // In increasing sub-grain order, once each, as a pass over all of them would: a grain
        // of several kicked sub-grains sums their impulses in the same order.
        self.kicked.sort_unstable();
        self.kicked.dedup();
        self.impulse_steps += 1;
        for &k in &self.kicked {
            let k = k as usize;
            let (jx, jy) = if self.order_free { (fixed::value(s.jx[k]), fixed::value(s.jy[k])) } else { (s.jx[k], s.jy[k]) };
            if jx == 0.0 && jy == 0.0 {
                continue;
            }
            match self.lean {
                Some((_, inv)) => kick_monomer(g, k, jx, jy, inv),
                None => kick_grain(g, s, k, jx, jy),
            }
        }
        self.clear_impulses();
    }

    /// Third to fifth derivatives for Gear's predictor–corrector at the current state: the
    /// acceleration is sampled along the Taylor path at t ± ε, t ± 2ε (ε = dt) and
    /// differentiated with five-point stencils; three passes, each path using the
    /// derivatives of the pass before.
    fn gear_start(&mut self) {
        let Some(mut gear) = self.gear.take() else { return };
        let t0 = self.time();
        let eps = self.dt;
        let g0 = self.grains.clone();
        let n = g0.len();
        let pos0 = [g0.x.clone(), g0.y.clone(), g0.theta.clone()];
        let vel0 = [g0.vx.clone(), g0.vy.clone(), g0.omega.clone()];
        let acc0 = [g0.ax.clone(), g0.ay.clone(), g0.alpha.clone()];
        gear.reset();
        for _pass in 0..3 {
            let mut samples: Vec<[Vec<f64>; 3]> = Vec::with_capacity(4);
            for &e in &[-2.0 * eps, -eps, eps, 2.0 * eps] {
                let (e2, e3, e4, e5) = (e * e / 2.0, e.powi(3) / 6.0, e.powi(4) / 24.0, e.powi(5) / 120.0);
                let g = &mut self.grains;
                for dof in 0..3 {
                    let (x, pv) = match dof {
                        0 => (&mut g.x, &mut g.pvx),
                        1 => (&mut g.y, &mut g.pvy),
                        _ => (&mut g.theta, &mut g.pomega),
                    };
                    let (b, c, d) = (&gear.b[dof], &gear.c[dof], &gear.d[dof]);
                    for k in 0..n {
                        x[k] = pos0[dof][k] + vel0[dof][k] * e + acc0[dof][k] * e2 + b[k] * e3 + c[k] * e4 + d[k] * e5;
                        pv[k] = vel0[dof][k] + acc0[dof][k] * e + b[k] * e2 + c[k] * e3 + d[k] * e4;
                    }
                }
                self.update_subgrains();
                self.forces(t0 + e);
                let g = &self.grains;
                samples.push([
                    (0..n).map(|k| g.fx[k] * g.inv_mass[k]).collect(),
                    (0..n).map(|k| g.fy[k] * g.inv_mass[k]).collect(),
                    (0..n).map(|k| g.torque[k] * g.inv_inertia[k]).collect(),
                ]);
            }
            for dof in 0..3 {
                for k in 0..n {
                    let (m2, m1, p1, p2) =
                        (samples[0][dof][k], samples[1][dof][k], samples[2][dof][k], samples[3][dof][k]);
                    let a0 = acc0[dof][k];
                    gear.b[dof][k] = (-p2 + 8.0 * p1 - 8.0 * m1 + m2) / (12.0 * eps);
                    gear.c[dof][k] = (-p2 + 16.0 * p1 - 30.0 * a0 + 16.0 * m1 - m2) / (12.0 * eps * eps);
                    gear.d[dof][k] = (p2 - 2.0 * p1 + 2.0 * m1 - m2) / (2.0 * eps.powi(3));
                }
            }
        }
        // Back to the unperturbed state, with forces and contact data of time t0.
        self.grains = g0;
        let g = &mut self.grains;
        g.pvx.copy_from_slice(&g.vx);
        g.pvy.copy_from_slice(&g.vy);
        g.pomega.copy_from_slice(&g.omega);
        self.update_subgrains();
        self.forces(t0);
        self.backstop_hits.clear();
        self.gear = Some(gear);
    }

    /// A large monomer scene's list gets the near blocks of the local rebuild test
    /// (`NeighborList::needs_rebuild_blocks`): each sub-grain's motion is then compared with
    /// its neighbourhood's, not with the fastest of the whole box.
    pub(crate) fn make_near_blocks(&mut self) {
        if super::neighbors::is_large(self.subs.len()) && self.subs.len() == self.grains.len() {
            let width = self.width();
            self.neighbors.make_near_blocks(width);
        }
    }

    /// Listed pairs in contact at the last step (their memories active): with
    /// [`World::near_base_count`], a check that two piles are in the same state of settling.
    pub fn pair_contacts(&self) -> usize {
        self.pair_mem.iter().filter(|m| m.active).count()
    }

    /// Sub-grains tested against the base until the next neighbour-list build (those within
    /// reach of the profile at any drive phase).
    pub fn near_base_count(&self) -> usize {
        self.near_base.len()
    }

    /// The base contacts of the last step by sub-grain (empty for a sub-grain not near the
    /// base): the layout of checkpoints and state hashes.
    pub fn base_mem_by_sub(&self) -> Vec<BaseSlot> {
        let mut all = vec![BaseSlot::default(); self.subs.len()];
        for (slot, &k) in self.base_mem.iter().zip(&self.near_base) {
            all[k as usize] = *slot;
        }
        all
    }

    /// The grains' predicted velocities `pvx`, `pvy` and forces `fx`, `fy` as the last step
    /// left them. After a lean step (monomers of one mass under Verlet) the grains' own arrays
    /// are not current: the predicted velocities are the sub-grains' `vx`, `vy` (borrowed),
    /// the forces are recomputed from the sub-grains' contact forces and the body terms at
    /// the current time, by the arithmetic of the step (the same bits). For checkpoints and
    /// state hashes.
    pub fn grain_mirrors(&self) -> [Cow<'_, Vec<f64>>; 4] {
        let (g, s) = (&self.grains, &self.subs);
        if !self.mirrors_stale {
            return [Cow::Borrowed(&g.pvx), Cow::Borrowed(&g.pvy), Cow::Borrowed(&g.fx), Cow::Borrowed(&g.fy)];
        }
        let b = self.body_terms(self.drive_now());
        let n = g.len();
        let (mut fx, mut fy) = (vec![0.0; n], vec![0.0; n]);
        body_forces_monomers(&mut fx, &mut fy, &s.fx[..n], &s.fy[..n], &g.mass[..n], &s.vx[..n], &s.vy[..n], b);
        [Cow::Borrowed(&s.vx), Cow::Borrowed(&s.vy), Cow::Owned(fx), Cow::Owned(fy)]
    }

    /// True when some grain has a rotational degree of freedom (otherwise the step skips all
    /// rotation work).
    pub fn is_rotating(&self) -> bool {
        self.rotating
    }

    /// Simulation time.
    pub fn time(&self) -> f64 {
        self.step as f64 * self.dt
    }

    /// Box width Λ.
    pub fn width(&self) -> f64 {
        self.scene.container.width
    }

    /// The drive at the current time.
    pub fn drive_now(&self) -> DriveState {
        self.drive.at(self.time())
    }

    /// Advance by one time step.
    pub fn step(&mut self) -> Result<()> {
        let dt = self.dt;
        let t_next = (self.step + 1) as f64 * dt;
        let mut clock = Clock::new(self.timing);
        // Monomers only under Verlet: the prediction writes the sub-grains too.
        let fused = self.gear.is_none() && !self.rotating && self.subs.len() == self.grains.len();
        let lean = self.lean.filter(|_| fused && !self.plain_monomer_step);
        // From here the grains' copies of the predicted velocities are not written.
        self.mirrors_stale |= lean.is_some();
        // With monomers under Verlet, the rebuild test's pass over the new positions is made
        // in the prediction's (and timed with it).
        let mut moved = None;
        match &mut self.gear {
            None if fused && !self.plain_monomer_step && self.neighbors.has_reference(self.subs.len()) => {
                let nl = &self.neighbors;
                let (xr, yr, floor, _) = nl.reference();
                let (g, s, lim) = (&mut self.grains, &mut self.subs, nl.motion_limit());
                let blocks = &mut self.motion_blocks;
                moved = Some(integrate::verlet_predict_monomers_moved(g, s, dt, xr, yr, floor, lim, lean.is_some(), blocks));
            }
            // (No reference yet: the list is rebuilt anyway. A lean step writes the grains'
            // predicted velocities here too, unread.)
            None if fused => integrate::verlet_predict_monomers(&mut self.grains, &mut self.subs, dt),
            None => integrate::verlet_predict(&mut self.grains, dt, self.rotating),
            Some(gear) => gear.predict(&mut self.grains, dt, self.rotating),
        }
        clock.lap(&mut self.times.predict);
        if !fused {
            self.update_subgrains();
        }
        clock.lap(&mut self.times.subgrains);
        let drive = self.drive.at(t_next);
        let rebuild = match moved {
            Some(m) => self.neighbors.needs_rebuild_blocks(m, &self.motion_blocks, drive.y),
            None => self.neighbors.needs_rebuild(&self.subs.x, &self.subs.y, drive.y),
        };
        // An order-free world wraps its grains into the box at fixed steps only (and rebuilds
        // there), so that its bits do not depend on when the lists are rebuilt.
        let wrap = self.wraps_at(self.step + 1);
        if rebuild || (wrap && self.order_free) || self.rebuild_every_step {
            // (The sub-grains were placed from the predicted poses above.)
            self.rebuild_neighbors(drive.y, wrap, true)?;
        }
        clock.lap(&mut self.times.neighbours);
        let ok = if fused {
            // The body forces in the corrector's pass (timed with it); the lean one also turns
            // fixed-point sums into values.
            self.contact_forces_timed(drive, &mut clock, lean.is_some());
            let b = self.body_terms(drive);
            let s = &mut self.subs;
            let g = &mut self.grains;
            match lean {
                Some((m, inv)) => {
                    let (fixed, n) = (self.order_free, g.len());
                    integrate::verlet_body_correct_monomers_lean(g, &mut s.fx, &mut s.fy, &s.vx, &s.vy, None, b, dt, m, inv, fixed, 0, n)
                }
                None => integrate::verlet_body_correct_monomers(g, &s.fx, &s.fy, b, dt),
            }
        } else {
            self.forces_timed(drive, &mut clock);
            match &mut self.gear {
                None => integrate::verlet_correct(&mut self.grains, dt, self.rotating),
                Some(gear) => gear.correct(&mut self.grains, dt, self.rotating),
            }
        };
        if self.impulses {
            self.apply_impulses();
        }
        if !self.backstop_hits.is_empty() {
            self.apply_backstops(self.drive.at(t_next));
        }
        clock.lap(&mut self.times.correct);
        self.step += 1;
        if self.fixed_overflow {
            return Err(self.blow_up_fixed());
        }
        if !ok {
            return Err(self.blow_up_non_finite());
        }
        if self.min_base_distance < -self.leak_depth {
            return Err(self.blow_up_leak());
        }
        Ok(())
    }

    fn forces(&mut self, t: f64) {
        let mut clock = Clock::new(false);
        self.forces_timed(self.drive.at(t), &mut clock);
    }

    fn forces_timed(&mut self, drive: DriveState, clock: &mut Clock) {
        self.contact_forces_timed(drive, clock, false);
        self.body_forces(drive);
        clock.lap(&mut self.times.body);
    }

    /// The pair and base stages: the sub-grains' contact forces. In an order-free world the
    /// sums are left in fixed point with `keep_fixed` (for the lean corrector, which reads
    /// them so), turned into values otherwise (timed with the base stage).
    fn contact_forces_timed(&mut self, drive: DriveState, clock: &mut Clock, keep_fixed: bool) {
        self.fixed_overflow = false;
        self.subs.fx.fill(0.0);
        self.subs.fy.fill(0.0);
        if self.contact_point {
            self.subs.tq.fill(0.0);
        }
        self.pair_forces();
        clock.lap(&mut self.times.pairs);
        self.base_forces(drive);
        if self.order_free && !keep_fixed {
            fixed::to_values(&mut self.subs.fx);
            fixed::to_values(&mut self.subs.fy);
        }
        clock.lap(&mut self.times.base);
    }

    /// Gravity and drag of the body stage with the drive in state `drive`.
    fn body_terms(&self, drive: DriveState) -> integrate::BodyTerms {
        let m = &self.model;
        let v_frame = match m.drag_frame {
            DragFrame::Lab => 0.0,
            DragFrame::Base => drive.v,
        };
        integrate::BodyTerms { grav: m.gravity, c: m.drag, v_frame }
    }

    /// Sub-grain positions and (predicted) velocities from their grain's pose.
    fn update_subgrains(&mut self) {
        let g = &self.grains;
        let s = &mut self.subs;
        if !self.rotating {
            s.x.copy_from_slice(&g.x);
            s.y.copy_from_slice(&g.y);
            // After a lean step the sub-grains hold the predicted velocities (the grains'
            // copies are not current).
            if !self.mirrors_stale {
                s.vx.copy_from_slice(&g.pvx);
                s.vy.copy_from_slice(&g.pvy);
            }
            return;
        }
        // sin θ, cos θ of the rotating grains, all at once (`sim::trig`), then every
        // sub-grain from its grain's pose: species run by species run where the grains are
        // numbered so (`Poses::runs`, loops of fixed length), else in passes over the
        // sub-grains (no loop of a grain's length, whose trip count varies in a mixture).
        let p = &mut self.poses;
        if !p.runs.is_empty() {
            for &(g0, g1, n) in &p.runs {
                if n > 1 {
                    super::trig::sin_cos_all(&g.theta[g0..g1], &mut p.sn[g0..g1], &mut p.cs[g0..g1]);
                }
            }
            place_runs(g, s, &p.sn, &p.cs, &p.runs);
            return;
        }
        if p.rot.len() == g.len() {
            // No monomers: every grain's angle, in place.
            super::trig::sin_cos_all(&g.theta, &mut p.sn, &mut p.cs);
        } else {
            for (t, &gi) in p.theta.iter_mut().zip(&p.rot) {
                *t = g.theta[gi as usize];
            }
            super::trig::sin_cos_all(&p.theta, &mut p.sn_rot, &mut p.cs_rot);
            for (k, &gi) in p.rot.iter().enumerate() {
                p.sn[gi as usize] = p.sn_rot[k];
                p.cs[gi as usize] = p.cs_rot[k];
            }
        }
        // Every grain-indexed slice of length ng: one bounds check per sub-grain serves all.
        // A monomer's sub-grain is its centre, copied (no sign of zero changed by a +0). (A
        // select by bit masks instead of the branch ran slower, even in a mixture.)
        let (ns, ng) = (s.len(), g.len());
        let (arm, grain, lone) = (&s.arm[..ns], &s.grain[..ns], &p.lone[..ns]);
        let (gx, gy, sn, cs) = (&g.x[..ng], &g.y[..ng], &p.sn[..ng], &p.cs[..ng]);
        let (sx, sy, srx, sry) = (&mut s.x[..ns], &mut s.y[..ns], &mut s.rx[..ns], &mut s.ry[..ns]);
        for k in 0..ns {
            let (gi, m) = (grain[k] as usize, lone[k]);
            let a = arm[k];
            let (rx, ry) = (a * cs[gi], a * sn[gi]);
            srx[k] = if m { 0.0 } else { rx };
            sry[k] = if m { 0.0 } else { ry };
            sx[k] = if m { gx[gi] } else { gx[gi] + rx };
            sy[k] = if m { gy[gi] } else { gy[gi] + ry };
        }
        let (pvx, pvy, w) = (&g.pvx[..ng], &g.pvy[..ng], &g.pomega[..ng]);
        let (svx, svy, srx, sry) = (&mut s.vx[..ns], &mut s.vy[..ns], &s.rx[..ns], &s.ry[..ns]);
        for k in 0..ns {
            let (gi, m) = (grain[k] as usize, lone[k]);
            svx[k] = if m { pvx[gi] } else { pvx[gi] - w[gi] * sry[k] };
            svy[k] = if m { pvy[gi] } else { pvy[gi] + w[gi] * srx[k] };
        }
    }

    /// Whether the rebuild of the positions at step `step` wraps the grains into the box:
    /// always, except in an order-free world, which wraps them at every `WRAP_EVERY`-th step
    /// only (and rebuilds there whatever the rebuild test says). Wrapping moves a grain by
    /// −Λ ⌊x/Λ⌋, which rounds; at fixed steps it rounds the same whatever the lists'
    /// schedule, and together with the order-free sums the trajectory does not depend on
    /// when, or how often, the lists are rebuilt.
    fn wraps_at(&self, step: u64) -> bool {
        !self.order_free || step.is_multiple_of(WRAP_EVERY)
    }

    /// Wrap grains into the box (with `wrap`), recompute sub-grains, rebuild the pair list and
    /// the list of sub-grains near the base.
    /// `drive_y`: the base's height at the time of the positions. `subs_current`: the
    /// sub-grains were placed from the grains' present poses (then a rotating scene whose
    /// grains the wrap did not move keeps them: the same values, without a second pass of
    /// sines and cosines).
    fn rebuild_neighbors(&mut self, drive_y: f64, wrap: bool, subs_current: bool) -> Result<()> {
        let width = self.width();
        let g = &mut self.grains;
        let mut wrapped = false;
        if wrap {
            for k in 0..g.len() {
                if let Some((x, im)) = wrap_into(g.x[k], width) {
                    wrapped = true;
                    g.x[k] = x;
                    g.image[k] += im;
                }
            }
        }
        if wrapped || !subs_current || !self.rotating {
            self.update_subgrains();
        }
        // Active contacts of the old list, grouped by their first sub-grain (a counting sort),
        // so that the new list finds its memory in O(1) per pair.
        let mut old = std::mem::take(&mut self.remap);
        if self.ec {
            // Branch free where the test is the contact state (about half the pairs, in no
            // order: a branch on it mispredicts), here and in the look-up below.
            let nl = &self.neighbors;
            let np = self.pair_mem.len().min(nl.i.len());
            old.start.clear();
            old.start.resize(self.subs.len() + 1, 0);
            old.active.clear();
            old.active.resize(np, 0);
            let mut m = 0;
            // The active flags from their bits (the same, by the invariant of `pair_active`):
            // a wide box's 40-byte memories are not all read to learn one flag each.
            let bits_active = &self.pair_active;
            for p in 0..np {
                let active = bits::get(bits_active, p);
                debug_assert_eq!(active, self.pair_mem[p].active);
                old.start[nl.i[p] as usize + 1] += active as u32;
                // The active pairs in order: m ≤ p < np.
                old.active[m] = p as u32;
                m += active as usize;
            }
            let mut acc = 0u32;
            for v in old.start.iter_mut() {
                acc += *v;
                *v = acc;
            }
            // (second sub-grain, old index) of the active pairs grouped by first sub-grain,
            // then LOOKAHEAD entries that match no sub-grain.
            old.items.clear();
            old.items.resize(m + LOOKAHEAD, (u32::MAX, 0));
            let fill = &mut old.start[..self.subs.len()];
            for &p in &old.active[..m] {
                let p = p as usize;
                let i = nl.i[p] as usize;
                old.items[fill[i] as usize] = (nl.j[p], p as u32);
                fill[i] += 1;
            }
            // `fill` now holds the ends of the groups: shift back to the starts.
            old.start.copy_within(0..self.subs.len(), 1);
            old.start[0] = 0;
            // Keep the old memory (indexed by old pair) while the new list is filled.
            std::mem::swap(&mut old.mem, &mut self.pair_mem);
        }
        if !self.neighbors.build(&self.subs.x, &self.subs.y, &self.subs.grain, width) {
            if self.ec {
                std::mem::swap(&mut old.mem, &mut self.pair_mem);
            }
            self.remap = old;
            return Err(self.blow_up_spread());
        }
        self.make_near_blocks();
        if self.ec {
            let nl = &self.neighbors;
            let np = nl.len();
            // Filled by one pass of pushes (a resize first wrote every 40-byte memory twice).
            self.pair_mem.clear();
            self.pair_mem.reserve(np);
            let none = Mem::default();
            // `pair_active` filled as the memories are (instead of a pass over them after).
            self.pair_active.clear();
            self.pair_active.reserve(bits::words(np));
            let mut word = 0u64;
            // Each new pair looks for its memory among the first LOOKAHEAD active contacts of
            // its first sub-grain, by selects rather than branches (past the group's end the
            // entries belong to the next group or are the padding: masked off by the count);
            // a sub-grain with more active contacts (rare: more than 2D packing allows but for
            // overlapping rows) is searched by a loop.
            for p in 0..np {
                let (i, j) = (nl.i[p] as usize, nl.j[p]);
                let (a, b) = (old.start[i] as usize, old.start[i + 1] as usize);
                let count = b - a;
                let mut found = u32::MAX;
                if count <= LOOKAHEAD {
                    let group = &old.items[a..a + LOOKAHEAD];
                    for (t, e) in group.iter().enumerate() {
                        // All ones on a hit, by arithmetic (a select here compiled to branches).
                        let hit = (((t < count) & (e.0 == j)) as u32).wrapping_neg();
                        found ^= (found ^ e.1) & hit;
                    }
                } else if let Some(e) = old.items[a..b].iter().find(|e| e.0 == j) {
                    found = e.1;
                }
                let src = if found == u32::MAX { &none } else { &old.mem[found as usize] };
                self.pair_mem.push(*src);
                // Its bit: the memories found are all active ones, `none` is not.
                word |= ((found != u32::MAX) as u64) << (p % 64);
                if p % 64 == 63 || p + 1 == np {
                    self.pair_active.push(word);
                    word = 0;
                }
            }
            debug_assert!(self.pair_active_in_sync());
        }
        self.remap = old;
        let lim = self.drive.amplitude
            + self.profile.reach(self.model.wall_range, self.model.r_g)
            + 0.5 * self.neighbors.skin;
        // The old list's slot of each sub-grain on it, for the remap below.
        let old_near = std::mem::take(&mut self.near_base);
        for (q, &k) in old_near.iter().enumerate() {
            self.slot_of[k as usize] = q as u32;
        }
        // Below each sub-grain not listed near the base, the floor it must stay above in the
        // base's frame until the next rebuild (see NeighborList::needs_rebuild).
        let y = &self.subs.y[..];
        let half_skin = 0.5 * self.neighbors.skin;
        self.neighbors.frame_ref = drive_y;
        let floor = &mut self.neighbors.floor;
        floor.clear();
        floor.resize(y.len(), f64::NEG_INFINITY);
        for (k, (&yk, f)) in y.iter().zip(floor.iter_mut()).enumerate() {
            if yk < lim {
                self.near_base.push(k as u32);
            } else {
                *f = yk - half_skin;
            }
        }
        // The slots follow their sub-grains to their new places (filled in `base_next`,
        // then swapped in). A sub-grain leaving the list is not tested against the base until
        // the next rebuild: its memory is dropped (one in contact at the last step lies below
        // A + reach < lim: nothing is lost). Only slots with contacts are copied.
        let nn = self.near_base.len();
        self.base_next.resize(nn, BaseSlot::default());
        self.base_next_n.clear();
        self.base_next_n.resize(nn, 0);
        for (q, &k) in self.near_base.iter().enumerate() {
            let old = self.slot_of[k as usize];
            let from = (old != u32::MAX && self.base_mem_n[old as usize] > 0).then_some(old as usize);
            match from {
                Some(o) => {
                    self.base_next[q] = self.base_mem[o];
                    self.base_next_n[q] = self.base_mem_n[o];
                }
                None => self.base_next[q].n = 0,
            }
        }
        for &k in &old_near {
            self.slot_of[k as usize] = u32::MAX;
        }
        std::mem::swap(&mut self.base_mem, &mut self.base_next);
        std::mem::swap(&mut self.base_mem_n, &mut self.base_next_n);
        // The new `base_next`: every slot empty, its counts 0.
        self.base_next.truncate(nn);
        self.base_next.resize(nn, BaseSlot::default());
        for slot in &mut self.base_next {
            slot.n = 0;
        }
        self.base_next_n.clear();
        self.base_next_n.resize(nn, 0);
        Ok(())
    }

    fn pair_forces(&mut self) {
        match (self.ec, self.contact_point, self.order_free) {
            (false, false, false) => self.pair_forces_plain::<false>(),
            (false, false, true) => self.pair_forces_plain::<true>(),
            (true, false, false) => self.pair_forces_ec::<false, false>(false),
            (true, false, true) => self.pair_forces_ec::<true, false>(false),
            (false, true, _) => self.pair_forces_general::<false>(),
            (true, true, _) => self.pair_forces_general::<true>(),
        }
    }

    /// The default path: shear at the sub-grain centres, no event correction. With `FIXED`,
    /// the sums in fixed point (`sim::fixed`).
    fn pair_forces_plain<const FIXED: bool>(&mut self) {
        let law = self.pair_law;
        let nl = &self.neighbors;
        let s = &mut self.subs;
        let np = nl.i.len();
        let (pi, pj, shift) = (&nl.i[..np], &nl.j[..np], &nl.shift[..np]);
        let n = s.x.len();
        let (x, y, vx, vy) = (&s.x[..n], &s.y[..n], &s.vx[..n], &s.vy[..n]);
        let (fxs, fys) = (&mut s.fx[..n], &mut s.fy[..n]);
        let mut bad = false;
        for p in 0..np {
            let (i, j) = (pi[p] as usize, pj[p] as usize);
            assert!(i < n && j < n);
            let rx = x[i] - x[j] + shift[p];
            let ry = y[i] - y[j];
            if let Some((fx, fy)) = law.pair_force(rx, ry, vx[i] - vx[j], vy[i] - vy[j]) {
                pair_sum::<FIXED>(fxs, fys, i, j, fx, fy, &mut bad);
            }
        }
        self.fixed_overflow |= bad;
    }

    /// Shear at the contact point (`model.shear_at = "contact"`): the relative velocity is
    /// that of the two sub-grains' surfaces at the midpoint of their centres, including the
    /// grains' spin, and the force acts there (an extra torque −(d/2) F·t on both). With
    /// `EC`, also the contact-event correction (its impulse acts at the sub-grain centre).
    fn pair_forces_general<const EC: bool>(&mut self) {
        let law = self.pair_law;
        let dt = self.dt;
        let r = law.range;
        let nl = &self.neighbors;
        let s = &mut self.subs;
        let g = &self.grains;
        let mem = &mut self.pair_mem;
        let active = &mut self.pair_active;
        let mut any = false;
        for p in 0..nl.i.len() {
            let (i, j) = (nl.i[p] as usize, nl.j[p] as usize);
            let rx = s.x[i] - s.x[j] + nl.shift[p];
            let ry = s.y[i] - s.y[j];
            let d2 = rx * rx + ry * ry;
            if d2 >= r * r {
                if EC && mem[p].active {
                    mem[p].active = false;
                    bits::clear(active, p);
                    if let Some((jx, jy)) = ce::exit(r, &mem[p], dt) {
                        s.jx[i] += jx;
                        s.jy[i] += jy;
                        s.jx[j] -= jx;
                        s.jy[j] -= jy;
                        any = true;
                        self.kicked.extend([i as u32, j as u32]);
                    }
                }
                continue;
            }
            let d = d2.sqrt();
            let (nx, ny) = (rx / d, ry / d);
            let (tx, ty) = (-ny, nx);
            let spin = 0.5 * d * (g.pomega[s.grain[i] as usize] + g.pomega[s.grain[j] as usize]);
            let (vx, vy) = (s.vx[i] - s.vx[j] - spin * tx, s.vy[i] - s.vy[j] - spin * ty);
            let (fx, fy) = law.force_along(nx, ny, d, vx, vy);
            s.fx[i] += fx;
            s.fy[i] += fy;
            s.fx[j] -= fx;
            s.fy[j] -= fy;
            let tq = -0.5 * d * (fx * tx + fy * ty);
            s.tq[i] += tq;
            s.tq[j] += tq;
            if EC {
                let el = law.km * (r - d);
                let now = Mem { active: true, d, vn: vx * nx + vy * ny, damp: (fx - el * nx, fy - el * ny) };
                let k = if mem[p].active {
                    None
                } else {
                    bits::set(active, p);
                    ce::entry(r, &now, dt)
                };
                mem[p] = now;
                if let Some((jx, jy)) = k {
                    s.jx[i] += jx;
                    s.jy[i] += jy;
                    s.jx[j] -= jx;
                    s.jy[j] -= jy;
                    any = true;
                    self.kicked.extend([i as u32, j as u32]);
                }
            }
        }
        self.impulses |= any;
    }

    /// Set `pair_active` from `pair_mem` (after the memories were rebuilt or restored).
    pub(crate) fn sync_pair_active(&mut self) {
        bits::fill_from(&mut self.pair_active, self.pair_mem.iter().map(|m| m.active));
    }

    /// Whether `pair_active` is `pair_mem`'s active flags (tests).
    pub fn pair_active_in_sync(&self) -> bool {
        let n = self.pair_mem.len();
        self.pair_active.len() == bits::words(n)
            && self.pair_mem.iter().enumerate().all(|(p, m)| bits::get(&self.pair_active, p) == m.active)
            && self.pair_active.last().is_none_or(|&w| n.is_multiple_of(64) || w >> (n % 64) == 0)
    }

    /// Pair forces with the contact-event correction (see `sim::contact_events`). Two passes:
    /// a branch-free one over the whole list picks the pairs in contact or remembered as in
    /// contact (a few in ten: a branch on that test mispredicts), then those pairs, in list
    /// order, get exactly the arithmetic of a single pass (the same sums in the same order).
    /// With `FIXED`, the sums in fixed point (`sim::fixed`).
    /// With `zero_shift`, every listed shift is +0.0 (a time-skewed block's list away from the
    /// seam) and is not read: each separation adds the constant 0.0 instead, the same bits.
    /// With `DENSE` (a time-skewed block's list), `pair_mem` holds only the memories of the
    /// pairs whose bit is set, in list order, one after another (not one per listed pair):
    /// the hits with a set bit are those pairs, in the same order, so the q-th such hit reads
    /// memory q; this step's contacts are written in order into `pair_mem_next`, which then
    /// becomes `pair_mem`. A block's memories are then a few hundred bytes, not a slot per
    /// listed pair (docs/PERFORMANCE.md, twenty-seventh session).
    fn pair_forces_ec<const FIXED: bool, const DENSE: bool>(&mut self, zero_shift: bool) {
        let law = self.pair_law;
        let dt = self.dt;
        let r = law.range;
        let r2 = r * r;
        let nl = &self.neighbors;
        let s = &mut self.subs;
        let np = nl.i.len();
        let (pi, pj, shift) = (&nl.i[..np], &nl.j[..np], &nl.shift[..np]);
        let mem: &mut [Mem] = if DENSE { &mut self.pair_mem[..] } else { &mut self.pair_mem[..np] };
        let next = &mut self.pair_mem_next;
        // (DENSE) The memories read so far: one per hit with a set bit.
        let mut read = 0usize;
        let active = &mut self.pair_active[..bits::words(np)];
        // Every per-sub-grain slice has length n: one check of i and j per pair lets the
        // compiler drop the others.
        let n = s.x.len();
        let (x, y, vx, vy) = (&s.x[..n], &s.y[..n], &s.vx[..n], &s.vy[..n]);
        let (fxs, fys, jxs, jys) = (&mut s.fx[..n], &mut s.fy[..n], &mut s.jx[..n], &mut s.jy[..n]);
        let kicked = &mut self.kicked;
        let hits = &mut self.pair_hits;
        hits.clear();
        hits.reserve(np);
        {
            let room = &mut hits.spare_capacity_mut()[..np];
            // Every listed sub-grain index is below the list's bound (checked once there,
            // not per pair: the bounds tests were half this pass's instructions).
            let m = super::pair_filter::contacts_into(room, pi, pj, (!zero_shift).then_some(shift), active, x, y, nl.bound(), r2);
            // SAFETY: contacts_into wrote the first m ≤ np slots.
            unsafe { hits.set_len(m) };
        }
        if DENSE {
            next.clear();
            next.reserve(hits.len());
        }
        let mut any = false;
        let mut bad = false;
        // The word of `active` that holds the bit of the current pair, kept in a register
        // while the hits (in list order) stay in it: written back when they leave it. (Set
        // and cleared in memory, each hit's read waited for the last hit's write.)
        let (mut wi, mut word) = (usize::MAX, 0u64);
        // The hits a chunk at a time: their separations and relative velocities gathered,
        // the distances and forces of the whole chunk in one vectorised loop
        // (`sim::pair_kernel`), then the sums and events in list order as before.
        let c = &mut *self.pair_chunk;
        let q = &mut *self.pair_quant;
        for chunk in hits.chunks(super::pair_kernel::CHUNK) {
            for (h, &p) in chunk.iter().enumerate() {
                let p = p as usize;
                let (i, j) = (pi[p] as usize, pj[p] as usize);
                assert!(i < n && j < n);
                c.rx[h] = x[i] - x[j] + if zero_shift { 0.0 } else { shift[p] };
                c.ry[h] = y[i] - y[j];
                c.vx[h] = vx[i] - vx[j];
                c.vy[h] = vy[i] - vy[j];
            }
            super::pair_kernel::contact_terms(c, chunk.len(), law);
            if FIXED {
                // (The forces quantised and range-checked for the whole chunk at once.)
                bad |= super::pair_kernel::quantize_forces(c, q, chunk.len(), r2);
            }
            for (h, &p) in chunk.iter().enumerate() {
                let p = p as usize;
                if p / 64 != wi {
                    if wi != usize::MAX {
                        active[wi] = word;
                    }
                    wi = p / 64;
                    word = active[wi];
                }
                let bit = 1u64 << (p % 64);
                let (i, j) = (pi[p] as usize, pj[p] as usize);
                assert!(i < n && j < n);
                let kick = if c.d2[h] < r2 {
                    if FIXED {
                        pair_sum_quantized(fxs, fys, i, j, q.qx[h], q.qy[h]);
                    } else {
                        pair_sum::<false>(fxs, fys, i, j, c.fx[h], c.fy[h], &mut bad);
                    }
                    let now = Mem { active: true, d: c.d[h], vn: c.vn[h], damp: (c.damp_x[h], c.damp_y[h]) };
                    // A contact that began this step: its bit set (a continuing one has it).
                    // The bit, not the memory, is asked (the same by the invariant of
                    // `pair_active`): then the memory is only written, and a wide box's step
                    // does not wait for it to come from beyond the cache. (With `DENSE` the
                    // memory of a set bit is the next one read.)
                    let k = if word & bit != 0 {
                        if DENSE {
                            debug_assert!(mem[read].active);
                            read += 1;
                        } else {
                            debug_assert!(mem[p].active);
                        }
                        None
                    } else {
                        word |= bit;
                        ce::entry(r, &now, dt)
                    };
                    if DENSE {
                        next.push(now);
                    } else {
                        mem[p] = now;
                    }
                    k
                } else {
                    // Listed only because it was in contact: it has just left.
                    word &= !bit;
                    if DENSE {
                        read += 1;
                        ce::exit(r, &mem[read - 1], dt)
                    } else {
                        mem[p].active = false;
                        ce::exit(r, &mem[p], dt)
                    }
                };
                if let Some((jx, jy)) = kick {
                    pair_sum::<FIXED>(jxs, jys, i, j, jx, jy, &mut bad);
                    any = true;
                    kicked.extend([i as u32, j as u32]);
                }
            }
        }
        if wi != usize::MAX {
            active[wi] = word;
        }
        if DENSE {
            debug_assert_eq!(read, self.pair_mem.len(), "a dense memory per set bit");
            std::mem::swap(&mut self.pair_mem, &mut self.pair_mem_next);
        }
        self.impulses |= any;
        self.fixed_overflow |= bad;
    }

    fn base_forces(&mut self, drive: DriveState) {
        let wall = self.wall_law;
        let pair = self.pair_law;
        let prof = &self.profile;
        let s = &mut self.subs;
        let g = &self.grains;
        let mirror = self.model.wall_model == WallModel::Mirror;
        let contact_point = self.contact_point;
        // A mirror image touches when 2s < r_g; a virtual grain at the face when s < R.
        let (face_range, event_range) = if mirror { (0.5 * pair.range, pair.range) } else { (wall.range, wall.range) };
        let reach = prof.reach(face_range, pair.range);
        let h = prof.height;
        let track = self.track_contacts;
        let (ec, dt) = (self.ec, self.dt);
        let order_free = self.order_free;
        let mut bad = false;
        if track {
            self.touch.touching.clear();
            self.touch.touching.resize(bits::words(self.grains.len()), 0);
            self.touch.tips.clear();
        }
        let mut min_s = f64::INFINITY;
        let mut deepest = 0u32;
        // Gear's corrector moves the poses after this stage: grains this close to the depth
        // are checked again once it has (`apply_backstops`).
        let backstop = -self.model.wall_backstop + if self.gear.is_some() { 0.01 } else { 0.0 };
        self.backstop_hits.clear();
        let mut any_kick = false;
        // This step's contacts of the sub-grain at hand (then written into its slot).
        let mut cur = BaseSlot::default();
        for (q, &k) in self.near_base.iter().enumerate() {
            let k = k as usize;
            let yr = s.y[k] - drive.y;
            if yr >= reach {
                if ec && self.base_mem_n[q] > 0 {
                    if base_events(&self.base_mem[q], &BaseSlot::default(), k, s, event_range, pair.range, dt, order_free, &mut bad) {
                        any_kick = true;
                        self.kicked.push(k as u32);
                    }
                    self.base_mem[q].n = 0;
                    self.base_mem_n[q] = 0;
                }
                continue;
            }
            let x = s.x[k];
            let (vx, vy) = (s.vx[k], s.vy[k] - drive.v);
            let spin = if contact_point { g.pomega[s.grain[k] as usize] } else { 0.0 };
            let (mut fx, mut fy, mut tq) = (0.0, 0.0, 0.0);
            let mut touched = false;
            cur.n = 0;
            prof.for_each_contact(x, yr, face_range, |c| {
                let (tx, ty) = (-c.ny, c.nx);
                // Velocity of the sub-grain's surface at the contact point (the face) when the
                // shear acts there; of its centre otherwise.
                let (ux, uy) = if contact_point { (vx - c.s * spin * tx, vy - c.s * spin * ty) } else { (vx, vy) };
                let (ax, ay) = if mirror {
                    let fn_ = wall.km * (pair.range - 2.0 * c.s) - 2.0 * wall.gm * (ux * c.nx + uy * c.ny);
                    (fn_ * c.nx, fn_ * c.ny)
                } else {
                    wall.force_along(c.nx, c.ny, c.s, ux, uy)
                };
                fx += ax;
                fy += ay;
                if contact_point {
                    tq -= c.s * (ax * tx + ay * ty);
                }
                if c.s < min_s {
                    min_s = c.s;
                    deepest = k as u32;
                }
                touched = true;
                if c.s < backstop {
                    self.backstop_hits.push((k as u32, c.nx, c.ny, c.s));
                }
                if ec {
                    let vn = ux * c.nx + uy * c.ny;
                    let m = if mirror {
                        // The image's distance 2s and approach speed 2 v_n against the range r_g.
                        let el = wall.km * (pair.range - 2.0 * c.s);
                        Mem { active: true, d: 2.0 * c.s, vn: 2.0 * vn, damp: (ax - el * c.nx, ay - el * c.ny) }
                    } else {
                        let el = wall.km * (wall.range - c.s);
                        Mem { active: true, d: c.s, vn, damp: (ax - el * c.nx, ay - el * c.ny) }
                    };
                    cur.push(c.feature, m);
                }
                if track && let Some(tip) = c.tip {
                    self.touch.tips.push(TipContact {
                        grain: s.grain[k],
                        sub: k as u32,
                        tip,
                        speed: -(vx * c.nx + vy * c.ny),
                        torque: s.rx[k] * ay - s.ry[k] * ax,
                    });
                }
            });
            if prof.tip_grains && yr > h - pair.range {
                let ry = yr - h;
                prof.for_each_tip_near(x, pair.range, |tip, xt| {
                    let rx = x - xt;
                    let d2 = rx * rx + ry * ry;
                    if d2 < pair.range * pair.range {
                        let d = d2.sqrt();
                        let inv = 1.0 / d;
                        let (nx, ny) = (rx * inv, ry * inv);
                        let (tx, ty) = (-ny, nx);
                        // The tip grain does not spin; the contact point is the midpoint.
                        let (ux, uy) = if contact_point { (vx - 0.5 * d * spin * tx, vy - 0.5 * d * spin * ty) } else { (vx, vy) };
                        let (ax, ay) = pair.force_along(nx, ny, d, ux, uy);
                        fx += ax;
                        fy += ay;
                        if contact_point {
                            tq -= 0.5 * d * (ax * tx + ay * ty);
                        }
                        touched = true;
                        if ec {
                            let el = pair.km * (pair.range - d);
                            let m =
                                Mem { active: true, d, vn: ux * nx + uy * ny, damp: (ax - el * nx, ay - el * ny) };
                            cur.push(4 * tip + 3, m);
                        }
                        if track {
                            self.touch.tips.push(TipContact {
                                grain: s.grain[k],
                                sub: k as u32,
                                tip,
                                speed: -(vx * rx + vy * ry) / d,
                                torque: s.rx[k] * ay - s.ry[k] * ax,
                            });
                        }
                    }
                });
            }
            if order_free {
                bad |= !(fixed::in_range(fx) & fixed::in_range(fy));
                fixed::add(&mut s.fx[k], fixed::quantize(fx));
                fixed::add(&mut s.fy[k], fixed::quantize(fy));
            } else {
                s.fx[k] += fx;
                s.fy[k] += fy;
            }
            if contact_point {
                s.tq[k] += tq;
            }
            if ec && (cur.n > 0 || self.base_mem_n[q] > 0) {
                if base_events(&self.base_mem[q], &cur, k, s, event_range, pair.range, dt, order_free, &mut bad) {
                    any_kick = true;
                    self.kicked.push(k as u32);
                }
                // The slot from this step's contacts (only its first n count).
                let (slot, n) = (&mut self.base_mem[q], cur.n as usize);
                slot.n = cur.n;
                slot.keys[..n].copy_from_slice(&cur.keys[..n]);
                slot.mem[..n].copy_from_slice(&cur.mem[..n]);
                self.base_mem_n[q] = cur.n;
            }
            if track && touched {
                bits::set(&mut self.touch.touching, s.grain[k] as usize);
            }
        }
        self.impulses |= any_kick;
        self.fixed_overflow |= bad;
        self.min_base_distance = min_s;
        self.deepest_sub = deepest;
    }

    /// The hard backstop: a sub-grain centre deeper than `wall_backstop` inside the base is
    /// moved back to that depth with its grain (a translation along the normal), and the
    /// normal velocity of the sub-grain relative to the base, if inward, is removed by an
    /// impulse at the sub-grain (effective mass 1/(1/M + (r × n)²/I)).
    fn apply_backstops(&mut self, drive: DriveState) {
        let depth = self.model.wall_backstop;
        let hits = std::mem::take(&mut self.backstop_hits);
        for &(k, nx, ny, s) in &hits {
            if s < -depth {
                self.backstop_push(k as usize, nx, ny, s, depth, drive);
                self.backstops += 1;
            }
        }
        // A push moves the grain's other sub-grains too: one on the opposite face of a valley
        // (a dimer across it) can end deeper than the backstop, and Gear's corrector has
        // moved the poses since the forces saw them. Settle every pushed grain against the
        // true closest point of each of its sub-grains, placed from the pose (alternating
        // pushes off two faces of a valley converge geometrically; the stress matrix found
        // centres at −0.212 with none). Part of the same backstop event: not counted again.
        let mut grains: Vec<u32> = hits.iter().map(|h| self.subs.grain[h.0 as usize]).collect();
        grains.dedup();
        for _pass in 0..32 {
            let mut moved = false;
            for &gi in &grains {
                let gi = gi as usize;
                let (f, n) = (self.grains.first[gi] as usize, self.grains.n[gi] as usize);
                let (sn, cs) = super::trig::sin_cos(self.grains.theta[gi]);
                for q in f..f + n {
                    let a = if n > 1 { self.subs.arm[q] } else { 0.0 };
                    let (x, y) = (self.grains.x[gi] + a * cs, self.grains.y[gi] + a * sn);
                    let c = self.profile.signed_distance(x, y - drive.y);
                    // (Not for the rounding left by a push to the depth itself.)
                    if c.s < -depth - 1e-12 {
                        self.backstop_push(q, c.nx, c.ny, c.s, depth, drive);
                        moved = true;
                    }
                }
            }
            if !moved {
                break;
            }
        }
        self.backstop_hits = hits;
        self.backstop_hits.clear();
    }

    /// Move sub-grain k's grain along (nx, ny) so that k sits at the backstop depth, and
    /// remove k's inward normal velocity relative to the base by an impulse at k.
    fn backstop_push(&mut self, k: usize, nx: f64, ny: f64, s: f64, depth: f64, drive: DriveState) {
        let gi = self.subs.grain[k] as usize;
        let g = &mut self.grains;
        let push = -s - depth;
        g.x[gi] += push * nx;
        g.y[gi] += push * ny;
        let (rx, ry) = (self.subs.rx[k], self.subs.ry[k]);
        let vx = g.vx[gi] - g.omega[gi] * ry;
        let vy = g.vy[gi] + g.omega[gi] * rx - drive.v;
        let vn = vx * nx + vy * ny;
        if vn < 0.0 {
            let rxn = rx * ny - ry * nx;
            let w = g.inv_mass[gi] + rxn * rxn * g.inv_inertia[gi];
            let j = -vn / w;
            g.vx[gi] += j * nx * g.inv_mass[gi];
            g.vy[gi] += j * ny * g.inv_mass[gi];
            g.omega[gi] += rxn * j * g.inv_inertia[gi];
        }
        let f = g.first[gi] as usize;
        for q in f..f + g.n[gi] as usize {
            self.subs.x[q] += push * nx;
            self.subs.y[q] += push * ny;
        }
    }

    /// Reduce sub-grain forces onto the grains; add gravity and the wall drag.
    fn body_forces(&mut self, drive: DriveState) {
        debug_assert!(!self.mirrors_stale, "body_forces reads the grains' pvx, pvy");
        let b = self.body_terms(drive);
        let m = &self.model;
        let g = &mut self.grains;
        let s = &self.subs;
        let c_rot = if m.rotation_drag { b.c } else { 0.0 };
        let contact_point = self.contact_point;
        if !self.rotating {
            let n = g.len();
            let (sfx, sfy, mass, pvx, pvy) = (&s.fx[..n], &s.fy[..n], &g.mass[..n], &g.pvx[..n], &g.pvy[..n]);
            body_forces_monomers(&mut g.fx[..n], &mut g.fy[..n], sfx, sfy, mass, pvx, pvy, b);
            return;
        }
        if !contact_point && !self.poses.runs.is_empty() {
            body_runs(g, s, b, c_rot, &self.poses.runs);
            return;
        }
        for gi in 0..g.len() {
            let f = g.first[gi] as usize;
            let n = g.n[gi] as usize;
            let (mut fx, mut fy, mut tq) = (0.0, 0.0, 0.0);
            for k in f..f + n {
                fx += s.fx[k];
                fy += s.fy[k];
                tq += s.rx[k] * s.fy[k] - s.ry[k] * s.fx[k];
            }
            if contact_point {
                tq += s.tq[f..f + n].iter().sum::<f64>();
            }
            (g.fx[gi], g.fy[gi]) = b.force(fx, fy, g.mass[gi], g.pvx[gi], g.pvy[gi]);
            g.torque[gi] = tq - c_rot * g.point_inertia[gi] * g.pomega[gi];
        }
    }

    fn first_bad_grain(&self) -> usize {
        let g = &self.grains;
        (0..g.len())
            .find(|&k| {
                ![g.x[k], g.y[k], g.theta[k], g.vx[k], g.vy[k], g.omega[k]].iter().all(|v| v.is_finite())
            })
            .unwrap_or(0)
    }

    fn blow_up_non_finite(&self) -> Error {
        Error::BlowUp {
            step: self.step,
            time: self.time(),
            grain: self.first_bad_grain(),
            what: "non-finite position or velocity".into(),
        }
    }

    fn blow_up_fixed(&self) -> Error {
        Error::BlowUp {
            step: self.step,
            time: self.time(),
            grain: self.first_bad_grain(),
            what: format!(
                "a contact force or impulse outside ±{} (the range of the order-free sums of large scenes, sim::fixed)",
                fixed::LIMIT
            ),
        }
    }

    fn blow_up_leak(&self) -> Error {
        let k = self.deepest_sub as usize;
        Error::BlowUp {
            step: self.step,
            time: self.time(),
            grain: self.subs.grain[k] as usize,
            what: format!(
                "sub-grain {k} went {:.4} inside the base, deeper than {} (a leak)",
                -self.min_base_distance, self.leak_depth
            ),
        }
    }

    fn blow_up_spread(&self) -> Error {
        let g = &self.grains;
        let k = (0..g.len()).max_by(|&a, &b| g.y[a].abs().total_cmp(&g.y[b].abs())).unwrap_or(0);
        Error::BlowUp {
            step: self.step,
            time: self.time(),
            grain: k,
            what: format!("grain flew to y = {:.3e}, too far to bin", g.y[k]),
        }
    }

    /// Total kinetic energy (translation + rotation).
    pub fn kinetic_energy(&self) -> f64 {
        let g = &self.grains;
        (0..g.len())
            .map(|k| {
                let i = if g.inv_inertia[k] > 0.0 { 1.0 / g.inv_inertia[k] } else { 0.0 };
                0.5 * g.mass[k] * (g.vx[k].powi(2) + g.vy[k].powi(2)) + 0.5 * i * g.omega[k].powi(2)
            })
            .sum()
    }

    /// A 64-bit FNV-1a hash of the dynamical state (positions, angles, velocities,
    /// accelerations, images, step), for determinism checks.
    pub fn state_hash(&self) -> u64 {
        let g = &self.grains;
        let mut h = Fnv::new();
        h.u64(self.step);
        for v in [&g.x, &g.y, &g.theta, &g.vx, &g.vy, &g.omega, &g.ax, &g.ay, &g.alpha] {
            for &x in v.iter() {
                h.u64(x.to_bits());
            }
        }
        for &i in &g.image {
            h.u64(i as u64);
        }
        h.finish()
    }
}

/// The body stage of `World::body_forces` (shear at the centres) for the grains g0..g1, of
/// N sub-grains each, laid out from first[g0] (a run of `Poses::runs`): the same sums in the
/// same order as the loop over any grains, with a loop of fixed length.
#[inline(always)]
fn body_rows<const N: usize>(g: &mut Grains, s: &Subs, b: integrate::BodyTerms, c_rot: f64, g0: usize, g1: usize) {
    let s0 = g.first[g0] as usize;
    let ns = (g1 - g0) * N;
    let (sfx, sfy, srx, sry) = (&s.fx[s0..s0 + ns], &s.fy[s0..s0 + ns], &s.rx[s0..s0 + ns], &s.ry[s0..s0 + ns]);
    let (mass, pvx, pvy, pw, inertia) = (&g.mass[g0..g1], &g.pvx[g0..g1], &g.pvy[g0..g1], &g.pomega[g0..g1], &g.point_inertia[g0..g1]);
    let (gfx, gfy, gtq) = (&mut g.fx[g0..g1], &mut g.fy[g0..g1], &mut g.torque[g0..g1]);
    let subs = sfx.chunks_exact(N).zip(sfy.chunks_exact(N)).zip(srx.chunks_exact(N).zip(sry.chunks_exact(N)));
    for (i, ((cfx, cfy), (crx, cry))) in subs.enumerate() {
        let (mut fx, mut fy, mut tq) = (0.0, 0.0, 0.0);
        for q in 0..N {
            fx += cfx[q];
            fy += cfy[q];
            tq += crx[q] * cfy[q] - cry[q] * cfx[q];
        }
        (gfx[i], gfy[i]) = b.force(fx, fy, mass[i], pvx[i], pvy[i]);
        gtq[i] = tq - c_rot * inertia[i] * pw[i];
    }
}

/// The sub-grains of the grains g0..g1, of N > 1 sub-grains each, laid out from first[g0] (a
/// run of `Poses::runs`): positions, arms and velocities from the poses with the same
/// operations as the pass over any sub-grains in `World::update_subgrains`, grain by grain
/// (the grain's values read once, no look-up per sub-grain).
#[inline(always)]
fn place_rows<const N: usize>(g: &Grains, s: &mut Subs, sn: &[f64], cs: &[f64], g0: usize, g1: usize) {
    let s0 = g.first[g0] as usize;
    let ns = (g1 - g0) * N;
    let (gx, gy, pvx, pvy, w) = (&g.x[g0..g1], &g.y[g0..g1], &g.pvx[g0..g1], &g.pvy[g0..g1], &g.pomega[g0..g1]);
    let (sn, cs) = (&sn[g0..g1], &cs[g0..g1]);
    let (arm, sx, sy) = (&s.arm[s0..s0 + ns], &mut s.x[s0..s0 + ns], &mut s.y[s0..s0 + ns]);
    let (srx, sry, svx, svy) = (&mut s.rx[s0..s0 + ns], &mut s.ry[s0..s0 + ns], &mut s.vx[s0..s0 + ns], &mut s.vy[s0..s0 + ns]);
    let pos = arm.chunks_exact(N).zip(sx.chunks_exact_mut(N).zip(sy.chunks_exact_mut(N)));
    let rest = srx.chunks_exact_mut(N).zip(sry.chunks_exact_mut(N)).zip(svx.chunks_exact_mut(N).zip(svy.chunks_exact_mut(N)));
    for (i, ((ca, (cx, cy)), ((crx, cry), (cvx, cvy)))) in pos.zip(rest).enumerate() {
        let (c, sv, x, y, vx, vy, om) = (cs[i], sn[i], gx[i], gy[i], pvx[i], pvy[i], w[i]);
        for q in 0..N {
            let a = ca[q];
            let (rx, ry) = (a * c, a * sv);
            crx[q] = rx;
            cry[q] = ry;
            cx[q] = x + rx;
            cy[q] = y + ry;
            cvx[q] = vx - om * ry;
            cvy[q] = vy + om * rx;
        }
    }
}

/// The sub-grains of the monomers g0..g1, laid out from first[g0]: each its grain's centre
/// and velocity, copied, with zero arm (as in `World::update_subgrains`).
#[inline(always)]
fn place_lone(g: &Grains, s: &mut Subs, g0: usize, g1: usize) {
    let s0 = g.first[g0] as usize;
    let s1 = s0 + (g1 - g0);
    s.x[s0..s1].copy_from_slice(&g.x[g0..g1]);
    s.y[s0..s1].copy_from_slice(&g.y[g0..g1]);
    s.rx[s0..s1].fill(0.0);
    s.ry[s0..s1].fill(0.0);
    s.vx[s0..s1].copy_from_slice(&g.pvx[g0..g1]);
    s.vy[s0..s1].copy_from_slice(&g.pvy[g0..g1]);
}

/// [`place_rows`] with AVX2 (and its SSE3 loads): sub-grains two to a 128-bit vector, each
/// half of it filled with its own grain's values as they are loaded (no shuffles). Dimers:
/// one grain per vector, its values broadcast. Trimers: two grains (six sub-grains) per three
/// vectors, the middle one holding the first grain's last sub-grain and the second grain's
/// first, so that its values are the two grains' side by side, loaded as they lie. The
/// compiler's own vectorisation of `place_rows` runs across four grains and spends most of
/// its instructions interleaving their values into sub-grain order. The same operations per
/// sub-grain (a product, then a sum or difference, no FMA), so the same bits.
///
/// # Safety
/// The processor must have AVX2 (`sim::simd::avx2`).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn place_rows_dup<const N: usize>(g: &Grains, s: &mut Subs, sn_all: &[f64], cs_all: &[f64], g0: usize, g1: usize) {
    use std::arch::x86_64::*;
    const { assert!(N == 2 || N == 3) };
    let s0 = g.first[g0] as usize;
    let ng = g1 - g0;
    let ns = ng * N;
    let (gx, gy, pvx, pvy, w) = (&g.x[g0..g1], &g.y[g0..g1], &g.pvx[g0..g1], &g.pvy[g0..g1], &g.pomega[g0..g1]);
    let (sn, cs) = (&sn_all[g0..g1], &cs_all[g0..g1]);
    let (arm, sx, sy) = (&s.arm[s0..s0 + ns], &mut s.x[s0..s0 + ns], &mut s.y[s0..s0 + ns]);
    let (srx, sry, svx, svy) = (&mut s.rx[s0..s0 + ns], &mut s.ry[s0..s0 + ns], &mut s.vx[s0..s0 + ns], &mut s.vy[s0..s0 + ns]);
    // Two sub-grains from sub-grain k on, their grains' values loaded by `$ld` (broadcast
    // or two side by side) from grain i, and stored.
    // SAFETY (of each use): i and what `$ld` reads from it lie within the grain slices, k + 1
    // within the sub-grain slices.
    macro_rules! pair {
        ($k:expr, $i:expr, $ld:ident) => {{
            let (k, i) = ($k, $i);
            unsafe {
                let (c, sv) = ($ld(cs.as_ptr().add(i)), $ld(sn.as_ptr().add(i)));
                let (x, y) = ($ld(gx.as_ptr().add(i)), $ld(gy.as_ptr().add(i)));
                let (vx, vy, om) = ($ld(pvx.as_ptr().add(i)), $ld(pvy.as_ptr().add(i)), $ld(w.as_ptr().add(i)));
                let a = _mm_loadu_pd(arm.as_ptr().add(k));
                let (rx, ry) = (_mm_mul_pd(a, c), _mm_mul_pd(a, sv));
                _mm_storeu_pd(srx.as_mut_ptr().add(k), rx);
                _mm_storeu_pd(sry.as_mut_ptr().add(k), ry);
                _mm_storeu_pd(sx.as_mut_ptr().add(k), _mm_add_pd(x, rx));
                _mm_storeu_pd(sy.as_mut_ptr().add(k), _mm_add_pd(y, ry));
                _mm_storeu_pd(svx.as_mut_ptr().add(k), _mm_sub_pd(vx, _mm_mul_pd(om, ry)));
                _mm_storeu_pd(svy.as_mut_ptr().add(k), _mm_add_pd(vy, _mm_mul_pd(om, rx)));
            }
        }};
    }
    if N == 2 {
        for i in 0..ng {
            pair!(2 * i, i, _mm_loaddup_pd);
        }
        return;
    }
    let mut i = 0;
    while i + 1 < ng {
        // Grains i and i + 1: sub-grains 3i .. 3i + 6.
        let k = 3 * i;
        pair!(k, i, _mm_loaddup_pd);
        pair!(k + 2, i, _mm_loadu_pd);
        pair!(k + 4, i + 1, _mm_loaddup_pd);
        i += 2;
    }
    if i < ng {
        // A last grain on its own, by the loop this one stands in for.
        place_rows::<N>(g, s, sn_all, cs_all, g0 + i, g1);
    }
}

dispatch! {
/// The sub-grains of every species run (`Poses::runs`) from the poses (compiled for AVX2 too,
/// `sim::simd`: the same operations, more of them per instruction where the compiler finds
/// them; the dimer and trimer rows then by [`place_rows_dup`]).
fn place_runs(g: &Grains, s: &mut Subs, sn: &[f64], cs: &[f64], runs: &[(usize, usize, usize)]) {
    for &(g0, g1, n) in runs {
        #[cfg(target_arch = "x86_64")]
        if n > 1 && super::simd::avx2() {
            // SAFETY: avx2() says the processor has AVX2.
            unsafe {
                if n == 2 {
                    place_rows_dup::<2>(g, s, sn, cs, g0, g1);
                } else {
                    place_rows_dup::<3>(g, s, sn, cs, g0, g1);
                }
            }
            continue;
        }
        match n {
            1 => place_lone(g, s, g0, g1),
            2 => place_rows::<2>(g, s, sn, cs, g0, g1),
            _ => place_rows::<3>(g, s, sn, cs, g0, g1),
        }
    }
}
}

dispatch! {
/// The body stage of every species run (`Poses::runs`; compiled for AVX2 too, as
/// [`place_runs`]).
fn body_runs(g: &mut Grains, s: &Subs, b: integrate::BodyTerms, c_rot: f64, runs: &[(usize, usize, usize)]) {
    for &(g0, g1, n) in runs {
        match n {
            1 => body_rows::<1>(g, s, b, c_rot, g0, g1),
            2 => body_rows::<2>(g, s, b, c_rot, g0, g1),
            _ => body_rows::<3>(g, s, b, c_rot, g0, g1),
        }
    }
}
}

dispatch! {
/// Gravity and drag on monomers (sub-grain k is grain k): grain force from the sub-grain's.
#[allow(clippy::too_many_arguments)]
fn body_forces_monomers(
    fx: &mut [f64],
    fy: &mut [f64],
    sfx: &[f64],
    sfy: &[f64],
    mass: &[f64],
    pvx: &[f64],
    pvy: &[f64],
    b: integrate::BodyTerms,
) {
    let n = fx.len();
    let (fy, sfx, sfy, mass, pvx, pvy) = (&mut fy[..n], &sfx[..n], &sfy[..n], &mass[..n], &pvx[..n], &pvy[..n]);
    for k in 0..n {
        (fx[k], fy[k]) = b.force(sfx[k], sfy[k], mass[k], pvx[k], pvy[k]);
    }
}
}

/// Event-correction impulses on sub-grain k from the base contacts that began (in `cur`,
/// not in `prev`) or ended (in `prev`, not in `cur`) within the step. Returns true if any.
/// With `fixed`, the impulses are summed in fixed point (`sim::fixed`; `bad` set for one
/// outside its range).
#[allow(clippy::too_many_arguments)]
fn base_events(
    prev: &BaseSlot,
    cur: &BaseSlot,
    k: usize,
    s: &mut Subs,
    wall_range: f64,
    tip_range: f64,
    dt: f64,
    fixed: bool,
    bad: &mut bool,
) -> bool {
    let range = |key: i64| if key.rem_euclid(4) == 3 { tip_range } else { wall_range };
    let mut any = false;
    let mut kick = |s: &mut Subs, jx: f64, jy: f64| {
        if fixed {
            *bad |= !(fixed::in_range(jx) & fixed::in_range(jy));
            fixed::add(&mut s.jx[k], fixed::quantize(jx));
            fixed::add(&mut s.jy[k], fixed::quantize(jy));
        } else {
            s.jx[k] += jx;
            s.jy[k] += jy;
        }
    };
    for i in 0..cur.n as usize {
        if prev.find(cur.keys[i]).is_none()
            && let Some((jx, jy)) = ce::entry(range(cur.keys[i]), &cur.mem[i], dt)
        {
            kick(s, jx, jy);
            any = true;
        }
    }
    for i in 0..prev.n as usize {
        if cur.find(prev.keys[i]).is_none()
            && let Some((jx, jy)) = ce::exit(range(prev.keys[i]), &prev.mem[i], dt)
        {
            kick(s, jx, jy);
            any = true;
        }
    }
    any
}

/// The pair term (`fx`, `fy`) added to sub-grain i's sums and taken from j's: with `FIXED`,
/// in fixed point (`sim::fixed`; the two integers are exact negatives, and `bad` is set for a
/// term outside its range), in floating point otherwise.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn pair_sum<const FIXED: bool>(xs: &mut [f64], ys: &mut [f64], i: usize, j: usize, fx: f64, fy: f64, bad: &mut bool) {
    if FIXED {
        *bad |= !(fixed::in_range(fx) & fixed::in_range(fy));
        pair_sum_quantized(xs, ys, i, j, fixed::quantize(fx), fixed::quantize(fy));
    } else {
        xs[i] += fx;
        ys[i] += fy;
        xs[j] -= fx;
        ys[j] -= fy;
    }
}

/// [`pair_sum`]'s order-free sums of a term already quantised (`fixed::quantize`) and
/// checked in range (`pair_kernel::quantize_forces`).
#[inline(always)]
fn pair_sum_quantized(xs: &mut [f64], ys: &mut [f64], i: usize, j: usize, qx: i64, qy: i64) {
    fixed::add(&mut xs[i], qx);
    fixed::add(&mut ys[i], qy);
    fixed::add(&mut xs[j], -qx);
    fixed::add(&mut ys[j], -qy);
}

/// `x` wrapped into [0, `width`) and the periods it was moved by (x − im Λ is the new x),
/// or None if it lies inside. x − ⌊x/Λ⌋ Λ rounds, and can round up to Λ itself (x a hair below
/// 0): then one period more, counted in the image too.
#[inline(always)]
pub(crate) fn wrap_into(x: f64, width: f64) -> Option<(f64, i64)> {
    if (0.0..width).contains(&x) {
        return None;
    }
    let im = (x / width).floor();
    let w = x - im * width;
    Some(if w >= width { (w - width, im as i64 + 1) } else { (w, im as i64) })
}

/// The impulse (`jx`, `jy`) on sub-grain k applied to its grain's velocities: the impulse
/// stage's arithmetic, which `integrate::verlet_body_correct_monomers_lean` repeats in its
/// pass for a time-skewed block.
#[inline(always)]
fn kick_grain(g: &mut Grains, s: &Subs, k: usize, jx: f64, jy: f64) {
    let gi = s.grain[k] as usize;
    g.vx[gi] += jx * g.inv_mass[gi];
    g.vy[gi] += jy * g.inv_mass[gi];
    g.omega[gi] += (s.rx[k] * jy - s.ry[k] * jx) * g.inv_inertia[gi];
}

/// [`kick_grain`] for a lean world's monomer k (grain k, of inverse mass `inv`): the same
/// velocities to the bit. Its ω is left as it is, where `kick_grain` adds (r × j)·(1/I) =
/// ±0 to it, which changes no ω but −0 (to +0); no monomer's ω is −0 unless set so by hand.
/// It reads two arrays instead of eight: in a time-skewed window, whose kernels read none of
/// the other six, this was a fifth of the corrector's time at 10⁵ sub-grains.
#[inline(always)]
fn kick_monomer(g: &mut Grains, k: usize, jx: f64, jy: f64, inv: f64) {
    g.vx[k] += jx * inv;
    g.vy[k] += jy * inv;
}

/// FNV-1a, 64 bit.
pub struct Fnv(u64);
impl Fnv {
    pub fn new() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
    pub fn u64(&mut self, v: u64) {
        for b in v.to_le_bytes() {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01B3);
        }
    }
    pub fn finish(&self) -> u64 {
        self.0
    }
}
impl Default for Fnv {
    fn default() -> Self {
        Self::new()
    }
}

/// Lap timer for the stages; free when off.
struct Clock {
    last: Option<Instant>,
}
impl Clock {
    fn new(on: bool) -> Self {
        Clock { last: on.then(Instant::now) }
    }
    #[inline]
    fn lap(&mut self, into: &mut u64) {
        if let Some(last) = self.last {
            let now = Instant::now();
            *into += (now - last).as_nanos() as u64;
            self.last = Some(now);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The impulse stage visits only the sub-grains the force stages listed as kicked, so a
    /// site that adds an impulse without listing it would leave it standing (and apply it
    /// again at every later step): after every step all impulses must be zero.
    #[test]
    fn every_impulse_is_listed_and_cleared_within_its_step() {
        for name in ["table1-5-mono-di", "table1-3-trimers", "single-dimer"] {
            let mut w = World::new(&Scene::load(name).unwrap()).unwrap();
            for _ in 0..4000 {
                w.step().unwrap();
                assert!(w.kicked.is_empty() && !w.impulses, "{name}: impulses left after step {}", w.step);
                let left = (0..w.subs.len()).find(|&k| w.subs.jx[k] != 0.0 || w.subs.jy[k] != 0.0);
                assert_eq!(left, None, "{name}: impulse left on a sub-grain after step {}", w.step);
            }
            assert!(w.impulse_steps >= 5, "{name}: only {} steps with impulses", w.impulse_steps);
        }
    }

    /// The lean monomer step (the grains' pvx, pvy, fx, fy not stored, the rebuild test's pass
    /// made in the prediction's, one mass for all) against the plain one: the same state to
    /// the bit, with what `grain_mirrors` gives equal to what the plain step stores, at every
    /// 50th step of a run with rebuilds; and after a checkpoint round trip in mid-run.
    #[test]
    fn the_lean_monomer_step_is_the_plain_one() {
        for scene in [Scene::load("table1-1-monomers").unwrap(), crate::perf::wide_scene(5000).unwrap()] {
            let name = scene.name.clone();
            let mut lean = World::new(&scene).unwrap();
            let mut plain = World::new(&scene).unwrap();
            assert!(lean.lean.is_some(), "{name}: not lean");
            plain.plain_monomer_step = true;
            for k in 1..=1500u64 {
                lean.step().unwrap();
                plain.step().unwrap();
                if k % 50 == 0 {
                    assert!(lean.mirrors_stale && !plain.mirrors_stale, "{name}: step {k}");
                    assert_eq!(lean.part_hashes(), plain.part_hashes(), "{name}: step {k}");
                    let p = &plain.grains;
                    let want = [&p.pvx, &p.pvy, &p.fx, &p.fy];
                    for (c, (got, want)) in lean.grain_mirrors().iter().zip(want).enumerate() {
                        let same = got.iter().zip(want.iter()).all(|(a, b)| a.to_bits() == b.to_bits());
                        assert!(same && got.len() == want.len(), "{name}: mirror {c} at step {k}");
                    }
                }
            }
            assert!(lean.neighbors.builds >= 10, "{name}: {} builds", lean.neighbors.builds);
            assert_eq!(lean.neighbors.builds, plain.neighbors.builds, "{name}");
            let mut e = crate::persist::Enc::new();
            lean.save_state(&mut e);
            let mut again = World::load_state(&scene, &mut crate::persist::Dec::new(&e.buf)).unwrap();
            for _ in 0..300 {
                again.step().unwrap();
                plain.step().unwrap();
            }
            assert_eq!(again.part_hashes(), plain.part_hashes(), "{name}: after the round trip");
        }
    }

    /// Every pair in `contacts` (i < j: the pairs in contact now, found independently of the
    /// world's list) is on the world's pair list, and every sub-grain within `reach` of the
    /// base is on its near-base list.
    fn assert_no_contact_missed(w: &World, contacts: &[(u32, u32)], reach: f64, name: &str) {
        let nl = &w.neighbors;
        let listed: std::collections::HashSet<(u32, u32)> = nl.i.iter().copied().zip(nl.j.iter().copied()).collect();
        for &(a, b) in contacts {
            assert!(listed.contains(&(a, b)), "{name}: pair {a}, {b} in contact but not listed at step {}", w.step);
        }
        let base_y = w.drive_now().y;
        let near: std::collections::HashSet<u32> = w.near_base.iter().copied().collect();
        for (k, &y) in w.subs.y.iter().enumerate() {
            if y - base_y < reach {
                assert!(near.contains(&(k as u32)), "{name}: sub-grain {k} within the base's reach but not listed at step {}", w.step);
            }
        }
    }

    /// The local rebuild test of large monomer scenes (`NeighborList::needs_rebuild_blocks`)
    /// keeps lists past tests (1) and (2), and they still miss no contact: at every step of
    /// a wide box's drop and first bounces, every pair of sub-grains closer than r_g (found by
    /// a fresh cell list without skin) is listed, and every sub-grain within the base's reach
    /// is on the near-base list; also after a checkpoint round trip (its blocks remade).
    #[test]
    fn the_local_rebuild_test_misses_no_contact() {
        let scene = crate::perf::wide_scene(6000).unwrap();
        let mut w = World::new(&scene).unwrap();
        assert!(w.neighbors.local, "no local test");
        let (r, width) = (w.pair_law.range, w.width());
        let reach = w.profile.reach(w.model.wall_range, w.model.r_g);
        let mut fresh = NeighborList::new(r, 0.0);
        fresh.by_column = true;
        let (mut kept, builds0) = (0u64, w.neighbors.builds);
        for k in 0..4000 {
            if k == 2500 {
                let mut e = crate::persist::Enc::new();
                w.save_state(&mut e);
                w = World::load_state(&scene, &mut crate::persist::Dec::new(&e.buf)).unwrap();
                assert!(w.neighbors.local, "no local test after the round trip");
            }
            let before = w.neighbors.builds;
            w.step().unwrap();
            let (s, nl) = (&w.subs, &w.neighbors);
            let frame = w.drive_now().y;
            if nl.builds == before {
                let m = super::super::neighbors::motion(&s.x, &s.y, &nl.x_ref, &nl.y_ref, &nl.floor, nl.motion_limit());
                kept += nl.needs_rebuild_after(m, frame) as u64;
            }
            assert!(fresh.build(&s.x, &s.y, &s.grain, width));
            let contacts: Vec<(u32, u32)> = (0..fresh.len())
                .filter_map(|p| {
                    let (a, b) = fresh.pair(p);
                    let (dx, dy) = (s.x[a] - s.x[b] + fresh.shift[p], s.y[a] - s.y[b]);
                    (dx * dx + dy * dy < r * r).then_some((a.min(b) as u32, a.max(b) as u32))
                })
                .collect();
            assert_no_contact_missed(&w, &contacts, reach, "wide-6000");
        }
        eprintln!("{} builds, {kept} steps on a list kept by the local test alone", w.neighbors.builds - builds0);
        assert!(kept > 20, "the local test kept a list on {kept} steps only");
    }

    /// The rebuild test lets the lists age while the whole pile moves (see
    /// `NeighborList::needs_rebuild`): at every step, every pair of sub-grains of different
    /// grains closer than r_g must be listed, and every sub-grain within the base's reach
    /// must be on the near-base list.
    #[test]
    fn the_lists_never_miss_a_contact() {
        let flat = format!("{}/benches/lammps/flat-200-monomers.toml", env!("CARGO_MANIFEST_DIR"));
        for name in ["table1-1-monomers", "table1-5-mono-di", "table1-3-trimers", flat.as_str()] {
            let mut w = World::new(&Scene::load(name).unwrap()).unwrap();
            let builds0 = w.neighbors.builds;
            let (r, width) = (w.pair_law.range, w.width());
            let reach = w.profile.reach(w.model.wall_range, w.model.r_g);
            let mut aged = 0u64;
            for _ in 0..6000 {
                let before = w.neighbors.builds;
                w.step().unwrap();
                let s = &w.subs;
                // Whether this step's list was kept although the classic test failed.
                let nl = &w.neighbors;
                let half = 0.5 * nl.skin;
                aged += (nl.builds == before
                    && (0..s.len()).any(|k| (s.x[k] - nl.x_ref[k]).hypot(s.y[k] - nl.y_ref[k]) > half))
                    as u64;
                // Every pair of other grains closer than r_g, by direct enumeration.
                let (mut ci, mut cj, mut cs) = (Vec::new(), Vec::new(), Vec::new());
                crate::sim::neighbors::brute_force_into(&s.x, &s.y, &s.grain, width, r, &mut ci, &mut cj, &mut cs);
                let contacts: Vec<(u32, u32)> = ci.into_iter().zip(cj).collect();
                assert_no_contact_missed(&w, &contacts, reach, name);
            }
            eprintln!("{name}: {} builds, {aged} steps on a list kept past the classic test", w.neighbors.builds - builds0);
            assert!(aged > 0, "{name}: the relaxed test never applied");
        }
    }

    /// The byte mirrors of the base slots' counts agree with the slots.
    fn base_counts_in_sync(w: &World) -> bool {
        let n = w.near_base.len();
        [w.base_mem.len(), w.base_next.len(), w.base_mem_n.len(), w.base_next_n.len()] == [n; 4]
            && (0..n).all(|q| w.base_mem_n[q] == w.base_mem[q].n && w.base_next_n[q] == w.base_next[q].n)
    }

    /// A large monomer scene sums its contact forces and impulses in fixed point, so its
    /// trajectory does not depend on the order of the pair list: listed by rows instead of
    /// by column (the same pairs in another order), it stays the same to the bit; with the
    /// sums in floating point (the control) the two orders part.
    #[test]
    fn order_free_sums_do_not_depend_on_the_list_order() {
        use crate::sim::neighbors::BY_COLUMN_FROM;
        let scene = crate::perf::wide_scene(BY_COLUMN_FROM + 1000).unwrap();
        let col = World::new(&scene).unwrap();
        assert!(col.order_free && col.ec, "the wide scene is not order-free under verlet_ec");
        let (mut col_fp, mut row_fp) = (col.clone(), col.clone());
        let mut row = col.clone();
        for w in [&mut row, &mut row_fp] {
            w.neighbors.by_column = false;
        }
        for w in [&mut col_fp, &mut row_fp] {
            w.order_free = false;
        }
        let mut worlds = [col, row, col_fp, row_fp];
        for w in &mut worlds {
            w.refresh().unwrap();
        }
        assert_ne!(worlds[0].neighbors.i, worlds[1].neighbors.i, "the same order both ways");
        for step in 1..=1500 {
            for w in &mut worlds {
                w.step().unwrap();
            }
            if step % 250 == 0 {
                assert_eq!(worlds[0].state_hash(), worlds[1].state_hash(), "order-free sums apart at step {step}");
            }
        }
        assert!(worlds[0].impulse_steps > 100, "too few steps with impulses: {}", worlds[0].impulse_steps);
        assert!(worlds[0].neighbors.builds > 20);
        assert_ne!(worlds[2].state_hash(), worlds[3].state_hash(), "floating-point sums in two orders gave the same bits");
    }

    /// An order-free world (fixed-point sums, wraps at fixed steps) takes the same steps to the
    /// bit whether its lists are rebuilt by the rebuild test or at every step; with
    /// floating-point sums and a wrap at every rebuild (the control) the two part.
    #[test]
    fn order_free_trajectory_does_not_depend_on_the_rebuild_schedule() {
        use crate::sim::neighbors::BY_COLUMN_FROM;
        let scene = crate::perf::wide_scene(BY_COLUMN_FROM + 1000).unwrap();
        let mut by_test = World::new(&scene).unwrap();
        assert!(by_test.order_free);
        // The grains nearest the boundary (numbered in x order) thrown across it.
        let n = by_test.grains.len();
        for g in (0..50).chain(n - 50..n) {
            by_test.set_velocity(g, if g < 50 { -0.5 } else { 0.5 }, 0.0, 0.0);
        }
        let mut every = by_test.clone();
        every.rebuild_every_step = true;
        let (mut fp, mut fp_every) = (by_test.clone(), every.clone());
        for w in [&mut fp, &mut fp_every] {
            w.order_free = false;
        }
        let mut worlds = [by_test, every, fp, fp_every];
        let width = worlds[0].width();
        let mut strayed = false;
        for step in 1..=1500 {
            for w in &mut worlds {
                w.step().unwrap();
            }
            strayed |= worlds[0].grains.x.iter().any(|x| !(0.0..width).contains(x));
            if step % 250 == 0 {
                assert_eq!(worlds[0].state_hash(), worlds[1].state_hash(), "rebuild schedules apart at step {step}");
            }
        }
        let (a, b) = (worlds[0].neighbors.builds, worlds[1].neighbors.builds);
        assert!(b >= 1500 && a * 5 < b, "builds: {a} by the test, {b} every step");
        // Grains crossed the boundary between wraps, and the wraps moved some (so both count).
        assert!(strayed && worlds[0].grains.image.iter().any(|&i| i != 0));
        assert_ne!(worlds[2].state_hash(), worlds[3].state_hash(), "the control's schedules gave the same bits");
    }

    /// The species runs (`Poses::runs`: sines and cosines in place, sub-grains placed and
    /// body forces summed grain by grain) give the bits of the pass over any grains, for one
    /// species and for mixtures numbered by species at the drop.
    #[test]
    fn species_runs_give_the_bits_of_the_general_pass() {
        let scenes = [("table1-2-dimers", 1), ("table1-3-trimers", 1), ("table1-5-mono-di", 2), ("table1-6-mono-tri", 2), ("table1-7-di-tri", 2)];
        for (name, want) in scenes {
            let mut runs = World::new(&Scene::load(name).unwrap()).unwrap();
            let species = runs.grains.species.clone();
            assert!(species.windows(2).all(|w| w[0] <= w[1]), "{name}: not numbered by species");
            assert_eq!(runs.poses.runs.len(), want, "{name}");
            let mut general = runs.clone();
            general.poses.runs.clear();
            for step in 0..3000 {
                runs.step().unwrap();
                general.step().unwrap();
                if step % 500 == 0 {
                    assert_eq!(runs.state_hash(), general.state_hash(), "{name}: apart at step {step}");
                }
            }
            assert_eq!(runs.state_hash(), general.state_hash(), "{name}");
            assert_eq!(runs.subs.x, general.subs.x, "{name}");
        }
    }

    /// Numbering a mixture's grains by species changes only the order of the sums: the same
    /// drop numbered in x order (species interleaved, no runs: the general pass) moves the
    /// same way, grain for grain, to rounding.
    #[test]
    fn numbering_a_mixture_by_species_moves_it_as_another_numbering() {
        for name in ["table1-5-mono-di", "table1-7-di-tri"] {
            let scene = Scene::load(name).unwrap();
            let placed = init::place(&scene);
            let mut perm: Vec<usize> = (0..placed.len()).collect();
            perm.sort_by(|&a, &b| placed[a].x.total_cmp(&placed[b].x));
            let shuffled: Vec<init::Placed> = perm.iter().map(|&k| placed[k]).collect();
            let mut by_species = World::with_placement(&scene, &placed).unwrap();
            let mut by_x = World::with_placement(&scene, &shuffled).unwrap();
            assert!(!by_species.poses.runs.is_empty() && by_x.poses.runs.is_empty(), "{name}");
            let mut worst = 0.0f64;
            for _ in 0..6000 {
                by_species.step().unwrap();
                by_x.step().unwrap();
                for (j, &k) in perm.iter().enumerate() {
                    let (a, b) = (&by_species.grains, &by_x.grains);
                    worst = worst.max((a.x[k] - b.x[j]).abs()).max((a.y[k] - b.y[j]).abs()).max((a.theta[k] - b.theta[j]).abs());
                }
            }
            eprintln!("{name}: largest difference by species against by x over 6000 steps: {worst:e}");
            assert!(worst > 0.0, "{name}: the same bits (the sums' order did not change?)");
            assert!(worst < 1e-9, "{name}: the numberings apart by {worst}");
        }
    }

    /// A scene from `BY_COLUMN_FROM` sub-grains on is numbered in x order and listed by
    /// column: the same pairs as by rows, and a trajectory that differs from the row-ordered
    /// one only by the rounding of the force sums in their other order.
    #[test]
    fn a_large_scene_is_listed_by_column_and_moves_as_by_rows() {
        use crate::sim::neighbors::BY_COLUMN_FROM;
        let small = World::new(&Scene::load("table1-1-monomers").unwrap()).unwrap();
        assert!(!small.neighbors.by_column);
        assert!(!small.grains.x.windows(2).all(|w| w[0] <= w[1]), "a preset renumbered");
        // Monomers, and dimers (sub-grains outside [0, Λ), rotation) in a box 26 times
        // Table I's.
        let mut dimers = Scene::load("table1-2-dimers").unwrap();
        dimers.species[0].count *= 26;
        dimers.container.width *= 26.0;
        dimers.base.teeth *= 26;
        for scene in [crate::perf::wide_scene(BY_COLUMN_FROM + 1000).unwrap(), dimers] {
            let name = scene.name.clone();
            assert!(scene.sub_grains() >= BY_COLUMN_FROM);
            let mut col = World::new(&scene).unwrap();
            assert!(col.neighbors.by_column);
            assert!(col.grains.x.windows(2).all(|w| w[0] <= w[1]), "{name}: grains not numbered in x order");
            let mut row = col.clone();
            row.neighbors.by_column = false;
            row.refresh().unwrap();
            col.refresh().unwrap();
            let pairs = |w: &World| {
                let mut v: Vec<(u32, u32)> = w.neighbors.i.iter().copied().zip(w.neighbors.j.iter().copied()).collect();
                v.sort_unstable();
                v
            };
            assert_eq!(pairs(&col), pairs(&row), "{name}");
            assert_ne!(col.neighbors.i, row.neighbors.i, "{name}: the same order both ways");
            let mut worst = 0.0f64;
            for step in 0..3000 {
                col.step().unwrap();
                row.step().unwrap();
                if step % 250 == 0 {
                    assert!(base_counts_in_sync(&col) && base_counts_in_sync(&row), "{name}: base slot counts out of sync at step {step}");
                    assert!(col.pair_active_in_sync() && row.pair_active_in_sync(), "{name}");
                }
                for k in 0..col.grains.len() {
                    worst = worst.max((col.grains.x[k] - row.grains.x[k]).abs()).max((col.grains.y[k] - row.grains.y[k]).abs());
                }
            }
            eprintln!("{name}: largest position difference by column against by rows over 3000 steps: {worst:e}");
            assert!(worst < 1e-9, "{name}: by column and by rows apart by {worst}");
            assert!(col.neighbors.builds > 20 && col.near_base_count() > 0, "{name}");
        }
    }
}
