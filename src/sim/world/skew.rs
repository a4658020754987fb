//! Time-skewed steps for large order-free monomer scenes (docs/PERFORMANCE.md, issue 6 item 3):
//! the same bits as the plain step, and faster where the plain step's state no longer fits in
//! the L2 cache, so on by default from `SKEW_FROM` sub-grains (`World::skew_allowed`;
//! `cargo run --release --example skew_run` times both).
//!
//! A wide box's step streams every array from beyond the L2 cache in each of its stages, so
//! its cost per sub-grain grows with N. Here the sub-grains are cut into blocks of
//! `SKEW_BLOCK` consecutive indices (narrow strips: large scenes are numbered in x order),
//! and up to `SKEW_K` steps are taken by a wavefront over the blocks while they stay in
//! cache: task (b, k) predicts block b to step k, runs the pairs whose higher sub-grain is in
//! it, and corrects block b − 1, whose pairs are then all done (the schedule of
//! `examples/skew_bound.rs`, with its seam tile). Each block's pair list, near-base list and
//! base slots are its own, rebuilt by their own test when the wavefront reaches them, with
//! `sim::strip`: kept while no sub-grain of the list's two blocks has moved skin/2 since its
//! build, or else while their displacements lie in a box of diagonal at most the skin and
//! the block's sub-grains off its near-base list keep above their floors (the global list's
//! tests (1) and (2), `World::skew_kept`).
//!
//! The same bits as the plain step: the sums are order-free (`sim::fixed`), the lists hold
//! every contact whenever they are used, and each block wraps its grains into the box at the
//! wrap steps (`World::wraps_at`) as the plain step does, so the trajectory does not depend on
//! the order or schedule of the work (tested against the plain step). (Until the nineteenth
//! session a window ended before each wrap step, which the plain step took: windows of at
//! most 255 steps, whose start and end cost about 6% of a window at 10⁵ sub-grains.)
//!
//! A window renumbers the sub-grains in x order for its steps (they drift out of their drop
//! order, and the blocks must be strips) and back at its end; the bits do not depend on the
//! numbering. It starts from the world's global lists (split by block) and ends with them
//! rebuilt from the blocks'. Pairs two or more blocks apart are in no block's list: a window starts
//! only if every such pair of blocks is farther apart than the cutoff plus `GUARD`, and every
//! block must stay within `GUARD`/2 of its x range at the start. A block that strays farther,
//! or a backstop hit, undoes the window (the state saved at its start comes back) and takes
//! its steps by the plain step instead. A blow-up is reported at its first step (the state
//! left is the window's, not that step's).

use super::*;
use crate::sim::integrate::{Refs, strayed};
use crate::sim::simd::dispatch;
use crate::sim::strip::{StripScratch, block_pairs};
use std::ops::Range;

/// Sub-grains from which `World::new` allows skewed windows. Measured on the twelfth
/// session's machine (a Xeon VM, 2 MiB of L2 per core; `skew_run -- N 1024 20000`, settled
/// piles, skewed over plain): 0.97–1.10 at 10⁴ sub-grains (≈ 2.5 MB of state), 0.89–1.06 at
/// 2·10⁴, 0.93 at 3·10⁴, 0.73–0.89 at 5·10⁴ (docs/PERFORMANCE.md, twelfth session). Below, the
/// plain step's state stays in cache and the skewed step has nothing to gain. On the
/// thirteenth session's machine (a Zen 3 VM, 512 KiB of L2 per core, 32 MiB of L3;
/// `skew_run -- 5000,10000,20000,100000 1024 20000 5`, one run, samples not yet alternated):
/// 1.17, 1.25, 1.12 and 0.86; with the samples alternated (`skew_run -- 20000,30000,50000
/// 1024 20000 5`): 1.15, 1.04 and 0.82. The crossing there is between 3·10⁴ and 5·10⁴, on the
/// Xeon below 3·10⁴: the threshold stands.
pub(crate) const SKEW_FROM: usize = 30_000;
/// Steps per wavefront (at most; a wavefront needs 2K + 2 blocks): `World::skew_k`'s default.
pub(crate) const SKEW_K: usize = 16;
/// Steps per window (at most): `World::skew_window`'s default. The state saved at its start
/// is what an undone window returns to. 2048 since the twenty-sixth session (1024 before): a
/// window's start and end cost about 335 ns per sub-grain at 10⁵, so a run of 1792 steps (the
/// bench's and `settled_scaling`'s samples) paid them twice; with one window, 3·10⁴
/// sub-grains ran 188.5 instead of 189.5 instructions and 0.314 instead of 0.333 L2 misses
/// per sub-grain-step (`benches/callgrind_cost.sh 30000:w2048`). Windows of 2048 steps fell
/// back as often as windows of 1024 on a pile still bouncing from its drop (2 of 15 against
/// 4 of 30; docs/PERFORMANCE.md, twenty-fifth session).
pub(crate) const SKEW_WINDOW: u64 = 2048;
/// How much farther apart than the cutoff blocks two or more apart must be at a window's
/// start (each may then move `GUARD`/2 in x; then its range is widened, as far as it stays
/// a cutoff clear of theirs).
const GUARD: f64 = 1.0;
/// The skin of the blocks' lists (at least): wider than the default 0.175, as the cost of a
/// block build outweighs that of the extra pairs it lists; the bits do not depend on it.
pub(crate) const SKEW_SKIN: f64 = 0.25;

/// Sub-grains per block (the last block takes the rest too): `World::skew_block`'s default.
/// 96 since the twenty-seventh session (`MOTION_BLOCK`, 64, before): with the block lists'
/// memories dense, the per-block work (about 1 300 instructions per block-task) weighs more
/// than a wider block's misses on this VM. `settled_scaling -- …,100000:b64,100000:b96 1e8 N`,
/// the rows in one process: 24.24 against 25.13 ns, 25.32 against 25.50 (b128 25.20), 25.24
/// against 27.08, and 25.20 against 26.43 at 3·10⁴ (fastest samples); counted at 3·10⁴
/// (`benches/callgrind_cost.sh 30000:b96`), 183.0 instructions and 0.43 modelled L2 misses per
/// sub-grain-step against 188.6 and 0.27: the model's misses cost less than it suggests here.
/// (A window needs 2K + 2 = 34 blocks: 3 264 sub-grains.)
pub(crate) const SKEW_BLOCK: usize = 96;

/// One block's pairs (the seam's: of the last block and block 0), as the global list holds
/// them, the positions of the sub-grains it covers at its build, and (but the seam's) the
/// floors of the block's near-base list.
#[derive(Clone, Debug, Default)]
struct List {
    i: Vec<u32>,
    j: Vec<u32>,
    shift: Vec<f64>,
    /// The memories of the pairs whose bit is set in `active` (the pairs in contact at the
    /// last step), in list order, one after another: a block's wavefront holds one memory per
    /// contact rather than one per listed pair (`World::pair_forces_ec` with `DENSE`).
    mem: Vec<Mem>,
    active: Vec<u64>,
    xr: Vec<f64>,
    yr: Vec<f64>,
    /// Every shift is +0.0 (a list away from the seam): the pair stage does not read them.
    zero_shift: bool,
    /// (Squared) how far a covered sub-grain may move before the list is rebuilt: half the
    /// skin it was built with, squared.
    lim: f64,
    /// For each covered sub-grain, the floor it must keep above in the base's frame while
    /// the list is kept by the common-motion test ([`World::skew_kept`]): its y at the build
    /// less half the skin if it is of the list's block and not on the block's near-base list
    /// (built at the same time), −∞ otherwise (as `NeighborList::floor`); and the base's
    /// height at the build. Not used for the seam's list.
    floor: Vec<f64>,
    frame_ref: f64,
}

impl List {
    fn clear(&mut self) {
        self.i.clear();
        self.j.clear();
        self.shift.clear();
        self.mem.clear();
        self.active.clear();
        self.xr.clear();
        self.yr.clear();
        self.floor.clear();
    }
}

/// One block's near-base sub-grains and their base slots (updated in place by the base stage:
/// `World::base_next`), with the slots' counts.
#[derive(Clone, Debug, Default)]
struct BlockBase {
    near: Vec<u32>,
    mem: Vec<BaseSlot>,
    mem_n: Vec<u8>,
}

