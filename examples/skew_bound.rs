//! Could time skewing make the cost per grain-step flat from 10³ to 10⁵ grains on this
//! machine (issue 6, item 3)? A stand-in for the lean monomer step, run two ways on the same
//! pile, with the same sums in the same order (so the same bits, checked):
//!
//! - **plain**: the step as five whole-array passes, as the core does it (predict; zero the
//!   forces; pairs; base; correct). At 10⁵ grains every pass streams its arrays from L3.
//! - **skewed, K steps at a time**: the grains cut into blocks of B consecutive indices (in x
//!   order, so narrow strips); task (b, k) predicts block b to step k, zeroes its forces,
//!   runs the pairs whose higher grain is in block b, then the base and the corrector of block
//!   b − 1 (whose pairs are all done by then). Task (b, k) needs task (b − 1, k) and task
//!   (b + 1, k − 1), so the tasks run by diagonals b + k, each in ascending k: a wavefront
//!   over K blocks, which stay in cache for the K steps.
//!
//! The pile: n monomers of diameter 1 in a box n/10 wide with walls at both ends (no periodic
//! seam: a real skewed step needs a seam tile, a small share of the work), 10 layers on a
//! floor vibrated at Γ = 2; Hooke spring and normal dashpot, gravity and drag. The pair list
//! (cutoff 1.3) is rebuilt every 8 K_max steps in both runs alike, untimed: only the steps are
//! timed. Each pair keeps a 32-byte memory of its contact, as the core's pairs do.
//!
//! ```text
//! cargo run --release --example skew_bound -- [n,n,...] [K,K,...] [B]
//! ```
//! (defaults: n = 1000, 10000, 100000; K = 1, 4, 8, 16; B = 64). Fastest of 5 samples of
//! ≈ 4·10⁷ grain-steps each.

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
const OMEGA: f64 = 1.414_213_562_373_095_1;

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
    fx: Vec<f64>,
    fy: Vec<f64>,
    pi: Vec<u32>,
    pj: Vec<u32>,
    mem: Vec<[f64; 4]>,
    /// Pairs of task b: `prange[b]..prange[b + 1]` (the pairs whose higher grain is in block b).
    prange: Vec<usize>,
    block: usize,
    step: u64,
}

