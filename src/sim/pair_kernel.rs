//! The arithmetic of the pair stage's contacts, a chunk of pairs at a time.
//!
//! The pair stage (`World::pair_forces_ec`) runs over the pairs the filter found in contact
//! or leaving contact. Each contact's force needs a square root and two divisions, which a
//! loop of one pair at a time issues one by one. Here the separations and relative
//! velocities of up to [`CHUNK`] pairs are first gathered into arrays, then
//! [`contact_terms`] computes every pair's distance, force, normal speed and dashpot part in
//! one loop over those arrays, which the compiler vectorises (two pairs per instruction on
//! the baseline, four with AVX2, chosen at run time as in `sim::simd`). The sums into the
//! sub-grains and the contact-event bookkeeping then follow in list order, one pair at a
//! time, as before.
//!
//! The same bits as the one-pair-at-a-time loop: each lane does the same IEEE operations in
//! the same order as `ContactLaw::force_along` (Rust never contracts a multiply and an add
//! into an FMA), and the sums are made in the same order. A test compares the two on random
//! pairs, and the state hashes of whole runs are unchanged.

use super::simd::dispatch;
use crate::model::force::ContactLaw;

/// Pairs per chunk: eleven arrays of this many f64 (11 KiB) stay in the L1 cache.
pub(crate) const CHUNK: usize = 128;

/// One chunk's inputs (separation r = r_i − r_j with its shift, relative velocity v_i − v_j)
/// and outputs (d², d, v·n, the force on i and its dashpot part, as `contact_events::Mem`
/// keeps it).
#[derive(Clone, Debug)]
pub(crate) struct PairChunk {
    pub rx: [f64; CHUNK],
    pub ry: [f64; CHUNK],
    pub vx: [f64; CHUNK],
    pub vy: [f64; CHUNK],
    pub d2: [f64; CHUNK],
    pub d: [f64; CHUNK],
    pub vn: [f64; CHUNK],
    pub fx: [f64; CHUNK],
    pub fy: [f64; CHUNK],
    pub damp_x: [f64; CHUNK],
    pub damp_y: [f64; CHUNK],
}

impl Default for PairChunk {
    fn default() -> Self {
        let z = [0.0; CHUNK];
        PairChunk { rx: z, ry: z, vx: z, vy: z, d2: z, d: z, vn: z, fx: z, fy: z, damp_x: z, damp_y: z }
    }
}

dispatch! {
/// For the first `n` (≤ [`CHUNK`]) entries: d² = r·r, d = √d², n = r/d, v·n, the force
/// `law.force_along(n, d, v)` and its dashpot part F − k m (R − d) n. Meaningful where
/// d² < R² (elsewhere computed all the same, and not used).
pub(crate) fn contact_terms(c: &mut PairChunk, n: usize, law: ContactLaw) {
    let n = n.min(CHUNK);
    let (km, range, gsm) = (law.km, law.range, law.gsm);
    let gd = law.gm - law.gsm;
    for h in 0..n {
        let (rx, ry, vx, vy) = (c.rx[h], c.ry[h], c.vx[h], c.vy[h]);
        let d2 = rx * rx + ry * ry;
        let d = d2.sqrt();
        let (nx, ny) = (rx / d, ry / d);
        // `ContactLaw::force_along`, term by term.
        let vn = vx * nx + vy * ny;
        let fn_ = km * (range - d) - gd * vn;
        let (fx, fy) = (fn_ * nx - gsm * vx, fn_ * ny - gsm * vy);
        let el = km * (range - d);
        c.d2[h] = d2;
        c.d[h] = d;
        c.vn[h] = vn;
        c.fx[h] = fx;
        c.fy[h] = fy;
        c.damp_x[h] = fx - el * nx;
        c.damp_y[h] = fy - el * ny;
    }
}
}

