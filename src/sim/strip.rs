//! One block's pair list from the sub-grains of a few blocks: the local build a time-skewed
//! step needs (docs/PERFORMANCE.md, issue 6 item 3), run while those blocks are in cache.
//!
//! A large monomer scene is numbered in x order, so a block of consecutive indices is a
//! narrow strip of the box. The list of block b holds the pairs whose higher index is in b
//! and whose lower index is in b or in given earlier blocks (b − 1; block 0 for the list
//! across the periodic seam). Only those few blocks are binned, in a cell grid over their
//! own bounding box, with every position taken to the minimum image of the block's first
//! sub-grain, so that the seam needs no special case. The pairs come out with the shift
//! convention of [`super::neighbors::NeighborList`] (the separation is x_lo − x_hi + shift),
//! in no order that anything relies on (a window's sums are order-free): the lower blocks'
//! sub-grains and the block's own are binned apart, so that a pair within the block is tried
//! once, from a half stencil, and not twice (docs/PERFORMANCE.md, twenty-fourth session).
//!
//! The cell grid is skipped (every candidate tried) when the blocks are so spread in y that
//! it would have many more cells than sub-grains (a grain thrown high above the pile).

use std::ops::Range;

/// Scratch of [`block_pairs`], kept between builds.
#[derive(Clone, Debug, Default)]
pub struct StripScratch {
    /// (x taken to the block's image, y, index) of every lower blocks' sub-grain binned, in
    /// cell order.
    sorted: Vec<(f64, f64, u32)>,
    /// The image shift of each of them (its x + shift is the x binned), in the order of
    /// `sorted`.
    shift: Vec<f64>,
    /// Where each cell's run of `sorted` starts (and, last, its length).
    cell_start: Vec<u32>,
    cursor: Vec<u32>,
    /// Cell column and row of each item.
    cell_of: Vec<(u32, u32)>,
    items: Vec<(f64, f64, u32, f64)>,
    /// `sorted`, `shift` and `cell_start` of the block's own sub-grains, and each own
    /// sub-grain's place in `own_sorted`.
    own_sorted: Vec<(f64, f64, u32)>,
    own_shift: Vec<f64>,
    own_start: Vec<u32>,
    own_slot: Vec<u32>,
}

