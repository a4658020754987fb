//! Verlet neighbour list of sub-grain pairs, built with a cell list, with a skin so that it is
//! reused across steps; and its brute-force twin for parity tests.
//!
//! Pairs of sub-grains of the same grain are never listed. The box is periodic in x with
//! width Λ: each pair stores the x shift (a multiple of Λ) that makes its separation the
//! minimum image at build time. Positions are not wrapped between builds, so the shift stays
//! valid until the next build.

/// The listed pairs and the data needed to decide when to rebuild.
#[derive(Clone, Debug, Default)]
pub struct NeighborList {
    /// Listing distance r_g + skin.
    pub cutoff: f64,
    pub skin: f64,
    /// First and second sub-grain of each pair (i < j): crate-only, so that `bound` stays
    /// true of them (the pair stage indexes by it without per-pair checks); read with
    /// [`NeighborList::pair`].
    pub(crate) i: Vec<u32>,
    pub(crate) j: Vec<u32>,
    /// x shift added to x_i − x_j.
    pub shift: Vec<f64>,
    /// Positions at the last build.
    pub(crate) x_ref: Vec<f64>,
    pub(crate) y_ref: Vec<f64>,
    /// For lists made at the same build in a moving frame (the near-base list, in the
    /// base's): each sub-grain k must keep y_k − (frame − frame_ref) ≥ floor[k] (−∞ for no
    /// constraint) unless no sub-grain has moved more than skin/2. Set by the owner after
    /// each build; all −∞ (and frame_ref 0) until then.
    pub(crate) floor: Vec<f64>,
    pub(crate) frame_ref: f64,
    /// Number of builds so far.
    pub builds: u64,
    /// For the local rebuild test of large scenes ([`NeighborList::needs_rebuild_blocks`]):
    /// the pairs (a ≤ b) of blocks of `MOTION_BLOCK` consecutive sub-grains whose x ranges at
    /// the build were closer than the cutoff plus `LOCAL_MARGIN` (periodic), and whether
    /// they are made for this list (false until [`NeighborList::make_near_blocks`]).
    pub(crate) near_blocks: Vec<(u32, u32)>,
    pub(crate) local: bool,
    /// One more than the largest sub-grain index listed (0 for none).
    bound: u32,
    /// Cells numbered column by column (x outer, y inner) instead of row by row, so that the
    /// pairs come out in x order: a wide box's pair stage then sweeps its memory once
    /// instead of once per row of cells ([`BY_COLUMN_FROM`]). The same pairs, in another
    /// order (so other roundings of the force sums).
    pub(crate) by_column: bool,
    // Scratch of the cell list.
    cell_count: Vec<u32>,
    cell_items: Vec<u32>,
    cell_of: Vec<u32>,
    cursor: Vec<u32>,
    /// (x, y, grain, index) of the sub-grains in cell order.
    sorted: Vec<(f64, f64, u32, u32)>,
}

use super::simd::dispatch;

/// Sub-grains per block of the motion pass's local rebuild test (and of the monomer
/// prediction's blocks, `integrate::verlet_predict_monomers_moved`).
pub(crate) const MOTION_BLOCK: usize = 64;

/// How much farther apart than the cutoff two blocks' x ranges must be at a build for the
/// local rebuild test to treat them as apart (see [`NeighborList::needs_rebuild_blocks`]).
pub(crate) const LOCAL_MARGIN: f64 = 1.0;

/// Sub-grain count from which the world lists its pairs by column (see `by_column`). Every
/// preset and test scene is far below it, so their results do not depend on it.
pub const BY_COLUMN_FROM: usize = 4096;

/// Whether a scene of `sub_grains` sub-grains is large: listed by column, numbered in x
/// order at the drop ([`crate::sim::init::place`]), and (monomers) given the local rebuild
/// test ([`NeighborList::needs_rebuild_blocks`]). The one place this is decided.
pub fn is_large(sub_grains: usize) -> bool {
    sub_grains >= BY_COLUMN_FROM
}

impl NeighborList {
    pub fn new(r_g: f64, skin: f64) -> Self {
        Self { cutoff: r_g + skin, skin, ..Default::default() }
    }

    /// Whether the list may miss a contact: the positions `x`, `y` (with `frame` the moving
    /// frame's height now, see `floor`) are not all covered by either of two sufficient
    /// tests. (1) No sub-grain has moved more than skin/2 since the build (the classic test:
    /// two sub-grains then closed in by at most skin). (2) The displacements since the build
    /// all lie in a box of diagonal at most skin (two sub-grains then closed in by at most
    /// the diagonal, whatever the common motion), every sub-grain keeps above its floor in
    /// the moving frame, and none has moved more than r_g in x. Test (2) holds while a pile
    /// moves as a whole, when (1) fails after the base has carried it skin/2. A large
    /// monomer scene's list also has the local test (3) of
    /// [`NeighborList::needs_rebuild_blocks`]. A NaN or infinite position always rebuilds.
    pub fn needs_rebuild(&self, x: &[f64], y: &[f64], frame: f64) -> bool {
        if !self.has_reference(x.len()) {
            return true;
        }
        let lim = self.motion_limit();
        if self.local {
            // Block by block, for the local test.
            let blocks: Vec<Motion> = (0..x.len())
                .step_by(MOTION_BLOCK)
                .map(|lo| {
                    let hi = (lo + MOTION_BLOCK).min(x.len());
                    motion(&x[lo..hi], &y[lo..hi], &self.x_ref[lo..hi], &self.y_ref[lo..hi], &self.floor[lo..hi], lim)
                })
                .collect();
            let m = blocks.iter().fold(Motion::NONE, |a, &b| a.join(b));
            return self.needs_rebuild_blocks(m, &blocks, frame);
        }
        // Both tests from one pass over the positions.
        let m = motion(x, y, &self.x_ref, &self.y_ref, &self.floor, lim);
        self.needs_rebuild_after(m, frame)
    }

