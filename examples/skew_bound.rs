//! Could time skewing make the cost per grain-step flat from 10³ to 10⁵ grains on this
//! machine (issue 6, item 3)? A stand-in for the lean monomer step, run two ways on the same
//! periodic pile, with the same sums in the same order (so the same bits, checked; the check
//! fails when the task order is broken):
//!
//! - **plain**: the step as whole-array passes, as the core does it (predict and zero the
//!   force sums; pairs; base and correct). At 10⁵ grains every pass streams its arrays from
//!   L3.
//! - **skewed, K steps at a time**: the grains cut into blocks of B consecutive indices (in x
//!   order, so narrow strips). Tile A is a wavefront: task (b, k) predicts block b to step
//!   k and zeroes its sums, runs the pairs whose higher grain is in block b, then the base and
//!   the corrector of block b − 1 (whose pairs are all done by then). Task (b, k) needs task
//!   (b − 1, k) and task (b + 1, k − 1), so the tasks run by diagonals b + k, each in
//!   ascending k, over K blocks that stay in cache for the K steps. Tile A leaves out the
//!   blocks that would need the other side of the periodic seam within the window (a
//!   region shrinking by one block a step at each end); tile B, the seam's, then finishes
//!   those steps one at a time (a share 2K/nb of the work).
//!
//! Each grain's force is three sums, each filled by one run of the list only, so that the
//! tiles' order leaves the bits alone: the pairs of its own block, those of the next block
//! (where it is the lower grain of a pair across the block boundary) and those across the
//! seam, added as ((f + g) + h). The core sums in one array in list order; a skewed core
//! step would need this split too (and its plain path with it, for large scenes).
//!
//! The pile: n monomers of diameter 1, 10 layers in a periodic box n/10 wide, on a floor
//! vibrated at Γ = 2; Hooke spring and normal dashpot (branch-free), gravity and drag. The
//! pair list (cutoff 1.3, minimum-image shifts) is rebuilt every 8 K_max steps in both runs
//! alike, untimed: only the steps are timed (a skewed core step must also meet its rebuilds,
//! which this does not model). Each pair keeps a 32-byte memory of its contact, as the core's
//! pairs do.
//!
//! ```text
//! cargo run --release --example skew_bound -- [n,n,...] [K,K,...] [B]
//! ```
//! (defaults: n = 1000, 10000, 100000; K = 1, 4, 8, 16; B = 64; K needs at least 2K + 2
//! blocks, `-` otherwise). Fastest of 5 samples of ≈ 4·10⁷ grain-steps each; × is against
//! the first n's plain step.

use std::time::Instant;

const DT: f64 = 0.005;
const KN: f64 = 20.0;
const GAMMA: f64 = 0.5;
const GRAV: f64 = 0.05;
const DRAG: f64 = 0.01;
const CUTOFF: f64 = 1.3;
const LAYERS: usize = 10;
/// Floor amplitude and angular frequency: A ω² / g = 2.
const AMP: f64 = 0.05;
const OMEGA: f64 = std::f64::consts::SQRT_2;

#[derive(Clone)]
struct Pile {
    n: usize,
    width: f64,
    x: Vec<f64>,
    y: Vec<f64>,
    vx: Vec<f64>,
    vy: Vec<f64>,
    ax: Vec<f64>,
    ay: Vec<f64>,
    // The predicted copies the force stages read (the core's sub-grain arrays).
    px: Vec<f64>,
    py: Vec<f64>,
    pvx: Vec<f64>,
    pvy: Vec<f64>,
    /// Three force sums per grain, each written by one run of the list only, so that the
    /// order the runs are made in does not change the bits: `f` from the pairs of the
    /// grain's own block (the pairs whose higher grain is in it), `g` from those of the next
    /// block (the grain is the lower one of a pair across the block boundary), `h` from the
    /// pairs across the periodic seam. The force is ((f + g) + h).
    fx: Vec<f64>,
    fy: Vec<f64>,
    gx: Vec<f64>,
    gy: Vec<f64>,
    hx: Vec<f64>,
    hy: Vec<f64>,
    /// Pairs (lower, higher grain) with the x shift of their minimum image at the build.
    pi: Vec<u32>,
    pj: Vec<u32>,
    shift: Vec<f64>,
    mem: Vec<[f64; 4]>,
    /// The pairs of block b: `prange[b]..prange[b + 1]`; the seam's: `prange[nb]..`.
    prange: Vec<usize>,
    block: usize,
    step: u64,
}