/// A chunk's forces in the units of the order-free sums (`sim::fixed`), for the fixed-point
/// pair stage: [`quantize_forces`] fills them from a [`PairChunk`] that [`contact_terms`]
/// filled. (Apart from `PairChunk`, and filled in a pass of its own, so that the float pair
/// stage, which `contact_terms` serves too, compiles as it did: with the quantisation in
/// `contact_terms`' loop, the 10³ pile's float step ran 3.5 more instructions per
/// sub-grain-step; docs/PERFORMANCE.md, twenty-fifth and twenty-sixth sessions.)
#[derive(Clone, Debug)]
pub(crate) struct Quantized {
    pub qx: [i64; CHUNK],
    pub qy: [i64; CHUNK],
}

impl Default for Quantized {
    fn default() -> Self {
        Quantized { qx: [0; CHUNK], qy: [0; CHUNK] }
    }
}

dispatch! {
/// For the first `n` (≤ [`CHUNK`]) pairs of `c`: the force quantised for the order-free
/// sums (`fixed::quantize`, into `q`); true if the force of some contact (d² < `r2`) is out
/// of the sums' range (`fixed::in_range`). The same values as quantising and checking each
/// contact's force in the pair loop, a chunk at a time in one vectorised loop instead.
pub(crate) fn quantize_forces(c: &PairChunk, q: &mut Quantized, n: usize, r2: f64) -> bool {
    use super::fixed::{in_range, quantize};
    let n = n.min(CHUNK);
    // (An integer or: a `bool` or-ed per element would not vectorise.)
    let mut bad = 0u64;
    for h in 0..n {
        let (fx, fy) = (c.fx[h], c.fy[h]);
        q.qx[h] = quantize(fx);
        q.qy[h] = quantize(fy);
        bad |= ((c.d2[h] < r2) & !(in_range(fx) & in_range(fy))) as u64;
    }
    bad != 0
}
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::params::ModelParams;
    use crate::sim::rng::SplitMix64;

    /// The chunk gives the bits of the one-pair arithmetic it replaces (the stage's code
    /// before: `force_along` on n = r/d, the memory's v·n and dashpot part), on both the
    /// baseline and the AVX2 copies, for pairs in and out of contact, at full and partial
    /// chunks.
    #[test]
    fn chunk_terms_are_the_one_pair_terms() {
        let law = ContactLaw::pair(&ModelParams::default());
        let mut rng = SplitMix64::new(5);
        let was = crate::sim::simd::avx2();
        for wide in [false, true] {
            crate::sim::simd::set(wide);
            for n in [1, 3, 4, 77, CHUNK] {
                let mut c = PairChunk::default();
                for h in 0..n {
                    let u = |rng: &mut SplitMix64| rng.uniform() * 2.0 - 1.0;
                    c.rx[h] = u(&mut rng) * law.range;
                    c.ry[h] = u(&mut rng) * law.range;
                    c.vx[h] = u(&mut rng);
                    c.vy[h] = u(&mut rng);
                }
                contact_terms(&mut c, n, law);
                for h in 0..n {
                    let (rx, ry, vx, vy) = (c.rx[h], c.ry[h], c.vx[h], c.vy[h]);
                    let d2 = rx * rx + ry * ry;
                    let d = d2.sqrt();
                    let (nx, ny) = (rx / d, ry / d);
                    let (fx, fy) = law.force_along(nx, ny, d, vx, vy);
                    let el = law.km * (law.range - d);
                    let want = [d2, d, vx * nx + vy * ny, fx, fy, fx - el * nx, fy - el * ny];
                    let got = [c.d2[h], c.d[h], c.vn[h], c.fx[h], c.fy[h], c.damp_x[h], c.damp_y[h]];
                    for (w, g) in want.iter().zip(&got) {
                        assert_eq!(w.to_bits(), g.to_bits(), "pair {h} of {n}, wide {wide}");
                    }
                }
            }
        }
        crate::sim::simd::set(was);
    }
}