    /// [`NeighborList::needs_rebuild_after`] with a third sufficient test, local, where the
    /// list has its near blocks ([`NeighborList::make_near_blocks`]); `blocks` are the motions
    /// of the blocks of `MOTION_BLOCK` sub-grains in order, `m` their join. Test (1) fails
    /// when the fastest of all the sub-grains has moved skin/2, so a large box rebuilds more
    /// often than a small one; test (3) compares each sub-grain only with the blocks around
    /// it. (3) holds when:
    /// - every position is finite, and test (2)'s stray limit holds;
    /// - every sub-grain keeps above its floor, in the base's frame as in test (2) or in the
    ///   lab's (see below);
    /// - for each pair of blocks listed near, and each block with itself, the displacements
    ///   of their sub-grains together lie in a box of diagonal at most skin, or the longest
    ///   displacement of one block and that of the other add up to at most skin (either way
    ///   two of them closed in by at most skin);
    /// - every displacement is shorter than (skin + `LOCAL_MARGIN`)/2 (two sub-grains of
    ///   blocks not near were at least cutoff + `LOCAL_MARGIN` apart, so they come no closer
    ///   than r_g).
    ///
    /// Without near blocks, tests (1) and (2) alone.
    pub(crate) fn needs_rebuild_blocks(&self, m: Motion, blocks: &[Motion], frame: f64) -> bool {
        if !self.needs_rebuild_after(m, frame) {
            return false;
        }
        if !(self.local && m.finite) {
            return true;
        }
        let above = m.bounds[4];
        // The floors in the base's frame as in test (2), or in the lab's: the near-base list
        // took in every sub-grain within reach of the base at any drive phase and skin/2
        // more, so one that kept above its floor cannot touch the base either.
        if !(above >= (frame - self.frame_ref).min(0.0) && self.within_stray(&m)) {
            return true;
        }
        let r = self.skin + LOCAL_MARGIN;
        // (Finite here: every position is.)
        if 4.0 * m.d2max >= r * r {
            return true;
        }
        debug_assert_eq!(blocks.len(), self.x_ref.len().div_ceil(MOTION_BLOCK));
        let (skin, s2) = (self.skin, self.skin * self.skin);
        self.near_blocks.iter().any(|&(a, b)| {
            let (p, q) = (&blocks[a as usize], &blocks[b as usize]);
            let (pb, qb) = (p.bounds, q.bounds);
            let (wx, wy) = (pb[1].max(qb[1]) - pb[0].min(qb[0]), pb[3].max(qb[3]) - pb[2].min(qb[2]));
            !(wx * wx + wy * wy <= s2 || p.d2max.sqrt() + q.d2max.sqrt() <= skin)
        })
    }