/// What one step of a window left to report.
#[derive(Clone, Copy, Debug)]
struct Note {
    min_s: f64,
    deepest: u32,
    /// The first grain with a non-finite velocity.
    bad: Option<usize>,
    overflow: bool,
    impulses: bool,
}

impl Default for Note {
    fn default() -> Self {
        Note { min_s: f64::INFINITY, deepest: 0, bad: None, overflow: false, impulses: false }
    }
}

/// The state of a window.
#[derive(Clone, Debug, Default)]
pub(crate) struct Skew {
    /// Sub-grains per block (`World::skew_block` at the window's start).
    bs: usize,
    nb: usize,
    n: usize,
    lists: Vec<List>,
    base: Vec<BlockBase>,
    /// The x range each block must stay within, of its sub-grains' images nearest `x0`.
    allow: Vec<(f64, f64)>,
    /// Each block's first sub-grain's x at the window's start, in one unwrapped frame, and
    /// the multiple of Λ that takes it there from the box.
    x0: Vec<f64>,
    x0_shift: Vec<f64>,
    /// The drive at the end of each step of the window.
    drives: Vec<DriveState>,
    width: f64,
    scratch: StripScratch,
    /// A rebuilt list's and block base's storage (the replaced ones', kept for the next
    /// rebuild: no allocation once they have grown).
    spare: List,
    /// The skin of the block lists built in the window.
    skin: f64,
    spare_base: BlockBase,
    /// The old list's contacts by higher sub-grain at a rebuild: the first (`heads`, by
    /// offset in the block) and, by contact (its memory's place), the next of the same and
    /// its lower sub-grain (`next`); `u32::MAX` for none.
    heads: Vec<u32>,
    next: Vec<(u32, u32)>,
    /// Some sub-grain of the block was given an impulse at its current step.
    kick: Vec<bool>,
    /// Some sub-grain of the block has moved too far from its own list's references, or from
    /// the next block's list's, as found when the block was last predicted (at step k). Neither
    /// list is rebuilt before its pairs at step k use the flag: a list is rebuilt only by its
    /// own pair task, and its task at k − 1 came before the block's correction at k − 1, which
    /// came before the block's prediction at k (any schedule keeps these dependencies).
    moved_own: Vec<bool>,
    moved_next: Vec<bool>,
    /// The window's numbering: its index p is the scene's `order[p]`.
    order: Vec<u32>,
    /// Storage reused from window to window.
    buf: Buffers,
    notes: Vec<Note>,
    /// A block left its range, or a backstop was hit: the window is undone.
    undo: bool,
    /// Block lists rebuilt (a diagnostic).
    builds: u64,
    /// Windows taken, and windows that could not start or were undone (diagnostics).
    pub(crate) windows: u64,
    pub(crate) fallbacks: u64,
    /// Seconds spent in windows taken, all told and in their wavefronts (diagnostics).
    window_secs: f64,
    /// Seconds in the windows' starts and ends by phase: [`World::skew_phase_seconds`].
    phase_secs: [f64; 6],
    wavefront_secs: f64,
}

/// x at its image nearest `x0` in a box of width `w` (x strays less than Λ/2 from it).
#[inline(always)]
fn image(x: f64, x0: f64, w: f64) -> f64 {
    let d = x - x0;
    if d > 0.5 * w {
        x - w
    } else if d < -0.5 * w {
        x + w
    } else {
        x
    }
}

impl Skew {
    /// Block b's x range, of its sub-grains' images nearest its first one's x at the start.
    fn range(&self, x: &[f64], b: usize) -> (f64, f64) {
        let (x0, w) = (self.x0[b], self.width);
        let xs = &x[self.block(b)];
        // Usually no sub-grain of the block is across the seam from the others: the range
        // as it is, moved to the frame (a constant shift, so the same values).
        let (a, c) = xs.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, c), &v| (a.min(v), c.max(v)));
        let sh = self.x0_shift[b];
        if c - a < 0.25 * w && (a + sh - x0).abs() < 0.25 * w {
            return (a + sh, c + sh);
        }
        xs.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, c), &v| {
            let v = image(v, x0, w);
            (a.min(v), c.max(v))
        })
    }

    /// Block b's sub-grains: `bs` of them, the last block taking the rest too (so that no
    /// block is narrow: the guard asks blocks two apart to be apart).
    fn block(&self, b: usize) -> Range<usize> {
        let bs = self.bs;
        b * bs..if b + 1 == self.nb { self.n } else { (b + 1) * bs }
    }

    /// The sub-grains list t covers: its block and the one before (the seam's: block 0 and
    /// the last block).
    fn covered(&self, t: usize) -> [Range<usize>; 2] {
        match t {
            0 => [self.block(0), 0..0],
            t if t == self.nb => [self.block(0), self.block(self.nb - 1)],
            t => [self.block(t - 1).start..self.block(t).end, 0..0],
        }
    }
}

dispatch! {
/// Whether any sub-grain at (`x`, `y`) is farther than √`lim` from its reference (`xr`,
/// `yr`), or not finite.
fn moved(x: &[f64], y: &[f64], xr: &[f64], yr: &[f64], lim: f64) -> bool {
    let n = x.len();
    let (y, xr, yr) = (&y[..n], &xr[..n], &yr[..n]);
    let mut out = false;
    for k in 0..n {
        out |= strayed(x[k], y[k], xr[k], yr[k], lim);
    }
    out
}
}

dispatch! {
/// [`moved`] of one block's sub-grains against two lists' references at once (`xr1`, `yr1`
/// with `lim1`; `xr2`, `yr2` with `lim2`, which may be empty: then false), the positions read
/// once: a block's own list and the next block's, tested as the block is predicted.
#[allow(clippy::too_many_arguments)]
fn moved_twice(x: &[f64], y: &[f64], xr1: &[f64], yr1: &[f64], lim1: f64, xr2: &[f64], yr2: &[f64], lim2: f64) -> (bool, bool) {
    if xr2.is_empty() {
        return (moved(x, y, xr1, yr1, lim1), false);
    }
    let n = x.len();
    let (y, xr1, yr1, xr2, yr2) = (&y[..n], &xr1[..n], &yr1[..n], &xr2[..n], &yr2[..n]);
    let (mut a, mut b) = (false, false);
    for k in 0..n {
        a |= strayed(x[k], y[k], xr1[k], yr1[k], lim1);
        b |= strayed(x[k], y[k], xr2[k], yr2[k], lim2);
    }
    (a, b)
}
}

/// Whether every value is +0.0 (bit for bit: adding the constant 0.0 then gives what adding
/// each gives).
fn all_zero(v: &[f64]) -> bool {
    v.iter().fold(0u64, |a, &s| a | s.to_bits()) == 0
}

/// `v` made `n` slots long, keeping what storage it has (the caller sets each slot's n).
fn fit_slots(v: &mut Vec<BaseSlot>, n: usize) {
    v.truncate(n);
    v.resize(n, BaseSlot::default());
}

/// The per-sub-grain arrays a window's steps read or write: positions, velocities and
/// accelerations of the grains, their images, and the sub-grains' positions, velocities, force
/// and impulse sums. A window runs a lean monomer world (`World::skew_eligible`), whose steps
/// read no other: its masses are uniform (`World::lean`), it does not rotate, its sub-grains
/// sit at their grains' centres, it has no shear at the contact point (`World::order_free`),
/// and its predicted velocities and grain forces are stale mirrors (`World::grain_mirrors`).
/// So only these are renumbered for a window, and saved for its undo; the others stay in the
/// scene's numbering throughout (the skew tests compare every array's bits with the plain
/// step's, through the state hash).
/// (Every field is named, so that a new one cannot be missed.)
fn window_arrays<'a>(g: &'a mut Grains, s: &'a mut Subs) -> ([&'a mut Vec<f64>; 14], &'a mut Vec<i64>) {
    #[rustfmt::skip]
    let Grains {
        x, y, vx, vy, ax, ay, image,
        n: _, species: _, first: _, theta: _, omega: _, pvx: _, pvy: _, pomega: _, alpha: _, fx: _, fy: _, torque: _,
        mass: _, inv_mass: _, inv_inertia: _, point_inertia: _,
    } = g;
    let Subs { x: sx, y: sy, vx: svx, vy: svy, fx: sfx, fy: sfy, jx, jy, rx: _, ry: _, arm: _, grain: _, tq: _ } = s;
    ([x, y, vx, vy, ax, ay, sx, sy, svx, svy, sfx, sfy, jx, jy], image)
}

