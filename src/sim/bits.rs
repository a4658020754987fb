//! Sets of small indices as bits in 64-bit words: index k is bit k % 64 of word k / 64. The
//! core keeps two such sets that observers and the pair filter read every step: the grains
//! touching the base (`World::touch`) and the pairs in contact (`World::pair_active`).

/// Words for `n` indices.
pub fn words(n: usize) -> usize {
    n.div_ceil(64)
}

/// Whether k is in the set.
#[inline(always)]
pub fn get(w: &[u64], k: usize) -> bool {
    w[k / 64] >> (k % 64) & 1 == 1
}

#[inline(always)]
pub fn set(w: &mut [u64], k: usize) {
    w[k / 64] |= 1 << (k % 64);
}

#[inline(always)]
pub fn clear(w: &mut [u64], k: usize) {
    w[k / 64] &= !(1 << (k % 64));
}

/// `out` as the set of the indices whose flag is true (resized to fit them).
pub fn fill_from(out: &mut Vec<u64>, flags: impl ExactSizeIterator<Item = bool>) {
    out.clear();
    out.resize(words(flags.len()), 0);
    for (k, f) in flags.enumerate() {
        out[k / 64] |= (f as u64) << (k % 64);
    }
}

/// One flag per index 0..n.
pub fn to_bools(w: &[u64], n: usize) -> Vec<bool> {
    (0..n).map(|k| get(w, k)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bits_round_trip_across_words() {
        let flags: Vec<bool> = (0..131).map(|k| k % 3 == 0 || k == 64 || k == 130).collect();
        let mut w = Vec::new();
        fill_from(&mut w, flags.iter().copied());
        assert_eq!(w.len(), 3);
        assert_eq!(to_bools(&w, 131), flags);
        set(&mut w, 1);
        clear(&mut w, 0);
        assert!(get(&w, 1) && !get(&w, 0) && get(&w, 64));
        // Nothing beyond the last index.
        assert_eq!(w[2] >> (131 % 64), 0);
    }
}