    /// Make the near blocks of the local rebuild test from the build's positions, in a box of
    /// width `width`: every pair of blocks of `MOTION_BLOCK` consecutive sub-grains whose x
    /// ranges (each block's least and greatest x) come closer than cutoff + `LOCAL_MARGIN`,
    /// across the periodic boundary too. Not made (the test stays off) unless every
    /// position lies in [−Λ/4, 5Λ/4) (grains a little outside the box: an order-free world
    /// wraps them at fixed steps only).
    pub(crate) fn make_near_blocks(&mut self, width: f64) {
        self.near_blocks.clear();
        self.local = false;
        let x = &self.x_ref;
        if x.is_empty() || !x.iter().all(|v| (-0.25 * width..1.25 * width).contains(v)) {
            return;
        }
        let reach = self.cutoff + LOCAL_MARGIN;
        // Each block's range, and its copies one period either way: two blocks' x differ by
        // less than 1.5 Λ, so their minimum image is one of these, and a pair across the
        // boundary is then a pair of overlapping or close ranges too.
        let mut ranges: Vec<(f64, f64, u32)> = Vec::new();
        for (b, xs) in x.chunks(MOTION_BLOCK).enumerate() {
            let (lo, hi) = xs.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, c), &v| (a.min(v), c.max(v)));
            for shift in [-width, 0.0, width] {
                ranges.push((lo + shift, hi + shift, b as u32));
            }
        }
        ranges.sort_by(|p, q| p.0.total_cmp(&q.0));
        for (t, &(_, hi, a)) in ranges.iter().enumerate() {
            self.near_blocks.push((a, a));
            // The ranges starting later: the gap is lo' − hi, growing along the sorted list.
            for &(lo2, _, b) in &ranges[t + 1..] {
                if lo2 - hi >= reach {
                    break;
                }
                self.near_blocks.push((a.min(b), a.max(b)));
            }
        }
        self.near_blocks.sort_unstable();
        self.near_blocks.dedup();
        self.local = true;
    }

    /// Whether the list holds reference positions for `n` sub-grains (otherwise it must be
    /// rebuilt, whatever the motion).
    pub(crate) fn has_reference(&self, n: usize) -> bool {
        self.x_ref.len() == n && self.y_ref.len() == n && self.floor.len() == n
    }

    /// The squared displacement (skin/2)² past which test (1) of [`needs_rebuild`] fails:
    /// the `lim` of the motion pass.
    ///
    /// [`needs_rebuild`]: NeighborList::needs_rebuild
    pub(crate) fn motion_limit(&self) -> f64 {
        0.25 * (self.skin * self.skin)
    }

    /// [`needs_rebuild`] from the motion pass `m` over the current positions (made with
    /// [`motion_limit`] against [`reference`], possibly in the predictor's pass:
    /// `integrate::verlet_predict_monomers_moved`), with the reference present.
    ///
    /// [`needs_rebuild`]: NeighborList::needs_rebuild
    /// [`motion_limit`]: NeighborList::motion_limit
    /// [`reference`]: NeighborList::reference
    pub(crate) fn needs_rebuild_after(&self, m: Motion, frame: f64) -> bool {
        let s2 = self.skin * self.skin;
        if !m.moved {
            return false;
        }
        // A NaN or infinite position: rebuild (and let the step report the blow-up).
        if !m.finite {
            return true;
        }
        !(m.boxed(s2, frame - self.frame_ref) && self.within_stray(&m))
    }

    /// No sub-grain of motion `m` has moved more than r_g in x (tests (2) and (3)): rebuilds
    /// wrap the grains into the box, which the minimum-image shifts and the cell binning rely
    /// on (a sub-grain at most about a grain length outside [0, Λ)).
    fn within_stray(&self, m: &Motion) -> bool {
        let stray = self.cutoff - self.skin;
        m.bounds[0] >= -stray && m.bounds[1] <= stray
    }

    /// Rebuild from positions `x`, `y` (x unwrapped or not) with `grain[k]` the grain of
    /// sub-grain k, in a box of width `width`. Returns false if the positions span too many
    /// cells to bin (a blown-up state).
    pub fn build(&mut self, x: &[f64], y: &[f64], grain: &[u32], width: f64) -> bool {
        build_dispatched(self, x, y, grain, width)
    }

    #[inline(always)]
    fn build_body(&mut self, x: &[f64], y: &[f64], grain: &[u32], width: f64) -> bool {
        let n = x.len();
        self.i.clear();
        self.j.clear();
        self.shift.clear();
        // Empty until sealed (a build that fails leaves the list empty).
        self.bound = 0;
        self.local = false;
        self.x_ref.clear();
        self.x_ref.extend_from_slice(x);
        self.y_ref.clear();
        self.y_ref.extend_from_slice(y);
        self.builds += 1;
        let c = self.cutoff;
        let c2 = c * c;
        let nx = (width / c).floor() as usize;
        if nx < 3 || n < 2 {
            brute_force_into(x, y, grain, width, c, &mut self.i, &mut self.j, &mut self.shift);
            self.seal();
            return true;
        }
        let cw = width / nx as f64;
        let (mut ymin, mut ymax) = (f64::INFINITY, f64::NEG_INFINITY);
        for &v in y {
            ymin = ymin.min(v);
            ymax = ymax.max(v);
        }
        if !(ymin.is_finite() && ymax.is_finite()) {
            return false;
        }
        let ny = ((ymax - ymin) / c).floor() as usize + 1;
        if ny.saturating_mul(nx) > 64 * n + (1 << 20) {
            return false;
        }
        let ncell = nx * ny;
        self.cell_count.clear();
        self.cell_count.resize(ncell + 1, 0);
        self.cell_of.clear();
        let inv_w = 1.0 / width;
        // Whether every sub-grain lies in [0, Λ) (always for monomers: grains are wrapped
        // before a build). Then two sub-grains in cells of neighbouring columns are less than
        // two columns apart, under Λ/2 once there are five or more: no minimum-image shift
        // outside the runs that wrap around the periodic boundary.
        let mut in_box = true;
        let (nxf, nyf) = ((nx - 1) as f64, (ny - 1) as f64);
        for k in 0..n {
            // x − ⌊x/Λ⌋ Λ, with the floor done by comparisons in the usual case (sub-grains
            // stray at most a grain length outside [0, Λ)).
            let q = x[k] * inv_w;
            let fl = if (0.0..1.0).contains(&q) {
                0.0
            } else if (-1.0..0.0).contains(&q) {
                -1.0
            } else if (1.0..2.0).contains(&q) {
                1.0
            } else {
                crate::model::floor(q)
            };
            in_box &= fl == 0.0;
            let xw = x[k] - fl * width;
            // The cell indices truncated as before (`as usize` of a non-negative value), but
            // clamped in floating point first, so that the conversion is a single instruction
            // (a float to usize conversion is a long sequence on x86-64). Both values are
            // finite here (y was checked, xw lies in [0, Λ]); `max(0.0)` keeps the tiny
            // negatives of rounding at 0 as the saturating conversion did.
            let cx = (xw / cw).max(0.0).min(nxf) as i32 as usize;
            let cy = ((y[k] - ymin) / c).max(0.0).min(nyf) as i32 as usize;
            let cell = if self.by_column { cx * ny + cy } else { cy * nx + cx } as u32;
            self.cell_of.push(cell);
            self.cell_count[cell as usize + 1] += 1;
        }
        let zero_shift = in_box && nx >= 5;
        // Prefix sum with the running total in a register (indexing k and k + 1 made each
        // step wait for the store of the one before; a pile with one grain high in the air
        // has thousands of cells).
        let mut acc = 0u32;
        for v in self.cell_count.iter_mut() {
            acc += *v;
            *v = acc;
        }
        // cell_count[c] is now the start of cell c; fill by a moving cursor, with copies of
        // the positions and grains in cell order, so that the pair search reads contiguous
        // memory.
        self.cell_items.clear();
        self.cell_items.resize(n, 0);
        self.cursor.clear();
        self.cursor.extend_from_slice(&self.cell_count[..ncell]);
        for k in 0..n {
            let cell = self.cell_of[k] as usize;
            self.cell_items[self.cursor[cell] as usize] = k as u32;
            self.cursor[cell] += 1;
        }
        self.sorted.clear();
        self.sorted.extend(self.cell_items.iter().map(|&k| {
            let k = k as usize;
            (x[k], y[k], grain[k], k as u32)
        }));
        let start = std::mem::take(&mut self.cell_count);
        let sorted = std::mem::take(&mut self.sorted);
        let mut out = (std::mem::take(&mut self.i), std::mem::take(&mut self.j), std::mem::take(&mut self.shift));
        let st = |cell: usize| start[cell] as usize;
        // Visit the cells in order and their sub-grains in cell order (empty cells cost one
        // test), each sub-grain against the rest of its own cell and the half stencil: east and
        // the three cells above. Cells are numbered row by row, so "the rest of this cell and
        // the east one" and "the three above" are each one contiguous run of the cell-ordered
        // arrays, except where the stencil wraps around the periodic x boundary (then two
        // runs, in the same order). The runs are the same for every sub-grain of a cell but
        // the first, which starts after it.
        // The cell's column and row kept by counting (a division per cell cost more than
        // the rest of an occupied cell's set-up).
        // By column (`by_column`), the half stencil is the rest of the cell and the one above
        // (one run), and the three cells of the east column (one run, or the first column
        // across the periodic boundary).
        let (mut cx, mut cy) = if self.by_column { (0usize, usize::MAX) } else { (usize::MAX, 0usize) };
        for cell in 0..ncell {
            if self.by_column {
                cy = cy.wrapping_add(1);
                if cy == ny {
                    cy = 0;
                    cx += 1;
                }
                debug_assert_eq!((cx, cy), (cell / ny, cell % ny));
            } else {
                cx = cx.wrapping_add(1);
                if cx == nx {
                    cx = 0;
                    cy += 1;
                }
                debug_assert_eq!((cx, cy), (cell % nx, cell / nx));
            }
            let (lo, hi) = (st(cell), st(cell + 1));
            if lo == hi {
                continue;
            }
            // Runs after the own-cell one: (lo, hi, wraps).
            let mut runs = [(0usize, 0usize, false); 4];
            let mut nr = 0;
            let mut run = |lo: usize, hi: usize, wraps: bool| {
                runs[nr] = (lo, hi.max(lo), wraps);
                nr += 1;
            };
            let own_end = if self.by_column {
                let (ex, wraps) = if cx + 1 < nx { (cx + 1, false) } else { (0, true) };
                let (r0, r1) = (cy.saturating_sub(1), (cy + 1).min(ny - 1));
                run(st(ex * ny + r0), st(ex * ny + r1 + 1), wraps);
                if cy + 1 < ny { st(cell + 2) } else { hi }
            } else if cx + 1 < nx {
                // The own run ends at `own_end`: with the east cell when it is the next one.
                st(cell + 2)
            } else {
                run(st(cy * nx), st(cy * nx + 1), true);
                hi
            };
            if !self.by_column && cy + 1 < ny {
                let row = (cy + 1) * nx;
                if cx == 0 {
                    run(st(row + nx - 1), st(row + nx), true);
                    run(st(row), st(row + 2), false);
                } else if cx + 1 == nx {
                    run(st(row + cx - 1), st(row + cx + 1), false);
                    run(st(row), st(row + 1), true);
                } else {
                    run(st(row + cx - 1), st(row + cx + 2), false);
                }
            }
            let runs = &runs[..nr];
            let others: usize = runs.iter().map(|&(lo, hi, _)| hi - lo).sum();
            // Room for every candidate of this cell's sub-grains at once.
            let m = (hi - lo) * (own_end - lo + others);
            if m == 0 {
                continue;
            }
            out.0.reserve(m);
            out.1.reserve(m);
            out.2.reserve(m);
            let len = out.0.len();
            debug_assert!(out.1.len() == len && out.2.len() == len);
            let (si, sj, ss) =
                (&mut out.0.spare_capacity_mut()[..m], &mut out.1.spare_capacity_mut()[..m], &mut out.2.spare_capacity_mut()[..m]);
            let mut k = 0;
            for a in lo..hi {
                let (xa, ya, ga, ka) = sorted[a];
                let here = Probe { p: ka as usize, x: xa, y: ya, grain: ga };
                // The own run first, then the others, each dispatched here: folding the two into
                // one loop over a chained iterator, or one closure, made the build 4% and 20%
                // more instructions (callgrind, flat 200 monomers).
                let (b0, b1) = (a + 1, own_end.max(a + 1));
                let own = &sorted[b0..b1];
                k = if zero_shift {
                    here.scan::<false>(si, sj, ss, k, own, width, c2)
                } else {
                    here.scan::<true>(si, sj, ss, k, own, width, c2)
                };
                for &(lo, hi, wraps) in runs {
                    let run = &sorted[lo..hi];
                    k = if zero_shift && !wraps {
                        here.scan::<false>(si, sj, ss, k, run, width, c2)
                    } else {
                        here.scan::<true>(si, sj, ss, k, run, width, c2)
                    };
                }
            }
            // SAFETY: the first k ≤ m slots of each spare capacity were written by the scans
            // (each write at index k happened before k was advanced past it).
            unsafe {
                out.0.set_len(len + k);
                out.1.set_len(len + k);
                out.2.set_len(len + k);
            }
        }
        (self.i, self.j, self.shift) = out;
        self.cell_count = start;
        self.sorted = sorted;
        self.seal();
        true
    }

    /// Set `bound` from the pairs (after a build or a restore).
    pub(crate) fn seal(&mut self) {
        // Each list on its own: a max over a plain slice of u32 vectorises, over a chain not.
        let top = |v: &[u32]| v.iter().copied().max().map_or(0, |k| k + 1);
        self.bound = top(&self.i).max(top(&self.j));
    }

    /// Set `bound` to `b`, known to exceed every listed index (a time-skewed window's block
    /// list, whose indices lie below its block's end): no pass over the pairs.
    pub(crate) fn set_bound(&mut self, b: u32) {
        debug_assert!({
            let top = |v: &[u32]| v.iter().copied().max().map_or(0, |k| k + 1);
            top(&self.i).max(top(&self.j)) <= b
        });
        self.bound = b;
    }

    /// The state the rebuild test compares against: positions at the last build, the floors
    /// and the moving frame's height then (see `floor`).
    pub fn reference(&self) -> (&[f64], &[f64], &[f64], f64) {
        (&self.x_ref, &self.y_ref, &self.floor, self.frame_ref)
    }

    /// One more than the largest sub-grain index in the list (0 when empty).
    pub fn bound(&self) -> u32 {
        self.bound
    }

    /// Sub-grains (i, j) of pair p, i < j.
    pub fn pair(&self, p: usize) -> (usize, usize) {
        (self.i[p] as usize, self.j[p] as usize)
    }

    pub fn len(&self) -> usize {
        self.i.len()
    }

    pub fn is_empty(&self) -> bool {
        self.i.is_empty()
    }
}