/// Swap the [`window_arrays`] of the world's grains and sub-grains with `saved`'s.
fn swap_window_arrays(g: &mut Grains, s: &mut Subs, saved: &mut (Grains, Subs)) {
    let (f, i) = window_arrays(g, s);
    let (fs, is) = window_arrays(&mut saved.0, &mut saved.1);
    for (v, sv) in f.into_iter().zip(fs) {
        std::mem::swap(v, sv);
    }
    std::mem::swap(i, is);
}

/// `v` in the order `order` (new index p holds old entry `order[p]`), through `scratch`
/// (which then holds `v`'s old storage: no allocation once both have grown).
fn gather<T: Copy>(v: &mut Vec<T>, order: &[u32], scratch: &mut Vec<T>) {
    if v.len() == order.len() {
        scratch.clear();
        scratch.extend(order.iter().map(|&o| v[o as usize]));
        std::mem::swap(v, scratch);
    }
}

/// Storage a window reuses from one window to the next: its saved start, the renumbering's
/// keys and scratch. At 10⁵ sub-grains each of these arrays was fresh memory from the system
/// (hundreds of kB to MB each) at every window; a sample of one window spent 9% of its time
/// in page faults (docs/PERFORMANCE.md, eighteenth session). A world's clone starts without
/// them (its first window allocates them once).
#[derive(Debug, Default)]
pub(crate) struct Buffers {
    saved: Option<(Grains, Subs)>,
    keyed: Vec<(f64, u32)>,
    inv: Vec<u32>,
    f: Vec<f64>,
    b: Vec<u8>,
    u: Vec<u32>,
    slots: Vec<BaseSlot>,
    idx: Vec<(u32, u32)>,
}

impl Clone for Buffers {
    fn clone(&self) -> Self {
        Buffers::default()
    }
}

impl World {
    /// Renumber the (monomer) grains and sub-grains so that new index p is old index
    /// `order[p]` (`inv` the inverse of `order`), lists and references with them
    /// ([`World::renumber_lists`]). Only the arrays a window's steps use ([`window_arrays`]),
    /// each gathered into `old`'s storage, which then holds the array as it was: at a
    /// window's start that is the state an undo returns to ([`swap_window_arrays`]), so it
    /// needs no copy of its own; at its end, scratch for the next window.
    fn renumber(&mut self, order: &[u32], inv: &[u32], re: &mut Buffers, old: &mut (Grains, Subs)) {
        let (f, i) = window_arrays(&mut self.grains, &mut self.subs);
        let (fs, is) = window_arrays(&mut old.0, &mut old.1);
        for (v, sv) in f.into_iter().zip(fs) {
            gather(v, order, sv);
        }
        gather(i, order, is);
        // Monomers: grain k is sub-grain k, in either numbering.
        self.renumber_lists(order, inv, re);
    }

    /// [`World::renumber`] for the pair and near-base lists and the rebuild test's
    /// references alone. A pair whose two indices change order is turned round: its shift and
    /// the damping part of its memory change sign, which the pair arithmetic does exactly, so
    /// the same bits follow (and renumbering back gives the lists back to the bit).
    fn renumber_lists(&mut self, order: &[u32], inv: &[u32], re: &mut Buffers) {
        let nl = &mut self.neighbors;
        for v in [&mut nl.x_ref, &mut nl.y_ref, &mut nl.floor] {
            gather(v, order, &mut re.f);
        }
        for p in 0..nl.i.len() {
            let (a, b) = (inv[nl.i[p] as usize], inv[nl.j[p] as usize]);
            if a < b {
                (nl.i[p], nl.j[p]) = (a, b);
            } else {
                (nl.i[p], nl.j[p]) = (b, a);
                nl.shift[p] = -nl.shift[p];
                let m = &mut self.pair_mem[p];
                m.damp = (-m.damp.0, -m.damp.1);
            }
        }
        nl.seal();
        // The near-base list in the new numbering's order, its slots and counts with it
        // (new indices are distinct: the unstable sort's order is the only one).
        re.idx.clear();
        re.idx.extend(self.near_base.iter().enumerate().map(|(q, &k)| (inv[k as usize], q as u32)));
        re.idx.sort_unstable_by_key(|e| e.0);
        re.u.clear();
        re.u.extend(re.idx.iter().map(|e| e.0));
        std::mem::swap(&mut self.near_base, &mut re.u);
        re.u.clear();
        re.u.extend(re.idx.iter().map(|e| e.1));
        assert_eq!((self.base_mem.len(), self.base_mem_n.len()), (re.u.len(), re.u.len()), "a slot per near-base sub-grain");
        gather(&mut self.base_mem, &re.u, &mut re.slots);
        gather(&mut self.base_mem_n, &re.u, &mut re.b);
    }

    /// Whether `run` may take this world's steps by windows of time-skewed steps: an
    /// order-free scene under verlet_ec, nothing timed or tracked, enough blocks.
    fn skew_eligible(&self) -> bool {
        self.skew_allowed
            && self.order_free
            && self.ec
            && self.lean.is_some()
            && !self.timing
            && !self.track_contacts
            && !self.impulses
            && self.backstop_hits.is_empty()
            && self.skew_k >= 1
            && self.skew_block >= 1
            && self.subs.len() / self.skew_block >= 2 * self.skew_k + 2
    }

    /// Whether `run` takes this world's steps by time-skewed windows (as it is now).
    pub fn takes_windows(&self) -> bool {
        self.skew_eligible()
    }

    /// Advance `n` steps: by windows of time-skewed steps where the world allows them
    /// (`skew_eligible`), by `step` otherwise. The same bits either way.
    pub fn run(&mut self, n: u64) -> Result<()> {
        let end = self.step + n;
        while self.step < end {
            if self.skew_eligible() {
                // (Wrap steps inside the window are taken by its blocks: `skew_predict`.)
                let l = (end - self.step).min(self.skew_window.max(1));
                if l >= self.skew_k as u64 {
                    // A window that ends just before a wrap step leaves the lists joined but not
                    // rebuilt: that step rebuilds them anyway, before they are used (its own
                    // prediction's rebuild test is then moot), carrying the joined memories.
                    let rebuild = self.step + l == end || !self.wraps_at(self.step + l + 1);
                    self.skewed_window(l, rebuild)?;
                    continue;
                }
            }
            self.step()?;
        }
        Ok(())
    }

    /// Block lists rebuilt by time-skewed windows so far.
    pub fn skew_builds(&self) -> u64 {
        self.skew_builds
    }

    /// Time-skewed windows taken so far, and those that fell back to the plain step.
    pub fn skew_windows(&self) -> (u64, u64) {
        (self.skew.windows, self.skew.fallbacks)
    }

    /// Seconds spent in the windows taken so far, all told and in their wavefronts (the rest
    /// is their start and end: renumbering, splitting and joining the lists).
    pub fn skew_seconds(&self) -> (f64, f64) {
        (self.skew.window_secs, self.skew.wavefront_secs)
    }