/// The pairs closer than `cutoff` whose higher sub-grain lies in `own` and lower in one of
/// `lower` (ranges of indices before `own`, or block 0 for the last block's list across the
/// seam) or, with `with_own`, in `own` too, in a periodic box of width `width`; appended to
/// `pi` (lower), `pj` (higher) and `shifts`. Monomers: every pair of distinct sub-grains is a
/// candidate.
#[allow(clippy::too_many_arguments)]
pub fn block_pairs(
    x: &[f64],
    y: &[f64],
    own: Range<usize>,
    lower: &[Range<usize>],
    with_own: bool,
    width: f64,
    cutoff: f64,
    scratch: &mut StripScratch,
    pi: &mut Vec<u32>,
    pj: &mut Vec<u32>,
    shifts: &mut Vec<f64>,
) {
    if own.is_empty() {
        return;
    }
    let c2 = cutoff * cutoff;
    let x0 = x[own.start];
    let half = 0.5 * width;
    // Every candidate's x at its image nearest x0 (sub-grains stray at most a little outside
    // the box, and a block spans much less than Λ/2: one comparison either way).
    let image = |v: f64| {
        let d = v - x0;
        if d > half {
            -width
        } else if d < -half {
            width
        } else {
            0.0
        }
    };
    // Of the lower blocks, only the sub-grains within the cutoff of the block's x range can
    // pair with it: the others are not binned (a block is a strip several cutoffs wide, so
    // this is most of a lower block). Not-a-number positions pair with nothing either way.
    let (mut olo, mut ohi) = (f64::INFINITY, f64::NEG_INFINITY);
    for k in own.clone() {
        let xs = x[k] + image(x[k]);
        olo = olo.min(xs);
        ohi = ohi.max(xs);
    }
    let (reach_lo, reach_hi) = (olo - cutoff, ohi + cutoff);
    let items = &mut scratch.items;
    items.clear();
    for r in lower {
        for k in r.clone() {
            let s = image(x[k]);
            let xs = x[k] + s;
            if (reach_lo..=reach_hi).contains(&xs) {
                items.push((xs, y[k], k as u32, s));
            }
        }
    }
    for k in own.clone() {
        let s = image(x[k]);
        items.push((x[k] + s, y[k], k as u32, s));
    }
    let (mut xmin, mut xmax, mut ymin, mut ymax) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for &(xs, ys, _, _) in items.iter() {
        xmin = xmin.min(xs);
        xmax = xmax.max(xs);
        ymin = ymin.min(ys);
        ymax = ymax.max(ys);
    }
    let n = items.len();
    let nx = ((xmax - xmin) / cutoff).floor() as usize + 1;
    let ny = ((ymax - ymin) / cutoff).floor() as usize + 1;
    let is_own = |k: u32| own.contains(&(k as usize));
    // (The fallback below, which tries every item.) A candidate of a lower block (every
    // index below the block's), or of the block itself below the probe: one test.
    let below = if with_own { u32::MAX } else { own.start as u32 };
    let takes = |kb: u32, ka: u32| (kb < ka) & (kb < below);
    let mut push = |lo: u32, hi: u32, shift: f64| {
        pi.push(lo);
        pj.push(hi);
        shifts.push(shift);
    };
    if !(xmin.is_finite() && ymin.is_finite() && xmax.is_finite() && ymax.is_finite()) || nx.saturating_mul(ny) > 4 * n + 64 {
        // Every candidate against every sub-grain of the block, by higher index.
        for a in 0..n {
            let (xa, ya, ka, sa) = items[a];
            if !is_own(ka) {
                continue;
            }
            for &(xb, yb, kb, sb) in items.iter() {
                let (dx, dy) = (xb - xa, yb - ya);
                if takes(kb, ka) && dx * dx + dy * dy < c2 {
                    push(kb, ka, sb - sa);
                }
            }
        }
        return;
    }
    let ncell = nx * ny;
    let nlow = n - own.len();
    let StripScratch { sorted, shift, cell_start, cursor, cell_of, own_sorted, own_shift, own_start, own_slot, .. } = scratch;
    let (nxf, nyf) = ((nx - 1) as f64, (ny - 1) as f64);
    cell_of.clear();
    for &(xs, ys, _, _) in items.iter() {
        let cx = ((xs - xmin) / cutoff).max(0.0).min(nxf) as usize;
        let cy = ((ys - ymin) / cutoff).max(0.0).min(nyf) as usize;
        cell_of.push((cx as u32, cy as u32));
    }
    // Two grids over the same cells: the lower blocks' sub-grains and the block's own. In each
    // cell the sub-grains keep the order of `items`, which is by index.
    bin(&items[..nlow], &cell_of[..nlow], ny, ncell, cell_start, cursor, sorted, shift, None);
    bin(&items[nlow..], &cell_of[nlow..], ny, ncell, own_start, cursor, own_sorted, own_shift, Some(own_slot));
    // The block's sub-grains by index (the last `own.len()` items). Each takes the lower
    // blocks' sub-grains in its 3 × 3 cells, and (with `with_own`) the block's own in half of
    // them: its own cell up to itself (the lower indices: a cell is in index order), the cell
    // above and the three of the next column, so that each pair of the block is tried once,
    // from the lower cell of the two. Every candidate is written at slot m and m advanced by
    // whether it is a pair (branch free: the test is unpredictable).
    for u in 0..own.len() {
        let t = nlow + u;
        let (xa, ya, ka, sa) = items[t];
        let (cx, cy) = (cell_of[t].0 as usize, cell_of[t].1 as usize);
        let (r0, r1) = (cy.saturating_sub(1), (cy + 1).min(ny - 1));
        let mut low = [(0usize, 0usize); 3];
        let mut room = 0;
        for (slot, ex) in low.iter_mut().zip(cx.saturating_sub(1)..=(cx + 1).min(nx - 1)) {
            *slot = (cell_start[ex * ny + r0] as usize, cell_start[ex * ny + r1 + 1] as usize);
            room += slot.1 - slot.0;
        }
        let mut mine = [(0usize, 0usize); 3];
        if with_own {
            let c = cx * ny + cy;
            mine[0] = (own_start[c] as usize, own_slot[u] as usize);
            if cy + 1 < ny {
                mine[1] = (own_start[c + 1] as usize, own_start[c + 2] as usize);
            }
            if cx + 1 < nx {
                let e = (cx + 1) * ny;
                mine[2] = (own_start[e + r0] as usize, own_start[e + r1 + 1] as usize);
            }
            room += mine.iter().map(|r| r.1 - r.0).sum::<usize>();
        }
        pi.reserve(room);
        pj.reserve(room);
        shifts.reserve(room);
        let m0 = pi.len();
        let (si, sj, ss) = (&mut pi.spare_capacity_mut()[..room], &mut pj.spare_capacity_mut()[..room], &mut shifts.spare_capacity_mut()[..room]);
        let mut m = 0;
        for &(lo, hi) in &low {
            for b in lo..hi {
                let (xb, yb, kb) = sorted[b];
                let (dx, dy) = (xb - xa, yb - ya);
                // m < room: one slot per candidate at most. (Every lower index is below the
                // block's.)
                si[m].write(kb);
                sj[m].write(ka);
                ss[m].write(shift[b] - sa);
                m += (dx * dx + dy * dy < c2) as usize;
            }
        }
        for &(lo, hi) in &mine {
            for b in lo..hi {
                let (xb, yb, kb) = own_sorted[b];
                let (dx, dy) = (xb - xa, yb - ya);
                let (sb, up) = (own_shift[b], kb > ka);
                si[m].write(if up { ka } else { kb });
                sj[m].write(if up { kb } else { ka });
                ss[m].write(if up { sa - sb } else { sb - sa });
                m += (dx * dx + dy * dy < c2) as usize;
            }
        }
        // SAFETY: the first m ≤ room spare slots of each were written above.
        unsafe {
            pi.set_len(m0 + m);
            pj.set_len(m0 + m);
            shifts.set_len(m0 + m);
        }
    }
}