dispatch! {
/// [`NeighborList::build`], compiled for AVX2 too (chosen at run time; the same operations,
/// so the same list).
fn build_dispatched(list: &mut NeighborList, x: &[f64], y: &[f64], grain: &[u32], width: f64) -> bool {
    list.build_body(x, y, grain, width)
}
}

/// One pass over the displacements (x − xr, y − yr) since a build, for the rebuild tests.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Motion {
    /// Some sub-grain farther than √lim from its reference, or a NaN displacement.
    pub(crate) moved: bool,
    /// Every position finite.
    pub(crate) finite: bool,
    /// (min dx, max dx, min dy, max dy, min of y − floor): meaningful when `finite`.
    pub(crate) bounds: [f64; 5],
    /// The largest squared displacement (meaningful when `finite`).
    pub(crate) d2max: f64,
}

impl Motion {
    /// The motion of no sub-grain at all (the identity of [`Motion::join`]).
    pub(crate) const NONE: Motion = Motion { moved: false, finite: true, bounds: EMPTY_BOX, d2max: 0.0 };

    /// The motion of two sets of sub-grains together (exact: min, max, or, and).
    pub(crate) fn join(self, o: Motion) -> Motion {
        let (a, b) = (self.bounds, o.bounds);
        Motion {
            moved: self.moved | o.moved,
            finite: self.finite & o.finite,
            bounds: [a[0].min(b[0]), a[1].max(b[1]), a[2].min(b[2]), a[3].max(b[3]), a[4].min(b[4])],
            d2max: self.d2max.max(o.d2max),
        }
    }