    /// [`World::skew_seconds`]'s start and end by phase, seconds: the sort in x, the
    /// renumbering, the split of the lists by block; at the end the join, the renumbering
    /// back and the global lists' rebuild (`examples/window_cost.rs` prints them).
    pub fn skew_phase_seconds(&self) -> [(&'static str, f64); 6] {
        let p = self.skew.phase_secs;
        [("sort", p[0]), ("renumber", p[1]), ("split", p[2]), ("join", p[3]), ("renumber back", p[4]), ("rebuild", p[5])]
    }

    /// `l` steps (at least `skew_k`) by a window of wavefronts, or by the plain step if the
    /// window cannot start or is undone. With `rebuild` false the global lists are left as
    /// the blocks' joined, without references: the next step must be a wrap step.
    fn skewed_window(&mut self, l: u64, rebuild: bool) -> Result<()> {
        let began = std::time::Instant::now();
        let mut sk = std::mem::take(&mut self.skew);
        // (The window's storage is reused from the last one: see `Buffers`.)
        let mut re = std::mem::take(&mut sk.buf);
        // (Filled by `renumber` below.)
        let mut saved = re.saved.take().unwrap_or_default();
        let start = self.step;
        // Lean steps (see `World::grain_mirrors`).
        self.mirrors_stale = true;
        // Renumbered in x order for the window (sub-grains drift out of their drop order;
        // the blocks must be strips), and back at its end.
        // (Each key computed once, not per comparison: a rem_euclid is a libm fmod. Keys and
        // indices together are distinct, so the unstable sort's order is the only one.)
        let t0 = std::time::Instant::now();
        let width = self.width();
        let keyed = &mut re.keyed;
        keyed.clear();
        keyed.extend(self.subs.x.iter().enumerate().map(|(k, &x)| (x.rem_euclid(width), k as u32)));
        keyed.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        sk.order.clear();
        sk.order.extend(keyed.iter().map(|e| e.1));
        sk.phase_secs[0] += t0.elapsed().as_secs_f64();
        let t0 = std::time::Instant::now();
        let mut inv = std::mem::take(&mut re.inv);
        inv.clear();
        inv.resize(sk.order.len(), 0);
        for (p, &o) in sk.order.iter().enumerate() {
            inv[o as usize] = p as u32;
        }
        self.renumber(&sk.order, &inv, &mut re, &mut saved);
        sk.phase_secs[1] += t0.elapsed().as_secs_f64();
        let t0 = std::time::Instant::now();
        // Undone: the grains as saved; the lists, which a window only reads, numbered back.
        let undo = |w: &mut World, mut sk: Skew, mut re: Buffers, mut saved: (Grains, Subs), inv: Vec<u32>| -> Result<()> {
            swap_window_arrays(&mut w.grains, &mut w.subs, &mut saved);
            w.renumber_lists(&inv, &sk.order, &mut re);
            (re.saved, re.inv) = (Some(saved), inv);
            sk.buf = re;
            w.kicked.clear();
            w.impulses = false;
            w.fixed_overflow = false;
            w.backstop_hits.clear();
            w.step = start;
            w.skew = sk;
            for _ in 0..l {
                w.step()?;
            }
            Ok(())
        };
        if !self.skew_begin(&mut sk, l as usize) {
            sk.fallbacks += 1;
            return undo(self, sk, re, saved, inv);
        }
        sk.phase_secs[2] += t0.elapsed().as_secs_f64();
        let waves = std::time::Instant::now();
        let mut done = 0;
        while done < l as usize && !sk.undo {
            let k = (l as usize - done).min(self.skew_k);
            self.wavefront(&mut sk, done, k);
            done += k;
        }
        let waves = waves.elapsed().as_secs_f64();
        if sk.undo {
            // Back to the window's start, global lists and all; the plain step instead.
            sk.builds = 0;
            sk.fallbacks += 1;
            return undo(self, sk, re, saved, inv);
        }
        // Blow-ups, at their first step.
        for (t, note) in sk.notes.iter().enumerate() {
            let at = start + t as u64 + 1;
            if note.overflow || note.bad.is_some() || note.min_s < -self.leak_depth {
                // Back in the scene's numbering, with the lists as the window found them (the
                // positions are the window's).
                self.positions_to_grains();
                self.renumber(&inv, &sk.order, &mut re, &mut saved);
                self.step = at;
                self.min_base_distance = note.min_s;
                self.deepest_sub = sk.order[note.deepest as usize];
                let e = if note.overflow {
                    self.blow_up_fixed()
                } else if let Some(g) = note.bad {
                    Error::BlowUp { step: at, time: self.time(), grain: sk.order[g] as usize, what: "non-finite position or velocity".into() }
                } else {
                    self.blow_up_leak()
                };
                (re.saved, re.inv) = (Some(saved), inv);
                sk.buf = re;
                self.skew = sk;
                return Err(e);
            }
        }
        self.impulse_steps += sk.notes.iter().filter(|n| n.impulses).count() as u64;
        let last = *sk.notes.last().expect("a window has steps");
        self.min_base_distance = last.min_s;
        // (Sub-grain 0 when nothing touched the base, as the plain stage leaves it.)
        self.deepest_sub = if last.min_s.is_finite() { sk.order[last.deepest as usize] } else { 0 };
        self.step = start + l;
        self.skew_builds += sk.builds;
        sk.builds = 0;
        sk.windows += 1;
        self.positions_to_grains();
        let t0 = std::time::Instant::now();
        self.skew_join(&mut sk);
        sk.phase_secs[3] += t0.elapsed().as_secs_f64();
        let t0 = std::time::Instant::now();
        self.renumber(&inv, &sk.order, &mut re, &mut saved);
        sk.phase_secs[4] += t0.elapsed().as_secs_f64();
        let t0 = std::time::Instant::now();
        (re.saved, re.inv) = (Some(saved), inv);
        sk.buf = re;
        let done = if rebuild {
            let wrap = self.wraps_at(self.step);
            self.rebuild_neighbors(self.drive_now().y, wrap, false)
        } else {
            debug_assert!(self.wraps_at(self.step + 1));
            Ok(())
        };
        sk.phase_secs[5] += t0.elapsed().as_secs_f64();
        sk.wavefront_secs += waves;
        sk.window_secs += began.elapsed().as_secs_f64();
        self.skew = sk;
        done
    }

    /// The grains' positions from their sub-grains' at a window's end: in a window only the
    /// sub-grains' are kept (`integrate::predict_monomers_block_skew`; a monomer's sub-grain
    /// is its centre).
    fn positions_to_grains(&mut self) {
        self.grains.x.copy_from_slice(&self.subs.x);
        self.grains.y.copy_from_slice(&self.subs.y);
    }

    /// Split the global lists and base slots by block (the global ones are only read: the
    /// block kernels swap the blocks' in and out of their places); false if a listed pair is
    /// two or more blocks apart or the guard does not hold.
    fn skew_begin(&mut self, sk: &mut Skew, steps: usize) -> bool {
        let n = self.subs.len();
        let bs = self.skew_block;
        let nb = n / bs;
        sk.bs = bs;
        sk.n = n;
        sk.nb = nb;
        sk.skin = self.neighbors.skin.max(self.skew_skin);
        sk.undo = false;
        sk.notes.clear();
        sk.notes.resize(steps, Note::default());
        sk.kick.clear();
        sk.kick.resize(nb, false);
        sk.moved_own.clear();
        sk.moved_own.resize(nb, true);
        sk.moved_next.clear();
        sk.moved_next.resize(nb, true);
        // The guard: blocks' x ranges now (each block's images nearest its first sub-grain:
        // blocks at the seam hold sub-grains wrapped to the other side), and every pair of
        // blocks two or more apart (across the seam too) farther apart than cutoff + GUARD.
        let x = &self.subs.x;
        let width = self.width();
        sk.width = width;
        // Each block's first sub-grain's image nearest the block before's (block 0's as it
        // is): the blocks' ranges then follow one another in one unwrapped frame.
        sk.x0.clear();
        sk.x0_shift.clear();
        let mut prev = x[0];
        for b in 0..nb {
            prev = image(x[b * bs], prev, width);
            sk.x0.push(prev);
            sk.x0_shift.push(prev - x[b * bs]);
        }
        sk.drives = (0..steps).map(|t| self.drive.at((self.step + t as u64 + 1) as f64 * self.dt)).collect();
        let ranges: Vec<(f64, f64)> = (0..nb).map(|b| sk.range(x, b)).collect();
        let d = self.neighbors.cutoff + GUARD;
        // Running max of hi over blocks ≤ b against lo of block b + 2 onwards (their min).
        let mut suffix_lo = vec![f64::INFINITY; nb + 1];
        for b in (0..nb).rev() {
            suffix_lo[b] = suffix_lo[b + 1].min(ranges[b].0);
        }
        let mut max_hi = f64::NEG_INFINITY;
        for b in 0..nb.saturating_sub(2) {
            max_hi = max_hi.max(ranges[b].1);
            if !(max_hi + d <= suffix_lo[b + 2]) {
                return false;
            }
        }
        // Across the seam: block 0 a period on against every block but the last; every block
        // but 0 a period on against all.
        let hi_but_last = ranges[..nb - 1].iter().fold(f64::NEG_INFINITY, |a, r| a.max(r.1));
        let hi_all = hi_but_last.max(ranges[nb - 1].1);
        let lo_but_0 = ranges[1..].iter().fold(f64::INFINITY, |a, r| a.min(r.0));
        if !(hi_but_last + d <= ranges[0].0 + width && hi_all + d <= lo_but_0 + width) {
            return false;
        }
        // The lists by block of the higher sub-grain; the seam's pairs (block 0 with the
        // last) last.
        let nl = &self.neighbors;
        sk.lists.resize_with(nb + 1, List::default);
        let lim = nl.motion_limit();
        for l in sk.lists.iter_mut() {
            l.clear();
            l.lim = lim;
        }
        for p in 0..nl.i.len() {
            let (i, j) = (nl.i[p] as usize, nl.j[p] as usize);
            let (bi, bj) = ((i / bs).min(nb - 1), (j / bs).min(nb - 1));
            let t = if bi == 0 && bj == nb - 1 {
                nb
            } else if bj - bi <= 1 {
                bj
            } else {
                return false;
            };
            let l = &mut sk.lists[t];
            let q = l.i.len();
            l.i.push(i as u32);
            l.j.push(j as u32);
            l.shift.push(nl.shift[p]);
            if q.is_multiple_of(64) {
                l.active.push(0);
            }
            // Only the contacts' memories, in order (`List::mem`).
            if bits::get(&self.pair_active, p) {
                debug_assert!(self.pair_mem[p].active);
                bits::set(&mut l.active, q);
                l.mem.push(self.pair_mem[p]);
            }
        }
        for t in 0..=nb {
            let cov = sk.covered(t);
            let own = (t < nb).then(|| sk.block(t));
            let l = &mut sk.lists[t];
            l.zero_shift = all_zero(&l.shift);
            debug_assert_eq!(l.active.len(), bits::words(l.i.len()));
            for r in cov {
                l.xr.extend_from_slice(&nl.x_ref[r.clone()]);
                l.yr.extend_from_slice(&nl.y_ref[r]);
            }
            // The global near-base list's floors, for the block's own sub-grains (the global
            // list and it were built at the same time).
            if let Some(own) = own {
                l.floor.resize(l.xr.len() - own.len(), f64::NEG_INFINITY);
                l.floor.extend_from_slice(&nl.floor[own]);
                l.frame_ref = nl.frame_ref;
            }
        }
        // Near-base lists and slots by block (the global list is in sub-grain order).
        sk.base.resize_with(nb, BlockBase::default);
        let mut q = 0;
        for b in 0..nb {
            let end = sk.block(b).end as u32;
            let q0 = q;
            while q < self.near_base.len() && self.near_base[q] < end {
                q += 1;
            }
            let bb = &mut sk.base[b];
            bb.near.clear();
            bb.near.extend_from_slice(&self.near_base[q0..q]);
            bb.mem.clear();
            bb.mem.extend_from_slice(&self.base_mem[q0..q]);
            bb.mem_n.clear();
            bb.mem_n.extend_from_slice(&self.base_mem_n[q0..q]);
        }
        sk.allow = ranges.iter().map(|&(lo, hi)| (lo - 0.5 * GUARD, hi + 0.5 * GUARD)).collect();
        true
    }

    /// The blocks' lists and slots joined into global ones (then renumbered back and rebuilt,
    /// which changes no bits: see the module's doc).
    fn skew_join(&mut self, sk: &mut Skew) {
        let nl = &mut self.neighbors;
        nl.i.clear();
        nl.j.clear();
        nl.shift.clear();
        self.pair_mem.clear();
        self.near_base.clear();
        self.base_mem.clear();
        self.base_mem_n.clear();
        for l in &sk.lists {
            nl.i.extend_from_slice(&l.i);
            nl.j.extend_from_slice(&l.j);
            nl.shift.extend_from_slice(&l.shift);
            // The contacts' memories spread out to their pairs, the others empty (as a global
            // rebuild leaves them).
            let mut q = 0;
            self.pair_mem.extend((0..l.i.len()).map(|p| {
                if bits::get(&l.active, p) {
                    q += 1;
                    l.mem[q - 1]
                } else {
                    Mem::default()
                }
            }));
            debug_assert_eq!(q, l.mem.len());
        }
        nl.seal();
        self.sync_pair_active();
        for bb in &sk.base {
            self.near_base.extend_from_slice(&bb.near);
            self.base_mem.extend_from_slice(&bb.mem);
            self.base_mem_n.extend_from_slice(&bb.mem_n);
        }
        let nn = self.near_base.len();
        self.base_next.clear();
        self.base_next.resize(nn, BaseSlot::default());
        self.base_next_n.clear();
        self.base_next_n.resize(nn, 0);
        self.kicked.clear();
        self.impulses = false;
    }

    /// `ks` steps of the window from its step `first` on, by the wavefront (tile A: the blocks
    /// that need nothing across the seam within these steps), then the seam's tile B step by
    /// step (the schedule of `examples/skew_bound.rs`). Needs nb ≥ 2 ks + 2.
    fn wavefront(&mut self, sk: &mut Skew, first: usize, ks: usize) {
        let nb = sk.nb;
        let inside = |b: usize, lo: usize, hi: isize| b >= lo && (b as isize) <= hi;
        for diag in 0..nb + ks - 1 {
            // Ascending k: task (b + 1, k − 1), on the same diagonal, comes before (b, k).
            // Block b − 1, corrected at the end of task (b, k), is predicted at the start of
            // the next, (b − 1, k + 1) (the same condition): the two in one pass unless the
            // wavefront ends or the prediction wraps (`skew_correct_predict`).
            let mut predicted = false;
            for k in 0..ks {
                let Some(b) = diag.checked_sub(k) else { break };
                if b >= nb {
                    continue;
                }
                let top = nb as isize - 1 - k as isize;
                if inside(b, k, top) && !std::mem::take(&mut predicted) {
                    self.skew_predict(sk, b, first + k);
                }
                debug_assert!(!predicted);
                if inside(b, k + 1, top) {
                    self.skew_pairs(sk, b, first + k);
                }
                if b >= 1 && inside(b - 1, k + 1, top - 1) {
                    let t = first + k;
                    if k + 1 < ks && !self.wraps_at(self.step + t as u64 + 2) {
                        self.skew_correct_predict(sk, b - 1, t);
                        predicted = true;
                    } else {
                        self.skew_correct(sk, b - 1, t);
                    }
                }
            }
        }
        for k in 0..ks {
            for b in (0..k).chain(nb - k..nb) {
                self.skew_predict(sk, b, first + k);
            }
            for t in (0..=k).chain(nb - k..=nb) {
                self.skew_pairs(sk, t, first + k);
            }
            for b in (0..=k).chain(nb - 1 - k..nb) {
                self.skew_correct(sk, b, first + k);
            }
        }
    }

    /// Predict block b at its next step, the window's step t (wrapping its grains into the box
    /// if that is a wrap step), zero its force sums, and keep it within its x range (widened if
    /// it can be; the window undone if not).
    fn skew_predict(&mut self, sk: &mut Skew, b: usize, t: usize) {
        let r = sk.block(b);
        let (lo, hi) = sk.allow[b];
        // Usually every sub-grain is inside, in the box's frame (the block's shift off): one
        // test each, no range.
        let sh = sk.x0_shift[b];
        let mut inside = integrate::predict_monomers_block_skew(&mut self.grains, &mut self.subs, self.dt, r.start, r.end, lo - sh, hi - sh);
        if self.wraps_at(self.step + t as u64 + 1) {
            // As the plain step's rebuild wraps them (a monomer's sub-grain is its centre,
            // copied). A wrapped sub-grain has moved by Λ against its lists' references: each
            // list that holds it is rebuilt by its test before it is used.
            let (g, s, width) = (&mut self.grains, &mut self.subs, sk.width);
            for k in r.clone() {
                // (In a window the position is the sub-grain's: `predict_monomers_block_skew`.)
                if let Some((x, im)) = wrap_into(s.x[k], width) {
                    g.image[k] += im;
                    s.x[k] = x;
                    // (Its range in the block's frame is then found by `Skew::range`.)
                    inside = false;
                }
            }
        }
        // The motion tests of the lists that hold the block but the seam's (its own, whose
        // references of this block follow those of the block before, and the next block's,
        // which begin with this block's), before either list is used at this step.
        let (x, y) = (&self.subs.x[r.clone()], &self.subs.y[r.clone()]);
        let Refs { xr1, yr1, lim1, xr2, yr2, lim2 } = Self::skew_refs(sk, b);
        (sk.moved_own[b], sk.moved_next[b]) = moved_twice(x, y, xr1, yr1, lim1, xr2, yr2, lim2);
        self.skew_keep_range(sk, b, inside);
    }

    /// The references of block b's two motion tests: its own list's and (if b is not the
    /// last block) the next block's, whose first sub-grains are b's.
    fn skew_refs(sk: &Skew, b: usize) -> Refs<'_> {
        let n = sk.block(b).len();
        let own = &sk.lists[b];
        let at = if b == 0 { 0 } else { sk.block(b - 1).len() };
        let (xr1, yr1) = (&own.xr[at..at + n], &own.yr[at..at + n]);
        let (xr2, yr2, lim2): (&[f64], &[f64], f64) = if b + 1 < sk.nb {
            let next = &sk.lists[b + 1];
            (&next.xr[..n], &next.yr[..n], next.lim)
        } else {
            (&[], &[], 0.0)
        };
        Refs { xr1, yr1, lim1: own.lim, xr2, yr2, lim2 }
    }

