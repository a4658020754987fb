//! Order-free sums of contact forces and impulses, for large monomer scenes.
//!
//! A floating-point sum depends on the order of its terms, so a step that visits the pairs in
//! another order (another list order, or a time-skewed schedule that runs strips of the box
//! several steps ahead of others) would round the force sums otherwise. Here each term is
//! rounded once to a multiple of 2⁻³⁶ (nearest, ties to even) and the sums are kept as
//! integers: integer addition is associative, so a sub-grain's sum is the same for any order
//! of its terms, and the pair terms of i and j cancel exactly (momentum is conserved to the
//! bit). The same idea as AMBER's SPFP fixed-point force accumulation on GPUs.
//!
//! Accuracy: a term moves by at most 2⁻³⁷ ≈ 7.3·10⁻¹² (simulation force units) against the
//! exact one, where a typical contact force is 10⁻² … 1: far below the integrator's error at
//! any dt the accuracy study uses. Range: every term must satisfy |f| < [`LIMIT`] = 2¹⁴
//! (sixteen thousand times a grain's weight at the paper's g = 0.05 would be 800; the paper's
//! spring of 20 at a whole diameter of overlap gives 20). A term outside it (or not finite)
//! is a blown-up state: the step stops with an error instead of wrapping silently.
//!
//! Storage: a sum lives in the `f64` slot of the sub-grain's force (or impulse) array as the
//! bits of its `i64` (0.0 is the integer 0), from the stage that zeroes the forces to the one
//! that reads them, which turns it back into the `f64` value ([`value`]) in place. No other
//! code reads the slots in between.

/// 2³⁶: one unit of the sums is 2⁻³⁶.
pub const SCALE: f64 = (1u64 << 36) as f64;
const INV_SCALE: f64 = 1.0 / SCALE;
/// Every term must be smaller than this in magnitude (2¹⁴; then |f| 2³⁶ < 2⁵⁰, inside the
/// exact range of the rounding below, and a sum of thousands of terms fits in an `i64`).
pub const LIMIT: f64 = 16384.0;
/// 1.5·2⁵²: adding it to a value of magnitude below 2⁵¹ rounds it to an integer (nearest,
/// ties to even: the current rounding mode), held in the low mantissa bits.
const MAGIC: f64 = 6755399441055744.0;

/// `f` in units of 2⁻³⁶, rounded to the nearest integer; exact negation: q(−f) = −q(f).
/// Only meaningful where [`in_range`] holds.
#[inline(always)]
pub fn quantize(f: f64) -> i64 {
    ((f * SCALE + MAGIC).to_bits() as i64).wrapping_sub(MAGIC.to_bits() as i64)
}

/// Whether `f` may be summed: finite and |f| < [`LIMIT`].
#[inline(always)]
pub fn in_range(f: f64) -> bool {
    f.abs() < LIMIT
}

/// Add `q` to the sum held in `slot`.
#[inline(always)]
pub fn add(slot: &mut f64, q: i64) {
    *slot = f64::from_bits((slot.to_bits() as i64).wrapping_add(q) as u64);
}

/// The value of the sum held in `slot`.
#[inline(always)]
pub fn value(slot: f64) -> f64 {
    (slot.to_bits() as i64) as f64 * INV_SCALE
}

/// Bits of `MAGIC` (1.5·2⁵²): as integers, `MAGIC_BITS + q` for −2⁵¹ ≤ q < 2⁵¹ are the bits
/// of the double `MAGIC + q` (the sum stays inside the mantissa).
const MAGIC_BITS: i64 = 0x4338_0000_0000_0000;

/// Whether every sum whose [`small_word`]s were or-ed into `acc` is small (−2⁵¹ ≤ q < 2⁵¹):
/// then [`value_small`] gives their values.
#[inline(always)]
pub fn all_small(acc: u64) -> bool {
    acc >> 52 == 0
}

/// `slot`'s sum offset by 2⁵¹, as unsigned: below 2⁵² exactly when −2⁵¹ ≤ q < 2⁵¹ (a sum
/// below −2⁵¹ wraps to a huge value), so that or-ing these tests a whole block at once
/// ([`all_small`]) in a loop that vectorises.
#[inline(always)]
pub fn small_word(slot: f64) -> u64 {
    (slot.to_bits() as i64).wrapping_add(1 << 51) as u64
}