    /// The box and floors of test (2) of [`NeighborList::needs_rebuild`] (meaningful when
    /// `finite`): the displacements lie in a box whose squared diagonal is at most `s2`, and
    /// every sub-grain is at least `lift` above its floor.
    pub(crate) fn boxed(&self, s2: f64, lift: f64) -> bool {
        let [x0, x1, y0, y1, above] = self.bounds;
        let (wx, wy) = (x1 - x0, y1 - y0);
        wx * wx + wy * wy <= s2 && above >= lift
    }
}

pub(crate) fn motion(x: &[f64], y: &[f64], xr: &[f64], yr: &[f64], floor: &[f64], lim: f64) -> Motion {
    let n = x.len();
    assert!(y.len() == n && xr.len() == n && yr.len() == n && floor.len() == n);
    #[cfg(target_arch = "x86_64")]
    if super::simd::avx2() {
        // SAFETY: AVX2 present; all five slices have n elements (asserted).
        return unsafe { motion_avx2(x, y, xr, yr, floor, lim) };
    }
    motion_from(Motion::NONE, 0, x, y, xr, yr, floor, lim)
}

/// The box of no displacement at all: every bound at its identity.
const EMPTY_BOX: [f64; 5] = [f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY];

/// `m` extended by the sub-grains from `k0` on (the scalar loop, and the AVX2 copy's tail).
/// `!(d² <= lim)` is also true for NaN, so a blown-up state counts as moved.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn motion_from(mut m: Motion, k0: usize, x: &[f64], y: &[f64], xr: &[f64], yr: &[f64], floor: &[f64], lim: f64) -> Motion {
    for k in k0..x.len() {
        let (dx, dy, ab) = (x[k] - xr[k], y[k] - yr[k], y[k] - floor[k]);
        let d2 = dx * dx + dy * dy;
        m.moved |= !(d2 <= lim);
        m.d2max = m.d2max.max(d2);
        m.finite &= x[k].is_finite() & y[k].is_finite();
        let b = m.bounds;
        m.bounds = [b[0].min(dx), b[1].max(dx), b[2].min(dy), b[3].max(dy), b[4].min(ab)];
    }
    m
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn motion_avx2(x: &[f64], y: &[f64], xr: &[f64], yr: &[f64], floor: &[f64], lim: f64) -> Motion {
    use std::arch::x86_64::*;
    let n = x.len();
    let (inf, ninf) = (_mm256_set1_pd(f64::INFINITY), _mm256_set1_pd(f64::NEG_INFINITY));
    let (limv, sign) = (_mm256_set1_pd(lim), _mm256_set1_pd(-0.0));
    let (mut x0, mut x1, mut y0, mut y1) = (inf, ninf, inf, ninf);
    let mut ab = _mm256_set1_pd(f64::INFINITY);
    let mut dm = _mm256_setzero_pd();
    let (mut moved, mut finite) = (_mm256_setzero_pd(), _mm256_castsi256_pd(_mm256_set1_epi64x(-1)));
    let mut k = 0;
    while k + 4 <= n {
        // SAFETY: k + 4 ≤ n = every slice's length.
        unsafe {
            let xk = _mm256_loadu_pd(x.as_ptr().add(k));
            let yk = _mm256_loadu_pd(y.as_ptr().add(k));
            let dx = _mm256_sub_pd(xk, _mm256_loadu_pd(xr.as_ptr().add(k)));
            let dy = _mm256_sub_pd(yk, _mm256_loadu_pd(yr.as_ptr().add(k)));
            let a = _mm256_sub_pd(yk, _mm256_loadu_pd(floor.as_ptr().add(k)));
            let d2 = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy));
            moved = _mm256_or_pd(moved, _mm256_cmp_pd::<_CMP_NLE_UQ>(d2, limv));
            dm = _mm256_max_pd(dm, d2);
            let fx = _mm256_cmp_pd::<_CMP_LT_OQ>(_mm256_andnot_pd(sign, xk), inf);
            let fy = _mm256_cmp_pd::<_CMP_LT_OQ>(_mm256_andnot_pd(sign, yk), inf);
            finite = _mm256_and_pd(finite, _mm256_and_pd(fx, fy));
            x0 = _mm256_min_pd(x0, dx);
            x1 = _mm256_max_pd(x1, dx);
            y0 = _mm256_min_pd(y0, dy);
            y1 = _mm256_max_pd(y1, dy);
            ab = _mm256_min_pd(ab, a);
        }
        k += 4;
    }
    let lanes = |v: __m256d| {
        let mut o = [0.0; 4];
        // SAFETY: four f64 into a four-element array.
        unsafe { _mm256_storeu_pd(o.as_mut_ptr(), v) };
        o
    };
    let (x0, x1, y0, y1, ab, dm) = (lanes(x0), lanes(x1), lanes(y0), lanes(y1), lanes(ab), lanes(dm));
    let mut b = EMPTY_BOX;
    let mut d2max = 0.0f64;
    for l in 0..4 {
        b = [b[0].min(x0[l]), b[1].max(x1[l]), b[2].min(y0[l]), b[3].max(y1[l]), b[4].min(ab[l])];
        d2max = d2max.max(dm[l]);
    }
    let m = Motion { moved: _mm256_movemask_pd(moved) != 0, finite: _mm256_movemask_pd(finite) == 0xF, bounds: b, d2max };
    motion_from(m, k, x, y, xr, yr, floor, lim)
}

