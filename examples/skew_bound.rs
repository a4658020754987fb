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
//! vibrated at Γ = 2; Hooke spring and normal dashpot (branch-free), gravity and drag. Each
//! block has its own pair list (cutoff 1.3, minimum-image shifts; candidates: grains fewer
//! than `REACH` indices apart), and each pair keeps a 32-byte memory of its contact, as the
//! core's pairs do. The lists are rebuilt in one of two ways, the same in both runs:
//!
//! - `global` (default): all together every 8 K_max steps, untimed; only the steps are timed.
//! - `local`: each list by its own test, when its pairs are next run (inside the wavefront,
//!   while its two blocks are in cache): rebuilt once a grain of its two blocks has moved
//!   skin/2 since its build. Timed with the steps. The `build` column gives steps per list
//!   build; a test skin of 0.03 rebuilds about as often as the core's lists (every 13.7 steps
//!   at 10³). Each build costs more than the core's (brute force over the grains that follow
//!   in index order, where the core's cell list tries only nearby cells): builds and tests
//!   come to ≈ 13 ns per grain-step at 10³, against the core's neighbours stage's 6.
//!
//! ```text
//! cargo run --release --example skew_bound -- [n,n,...] [K,K,...] [B] [global|local] [skin]
//! ```
//! (defaults: n = 1000, 10000, 100000; K = 1, 4, 8, 16; B = 64; global; skin 0.3 (the lists'
//! own); K needs at least 2K + 2 blocks, `-` otherwise). Fastest of 5 samples of ≈ 4·10⁷
//! grain-steps each; × is against the first n's plain step.

use std::time::Instant;

const DT: f64 = 0.005;
const KN: f64 = 20.0;
const GAMMA: f64 = 0.5;
const GRAV: f64 = 0.05;
const DRAG: f64 = 0.01;
const CUTOFF: f64 = 1.3;
const LAYERS: usize = 10;
/// Pairs are looked for among grains less than this many indices apart: three columns of
/// the pile either way (it keeps its x order over these runs).
const REACH: usize = 30;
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
    /// The pairs of block b (those whose higher grain is in it): `lists[b]`; the seam's:
    /// `lists[nb]`.
    lists: Vec<List>,
    /// Each list rebuilt by its own test when its pairs are next run (inside the wavefront),
    /// instead of all of them together between timed steps.
    local: bool,
    /// Squared displacement since its build under which a local list is kept: (s/2)², for
    /// the test's skin s of at most the lists' 0.3.
    keep2: f64,
    block: usize,
    step: u64,
}

/// One block's pairs (lower, higher grain) with the x shift of their minimum image at the
/// build, and the positions at the build of the grains they can involve.
#[derive(Clone, Default)]
struct List {
    pi: Vec<u32>,
    pj: Vec<u32>,
    shift: Vec<f64>,
    mem: Vec<[f64; 4]>,
    spans: [(usize, usize); 2],
    xr: Vec<f64>,
    yr: Vec<f64>,
    builds: u64,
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
            lists: vec![List::default(); n.div_ceil(block) + 1],
            local: false,
            keep2: 0.0,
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

    /// Every block's pair list from the current positions.
    fn rebuild(&mut self) {
        for b in 0..=self.blocks() {
            self.build(b);
        }
    }

    /// Block b's pair list (b = the number of blocks: the seam's) from the current positions:
    /// the pairs within the cutoff among grains less than `REACH` indices apart (around the
    /// periodic seam too: the pile keeps its x order over these runs), in order of the lower
    /// grain, then the higher (the seam's: of the higher, then the lower).
    fn build(&mut self, b: usize) {
        let (n, bs, nb, w) = (self.n, self.block, self.blocks(), self.width);
        let mut l = std::mem::take(&mut self.lists[b]);
        l.pi.clear();
        l.pj.clear();
        l.shift.clear();
        let (x, y) = (&self.x, &self.y);
        // Only the seam's pairs have a shift (the box is many blocks wide).
        let push = |l: &mut List, lo: usize, hi: usize, seam: bool| {
            let dx = x[lo] - x[hi];
            let shift = if seam { -w * (dx / w).round() } else { 0.0 };
            let dy = y[lo] - y[hi];
            if (dx + shift).powi(2) + dy * dy < CUTOFF * CUTOFF {
                assert!(hi / bs == lo / bs || hi / bs == lo / bs + 1 || (lo / bs == 0 && hi / bs == nb - 1), "a pair spans more than two blocks");
                l.pi.push(lo as u32);
                l.pj.push(hi as u32);
                l.shift.push(shift);
            }
        };
        if b < nb {
            // (Blocks of at least REACH grains: no lower grain further down than block b − 1.)
            let (first, end) = self.span(b);
            for i in b.saturating_sub(1) * bs..end {
                for j in (i + 1).max(first)..(i + REACH).min(end) {
                    push(&mut l, i, j, false);
                }
            }
            l.spans = [(b.saturating_sub(1) * bs, end), (0, 0)];
        } else {
            for i in n - (REACH - 1)..n {
                for j in n..i + REACH {
                    push(&mut l, j - n, i, true);
                }
            }
            l.spans = [self.span(0), self.span(nb - 1)];
        }
        l.mem.clear();
        l.mem.resize(l.pi.len(), [0.0; 4]);
        l.xr.clear();
        l.yr.clear();
        for (a, z) in l.spans {
            l.xr.extend_from_slice(&x[a..z]);
            l.yr.extend_from_slice(&y[a..z]);
        }
        l.builds += 1;
        self.lists[b] = l;
    }