    /// Keep block b, just predicted, within its x range (`inside`: every sub-grain is, in the
    /// box's frame): widened if it can be, the window undone if not.
    fn skew_keep_range(&mut self, sk: &mut Skew, b: usize, inside: bool) {
        let (lo, hi) = sk.allow[b];
        let (a, c) = if inside { (lo, hi) } else { sk.range(&self.subs.x, b) };
        if !(lo <= a && c <= hi) {
            // Widen the block's range if it stays clear of every block two or more away
            // (theirs are where their sub-grains stay, at whatever step they are); undo the
            // window otherwise.
            let grown = (lo.min(a - 0.5 * GUARD), hi.max(c + 0.5 * GUARD));
            let cut = self.neighbors.cutoff;
            let nb = sk.nb;
            let clear = (0..nb).filter(|&o| (o + nb - b) % nb > 1 && (b + nb - o) % nb > 1).all(|o| {
                let (p, q) = sk.allow[o];
                [-sk.width, 0.0, sk.width].iter().all(|&sh| (p + sh - grown.1).max(grown.0 - (q + sh)) >= cut)
            });
            if clear && grown.0.is_finite() && grown.1.is_finite() {
                sk.allow[b] = grown;
            } else {
                sk.undo = true;
            }
        }
    }

    /// Exchange the world's pair list (pairs, shifts, memories, active bits) with block list
    /// `l`: in before the core's pair stage runs on the block's pairs, back out after it.
    fn swap_pairs(&mut self, l: &mut List) {
        let nl = &mut self.neighbors;
        std::mem::swap(&mut nl.i, &mut l.i);
        std::mem::swap(&mut nl.j, &mut l.j);
        std::mem::swap(&mut nl.shift, &mut l.shift);
        std::mem::swap(&mut self.pair_mem, &mut l.mem);
        std::mem::swap(&mut self.pair_active, &mut l.active);
    }