impl Pile {
    fn new(n: usize, block: usize) -> Pile {
        let cols = n / LAYERS;
        let mut s = Pile {
            n,
            width: cols as f64,
            x: vec![0.0; n],
            y: vec![0.0; n],
            vx: vec![0.0; n],
            vy: vec![0.0; n],
            ax: vec![0.0; n],
            ay: vec![0.0; n],
            px: vec![0.0; n],
            py: vec![0.0; n],
            pvx: vec![0.0; n],
            pvy: vec![0.0; n],
            fx: vec![0.0; n],
            fy: vec![0.0; n],
            pi: vec![],
            pj: vec![],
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

    /// The pair list from the current positions (grains within 60 indices: the pile keeps
    /// its x order over these runs), ordered by task.
    fn rebuild(&mut self) {
        let n = self.n;
        let mut pairs = vec![];
        for i in 0..n {
            for j in i + 1..(i + 60).min(n) {
                let (dx, dy) = (self.x[i] - self.x[j], self.y[i] - self.y[j]);
                if dx * dx + dy * dy < CUTOFF * CUTOFF {
                    pairs.push((i as u32, j as u32));
                }
            }
        }
        let b = self.block;
        // Stable: within a task, the pairs keep their order.
        pairs.sort_by_key(|&(_, j)| j as usize / b);
        assert!(pairs.iter().all(|&(i, j)| (j as usize / b) - (i as usize / b) <= 1), "a pair spans more than two blocks");
        let nb = n.div_ceil(b);
        self.prange = vec![0; nb + 2];
        for &(_, j) in &pairs {
            self.prange[j as usize / b + 1] += 1;
        }
        for t in 0..nb + 1 {
            self.prange[t + 1] += self.prange[t];
        }
        // In place (fresh allocations of a wide box's lists would be paged in by the timed
        // steps).
        self.pi.clear();
        self.pi.extend(pairs.iter().map(|p| p.0));
        self.pj.clear();
        self.pj.extend(pairs.iter().map(|p| p.1));
        self.mem.clear();
        self.mem.resize(pairs.len(), [0.0; 4]);
    }

    fn predict(&mut self, lo: usize, hi: usize) {
        let (h, h2) = (0.5 * DT, 0.5 * DT * DT);
        for k in lo..hi {
            self.x[k] += self.vx[k] * DT + self.ax[k] * h2;
            self.y[k] += self.vy[k] * DT + self.ay[k] * h2;
            self.px[k] = self.x[k];
            self.py[k] = self.y[k];
            self.pvx[k] = self.vx[k] + self.ax[k] * h;
            self.pvy[k] = self.vy[k] + self.ay[k] * h;
        }
    }

    fn zero(&mut self, lo: usize, hi: usize) {
        self.fx[lo..hi].fill(0.0);
        self.fy[lo..hi].fill(0.0);
    }

    fn pairs(&mut self, p0: usize, p1: usize) {
        let (px, py, pvx, pvy) = (&self.px, &self.py, &self.pvx, &self.pvy);
        let (fx, fy) = (&mut self.fx, &mut self.fy);
        for p in p0..p1 {
            let (i, j) = (self.pi[p] as usize, self.pj[p] as usize);
            let (dx, dy) = (px[i] - px[j], py[i] - py[j]);
            let r2 = dx * dx + dy * dy;
            // Without a branch on the contact (a branch on it would be learnt by heart in
            // a small pile that repeats its pattern each step, and not in a large one).
            let c = r2 < 1.0;
            let d = if c { r2.sqrt() } else { 1.0 };
            let (nx, ny) = (dx / d, dy / d);
            let vn = (pvx[i] - pvx[j]) * nx + (pvy[i] - pvy[j]) * ny;
            let f = if c { KN * (1.0 - d) - GAMMA * vn } else { 0.0 };
            fx[i] += f * nx;
            fy[i] += f * ny;
            fx[j] -= f * nx;
            fy[j] -= f * ny;
            let old = self.mem[p];
            self.mem[p] = if c { [d, vn, f * nx, f * ny] } else { old };
        }
    }

    /// Floor (vibrated) and the two end walls, for grains lo..hi at step `step`'s end.
    fn base(&mut self, lo: usize, hi: usize, step: u64) {
        let t = (step + 1) as f64 * DT;
        let (yf, vf) = (AMP * (OMEGA * t).sin(), AMP * OMEGA * (OMEGA * t).cos());
        for k in lo..hi {
            let s = self.py[k] - yf;
            if s < 0.5 {
                self.fy[k] += KN * (0.5 - s) - GAMMA * (self.pvy[k] - vf);
            }
            if self.px[k] < 0.5 {
                self.fx[k] += KN * (0.5 - self.px[k]) - GAMMA * self.pvx[k];
            }
            if self.px[k] > self.width - 0.5 {
                self.fx[k] -= KN * (self.px[k] - self.width + 0.5) + GAMMA * self.pvx[k];
            }
        }
    }

    fn correct(&mut self, lo: usize, hi: usize) {
        let h = 0.5 * DT;
        for k in lo..hi {
            let anx = self.fx[k] - DRAG * self.pvx[k];
            let any = self.fy[k] - GRAV - DRAG * self.pvy[k];
            self.vx[k] += (self.ax[k] + anx) * h;
            self.ax[k] = anx;
            self.vy[k] += (self.ay[k] + any) * h;
            self.ay[k] = any;
        }
    }

    /// One step as five whole-array passes.
    fn plain_step(&mut self) {
        let n = self.n;
        self.predict(0, n);
        self.zero(0, n);
        let np = self.pi.len();
        self.pairs(0, np);
        self.base(0, n, self.step);
        self.correct(0, n);
        self.step += 1;
    }

    /// `k_steps` steps by the skewed wavefront.
    fn skewed_steps(&mut self, k_steps: usize) {
        let (n, b) = (self.n, self.block);
        let nb = n.div_ceil(b);
        let s0 = self.step;
        for p in 0..=nb + k_steps - 1 {
            // Ascending k: task (b + 1, k − 1), on the same diagonal, comes before (b, k).
            for k in 0..k_steps {
                let Some(t) = p.checked_sub(k) else { break };
                if t > nb {
                    continue;
                }
                let step = s0 + k as u64;
                if t < nb {
                    let (lo, hi) = (t * b, ((t + 1) * b).min(n));
                    self.predict(lo, hi);
                    self.zero(lo, hi);
                    self.pairs(self.prange[t], self.prange[t + 1]);
                }
                if t >= 1 {
                    let (lo, hi) = ((t - 1) * b, (t * b).min(n));
                    self.base(lo, hi, step);
                    self.correct(lo, hi);
                }
            }
        }
        self.step += k_steps as u64;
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
    println!("ns per grain-step (fastest of 5 samples), blocks of {block}; ×: against the first n");
    print!("{:>8} {:>6} {:>6} {:>14}", "n", "pairs", "touch", "plain");
    for k in &ks {
        print!(" {:>14}", format!("K={k}"));
    }
    println!();
    let mut first: Option<Vec<f64>> = None;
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
        // The same bits both ways: 64 steps plain against 64 skewed, for every K.
        for &k in &ks {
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
            row.push(time(&pile, k, every, steps, 5));
        }
        let contacts = (0..pile.pi.len())
            .filter(|&p| {
                let (i, j) = (pile.pi[p] as usize, pile.pj[p] as usize);
                (pile.x[i] - pile.x[j]).powi(2) + (pile.y[i] - pile.y[j]).powi(2) < 1.0
            })
            .count();
        let per = |c: usize| c as f64 / n as f64;
        print!("{n:>8} {:>6.2} {:>6.2}", per(pile.pi.len()), per(contacts));
        for (c, v) in row.iter().enumerate() {
            let r = first.as_ref().map(|f| format!(" ×{:.2}", v / f[c])).unwrap_or_default();
            print!(" {:>14}", format!("{v:.2}{r}"));
        }
        println!();
        first.get_or_insert(row);
    }
}