    /// Whether every grain block b's list can involve has moved less than skin/2 since its
    /// build.
    fn valid(&self, b: usize) -> bool {
        let l = &self.lists[b];
        let mut k = 0;
        let mut ok = true;
        for (a, z) in l.spans {
            for g in a..z {
                let (dx, dy) = (self.x[g] - l.xr[k], self.y[g] - l.yr[k]);
                ok &= dx * dx + dy * dy < self.keep2;
                k += 1;
            }
        }
        ok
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
        if self.local && !self.valid(b) {
            self.build(b);
        }
        if b == self.blocks() {
            self.pairs_of::<true>(b)
        } else {
            self.pairs_of::<false>(b)
        }
    }

    fn pairs_of<const SEAM: bool>(&mut self, b: usize) {
        let first = b * self.block;
        let n = self.n;
        let (px, py, pvx, pvy) = (&self.px[..n], &self.py[..n], &self.pvx[..n], &self.pvy[..n]);
        let (fx, fy, gx, gy) = (&mut self.fx[..n], &mut self.fy[..n], &mut self.gx[..n], &mut self.gy[..n]);
        let (hx, hy) = (&mut self.hx[..n], &mut self.hy[..n]);
        let l = &mut self.lists[b];
        let (pi, pj, shift, mem) = (&l.pi[..], &l.pj[..], &l.shift[..l.pi.len()], &mut l.mem[..l.pi.len()]);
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

/// ns per grain-step of `steps` steps run `k` at a time (0: plain), fastest of `samples`;
/// with global lists, all rebuilt every `every` steps (a multiple of k), untimed.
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
            if !s.local {
                s.rebuild();
            }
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
    let local = match args.get(4).map(String::as_str) {
        None | Some("global") => false,
        Some("local") => true,
        Some(o) => panic!("rebuilds: global or local, not {o}"),
    };
    let skin: f64 = args.get(5).map(|a| a.parse().expect("skin: a number")).unwrap_or(CUTOFF - 1.0);
    assert!((0.0..=CUTOFF - 1.0).contains(&skin), "skin: from 0 to {}", CUTOFF - 1.0);
    assert!(block >= REACH && ks.iter().all(|&k| k >= 1), "B: at least {REACH} (a pair's grains are less than {REACH} apart); K: at least 1");
    println!("ns per grain-step (fastest of 5 samples), blocks of {block}; ×: against the first n's plain step; -: too few blocks");
    print!("{:>8} {:>6} {:>6} {:>6} {:>14}", "n", "pairs", "touch", "build", "plain");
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
        pile.local = local;
        pile.keep2 = 0.25 * skin * skin;
        // Steps per list build, by the plain step over 1024 steps (local lists only).
        let build = if local {
            let mut c = pile.clone();
            let before: u64 = c.lists.iter().map(|l| l.builds).sum();
            for _ in 0..1024 {
                c.plain_step();
            }
            let builds: u64 = c.lists.iter().map(|l| l.builds).sum::<u64>() - before;
            format!("{:.1}", 1024.0 * c.lists.len() as f64 / builds.max(1) as f64)
        } else {
            "-".to_string()
        };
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
        let (mut pairs, mut contacts) = (0, 0);
        for l in &pile.lists {
            pairs += l.pi.len();
            contacts += (0..l.pi.len())
                .filter(|&p| {
                    let (i, j) = (l.pi[p] as usize, l.pj[p] as usize);
                    (pile.x[i] - pile.x[j] + l.shift[p]).powi(2) + (pile.y[i] - pile.y[j]).powi(2) < 1.0
                })
                .count();
        }
        let per = |c: usize| c as f64 / n as f64;
        print!("{n:>8} {:>6.2} {:>6.2} {build:>6}", per(pairs), per(contacts));
        let plain0 = *first.get_or_insert(row[0]);
        for v in &row {
            let cell = if v.is_nan() { "-".to_string() } else { format!("{v:.2} ×{:.2}", v / plain0) };
            print!(" {cell:>14}");
        }
        println!();
    }
}