    /// [`World::swap_pairs`] for the near-base list and base slots, around the base stage.
    fn swap_base(&mut self, bb: &mut BlockBase) {
        std::mem::swap(&mut self.near_base, &mut bb.near);
        std::mem::swap(&mut self.base_mem, &mut bb.mem);
        std::mem::swap(&mut self.base_mem_n, &mut bb.mem_n);
    }

    /// List t's pairs at the window's step `step` (rebuilt first if its test says so).
    fn skew_pairs(&mut self, sk: &mut Skew, t: usize, step: usize) {
        let cov = sk.covered(t);
        // Every index of the list is below its block's end (the seam's: the last block's).
        let bound = sk.block(t.min(sk.nb - 1)).end as u32;
        let (x, y) = (&self.subs.x, &self.subs.y);
        let l = &sk.lists[t];
        let lim = l.lim;
        let mut at = 0;
        // (A block's list by the tests made when its blocks were predicted: `skew_predict`.)
        let mut stale = match t {
            0 => sk.moved_own[0],
            t if t < sk.nb => sk.moved_own[t] | sk.moved_next[t - 1],
            _ => false,
        };
        if t == sk.nb {
            for r in cov.iter() {
                let m = r.len();
                stale |= moved(&x[r.clone()], &y[r.clone()], &l.xr[at..at + m], &l.yr[at..at + m], lim);
                at += m;
            }
        } else if stale && self.skew_common_motion && Self::skew_kept(sk, x, y, t, step) {
            stale = false;
        }
        if stale {
            self.skew_rebuild(sk, t, step);
        }
        let l = &mut sk.lists[t];
        self.swap_pairs(l);
        self.neighbors.set_bound(bound);
        self.fixed_overflow = false;
        self.pair_forces_ec::<true, true>(l.zero_shift);
        self.swap_pairs(l);
        let note = &mut sk.notes[step];
        note.overflow |= self.fixed_overflow;
        note.impulses |= self.impulses;
        for &k in &self.kicked {
            sk.kick[(k as usize / sk.bs).min(sk.nb - 1)] = true;
        }
        self.impulses = false;
        self.kicked.clear();
    }

    /// Whether block list t (not the seam's), some of whose sub-grains have moved more than
    /// skin/2 since its build, is still complete at the window's step `step` by the common-
    /// motion test, test (2) of `NeighborList::needs_rebuild`: every position finite, the
    /// displacements of the list's sub-grains since its build in a box of diagonal at most
    /// the skin (two of them then closed in by at most the skin, whatever their common
    /// motion), and the block's sub-grains not on its near-base list above their floors, in
    /// the base's frame or in the lab's (so still out of the base's reach: see
    /// `NeighborList::needs_rebuild_blocks`). Run only when the plain test has failed: a
    /// settled 10⁵ pile's block lists then last 32.1 block-steps instead of 25.1
    /// (docs/PERFORMANCE.md, twenty-third session).
    fn skew_kept(sk: &Skew, x: &[f64], y: &[f64], t: usize, step: usize) -> bool {
        let [r, _] = sk.covered(t);
        let l = &sk.lists[t];
        let m = crate::sim::neighbors::motion(&x[r.clone()], &y[r], &l.xr, &l.yr, &l.floor, l.lim);
        // (4 lim is the skin squared.)
        m.finite && m.boxed(4.0 * l.lim, (sk.drives[step].y - l.frame_ref).min(0.0))
    }