impl Pile {
    fn new(n: usize, block: usize) -> Pile {
        let cols = n / LAYERS;
        let z = vec![0.0; n];
        let mut s = Pile {
            n,
            width: cols as f64,
            x: z.clone(),
            y: z.clone(),
            vx: z.clone(),
            vy: z.clone(),
            ax: z.clone(),
            ay: z.clone(),
            px: z.clone(),
            py: z.clone(),
            pvx: z.clone(),
            pvy: z.clone(),
            fx: z.clone(),
            fy: z.clone(),
            gx: z.clone(),
            gy: z.clone(),
            hx: z.clone(),
            hy: z,
            pi: vec![],
            pj: vec![],
            shift: vec![],
            mem: vec![],
            prange: vec![],
            block,
            step: 0,
        };
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut uniform = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        // Column by column, so that index order is x order.
        for c in 0..cols {
            for r in 0..LAYERS {
                let k = c * LAYERS + r;
                s.x[k] = 0.5 + c as f64 + 0.02 * uniform();
                s.y[k] = 0.5 + r as f64 * 1.01;
                s.vx[k] = 0.05 * uniform();
                s.vy[k] = 0.05 * uniform();
            }
        }
        s.px.copy_from_slice(&s.x);
        s.py.copy_from_slice(&s.y);
        s.rebuild();
        s
    }

    fn blocks(&self) -> usize {
        self.n.div_ceil(self.block)
    }

    /// The pair list from the current positions (grains within 60 indices, around the
    /// periodic seam too: the pile keeps its x order over these runs), ordered by block,
    /// the seam's pairs last.
    fn rebuild(&mut self) {
        let (n, b, nb, w) = (self.n, self.block, self.blocks(), self.width);
        let mut pairs = vec![];
        for i in 0..n {
            for dj in 1..60.min(n) {
                let j = (i + dj) % n;
                let (lo, hi) = (i.min(j), i.max(j));
                let dx = self.x[lo] - self.x[hi];
                let shift = -w * (dx / w).round();
                let dy = self.y[lo] - self.y[hi];
                if (dx + shift).powi(2) + dy * dy < CUTOFF * CUTOFF {
                    let key = if hi / b - lo / b <= 1 {
                        hi / b
                    } else {
                        assert!(lo / b == 0 && hi / b == nb - 1, "a pair spans more than two blocks");
                        nb
                    };
                    pairs.push((key, lo as u32, hi as u32, shift));
                }
            }
        }
        // Stable: within a block, the pairs keep their order.
        pairs.sort_by_key(|p| p.0);
        self.prange.clear();
        self.prange.resize(nb + 2, 0);
        for p in &pairs {
            self.prange[p.0 + 1] += 1;
        }
        for t in 0..nb + 1 {
            self.prange[t + 1] += self.prange[t];
        }
        // In place (fresh allocations of a wide box's lists would be paged in by the timed
        // steps).
        self.pi.clear();
        self.pi.extend(pairs.iter().map(|p| p.1));
        self.pj.clear();
        self.pj.extend(pairs.iter().map(|p| p.2));
        self.shift.clear();
        self.shift.extend(pairs.iter().map(|p| p.3));
        self.mem.clear();
        self.mem.resize(pairs.len(), [0.0; 4]);
    }

    /// Grains of block b.
    fn span(&self, b: usize) -> (usize, usize) {
        (b * self.block, ((b + 1) * self.block).min(self.n))
    }

    /// Predict block b and zero its force sums.
    fn predict(&mut self, b: usize) {
        let (lo, hi) = self.span(b);
        let (h, h2) = (0.5 * DT, 0.5 * DT * DT);
        for k in lo..hi {
            self.x[k] += self.vx[k] * DT + self.ax[k] * h2;
            self.y[k] += self.vy[k] * DT + self.ay[k] * h2;
            self.px[k] = self.x[k];
            self.py[k] = self.y[k];
            self.pvx[k] = self.vx[k] + self.ax[k] * h;
            self.pvy[k] = self.vy[k] + self.ay[k] * h;
        }
        for a in [&mut self.fx, &mut self.fy, &mut self.gx, &mut self.gy, &mut self.hx, &mut self.hy] {
            a[lo..hi].fill(0.0);
        }
    }

    /// The pairs of block `b` (`b` = the number of blocks: the seam's).
    fn pairs(&mut self, b: usize) {
        if b == self.blocks() {
            self.pairs_of::<true>(b)
        } else {
            self.pairs_of::<false>(b)
        }
    }