/// The or of every slot's [`small_word`]: [`all_small`] of it (or-ed with other arrays')
/// says whether [`value_small`] gives all their values.
#[inline(always)]
pub fn small_words(slots: &[f64]) -> u64 {
    slots.iter().fold(0u64, |a, &v| a | small_word(v))
}

/// [`value`] for a small sum (−2⁵¹ ≤ q < 2⁵¹, [`all_small`]) by integer and floating-point
/// additions that vectorise (AVX2 has no conversion of 64-bit integers): (MAGIC + q) − MAGIC
/// is q exactly, as `q as f64` is, so the same bits.
#[inline(always)]
pub fn value_small(slot: f64) -> f64 {
    (f64::from_bits((slot.to_bits() as i64).wrapping_add(MAGIC_BITS) as u64) - MAGIC) * INV_SCALE
}

/// Every slot's sum turned into its value, in place.
pub fn to_values(slots: &mut [f64]) {
    for v in slots {
        *v = value(*v);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounds_to_nearest_and_negates_exactly() {
        let u = 1.0 / SCALE;
        // Hand-derived: 2.5 units rounds to 2 (tie to even), 3.5 to 4, 0.49 to 0, 0.51 to 1.
        for (f, q) in [(2.5 * u, 2), (3.5 * u, 4), (0.49 * u, 0), (0.51 * u, 1), (1.0, 1 << 36), (0.0, 0)] {
            assert_eq!(quantize(f), q, "{f}");
            assert_eq!(quantize(-f), -q, "{f}");
        }
        let mut s = 0.0;
        for f in [0.3, -1.7, 1e-3, 5000.0] {
            let before = value(s);
            add(&mut s, quantize(f));
            assert!((value(s) - before - f).abs() <= 0.5 * u * (1.0 + 1e-9), "{f}");
        }
    }

    #[test]
    fn sums_do_not_depend_on_the_order() {
        let terms: Vec<f64> = (0..200).map(|k| ((k * 7919) % 1013) as f64 * 1e-3 - 0.5).collect();
        let sum = |ts: &mut dyn Iterator<Item = &f64>| {
            let mut s = 0.0;
            for &t in ts {
                add(&mut s, quantize(t));
            }
            s.to_bits()
        };
        let fwd = sum(&mut terms.iter());
        assert_eq!(fwd, sum(&mut terms.iter().rev()));
        assert_eq!(fwd, sum(&mut terms.iter().step_by(2).chain(terms.iter().skip(1).step_by(2))));
        // The floating-point sums of these orders differ (so the test above is not empty).
        let f: f64 = terms.iter().sum();
        let g: f64 = terms.iter().rev().sum();
        let h: f64 = terms.iter().step_by(2).chain(terms.iter().skip(1).step_by(2)).sum();
        assert!(f.to_bits() != g.to_bits() || f.to_bits() != h.to_bits());
    }

    #[test]
    fn small_sums_take_the_same_value_by_the_vector_path() {
        let edge = (1i64 << 51) - 1;
        for q in [0i64, 1, -1, 2, -3, 1 << 36, -(1 << 36), 123_456_789_012, -987_654_321_098, 1 << 50, -(1 << 50), edge, -edge, -edge - 1] {
            let slot = f64::from_bits(q as u64);
            assert!(all_small(small_word(slot)), "{q}");
            assert_eq!(value_small(slot).to_bits(), value(slot).to_bits(), "{q}");
        }
        // Sums from 2⁵¹ up and below −2⁵¹ are not small (the exact path takes them).
        for q in [1i64 << 51, -(1i64 << 51) - 1, 1 << 52, -(1 << 60), i64::MAX, i64::MIN] {
            assert!(!all_small(small_word(f64::from_bits(q as u64))), "{q}");
        }
        // Or-ed: one large sum among small ones is seen.
        let acc = [3i64, -5, 1 << 51, 7].iter().fold(0u64, |a, &q| a | small_word(f64::from_bits(q as u64)));
        assert!(!all_small(acc));
    }

    #[test]
    fn the_range_excludes_non_finite_and_large_terms() {
        assert!(in_range(LIMIT * 0.999) && in_range(-LIMIT * 0.999));
        assert!(!in_range(LIMIT) && !in_range(f64::NAN) && !in_range(f64::INFINITY));
        // The largest term still rounds exactly (|f| 2³⁶ < 2⁵¹).
        let f = LIMIT - 1.0 / SCALE;
        assert_eq!(quantize(f) as f64, f * SCALE);
    }
}