    /// Rebuild list t (and, for a block's list, the block's near-base list and slots) from
    /// the positions at the window's step `step`, carrying the memories of its contacts.
    fn skew_rebuild(&mut self, sk: &mut Skew, t: usize, step: usize) {
        let nb = sk.nb;
        let (own, lower, with_own) = match t {
            0 => (sk.block(0), None, true),
            t if t == nb => (sk.block(nb - 1), Some(sk.block(0)), false),
            t => (sk.block(t), Some(sk.block(t - 1)), true),
        };
        let lower = lower.as_slice();
        let cov = sk.covered(t);
        let mut l = std::mem::take(&mut sk.spare);
        l.clear();
        l.lim = 0.25 * sk.skin * sk.skin;
        let (x, y) = (&self.subs.x, &self.subs.y);
        block_pairs(x, y, own.clone(), lower, with_own, self.width(), self.model.r_g + sk.skin, &mut sk.scratch, &mut l.i, &mut l.j, &mut l.shift);
        l.zero_shift = all_zero(&l.shift);
        // The old list's contacts (memory q for the q-th set bit), chained by higher
        // sub-grain (every higher index of a list lies in its own block); each new pair takes
        // the memory of the same pair there, and the new memories stay in list order.
        let old = &sk.lists[t];
        let (heads, next) = (&mut sk.heads, &mut sk.next);
        heads.clear();
        heads.resize(own.len(), u32::MAX);
        next.clear();
        for (w, &word) in old.active.iter().enumerate() {
            let mut word = word;
            while word != 0 {
                let p = w * 64 + word.trailing_zeros() as usize;
                word &= word - 1;
                let o = old.j[p] as usize - own.start;
                next.push((heads[o], old.i[p]));
                heads[o] = (next.len() - 1) as u32;
            }
        }
        debug_assert_eq!(next.len(), old.mem.len());
        l.active.resize(bits::words(l.i.len()), 0);
        for (p, (&i, &j)) in l.i.iter().zip(&l.j).enumerate() {
            let mut q = heads[j as usize - own.start];
            while q != u32::MAX && next[q as usize].1 != i {
                q = next[q as usize].0;
            }
            if q != u32::MAX {
                l.mem.push(old.mem[q as usize]);
                bits::set(&mut l.active, p);
            }
        }
        for r in cov {
            l.xr.extend_from_slice(&x[r.clone()]);
            l.yr.extend_from_slice(&y[r]);
        }
        sk.spare = std::mem::replace(&mut sk.lists[t], l);
        sk.builds += 1;
        if t == nb {
            return;
        }
        // The block's near-base list, as the global rebuild makes it, its slots carried, and
        // the floors of the others.
        let drive_lim = self.drive.amplitude + self.profile.reach(self.model.wall_range, self.model.r_g) + 0.5 * sk.skin;
        let half_skin = 0.5 * sk.skin;
        let l = &mut sk.lists[t];
        l.floor.resize(l.xr.len() - own.len(), f64::NEG_INFINITY);
        l.frame_ref = sk.drives[step].y;
        let old = &sk.base[t];
        let bb = &mut sk.spare_base;
        bb.near.clear();
        bb.mem_n.clear();
        for k in own {
            if y[k] < drive_lim {
                bb.near.push(k as u32);
                l.floor.push(f64::NEG_INFINITY);
            } else {
                l.floor.push(y[k] - half_skin);
            }
        }
        let nn = bb.near.len();
        // The slots' storage is the spare's (another block's old slots): a slot counts only
        // its first n contacts, so a slot without contacts needs only n = 0 (a 200-byte slot
        // is not rewritten whole).
        fit_slots(&mut bb.mem, nn);
        let mut o = 0;
        for (q, &k) in bb.near.iter().enumerate() {
            while o < old.near.len() && old.near[o] < k {
                o += 1;
            }
            let kept = o < old.near.len() && old.near[o] == k && old.mem_n[o] > 0;
            if kept {
                bb.mem[q] = old.mem[o];
                bb.mem_n.push(old.mem_n[o]);
            } else {
                bb.mem[q].n = 0;
                bb.mem_n.push(0);
            }
        }
        std::mem::swap(&mut sk.base[t], &mut sk.spare_base);
    }

    /// Base forces, the corrector and the impulses of block b at the window's step t.
    fn skew_correct(&mut self, sk: &mut Skew, b: usize, t: usize) {
        let (body, kicked) = self.skew_base(sk, b, t);
        let r = sk.block(b);
        let (m, inv) = self.lean.expect("lean");
        let (g, s) = (&mut self.grains, &mut self.subs);
        // With impulses (all of this block's are in: its pairs, the next block's and the
        // seam's, and its base events), the corrector applies them in its pass, as
        // `apply_impulses` gives them.
        let impulses = kicked.then_some((&mut s.jx[..], &mut s.jy[..]));
        let ok = integrate::verlet_body_correct_monomers_lean(g, &mut s.fx, &mut s.fy, &s.vx, &s.vy, impulses, body, self.dt, m, inv, true, r.start, r.end);
        self.skew_note_bad(sk, b, t, ok);
    }

    /// [`World::skew_correct`] of block b at the window's step t and [`World::skew_predict`]
    /// of it at step t + 1 (not a wrap step) in one pass over its arrays: the same arithmetic,
    /// so the same bits.
    fn skew_correct_predict(&mut self, sk: &mut Skew, b: usize, t: usize) {
        let (body, kicked) = self.skew_base(sk, b, t);
        let r = sk.block(b);
        let (m, inv) = self.lean.expect("lean");
        let (lo, hi) = sk.allow[b];
        let sh = sk.x0_shift[b];
        let refs = Self::skew_refs(sk, b);
        assert!(!refs.xr2.is_empty(), "a block inside the wavefront has a next block");
        let out = integrate::verlet_correct_predict_monomers_lean(&mut self.grains, &mut self.subs, kicked, body, self.dt, m, inv, r.start, r.end, lo - sh, hi - sh, refs);
        self.skew_note_bad(sk, b, t, out.finite);
        (sk.moved_own[b], sk.moved_next[b]) = out.moved;
        self.skew_keep_range(sk, b, out.inside);
    }

    /// The first non-finite velocity of block b at the window's step t, noted if the
    /// corrector found one (`ok` false) and none is noted yet.
    fn skew_note_bad(&self, sk: &mut Skew, b: usize, t: usize, ok: bool) {
        if !ok && sk.notes[t].bad.is_none() {
            let g = &self.grains;
            sk.notes[t].bad = sk.block(b).find(|&k| !(g.vx[k].is_finite() && g.vy[k].is_finite()));
        }
    }