/// The x shift (−Λ, 0 or +Λ) that makes dx the minimum image, for |dx| < 1.5 Λ (sub-grain
/// x never strays more than a grain length outside [0, Λ) between wraps). Comparisons, not
/// `round`, which is a library call on baseline x86-64.
#[inline(always)]
fn min_image_shift(dx: f64, width: f64) -> f64 {
    let half = 0.5 * width;
    if dx > half {
        -width
    } else if dx < -half {
        width
    } else {
        0.0
    }
}

/// The sub-grain whose pairs are being searched.
struct Probe {
    p: usize,
    x: f64,
    y: f64,
    grain: u32,
}

impl Probe {
    /// List (p, q) for every q of the run (cell-ordered (x, y, grain, index) of sub-grains)
    /// of another grain within the listing distance (c2 its square), in run order, into the
    /// slots from `k` on; returns the new count. Branch free: every candidate is written at
    /// slot k and k advanced by whether it is listed (the pair test is unpredictable; a
    /// branch on it mispredicts). The slots hold at least k + the run's length. Without
    /// `MIN_IMAGE` (a run whose sub-grains are all less than Λ/2 away in x) the shift is 0,
    /// stored with the sign it would have had.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn scan<const MIN_IMAGE: bool>(
        &self,
        si: &mut [std::mem::MaybeUninit<u32>],
        sj: &mut [std::mem::MaybeUninit<u32>],
        ss: &mut [std::mem::MaybeUninit<f64>],
        mut k: usize,
        run: &[(f64, f64, u32, u32)],
        width: f64,
        c2: f64,
    ) -> usize {
        let m = run.len();
        // Every candidate is written at slot k, and k ≤ (the slots before this run) + b: the
        // caller gives room for k plus the run.
        assert!(k + m <= si.len().min(sj.len()).min(ss.len()));
        for &(xq, yq, gq, q) in run {
            let q = q as usize;
            let dx = self.x - xq;
            let shift = if MIN_IMAGE { min_image_shift(dx, width) } else { 0.0 };
            let dxs = dx + shift;
            let dy = self.y - yq;
            let keep = (self.grain != gq) & (dxs * dxs + dy * dy < c2);
            let first = self.p < q;
            let (a, bq) = if first { (self.p, q) } else { (q, self.p) };
            let s = if first { shift } else { -shift };
            // SAFETY: k < (k at entry) + m ≤ the slots' length (asserted above).
            unsafe {
                si.get_unchecked_mut(k).write(a as u32);
                sj.get_unchecked_mut(k).write(bq as u32);
                ss.get_unchecked_mut(k).write(s);
            }
            k += keep as usize;
        }
        k
    }
}

