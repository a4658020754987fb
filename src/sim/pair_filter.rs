//! The first pass of the pair stage: which listed pairs are in contact (d² < r²) or were at
//! the last step (their memory is active: a bit per pair, `World::pair_active`), as their
//! indices in list order.
//!
//! Two copies of the same test: a scalar loop, and with AVX2 four pairs at a time (the
//! positions loaded one by one into vectors, the four indices written at once and the count
//! advanced by how many passed). Both compute d² with the same operations in the same order, that is
//! (x_i − x_j + shift)² plus (y_i − y_j)², and compare it the same way (false for NaN), so
//! they list the same pairs; `sim::simd` chooses at run time and a test compares them on
//! random lists.

use std::mem::MaybeUninit;

/// Write the indices p of the pairs (i[p], j[p]) with d² < r2 or bit p of `active`
/// (`sim::bits`) into `room`, in order; return how many. All slices have the list's length
/// but `x`, `y` and `active` (a bit per pair). `shift` None: every shift is +0.0, not read
/// (the constant 0.0 is added instead: the same bits, a stream fewer).
///
/// Panics unless every index is below `bound` ≤ the length of `x` and `y` (the caller
/// passes the neighbour list's bound, so the pairs are not checked one by one), and
/// `room` holds a slot per pair.
#[allow(clippy::too_many_arguments)]
pub(crate) fn contacts_into(
    room: &mut [MaybeUninit<u32>],
    i: &[u32],
    j: &[u32],
    shift: Option<&[f64]>,
    active: &[u64],
    x: &[f64],
    y: &[f64],
    bound: u32,
    r2: f64,
) -> usize {
    let np = i.len();
    assert!(j.len() == np && shift.is_none_or(|s| s.len() == np) && active.len() == super::bits::words(np) && room.len() >= np);
    assert!(bound as usize <= x.len().min(y.len()) && bound <= i32::MAX as u32);
    debug_assert!(i.iter().chain(j).all(|&k| k < bound));
    let l = List { i, j, shift, active, x, y, r2 };
    #[cfg(target_arch = "x86_64")]
    if super::simd::avx2() {
        // SAFETY: AVX2 is present (avx2()); the indices are below bound ≤ len(x), len(y)
        // and fit an i32 (asserted), room has np slots.
        return unsafe { if shift.is_some() { contacts_avx2::<true>(room, &l) } else { contacts_avx2::<false>(room, &l) } };
    }
    // SAFETY: as above for the indices; m ≤ p < np ≤ room's length.
    unsafe { contacts_scalar(room, &l, 0, 0) }
}

/// The list and positions both copies read (lengths as for [`contacts_into`]).
struct List<'a> {
    i: &'a [u32],
    j: &'a [u32],
    /// None: every shift +0.0.
    shift: Option<&'a [f64]>,
    active: &'a [u64],
    x: &'a [f64],
    y: &'a [f64],
    r2: f64,
}

/// The scalar loop from pair `p0` on, with `m0` indices already written.
#[inline(always)]
unsafe fn contacts_scalar(room: &mut [MaybeUninit<u32>], l: &List, p0: usize, m0: usize) -> usize {
    let List { i, j, shift, active, x, y, r2 } = *l;
    let mut m = m0;
    for p in p0..i.len() {
        let (a, b) = (i[p] as usize, j[p] as usize);
        // SAFETY (caller): a, b < len(x), len(y); m ≤ p < room's length.
        unsafe {
            let rx = x.get_unchecked(a) - x.get_unchecked(b) + shift.map_or(0.0, |s| s[p]);
            let ry = y.get_unchecked(a) - y.get_unchecked(b);
            let keep = (rx * rx + ry * ry < r2) | super::bits::get(active, p);
            room.get_unchecked_mut(m).write(p as u32);
            m += keep as usize;
        }
    }
    m
}