    fn pairs_of<const SEAM: bool>(&mut self, b: usize) {
        let (p0, p1) = (self.prange[b], self.prange[b + 1]);
        let first = b * self.block;
        let n = self.n;
        let (px, py, pvx, pvy) = (&self.px[..n], &self.py[..n], &self.pvx[..n], &self.pvy[..n]);
        let (fx, fy, gx, gy) = (&mut self.fx[..n], &mut self.fy[..n], &mut self.gx[..n], &mut self.gy[..n]);
        let (hx, hy) = (&mut self.hx[..n], &mut self.hy[..n]);
        let (pi, pj, shift, mem) = (&self.pi[p0..p1], &self.pj[p0..p1], &self.shift[p0..p1], &mut self.mem[p0..p1]);
        for p in 0..pi.len() {
            let (i, j) = (pi[p] as usize, pj[p] as usize);
            assert!(i < n && j < n);
            let (dx, dy) = (px[i] - px[j] + shift[p], py[i] - py[j]);
            let r2 = dx * dx + dy * dy;
            // Without a branch on the contact (a branch on it would be learnt by heart in
            // a small pile that repeats its pattern each step, and not in a large one).
            let c = r2 < 1.0;
            let d = if c { r2.sqrt() } else { 1.0 };
            let (nx, ny) = (dx / d, dy / d);
            let vn = (pvx[i] - pvx[j]) * nx + (pvy[i] - pvy[j]) * ny;
            let f = if c { KN * (1.0 - d) - GAMMA * vn } else { 0.0 };
            let (ex, ey) = (f * nx, f * ny);
            if SEAM {
                hx[i] += ex;
                hy[i] += ey;
                hx[j] -= ex;
                hy[j] -= ey;
            } else {
                if i >= first {
                    fx[i] += ex;
                    fy[i] += ey;
                } else {
                    gx[i] += ex;
                    gy[i] += ey;
                }
                fx[j] -= ex;
                fy[j] -= ey;
            }
            let old = mem[p];
            mem[p] = if c { [d, vn, ex, ey] } else { old };
        }
    }

    /// The floor's height and velocity at step `step`'s end.
    fn floor(step: u64) -> (f64, f64) {
        let t = (step + 1) as f64 * DT;
        (AMP * (OMEGA * t).sin(), AMP * OMEGA * (OMEGA * t).cos())
    }

    /// The vibrated floor (at `yf`, moving at `vf`) and the corrector of block b.
    fn correct(&mut self, b: usize, (yf, vf): (f64, f64)) {
        let (lo, hi) = self.span(b);
        let h = 0.5 * DT;
        for k in lo..hi {
            let s = self.py[k] - yf;
            let base = if s < 0.5 { KN * (0.5 - s) - GAMMA * (self.pvy[k] - vf) } else { 0.0 };
            let anx = ((self.fx[k] + self.gx[k]) + self.hx[k]) - DRAG * self.pvx[k];
            let any = ((self.fy[k] + self.gy[k]) + self.hy[k]) + base - GRAV - DRAG * self.pvy[k];
            self.vx[k] += (self.ax[k] + anx) * h;
            self.ax[k] = anx;
            self.vy[k] += (self.ay[k] + any) * h;
            self.ay[k] = any;
        }
    }

    /// One step as whole-array passes.
    fn plain_step(&mut self) {
        let nb = self.blocks();
        // (Block by block, the same loops as whole-array ones.)
        for b in 0..nb {
            self.predict(b);
        }
        for b in 0..=nb {
            self.pairs(b);
        }
        let floor = Self::floor(self.step);
        for b in 0..nb {
            self.correct(b, floor);
        }
        self.step += 1;
    }

    /// `ks` steps by the skewed wavefront (tile A: the blocks that need nothing from across
    /// the seam within the window, a region shrinking by a block a step at both ends), then
    /// the seam's tile B step by step. Step k (0-based) of tile A predicts blocks
    /// [k, nb − 1 − k], runs the pairs of [k + 1, nb − 1 − k] and corrects
    /// [k + 1, nb − 2 − k]; tile B does the rest of each step. Needs nb ≥ 2 ks + 2.
    fn skewed_steps(&mut self, ks: usize) {
        let nb = self.blocks();
        assert!(nb >= 2 * ks + 2, "too few blocks for {ks} steps at a time");
        let floors: Vec<(f64, f64)> = (0..ks as u64).map(|k| Self::floor(self.step + k)).collect();
        let inside = |b: usize, lo: usize, hi: isize| b >= lo && (b as isize) <= hi;
        for diag in 0..nb + ks - 1 {
            // Ascending k: task (b + 1, k − 1), on the same diagonal, comes before (b, k).
            for (k, &floor) in floors.iter().enumerate() {
                let Some(b) = diag.checked_sub(k) else { break };
                if b >= nb {
                    continue;
                }
                let top = nb as isize - 1 - k as isize;
                if inside(b, k, top) {
                    self.predict(b);
                }
                if inside(b, k + 1, top) {
                    self.pairs(b);
                }
                if b >= 1 && inside(b - 1, k + 1, top - 1) {
                    self.correct(b - 1, floor);
                }
            }
        }
        for (k, &floor) in floors.iter().enumerate() {
            for b in (0..k).chain(nb - k..nb) {
                self.predict(b);
            }
            for b in (0..=k).chain(nb - k..=nb) {
                self.pairs(b);
            }
            for b in (0..=k).chain(nb - 1 - k..nb) {
                self.correct(b, floor);
            }
        }
        self.step += ks as u64;
    }