/// All pairs closer than `cutoff` by direct enumeration (minimum image in x), i < j.
#[allow(clippy::too_many_arguments)]
pub fn brute_force_into(
    x: &[f64],
    y: &[f64],
    grain: &[u32],
    width: f64,
    cutoff: f64,
    pi: &mut Vec<u32>,
    pj: &mut Vec<u32>,
    shifts: &mut Vec<f64>,
) {
    let c2 = cutoff * cutoff;
    for a in 0..x.len() {
        for b in a + 1..x.len() {
            if grain[a] == grain[b] {
                continue;
            }
            let dx = x[a] - x[b];
            let shift = -width * (dx / width).round();
            let dy = y[a] - y[b];
            if (dx + shift).powi(2) + dy * dy < c2 {
                pi.push(a as u32);
                pj.push(b as u32);
                shifts.push(shift);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::rng::SplitMix64;

    /// The local rebuild test's near blocks: blocks whose x ranges come within cutoff +
    /// LOCAL_MARGIN, across the periodic boundary too, each block with itself, and no others.
    #[test]
    fn near_blocks_are_the_blocks_within_reach() {
        let b = MOTION_BLOCK;
        let mut nl = NeighborList::new(1.0, 0.175);
        let reach = nl.cutoff + LOCAL_MARGIN;
        // Block 0 spans [0.2, 5]; 1 [50, 55]; 2 starts reach − 0.1 after block 0 ends; 3 ends
        // 0.7 before block 0's start across the boundary; 4 is reach + 0.1 after block 1.
        let spans = [(0.2, 5.0), (50.0, 55.0), (5.0 + reach - 0.1, 8.0 + reach), (98.9, 99.5), (55.0 + reach + 0.1, 60.0 + reach)];
        nl.x_ref = spans.iter().flat_map(|&(lo, hi)| (0..b).map(move |k| lo + (hi - lo) * k as f64 / (b - 1) as f64)).collect();
        nl.make_near_blocks(100.0);
        assert!(nl.local);
        let want = vec![(0, 0), (0, 2), (0, 3), (1, 1), (2, 2), (3, 3), (4, 4)];
        assert_eq!(nl.near_blocks, want);
        // Strays a little outside the box (block 3 past Λ, block 0 below 0): the same blocks.
        nl.x_ref[4 * b - 1] = 100.3;
        nl.x_ref[0] = -0.5;
        nl.make_near_blocks(100.0);
        assert!(nl.local);
        assert_eq!(nl.near_blocks, want);
        // Block 1 strayed below 0 by 51 (its copy a period on comes within reach of block 3's
        // copy, as its minimum image says): one more pair.
        nl.x_ref[b] = -1.0;
        nl.make_near_blocks(100.0);
        assert!(nl.near_blocks.contains(&(1, 3)) && nl.near_blocks.contains(&(0, 1)), "{:?}", nl.near_blocks);
        // A position farther than Λ/4 outside the box: no local test.
        nl.x_ref[b] = 50.0;
        nl.x_ref[3] = 126.0;
        nl.make_near_blocks(100.0);
        assert!(!nl.local && nl.near_blocks.is_empty());
    }

    fn sorted_pairs(l: &NeighborList) -> Vec<(u32, u32, i64)> {
        let mut v: Vec<_> =
            (0..l.len()).map(|k| (l.i[k], l.j[k], (l.shift[k] * 1000.0).round() as i64)).collect();
        v.sort();
        v
    }

    #[test]
    fn cell_list_matches_brute_force() {
        let mut rng = SplitMix64::new(11);
        for &(n, width, height) in &[(300usize, 20.0, 6.0), (500, 5.0, 30.0), (40, 1.2, 3.0), (2000, 40.0, 10.0), (120, 1.6, 4.0), (150, 2.1, 2.0), (20_000, 400.0, 6.0)] {
            let x: Vec<f64> = (0..n).map(|_| rng.uniform() * width * 1.2 - 0.1 * width).collect();
            let y: Vec<f64> = (0..n).map(|_| rng.uniform() * height).collect();
            let grain: Vec<u32> = (0..n as u32).map(|k| k / 2).collect();
            let mut cell = NeighborList::new(0.4, 0.1);
            assert!(cell.build(&x, &y, &grain, width));
            let mut col = NeighborList::new(0.4, 0.1);
            col.by_column = true;
            assert!(col.build(&x, &y, &grain, width));
            assert_eq!(sorted_pairs(&col), sorted_pairs(&cell), "by column, n = {n}, width = {width}");
            let mut brute = NeighborList::new(0.4, 0.1);
            brute_force_into(&x, &y, &grain, width, 0.5, &mut brute.i, &mut brute.j, &mut brute.shift);
            assert_eq!(sorted_pairs(&cell), sorted_pairs(&brute), "n = {n}, width = {width}");
            assert!(!cell.is_empty());
            // Pairs come out in cell order with i < j, and no pair twice.
            assert!((0..cell.len()).all(|k| cell.i[k] < cell.j[k]));
            let mut seen = sorted_pairs(&cell);
            seen.dedup();
            assert_eq!(seen.len(), cell.len());
        }
    }

    #[test]
    fn rebuild_once_two_may_have_closed_in_by_the_skin() {
        let x = vec![0.0, 1.0];
        let y = vec![0.0, 0.0];
        let mut l = NeighborList::new(0.4, 0.1);
        l.build(&x, &y, &[0, 1], 20.0);
        l.floor = vec![f64::NEG_INFINITY; 2];
        assert!(!l.needs_rebuild(&[0.049, 1.0], &y, 0.0));
        // Past skin/2 but closed in by less than the skin: kept; by more: rebuilt.
        assert!(!l.needs_rebuild(&[0.051, 1.0], &y, 0.0));
        assert!(!l.needs_rebuild(&[0.049, 0.951], &y, 0.0));
        assert!(l.needs_rebuild(&[0.051, 0.949], &y, 0.0));
        assert!(l.needs_rebuild(&[f64::NAN, 1.0], &y, 0.0));
        assert!(l.needs_rebuild(&[f64::INFINITY, 1.0], &y, 0.0));
    }

    #[test]
    fn a_list_ages_while_everything_moves_together_and_above_its_floor() {
        let (x, y) = (vec![0.0, 1.0, 2.0], vec![0.0, 0.0, 3.0]);
        let mut l = NeighborList::new(0.4, 0.1);
        l.build(&x, &y, &[0, 1, 2], 20.0);
        l.floor = vec![f64::NEG_INFINITY, f64::NEG_INFINITY, 3.0 - 0.05];
        l.frame_ref = 0.5;
        // All moved 0.2 (> skin/2) the same way: kept, but for the floor of sub-grain 2.
        let up: Vec<f64> = y.iter().map(|v| v + 0.2).collect();
        assert!(!l.needs_rebuild(&x, &up, 0.5));
        let x2: Vec<f64> = x.iter().map(|v| v - 0.2).collect();
        assert!(!l.needs_rebuild(&x2, &y, 0.5));
        let down: Vec<f64> = y.iter().map(|v| v - 0.2).collect();
        assert!(l.needs_rebuild(&x, &down, 0.5), "sub-grain 2 fell 0.2 below its build height in a still frame");
        assert!(!l.needs_rebuild(&x, &down, 0.5 - 0.2), "the frame fell with it");
        assert!(l.needs_rebuild(&x, &down, 0.5 - 0.1));
        // Moving apart by more than the skin: rebuilt.
        let spread = vec![0.0, 1.0 + 0.06, 2.0 - 0.06];
        assert!(l.needs_rebuild(&spread, &y, 0.5));
    }
}
