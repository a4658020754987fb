//! A vectorised pre-filter for "has any grain left its x range?", shared by the drift's and
//! the event detector's cell-crossing checks, which run every 0.01 time units and almost
//! always find every grain inside its cell.
//!
//! Each grain's range is kept in the box frame (x wrapped into [0, Λ)) for the periodic image
//! it had when the range was set, narrowed by [`MARGIN`] at both ends. One pass over the grains
//! (integer XORs of the images and comparisons, no conversion of the image count) then names
//! the grains that may be outside their range, or have changed image; the caller runs its
//! exact test on the unwrapped x of those only. The filter is conservative: a grain inside
//! the narrowed box-frame range is inside the exact range, whatever the rounding of
//! x + image · Λ (far below the margin), for closed and half-open ranges alike.

/// How much narrower the box-frame range is than the exact one (far above the rounding of
/// x + image · Λ, far below any grain's motion in a step).
pub const MARGIN: f64 = 1e-7;

/// Per-grain box-frame ranges and the images they were set for (scratch derived from the
/// observer's exact ranges: not saved in checkpoints, rebuilt after a restore).
#[derive(Clone, Debug, Default)]
pub struct RangeFilter {
    lo: Vec<f64>,
    hi: Vec<f64>,
    image: Vec<i64>,
}

impl RangeFilter {
    /// Forget every range (they are set again before the next use).
    pub fn clear(&mut self) {
        self.lo.clear();
        self.hi.clear();
        self.image.clear();
    }

    /// Whether it holds a range for each of `n` grains.
    pub fn covers(&self, n: usize) -> bool {
        self.lo.len() == n && self.hi.len() == n && self.image.len() == n
    }

    /// Room for `n` grains (new entries must be set before use).
    pub fn resize(&mut self, n: usize) {
        self.lo.resize(n, 0.0);
        self.hi.resize(n, 0.0);
        self.image.resize(n, 0);
    }

    /// Grain g's exact unwrapped range (lo, hi), for its current `image` in a box of `width`.
    pub fn set(&mut self, g: usize, (lo, hi): (f64, f64), image: i64, width: f64) {
        let off = image as f64 * width;
        self.lo[g] = lo - off + MARGIN;
        self.hi[g] = hi - off - MARGIN;
        self.image[g] = image;
    }

    /// The image grain g's range was set for.
    pub fn image(&self, g: usize) -> i64 {
        self.image[g]
    }

    /// Conservatively, the grains (box-frame x, periodic image) that may lie outside their
    /// range or have changed image since it was set, in increasing order, into `out` (cleared
    /// first): every grain when it holds no range for each of them. Chunks of grains are
    /// tested in one vectorised pass each (integer ORs of XORs and of the comparisons' bits:
    /// baseline x86-64 has no 64-bit integer compare in SIMD), and only a chunk with a flag is
    /// looked at grain by grain, so that a caller's exact test runs on a few grains instead of
    /// all of them whenever one has moved.
    pub fn flagged_into(&self, x: &[f64], image: &[i64], out: &mut Vec<u32>) {
        out.clear();
        let n = x.len();
        if !self.covers(n) || image.len() != n {
            out.extend(0..n as u32);
            return;
        }
        let (lo, hi, fim) = (&self.lo[..n], &self.hi[..n], &self.image[..n]);
        let flag = |k: usize| ((image[k] ^ fim[k]) != 0) | (x[k] < lo[k]) | (x[k] >= hi[k]);
        const CHUNK: usize = 16;
        let mut k0 = 0;
        while k0 < n {
            let k1 = (k0 + CHUNK).min(n);
            let any = if k1 - k0 == CHUNK {
                // Fixed-length chunk: unrolled and vectorised.
                fn c<T>(v: &[T], k0: usize) -> &[T; CHUNK] {
                    v[k0..k0 + CHUNK].try_into().unwrap()
                }
                let (xs, ls, hs, is, fs) = (c(x, k0), c(lo, k0), c(hi, k0), c(image, k0), c(fim, k0));
                let (mut moved, mut outside) = (0u64, 0u64);
                for k in 0..CHUNK {
                    moved |= (is[k] ^ fs[k]) as u64;
                    outside |= ((xs[k] < ls[k]) | (xs[k] >= hs[k])) as u64;
                }
                (moved | outside) != 0
            } else {
                (k0..k1).any(flag)
            };
            if any {
                out.extend((k0..k1).filter(|&k| flag(k)).map(|k| k as u32));
            }
            k0 = k1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flagged(f: &RangeFilter, x: &[f64], image: &[i64]) -> Vec<u32> {
        let mut out = Vec::new();
        f.flagged_into(x, image, &mut out);
        out
    }

    #[test]
    fn flags_leaving_grains_and_image_changes_only() {
        let width = 20.0;
        let mut f = RangeFilter::default();
        assert_eq!(flagged(&f, &[1.0], &[0]), [0], "no range yet");
        f.resize(2);
        // Grain 0 in [1, 2) at image 0; grain 1 in [41, 42) unwrapped, at image 2 (box x 1.5).
        f.set(0, (1.0, 2.0), 0, width);
        f.set(1, (41.0, 42.0), 2, width);
        assert!(flagged(&f, &[1.5, 1.5], &[0, 2]).is_empty());
        assert_eq!(flagged(&f, &[2.0, 1.5], &[0, 2]), [0], "at the half-open end");
        assert_eq!(flagged(&f, &[0.99, 1.5], &[0, 2]), [0]);
        assert_eq!(flagged(&f, &[1.5, 1.5], &[0, 1]), [1], "image changed");
        assert_eq!(flagged(&f, &[1.5, 1.0 + 0.5 * MARGIN], &[0, 2]), [1], "within the margin");
        assert_eq!(f.image(1), 2);
    }

    #[test]
    fn flagged_lists_the_grains_in_every_chunk() {
        let width = 20.0;
        let mut f = RangeFilter::default();
        assert_eq!(flagged(&f, &[1.0, 2.0], &[0, 0]), [0, 1], "no range yet: every grain");
        // 40 grains (two full chunks and a partial one), each in [g/4, g/4 + 1) at image 0.
        let n = 40;
        f.resize(n);
        for g in 0..n {
            f.set(g, (g as f64 / 4.0, g as f64 / 4.0 + 1.0), 0, width);
        }
        let mut x: Vec<f64> = (0..n).map(|g| g as f64 / 4.0 + 0.5).collect();
        let mut image = vec![0i64; n];
        assert!(flagged(&f, &x, &image).is_empty());
        x[3] += 0.6;
        x[17] -= 0.6;
        image[39] = 1;
        assert_eq!(flagged(&f, &x, &image), [3, 17, 39]);
    }
}