    fn same_bits(&self, o: &Pile) -> bool {
        let eq = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(u, v)| u.to_bits() == v.to_bits());
        eq(&self.x, &o.x) && eq(&self.y, &o.y) && eq(&self.vx, &o.vx) && eq(&self.vy, &o.vy) && eq(&self.ax, &o.ax) && eq(&self.ay, &o.ay)
    }
}

/// ns per grain-step of `steps` steps run `k` at a time (0: plain), the list rebuilt every
/// `every` steps (a multiple of k), untimed; fastest of `samples`.
fn time(base: &Pile, k: usize, every: usize, steps: usize, samples: usize) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..samples {
        let mut s = base.clone();
        let mut timed = 0.0;
        let mut done = 0;
        while done < steps {
            let t0 = Instant::now();
            for _ in 0..every / k.max(1) {
                if k == 0 {
                    s.plain_step();
                } else {
                    s.skewed_steps(k);
                }
            }
            timed += t0.elapsed().as_secs_f64();
            done += every;
            s.rebuild();
        }
        best = best.min(timed / done as f64);
        assert!(s.x.iter().chain(&s.y).all(|v| v.is_finite()), "the pile blew up");
    }
    best * 1e9 / base.n as f64
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let list = |i: usize, d: &[usize]| -> Vec<usize> {
        args.get(i).map(|s| s.split(',').map(|v| v.parse().expect("positive integers, comma separated")).collect()).unwrap_or(d.to_vec())
    };
    let sizes = list(1, &[1000, 10_000, 100_000]);
    let ks = list(2, &[1, 4, 8, 16]);
    let block: usize = args.get(3).map(|a| a.parse().expect("B: a positive integer")).unwrap_or(64);
    assert!(block >= 1 && ks.iter().all(|&k| k >= 1), "K and B: at least 1");
    println!("ns per grain-step (fastest of 5 samples), blocks of {block}; ×: against the first n's plain step; -: too few blocks");
    print!("{:>8} {:>6} {:>6} {:>14}", "n", "pairs", "touch", "plain");
    for k in &ks {
        print!(" {:>14}", format!("K={k}"));
    }
    println!();
    let mut first: Option<f64> = None;
    for &n in &sizes {
        assert!(n % LAYERS == 0 && n >= 2 * block, "n: a multiple of {LAYERS}, at least 2 B");
        let mut pile = Pile::new(n, block);
        // Settle 20 time units, plain.
        for s in 0..4000 {
            pile.plain_step();
            if s % 16 == 15 {
                pile.rebuild();
            }
        }
        pile.rebuild();
        // K steps at a time need at least 2 K + 2 blocks.
        let fits = |k: usize| pile.blocks() >= 2 * k + 2;
        // The same bits both ways: 64 steps plain against 64 skewed, for every K.
        for &k in ks.iter().filter(|&&k| fits(k)) {
            let (mut a, mut b) = (pile.clone(), pile.clone());
            for _ in 0..64 {
                a.plain_step();
            }
            for _ in 0..64 / k.min(64) {
                b.skewed_steps(k.min(64));
            }
            assert!(a.same_bits(&b), "n = {n}, K = {k}: the skewed steps differ from the plain ones");
        }
        let steps = ((4e7 / n as f64) as usize).max(256);
        let every = 8 * ks.iter().max().unwrap();
        let mut row = vec![time(&pile, 0, every, steps, 5)];
        for &k in &ks {
            row.push(if fits(k) { time(&pile, k, every, steps, 5) } else { f64::NAN });
        }
        let contacts = (0..pile.pi.len())
            .filter(|&p| {
                let (i, j) = (pile.pi[p] as usize, pile.pj[p] as usize);
                (pile.x[i] - pile.x[j] + pile.shift[p]).powi(2) + (pile.y[i] - pile.y[j]).powi(2) < 1.0
            })
            .count();
        let per = |c: usize| c as f64 / n as f64;
        print!("{n:>8} {:>6.2} {:>6.2}", per(pile.pi.len()), per(contacts));
        let plain0 = *first.get_or_insert(row[0]);
        for v in &row {
            let cell = if v.is_nan() { "-".to_string() } else { format!("{v:.2} ×{:.2}", v / plain0) };
            print!(" {cell:>14}");
        }
        println!();
    }
}