    /// The base stage of block b at the window's step t, its notes taken: the body terms of
    /// the step and whether the block has impulses.
    fn skew_base(&mut self, sk: &mut Skew, b: usize, t: usize) -> (integrate::BodyTerms, bool) {
        let drive = sk.drives[t];
        let bb = &mut sk.base[b];
        self.swap_base(bb);
        self.fixed_overflow = false;
        self.base_forces(drive);
        self.swap_base(bb);
        let note = &mut sk.notes[t];
        // The smallest distance, at the lowest sub-grain among equals (the plain stage's
        // first in order).
        let (s, d) = (self.min_base_distance, self.deepest_sub);
        if s < note.min_s || (s == note.min_s && sk.order[d as usize] < sk.order[note.deepest as usize]) {
            note.min_s = s;
            note.deepest = d;
        }
        note.overflow |= self.fixed_overflow;
        note.impulses |= self.impulses;
        sk.undo |= !self.backstop_hits.is_empty();
        let kicked = std::mem::take(&mut sk.kick[b]) | !self.kicked.is_empty();
        self.impulses = false;
        self.kicked.clear();
        (self.body_terms(drive), kicked)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `run` by time-skewed windows takes the plain step's steps, to the bit, on a wide pile
    /// from its drop (grains falling, then bouncing), through wrap steps inside the windows and
    /// windows of several lengths.
    #[test]
    fn skewed_windows_take_the_plain_steps() {
        let scene = crate::perf::wide_scene(crate::sim::neighbors::BY_COLUMN_FROM + 1000).unwrap();
        let plain_default = World::new(&scene).unwrap();
        assert!(!plain_default.skew_allowed, "skewed windows are on by default below SKEW_FROM");
        let large = World::new(&crate::perf::wide_scene(SKEW_FROM).unwrap()).unwrap();
        assert!(large.skew_allowed && large.skew_eligible(), "skewed windows are off by default from SKEW_FROM");
        let mut plain = plain_default;
        let mut skewed = plain.clone();
        skewed.skew_allowed = true;
        assert!(skewed.skew_eligible() && !plain.skew_eligible());
        for round in 1..=6 {
            plain.run(300).unwrap();
            skewed.run(300).unwrap();
            assert_eq!(plain.step, skewed.step);
            assert_eq!(plain.state_hash(), skewed.state_hash(), "apart after {} steps", 300 * round);
            let (a, b) = (plain.grain_mirrors(), skewed.grain_mirrors());
            for (u, v) in a.iter().zip(b.iter()) {
                assert!(u.iter().zip(v.iter()).all(|(p, q)| p.to_bits() == q.to_bits()), "mirrors apart after {} steps", 300 * round);
            }
        }
        let (taken, fell_back) = skewed.skew_windows();
        eprintln!("{taken} windows, {fell_back} fell back, {} block builds", skewed.skew_builds());
        // One window per round, none undone, so every step was a window's: each round's holds
        // a wrap step (256, 512, …, 1536).
        assert!(taken == 6 && fell_back == 0 && skewed.skew_builds() > 100, "{taken} windows, {} block builds", skewed.skew_builds());
        assert_eq!(plain.impulse_steps, skewed.impulse_steps);
        // Settled for 100 time units (as the bench's piles are: grains far from their drop
        // order, which the window's renumbering in x order puts right).
        let mut plain = World::new(&scene).unwrap();
        plain.run(20_000).unwrap();
        let mut skewed = plain.clone();
        skewed.skew_allowed = true;
        // (And by wavefronts of another, odd, number of steps, with block lists of a wider skin.)
        let mut skewed_5 = skewed.clone();
        skewed_5.skew_k = 5;
        skewed_5.skew_skin = 0.4;
        // (And by blocks of another size, not a power of two.)
        let mut skewed_b = skewed.clone();
        skewed_b.skew_block = 100;
        skewed_b.skew_k = 8;
        plain.run(1000).unwrap();
        skewed.run(1000).unwrap();
        skewed_5.run(1000).unwrap();
        skewed_b.run(1000).unwrap();
        assert_eq!(plain.state_hash(), skewed.state_hash(), "settled: apart after 1000 steps");
        assert_eq!(plain.state_hash(), skewed_5.state_hash(), "settled, wavefronts of 5 steps, skin 0.4: apart after 1000 steps");
        assert!(skewed_5.skew_windows().0 >= 1, "settled, wavefronts of 5 steps: {:?} windows", skewed_5.skew_windows());
        assert_eq!(plain.state_hash(), skewed_b.state_hash(), "settled, blocks of 100, wavefronts of 8 steps: apart after 1000 steps");
        assert!(skewed_b.skew_windows().0 >= 1, "settled, blocks of 100: {:?} windows", skewed_b.skew_windows());
        assert_eq!((plain.min_base_distance.to_bits(), plain.deepest_sub), (skewed.min_base_distance.to_bits(), skewed.deepest_sub));
        let (taken, fell_back) = skewed.skew_windows();
        eprintln!("settled: {taken} windows, {fell_back} fell back");
        assert!(taken >= 1, "settled: {taken} windows, {fell_back} fell back");
        // The common-motion test kept lists the plain test would have rebuilt (the same bits
        // without it, and more builds).
        let mut skewed_c0 = skewed.clone();
        skewed_c0.skew_common_motion = false;
        let (b_kept, b_plain) = (skewed.skew_builds(), skewed_c0.skew_builds());
        skewed_c0.run(1000).unwrap();
        let (mut again, mut plain_again) = (skewed.clone(), plain.clone());
        again.run(1000).unwrap();
        plain_again.run(1000).unwrap();
        assert_eq!(plain_again.state_hash(), skewed_c0.state_hash(), "settled, plain motion test: apart after 2000 steps");
        assert_eq!(plain_again.state_hash(), again.state_hash(), "settled: apart after 2000 steps");
        let (kept, rebuilt) = (again.skew_builds() - b_kept, skewed_c0.skew_builds() - b_plain);
        eprintln!("settled: {kept} block builds with the common-motion test, {rebuilt} without");
        assert!(5 * kept < 4 * rebuilt, "the common-motion test kept few lists: {kept} builds against {rebuilt}");
        // The pile lifted clear of the base's reach and let fall: it moves as a whole, so the
        // common-motion test holds all the way down, and the floors alone have the block
        // lists (with their near-base lists, empty at the start) rebuilt in time for the base.
        let mut falling = plain.clone();
        let reach = falling.drive.amplitude + falling.profile.reach(falling.model.wall_range, falling.model.r_g);
        let lift = reach + SKEW_SKIN - falling.subs.y.iter().fold(f64::INFINITY, |a, &v| a.min(v));
        for k in 0..falling.grains.len() {
            falling.grains.y[k] += lift;
            falling.grains.vy[k] = 0.0;
        }
        falling.refresh().unwrap();
        assert_eq!(falling.near_base_count(), 0);
        let mut falling_skewed = falling.clone();
        falling_skewed.skew_allowed = true;
        let before_f = falling_skewed.skew_windows();
        // (Under the drag it falls at about 0.1 per time unit: 20 time units.)
        falling.run(4000).unwrap();
        falling_skewed.run(4000).unwrap();
        assert!(falling.near_base_count() > falling.grains.len() / 10, "the pile did not reach the base: {} near", falling.near_base_count());
        assert_eq!(falling.state_hash(), falling_skewed.state_hash(), "falling: apart after 4000 steps");
        let (taken_f, fell_f) = falling_skewed.skew_windows();
        assert!(taken_f - before_f.0 >= 1 && fell_f == before_f.1, "falling: {:?} windows against {before_f:?}", (taken_f, fell_f));
        // The pile moved back by one tooth (not wrapped: the step is not a wrap step), so that
        // the grains of the first tooth lie just outside the box: the next wrap step, inside
        // a window, wraps them across the seam.
        let mut moved_plain = plain.clone();
        assert!(!moved_plain.wraps_at(moved_plain.step));
        let tooth = moved_plain.width() / moved_plain.scene.base.teeth as f64;
        for k in 0..moved_plain.grains.len() {
            moved_plain.grains.x[k] -= tooth;
        }
        moved_plain.refresh().unwrap();
        let outside = moved_plain.grains.x.iter().filter(|&&x| x < 0.0).count();
        let mut moved_skewed = moved_plain.clone();
        moved_skewed.skew_allowed = true;
        let before = moved_skewed.skew_windows();
        moved_plain.run(600).unwrap();
        moved_skewed.run(600).unwrap();
        assert_eq!(moved_plain.state_hash(), moved_skewed.state_hash(), "moved across the seam: apart after 600 steps");
        let (taken_m, fell_m) = moved_skewed.skew_windows();
        let wrapped = moved_skewed.grains.image.iter().filter(|&&i| i != 0).count();
        eprintln!("moved across the seam: {outside} grains outside, {wrapped} with an image; {} windows, {} fell back", taken_m - before.0, fell_m - before.1);
        assert!(outside > 0 && wrapped >= outside, "{outside} grains outside, {wrapped} with an image");
        assert!(taken_m - before.0 == 1 && fell_m == before.1, "moved across the seam: the wrap step was not a window's");
        // A grain thrown fast along the pile, high above it: its block strays past what the
        // guard allows, and its window is undone and taken by the plain step.
        let g = plain.grains.len() / 2;
        for w in [&mut plain, &mut skewed] {
            let x = w.grains.x[g];
            w.relocate(g, x, 40.0, 0.0);
            w.set_velocity(g, 40.0, 0.0, 0.0);
            w.refresh().unwrap();
        }
        plain.run(600).unwrap();
        skewed.run(600).unwrap();
        assert_eq!(plain.state_hash(), skewed.state_hash(), "thrown: apart after 600 steps");
        let (taken_after, fell_after) = skewed.skew_windows();
        eprintln!("thrown: {} windows, {} fell back", taken_after - taken, fell_after - fell_back);
        assert!(fell_after > fell_back, "thrown: no window undone");
    }

    /// A blow-up inside a window (here a leak, the leak depth raised above the face so that
    /// the settled pile's deepest base contact counts as one) is reported as the plain step
    /// reports it: the same step, grain, sub-grain and depth, and the window is not undone.
    #[test]
    fn a_blow_up_inside_a_window_is_reported_as_the_plain_step_reports_it() {
        let scene = crate::perf::wide_scene(crate::sim::neighbors::BY_COLUMN_FROM + 1000).unwrap();
        let mut settled = World::new(&scene).unwrap();
        // To a wrap step; the runs below take the 255 steps up to the next one (one window).
        settled.run(20 * WRAP_EVERY).unwrap();
        let (first, last) = (settled.step + 1, settled.step + WRAP_EVERY - 1);
        // The shallowest leak depth whose leak the plain step meets inside that window, not at
        // its first steps (then the window has run a while when it meets it).
        let mut found = None;
        for depth in [-0.30, -0.32, -0.34, -0.36, -0.38, -0.40, -0.42, -0.44, -0.46, -0.48, -0.50] {
            let mut plain = settled.clone();
            plain.leak_depth = depth;
            match plain.run(WRAP_EVERY - 1) {
                Err(e @ Error::BlowUp { step, .. }) if step >= first + SKEW_K as u64 && step <= last => {
                    found = Some((depth, e.to_string()));
                    break;
                }
                _ => continue,
            }
        }
        let (depth, plain_error) = found.expect("no leak depth gives a leak inside the window");
        assert!(plain_error.contains("inside the base"), "{plain_error}");
        let mut skewed = settled.clone();
        skewed.skew_allowed = true;
        skewed.leak_depth = depth;
        let skewed_error = skewed.run(WRAP_EVERY - 1).expect_err("the skewed window met no leak").to_string();
        eprintln!("leak depth {depth}: {plain_error}");
        assert_eq!(skewed_error, plain_error);
        assert_eq!(skewed.skew_windows().1, 0, "the window was undone: the plain step reported the leak");
    }
}