/// For each 4-bit mask, the positions of its set bits in order (then padding), and their
/// number.
#[cfg(target_arch = "x86_64")]
const PACK: [([i32; 4], u8); 16] = {
    let mut t = [([0i32; 4], 0u8); 16];
    let mut b = 0;
    while b < 16 {
        let mut n = 0;
        let mut k = 0i32;
        while k < 4 {
            if b & (1 << k) != 0 {
                t[b].0[n] = k;
                n += 1;
            }
            k += 1;
        }
        t[b].1 = n as u8;
        b += 1;
    }
    t
};

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn contacts_avx2<const SHIFT: bool>(room: &mut [MaybeUninit<u32>], l: &List) -> usize {
    let List { i, j, shift, active, x, y, r2 } = *l;
    use std::arch::x86_64::*;
    let np = i.len();
    let r2v = _mm256_set1_pd(r2);
    let (xp, yp) = (x.as_ptr(), y.as_ptr());
    let out = room.as_mut_ptr() as *mut u32;
    let mut m = 0usize;
    let mut p = 0usize;
    while p + 4 <= np {
        // SAFETY: p + 4 ≤ np for the four-wide loads; the loaded indices < len(x), len(y)
        // (caller); the four slots from m ≤ p end at or before p + 4 ≤ np ≤ room's length.
        unsafe {
            // The positions by scalar loads put together: on Zen 3 four gathers per four
            // pairs cost more than the sixteen loads.
            let (ip, jp) = (i.as_ptr().add(p), j.as_ptr().add(p));
            let (a0, a1, a2, a3) = (*ip as usize, *ip.add(1) as usize, *ip.add(2) as usize, *ip.add(3) as usize);
            let (b0, b1, b2, b3) = (*jp as usize, *jp.add(1) as usize, *jp.add(2) as usize, *jp.add(3) as usize);
            let ld = |v: *const f64, k0: usize, k1: usize, k2: usize, k3: usize| {
                _mm256_set_pd(*v.add(k3), *v.add(k2), *v.add(k1), *v.add(k0))
            };
            let sh = match shift {
                Some(s) if SHIFT => _mm256_loadu_pd(s.as_ptr().add(p)),
                _ => _mm256_setzero_pd(),
            };
            let rx = _mm256_add_pd(_mm256_sub_pd(ld(xp, a0, a1, a2, a3), ld(xp, b0, b1, b2, b3)), sh);
            let ry = _mm256_sub_pd(ld(yp, a0, a1, a2, a3), ld(yp, b0, b1, b2, b3));
            let d2 = _mm256_add_pd(_mm256_mul_pd(rx, rx), _mm256_mul_pd(ry, ry));
            let near = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(d2, r2v)) as usize;
            // p is a multiple of 4: its four bits lie in one word.
            let was = (active[p / 64] >> (p % 64) & 0xF) as usize;
            let (pos, n) = PACK[near | was];
            let idx = _mm_add_epi32(_mm_loadu_si128(pos.as_ptr() as *const __m128i), _mm_set1_epi32(p as i32));
            _mm_storeu_si128(out.add(m) as *mut __m128i, idx);
            m += n as usize;
        }
        p += 4;
    }
    // SAFETY: as for the scalar path.
    unsafe { contacts_scalar(room, l, p, m) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::rng::SplitMix64;

    /// Both copies list the same pairs as the plain definition, on random lists of every
    /// length up to 41 (so every tail length) and a few over one word of active bits, with
    /// NaN positions and active memories.
    #[test]
    fn scalar_and_avx2_list_the_same_pairs() {
        let mut rng = SplitMix64::new(5);
        let n = 60;
        for np in (0usize..42).chain([64, 100, 131]) {
            for round in 0..20 {
                let mut x: Vec<f64> = (0..n).map(|_| rng.uniform() * 3.0).collect();
                let y: Vec<f64> = (0..n).map(|_| rng.uniform() * 3.0).collect();
                if round % 5 == 4 {
                    x[7] = f64::NAN;
                }
                let i: Vec<u32> = (0..np).map(|_| (rng.uniform() * 30.0) as u32).collect();
                let j: Vec<u32> = i.iter().map(|&a| a + 1 + (rng.uniform() * 29.0) as u32).collect();
                let shift: Vec<f64> = (0..np).map(|_| if rng.uniform() < 0.2 { -3.0 } else { 0.0 }).collect();
                let mem: Vec<bool> = (0..np).map(|_| rng.uniform() < 0.3).collect();
                let mut active = Vec::new();
                crate::sim::bits::fill_from(&mut active, mem.iter().copied());
                let r2 = 1.0;
                let want: Vec<u32> = (0..np)
                    .filter(|&p| {
                        let (a, b) = (i[p] as usize, j[p] as usize);
                        let rx = x[a] - x[b] + shift[p];
                        let ry = y[a] - y[b];
                        rx * rx + ry * ry < r2 || mem[p]
                    })
                    .map(|p| p as u32)
                    .collect();
                // And the same list with every shift +0.0, given as such and as None (not read).
                let zeros = vec![0.0; np];
                let want_zero: Vec<u32> = (0..np)
                    .filter(|&p| {
                        let (a, b) = (i[p] as usize, j[p] as usize);
                        let rx = x[a] - x[b] + 0.0;
                        let ry = y[a] - y[b];
                        rx * rx + ry * ry < r2 || mem[p]
                    })
                    .map(|p| p as u32)
                    .collect();
                let mut got = Vec::new();
                for wide in [false, true] {
                    crate::sim::simd::set(wide);
                    for sh in [Some(&shift[..]), Some(&zeros[..]), None] {
                        let mut room = vec![MaybeUninit::new(u32::MAX); np];
                        let m = contacts_into(&mut room, &i, &j, sh, &active, &x, &y, n as u32, r2);
                        got.push(room[..m].iter().map(|v| unsafe { v.assume_init() }).collect::<Vec<u32>>());
                    }
                }
                crate::sim::simd::set(true);
                for (w, name) in [(0, "scalar"), (3, "avx2")] {
                    assert_eq!(got[w], want, "{name}, {np} pairs");
                    assert_eq!(got[w + 1], want_zero, "{name}, {np} pairs, zero shifts");
                    assert_eq!(got[w + 2], want_zero, "{name}, {np} pairs, shifts not read");
                }
            }
        }
    }
}