/// Bin `items` (with their cells `cell_of`, column-major in `ncell` cells of `ny` rows): the
/// cells' starts in `start` (`ncell` + 1 of them), the items in cell order, each cell's in
/// the order given, in `sorted` and `shift`; with `slot`, each item's place in `sorted`.
#[allow(clippy::too_many_arguments)]
fn bin(
    items: &[(f64, f64, u32, f64)],
    cell_of: &[(u32, u32)],
    ny: usize,
    ncell: usize,
    start: &mut Vec<u32>,
    cursor: &mut Vec<u32>,
    sorted: &mut Vec<(f64, f64, u32)>,
    shift: &mut Vec<f64>,
    mut slot: Option<&mut Vec<u32>>,
) {
    let cell = |t: usize| cell_of[t].0 as usize * ny + cell_of[t].1 as usize;
    start.clear();
    start.resize(ncell + 1, 0);
    for t in 0..items.len() {
        start[cell(t) + 1] += 1;
    }
    let mut acc = 0;
    for v in start.iter_mut() {
        acc += *v;
        *v = acc;
    }
    sorted.clear();
    sorted.resize(items.len(), (0.0, 0.0, 0));
    shift.clear();
    shift.resize(items.len(), 0.0);
    if let Some(s) = slot.as_deref_mut() {
        s.clear();
        s.resize(items.len(), 0);
    }
    cursor.clear();
    cursor.extend_from_slice(&start[..ncell]);
    for (t, &(xs, ys, k, s)) in items.iter().enumerate() {
        let c = cell(t);
        let at = cursor[c] as usize;
        sorted[at] = (xs, ys, k);
        shift[at] = s;
        if let Some(v) = slot.as_deref_mut() {
            v[t] = at as u32;
        }
        cursor[c] += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::neighbors::brute_force_into;
    use crate::sim::rng::SplitMix64;

    /// The pairs of every block's list (and the seam's), gathered, are the pairs of the
    /// brute-force list whose indices lie in the same or neighbouring blocks, with the same
    /// shifts; here that is every pair (the pile is numbered in x order).
    #[test]
    fn block_lists_are_the_brute_force_pairs() {
        let mut rng = SplitMix64::new(11);
        let (width, cutoff, b) = (40.0, 1.3, 32usize);
        for spread in [false, true] {
            // Grains on a jittered lattice 8 high, numbered in x order; some strayed outside
            // [0, Λ) (as between an order-free world's wraps) and, with `spread`, one thrown
            // far above (the brute-force branch).
            let mut pts: Vec<(f64, f64)> = Vec::new();
            for c in 0..(width / 0.9) as usize {
                for r in 0..8 {
                    pts.push((c as f64 * 0.9 + 0.3 * rng.uniform() - 0.4, r as f64 * 0.9 + 0.3 * rng.uniform()));
                }
            }
            pts.sort_by(|p, q| p.0.total_cmp(&q.0));
            pts.last_mut().unwrap().0 = width + 0.2;
            if spread {
                let n = pts.len();
                pts[40].1 = 500.0;
                pts[n - 3].1 = 300.0;
            }
            let (x, y): (Vec<f64>, Vec<f64>) = pts.into_iter().unzip();
            assert!(x[0] < 0.0 && *x.last().unwrap() >= width);
            let n = x.len();
            let (mut wi, mut wj, mut ws) = (Vec::new(), Vec::new(), Vec::new());
            brute_force_into(&x, &y, &(0..n as u32).collect::<Vec<_>>(), width, cutoff, &mut wi, &mut wj, &mut ws);
            let mut want: Vec<(u32, u32, i64)> = wi.iter().zip(&wj).zip(&ws).map(|((&i, &j), &s)| (i, j, s.round() as i64)).collect();
            want.sort_unstable();
            let nb = n.div_ceil(b);
            let blk = |k: usize| k * b..((k + 1) * b).min(n);
            let mut scratch = StripScratch::default();
            let (mut gi, mut gj, mut gs) = (Vec::new(), Vec::new(), Vec::new());
            for k in 0..nb {
                let lower: Vec<Range<usize>> = if k == 0 { vec![] } else { vec![blk(k - 1)] };
                let before = gj.len();
                block_pairs(&x, &y, blk(k), &lower, true, width, cutoff, &mut scratch, &mut gi, &mut gj, &mut gs);
                assert!(gi[before..].iter().zip(&gj[before..]).all(|(&i, &j)| i < j && blk(k).contains(&(j as usize))), "block {k}: a pair's higher index outside the block");
            }
            // The seam: the last block's pairs with block 0.
            block_pairs(&x, &y, blk(nb - 1), &[blk(0)], false, width, cutoff, &mut scratch, &mut gi, &mut gj, &mut gs);
            let mut got: Vec<(u32, u32, i64)> = gi.iter().zip(&gj).zip(&gs).map(|((&i, &j), &s)| (i, j, s.round() as i64)).collect();
            got.sort_unstable();
            let seam = got.iter().filter(|p| p.2 != 0).count();
            // (Each pair once: no list repeats another's.)
            assert_eq!(got, want, "spread {spread}");
            assert!(seam > 5 && want.len() > 3 * n / 2, "spread {spread}: {seam} seam pairs, {} pairs", want.len());
        }
    }
}
