//! Time integrators for rigid grains in 2D (translation x, y and rotation θ, each a scalar
//! degree of freedom).
//!
//! Velocity Verlet with a velocity predictor: the forces depend on velocity (dissipation,
//! shear, drag), so the force at t_{n+1} is evaluated with the full-step prediction
//! v* = v_n + a_n dt (error O(dt²)), which keeps the scheme second order:
//!
//! ```text
//! x_{n+1} = x_n + v_n dt + a_n dt²/2
//! v*      = v_n + a_n dt
//! a_{n+1} = F(x_{n+1}, v*, t_{n+1}) / M
//! v_{n+1} = v_n + (a_n + a_{n+1}) dt/2
//! ```

use super::neighbors::{self, Motion};
use super::simd::dispatch;
use super::world::{Grains, Subs};

/// True when v is infinite or NaN (its exponent all ones): integer operations, so that the
/// loops that check it vectorise.
#[inline(always)]
fn non_finite(v: f64) -> bool {
    v.to_bits() & EXP == EXP
}

const EXP: u64 = 0x7ff0_0000_0000_0000;

/// v's exponent field plus one in its lowest bit: bit 63 set exactly when v is not finite
/// (all exponent bits set), so that or-ing these over a loop ([`any_non_finite`]) tests it
/// for all in integer operations that vectorise (a `bool` or-ed per element was packed into
/// bytes each iteration).
#[inline(always)]
fn finite_word(v: f64) -> u64 {
    (v.to_bits() & EXP) + (1 << 52)
}

#[inline(always)]
fn any_non_finite(acc: u64) -> bool {
    acc >> 63 != 0
}

dispatch! {
/// Positions to x_{n+1}, predicted velocities v*.
pub fn verlet_predict(g: &mut Grains, dt: f64, rotating: bool) {
    let h = 0.5 * dt * dt;
    verlet_predict_dof(&mut g.x, &g.vx, &g.ax, &mut g.pvx, dt, h);
    verlet_predict_dof(&mut g.y, &g.vy, &g.ay, &mut g.pvy, dt, h);
    if rotating {
        verlet_predict_dof(&mut g.theta, &g.omega, &g.alpha, &mut g.pomega, dt, h);
    }
}
}

/// One degree of freedom of [`verlet_predict`]. The slices are separate arguments so that
/// the compiler knows they do not overlap (reborrowed from an array of tuples it did not,
/// and ran the scalar fallback behind its runtime overlap checks): the loop vectorises.
#[inline(always)]
fn verlet_predict_dof(x: &mut [f64], v: &[f64], a: &[f64], pv: &mut [f64], dt: f64, h: f64) {
    let n = x.len();
    let (v, a, pv) = (&v[..n], &a[..n], &mut pv[..n]);
    for k in 0..n {
        x[k] += v[k] * dt + a[k] * h;
        pv[k] = v[k] + a[k] * dt;
    }
}

/// [`verlet_predict`] for a scene of monomers only (no rotation, sub-grain k is grain k),
/// writing the sub-grains' positions and predicted velocities in the same pass: the same
/// arithmetic, without four copies of the arrays afterwards.
pub fn verlet_predict_monomers(g: &mut Grains, s: &mut Subs, dt: f64) {
    let n = g.len();
    predict_monomers_block(g, s, dt, 0, n, false);
}

/// One degree of freedom of the monomer prediction, into the grain (`x`, and the predicted
/// velocity `pv` when `PV`) and the sub-grain (`sx`, `sv`).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn predict_dof_into<const PV: bool>(x: &mut [f64], v: &[f64], a: &[f64], pv: &mut [f64], sx: &mut [f64], sv: &mut [f64], dt: f64, h: f64) {
    let n = x.len();
    let (v, a, pv, sx, sv) = (&v[..n], &a[..n], &mut pv[..n], &mut sx[..n], &mut sv[..n]);
    for k in 0..n {
        let (xn, pn) = predict_one(x[k], v[k], a[k], dt, h);
        x[k] = xn;
        if PV {
            pv[k] = pn;
        }
        sx[k] = xn;
        sv[k] = pn;
    }
}

/// [`predict_dof_into`] of a window's block, lean, with the position only in the sub-grain's
/// `sx` (read and written).
#[inline(always)]
fn predict_dof_in_place(sx: &mut [f64], v: &[f64], a: &[f64], sv: &mut [f64], dt: f64, h: f64) {
    let n = sx.len();
    let (v, a, sv) = (&v[..n], &a[..n], &mut sv[..n]);
    for k in 0..n {
        (sx[k], sv[k]) = predict_one(sx[k], v[k], a[k], dt, h);
    }
}

/// One degree of freedom's prediction: the position x + (v dt + a h), with h = dt²/2, and
/// the predicted velocity v + a dt (the arithmetic every monomer prediction shares, so that
/// its passes give the same bits).
#[inline(always)]
fn predict_one(x: f64, v: f64, a: f64, dt: f64, h: f64) -> (f64, f64) {
    (x + (v * dt + a * h), v + a * dt)
}

/// [`verlet_predict_monomers`] and the motion pass of the neighbour list's rebuild test
/// (`NeighborList::needs_rebuild`) in one sweep: block by block (`PREDICT_BLOCK` sub-grains,
/// every array's block in L1), each block predicted and then tested against the build's
/// reference `xr`, `yr`, `floor` with limit `lim`, instead of the positions read again by a
/// second pass over the whole box (a wide box streams them from beyond the L2 cache). The
/// same arithmetic per element as the two passes, and the blocks' motions joined by min, max,
/// or and and, which do not round: the same state and the same answer; each block's motion
/// is also left in `blocks`, in order (the local rebuild test). With `lean`, the
/// grains' predicted velocities `pvx`, `pvy` are not written (the world's lean monomer step
/// keeps them only in the sub-grains' `vx`, `vy`; `World::grain_mirrors` gives them): two
/// arrays fewer written.
#[allow(clippy::too_many_arguments)]
pub(crate) fn verlet_predict_monomers_moved(
    g: &mut Grains,
    s: &mut Subs,
    dt: f64,
    xr: &[f64],
    yr: &[f64],
    floor: &[f64],
    lim: f64,
    lean: bool,
    blocks: &mut Vec<Motion>,
) -> Motion {
    let n = g.len();
    assert!(xr.len() == n && yr.len() == n && floor.len() == n && s.x.len() == n && s.y.len() == n);
    let mut m = Motion::NONE;
    blocks.clear();
    let mut lo = 0;
    while lo < n {
        let hi = (lo + PREDICT_BLOCK).min(n);
        predict_monomers_block(g, s, dt, lo, hi, lean);
        let b = neighbors::motion(&s.x[lo..hi], &s.y[lo..hi], &xr[lo..hi], &yr[lo..hi], &floor[lo..hi], lim);
        blocks.push(b);
        m = m.join(b);
        lo = hi;
    }
    m
}

/// Sub-grains per block of [`verlet_predict_monomers_moved`]: its 14 arrays' blocks (7 KB)
/// stay in L1 between the prediction and the test; and the blocks of the local rebuild
/// test, whose block motions it leaves (`NeighborList::needs_rebuild_blocks`).
const PREDICT_BLOCK: usize = neighbors::MOTION_BLOCK;

dispatch! {
/// [`verlet_predict_monomers`] for grains `lo..hi`; with `lean`, without the grains'
/// predicted velocities.
pub(crate) fn predict_monomers_block(g: &mut Grains, s: &mut Subs, dt: f64, lo: usize, hi: usize, lean: bool) {
    let h = 0.5 * dt * dt;
    let (x, v, a, pv, sx, sv) = (&mut g.x[lo..hi], &g.vx[lo..hi], &g.ax[lo..hi], &mut g.pvx[lo..hi], &mut s.x[lo..hi], &mut s.vx[lo..hi]);
    let (y, w, b, pw, sy, sw) = (&mut g.y[lo..hi], &g.vy[lo..hi], &g.ay[lo..hi], &mut g.pvy[lo..hi], &mut s.y[lo..hi], &mut s.vy[lo..hi]);
    if lean {
        predict_dof_into::<false>(x, v, a, pv, sx, sv, dt, h);
        predict_dof_into::<false>(y, w, b, pw, sy, sw, dt, h);
    } else {
        predict_dof_into::<true>(x, v, a, pv, sx, sv, dt, h);
        predict_dof_into::<true>(y, w, b, pw, sy, sw, dt, h);
    }
}
}

dispatch! {
/// The lean [`predict_monomers_block`] of a time-skewed window's block (`sim::world::skew`),
/// with the block's force sums zeroed and whether every new x lies in [`l0`, `h0`] (false for
/// a NaN): the window's per-block pass, compiled with the wide vectors too (the range test
/// was a `bool` fold in the baseline build). In a window the positions are the sub-grains'
/// alone: the prediction reads and writes `s.x`, `s.y` (a monomer's sub-grain is its
/// centre) and leaves the grains' `x`, `y` as they were, which the window writes back at its
/// end (two arrays fewer written per step; the same arithmetic, so the same bits).
#[allow(clippy::too_many_arguments)]
pub(crate) fn predict_monomers_block_skew(g: &mut Grains, s: &mut Subs, dt: f64, lo: usize, hi: usize, l0: f64, h0: f64) -> bool {
    let h = 0.5 * dt * dt;
    predict_dof_in_place(&mut s.x[lo..hi], &g.vx[lo..hi], &g.ax[lo..hi], &mut s.vx[lo..hi], dt, h);
    predict_dof_in_place(&mut s.y[lo..hi], &g.vy[lo..hi], &g.ay[lo..hi], &mut s.vy[lo..hi], dt, h);
    s.fx[lo..hi].fill(0.0);
    s.fy[lo..hi].fill(0.0);
    let inside = s.x[lo..hi].iter().fold(0usize, |n, &x| n + ((l0 <= x) & (x <= h0)) as usize);
    inside == hi - lo
}
}

dispatch! {
/// Velocities to v_{n+1} from the new forces; a_{n+1} stored. Returns false if any state
/// component is not finite.
pub fn verlet_correct(g: &mut Grains, dt: f64, rotating: bool) -> bool {
    let h = 0.5 * dt;
    // A non-finite force or position shows in v at this very step.
    let mut bad = correct_dof(&mut g.vx, &mut g.ax, &g.fx, &g.inv_mass, h);
    bad |= correct_dof(&mut g.vy, &mut g.ay, &g.fy, &g.inv_mass, h);
    if rotating {
        bad |= correct_dof(&mut g.omega, &mut g.alpha, &g.torque, &g.inv_inertia, h);
    }
    !bad
}
}

/// Gravity and the drag of the body stage: `grav`, the drag coefficient `c` and the velocity
/// `v_frame` of the frame the drag is relative to (up, 0 in the lab frame).
#[derive(Clone, Copy, Debug)]
pub struct BodyTerms {
    pub grav: f64,
    pub c: f64,
    pub v_frame: f64,
}

impl BodyTerms {
    /// The force on a grain of mass `m` moving at (`pvx`, `pvy`) whose contacts sum to
    /// (`fx`, `fy`).
    #[inline(always)]
    pub fn force(&self, fx: f64, fy: f64, m: f64, pvx: f64, pvy: f64) -> (f64, f64) {
        let Self { grav, c, v_frame } = *self;
        (fx - c * m * pvx, fy - m * grav - c * m * (pvy - v_frame))
    }
}

dispatch! {
/// The body stage and [`verlet_correct`] in one pass, for a scene of monomers only (grain k
/// is sub-grain k): the grain force from the sub-grain's contact force `sfx`, `sfy` and
/// the body terms `b`, stored, and the
/// velocities corrected with it. The same arithmetic in the same order as the two passes,
/// so the same bits; the grain arrays are read once instead of twice (a wide box streams
/// them from beyond the L2 cache). Returns false if any new velocity is not finite.
pub fn verlet_body_correct_monomers(g: &mut Grains, sfx: &[f64], sfy: &[f64], b: BodyTerms, dt: f64) -> bool {
    let h = 0.5 * dt;
    let n = g.len();
    let (sfx, sfy, mass, inv) = (&sfx[..n], &sfy[..n], &g.mass[..n], &g.inv_mass[..n]);
    let (pvx, pvy) = (&g.pvx[..n], &g.pvy[..n]);
    let (fx, fy) = (&mut g.fx[..n], &mut g.fy[..n]);
    let (vx, vy, ax, ay) = (&mut g.vx[..n], &mut g.vy[..n], &mut g.ax[..n], &mut g.ay[..n]);
    let mut bad = false;
    for k in 0..n {
        let (fxk, fyk) = b.force(sfx[k], sfy[k], mass[k], pvx[k], pvy[k]);
        fx[k] = fxk;
        fy[k] = fyk;
        let anx = fxk * inv[k];
        vx[k] += (ax[k] + anx) * h;
        ax[k] = anx;
        let any = fyk * inv[k];
        vy[k] += (ay[k] + any) * h;
        ay[k] = any;
        bad |= non_finite(vx[k]) | non_finite(vy[k]);
    }
    !bad
}
}

dispatch! {
/// [`verlet_body_correct_monomers`] for the lean monomer step: every grain of mass `m`
/// (1/m = `inv`), the predicted velocities read from the sub-grains (`svx`, `svy`, the same
/// values), the grain forces not stored (`World::grain_mirrors` recomputes them, by the same
/// arithmetic, when asked). Two arrays fewer written and two fewer read than
/// [`verlet_body_correct_monomers`], the same velocities and accelerations to the bit. With
/// `fixed`, `sfx`, `sfy` hold fixed-point sums (`sim::fixed`), turned into their values in
/// place as they are read. Grains `lo..hi` only (a time-skewed step corrects a block at a
/// time).
///
/// With `impulses` (fixed-point sums too, so `fixed` must hold; a time-skewed block with
/// impulses, which otherwise took a second pass over them), the grains' impulses are applied
/// in the same pass: each grain whose impulse sums are not both zero gets v += j/m, as
/// `World::apply_impulses` gives it (a grain with none is untouched), and the sums are
/// zeroed. The result is the finiteness of the corrected velocities before the impulses, as
/// the plain step tests them.
#[allow(clippy::too_many_arguments)]
pub fn verlet_body_correct_monomers_lean(
    g: &mut Grains,
    sfx: &mut [f64],
    sfy: &mut [f64],
    svx: &[f64],
    svy: &[f64],
    impulses: Option<(&mut [f64], &mut [f64])>,
    b: BodyTerms,
    dt: f64,
    m: f64,
    inv: f64,
    fixed: bool,
    lo: usize,
    hi: usize,
) -> bool {
    let h = 0.5 * dt;
    let (sfx, sfy, svx, svy) = (&mut sfx[lo..hi], &mut sfy[lo..hi], &svx[lo..hi], &svy[lo..hi]);
    let (vx, vy, ax, ay) = (&mut g.vx[lo..hi], &mut g.vy[lo..hi], &mut g.ax[lo..hi], &mut g.ay[lo..hi]);
    let mut l = LeanBlock { sfx, sfy, svx, svy, vx, vy, ax, ay, b, h, m, inv };
    use super::fixed::small_words;
    // (One loop per case, so that none tests `fixed`, the impulses or the sums' size per
    // grain. The sums' values by the vector path when every one is small, always short of a
    // blow-up: a term is below 2⁵⁰ in magnitude; by the exact conversion otherwise.)
    let acc = match impulses {
        None if !fixed => l.correct::<false>(&mut [], &mut [], |v| v),
        None => {
            if super::fixed::all_small(small_words(l.sfx) | small_words(l.sfy)) {
                l.correct::<false>(&mut [], &mut [], super::fixed::value_small)
            } else {
                l.correct::<false>(&mut [], &mut [], super::fixed::value)
            }
        }
        Some((sjx, sjy)) => {
            assert!(fixed, "impulses are applied in the corrector's pass for fixed-point sums only");
            let (sjx, sjy) = (&mut sjx[lo..hi], &mut sjy[lo..hi]);
            if super::fixed::all_small(small_words(l.sfx) | small_words(l.sfy) | small_words(sjx) | small_words(sjy)) {
                l.correct::<true>(sjx, sjy, super::fixed::value_small)
            } else {
                l.correct::<true>(sjx, sjy, super::fixed::value)
            }
        }
    };
    !any_non_finite(acc)
}
}

/// One block of [`verlet_body_correct_monomers_lean`]: its slices (each of the block's
/// length) and constants.
struct LeanBlock<'a> {
    sfx: &'a mut [f64],
    sfy: &'a mut [f64],
    svx: &'a [f64],
    svy: &'a [f64],
    vx: &'a mut [f64],
    vy: &'a mut [f64],
    ax: &'a mut [f64],
    ay: &'a mut [f64],
    b: BodyTerms,
    h: f64,
    m: f64,
    inv: f64,
}

impl LeanBlock<'_> {
    /// The corrector's loop, the sums read by `value`, with the impulses `sjx`, `sjy` if
    /// `KICK` (unread otherwise); the or of the new velocities' [`finite_word`]s.
    #[inline(always)]
    fn correct<const KICK: bool>(&mut self, sjx: &mut [f64], sjy: &mut [f64], value: impl Fn(f64) -> f64) -> u64 {
        let n = self.vx.len();
        let (sfx, sfy, svx, svy) = (&mut self.sfx[..n], &mut self.sfy[..n], &self.svx[..n], &self.svy[..n]);
        let (vx, vy, ax, ay) = (&mut self.vx[..n], &mut self.vy[..n], &mut self.ax[..n], &mut self.ay[..n]);
        let (b, h, m, inv) = (self.b, self.h, self.m, self.inv);
        let (sjx, sjy) = if KICK { (&mut sjx[..n], &mut sjy[..n]) } else { (sjx, sjy) };
        let mut acc = 0u64;
        for k in 0..n {
            sfx[k] = value(sfx[k]);
            sfy[k] = value(sfy[k]);
            let (j, jy) = if KICK { (sjx[k], sjy[k]) } else { (0.0, 0.0) };
            let c = lean_correct_one::<KICK>(b, h, m, inv, sfx[k], sfy[k], svx[k], svy[k], vx[k], vy[k], ax[k], ay[k], j, jy, &value);
            (vx[k], vy[k], ax[k], ay[k]) = (c.vx, c.vy, c.ax, c.ay);
            acc |= c.finite;
            if KICK {
                sjx[k] = 0.0;
                sjy[k] = 0.0;
            }
        }
        acc
    }
}

/// One grain's step of the lean corrector: its new velocity and acceleration and the
/// [`finite_word`]s of the velocity before its impulse.
struct Corrected {
    vx: f64,
    vy: f64,
    ax: f64,
    ay: f64,
    finite: u64,
}

/// The arithmetic of [`LeanBlock::correct`] for one grain: the contact force's values `fx`,
/// `fy`, the predicted velocity (`svx`, `svy`), the velocity and acceleration before; with
/// `KICK`, the impulse sums' slots `sjx`, `sjy` (v += j/m where they are not both zero).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn lean_correct_one<const KICK: bool>(
    b: BodyTerms,
    h: f64,
    m: f64,
    inv: f64,
    fx: f64,
    fy: f64,
    svx: f64,
    svy: f64,
    vx: f64,
    vy: f64,
    ax: f64,
    ay: f64,
    sjx: f64,
    sjy: f64,
    value: &impl Fn(f64) -> f64,
) -> Corrected {
    let (fxk, fyk) = b.force(fx, fy, m, svx, svy);
    let anx = fxk * inv;
    let wx = vx + (ax + anx) * h;
    let any = fyk * inv;
    let wy = vy + (ay + any) * h;
    let finite = finite_word(wx) | finite_word(wy);
    let (vx, vy) = if KICK {
        let kicked = (sjx.to_bits() | sjy.to_bits()) != 0;
        let (jx, jy) = (value(sjx), value(sjy));
        (if kicked { wx + jx * inv } else { wx }, if kicked { wy + jy * inv } else { wy })
    } else {
        (wx, wy)
    };
    Corrected { vx, vy, ax: anx, ay: any, finite }
}

/// Whether a sub-grain at (`x`, `y`) is farther than √`lim` from its reference (`xr`, `yr`),
/// or not finite: the motion test of a block's lists (`sim::world::skew`).
#[inline(always)]
pub(crate) fn strayed(x: f64, y: f64, xr: f64, yr: f64, lim: f64) -> bool {
    let (dx, dy) = (x - xr, y - yr);
    !(dx * dx + dy * dy <= lim)
}

/// What [`verlet_correct_predict_monomers_lean`] found: whether every corrected velocity is
/// finite, whether every predicted x lies in the range asked, and the motion tests against
/// the two lists' references.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct CorrectPredict {
    pub finite: bool,
    pub inside: bool,
    pub moved: (bool, bool),
}

/// The reference positions and limits of a block's two motion tests (`sim::world::skew`'s
/// `moved_twice`): its own list's (`xr1`, `yr1`, `lim1`) and the next block's.
#[derive(Clone, Copy)]
pub(crate) struct Refs<'a> {
    pub xr1: &'a [f64],
    pub yr1: &'a [f64],
    pub lim1: f64,
    pub xr2: &'a [f64],
    pub yr2: &'a [f64],
    pub lim2: f64,
}

dispatch! {
/// A time-skewed block's corrector at one step and its prediction to the next in one pass
/// (`sim::world::skew`: the two are consecutive tasks of a wavefront's diagonal, with nothing
/// between them that reads the block): for grains `lo..hi` of a lean monomer world with
/// fixed-point sums, [`verlet_body_correct_monomers_lean`] (with `kick`, the impulses),
/// then [`predict_monomers_block_skew`] with its range [`l0`, `h0`] (the positions in the
/// sub-grains' arrays alone, as there), then the motion tests of
/// the block against `refs` (`moved_twice`). Per grain the same arithmetic in the same
/// order as the three passes, so the same bits; the state is read once instead of three
/// times. The force sums are left zero, as the prediction leaves them.
#[allow(clippy::too_many_arguments)]
pub(crate) fn verlet_correct_predict_monomers_lean(
    g: &mut Grains,
    s: &mut Subs,
    kick: bool,
    b: BodyTerms,
    dt: f64,
    m: f64,
    inv: f64,
    lo: usize,
    hi: usize,
    l0: f64,
    h0: f64,
    refs: Refs,
) -> CorrectPredict {
    use super::fixed::small_words;
    let mut words = small_words(&s.fx[lo..hi]) | small_words(&s.fy[lo..hi]);
    if kick {
        words |= small_words(&s.jx[lo..hi]) | small_words(&s.jy[lo..hi]);
    }
    let fast = super::fixed::all_small(words);
    let c = Consts { b, dt, m, inv, l0, h0, lim1: refs.lim1, lim2: refs.lim2 };
    let n = hi - lo;
    let (sfx, sfy, svx, svy) = (&mut s.fx[lo..hi], &mut s.fy[lo..hi], &mut s.vx[lo..hi], &mut s.vy[lo..hi]);
    let (sx, sy, sjx, sjy) = (&mut s.x[lo..hi], &mut s.y[lo..hi], &mut s.jx[lo..hi], &mut s.jy[lo..hi]);
    let (vx, vy, ax, ay) = (&mut g.vx[lo..hi], &mut g.vy[lo..hi], &mut g.ax[lo..hi], &mut g.ay[lo..hi]);
    let (xr1, yr1, xr2, yr2) = (&refs.xr1[..n], &refs.yr1[..n], &refs.xr2[..n], &refs.yr2[..n]);
    use super::fixed::{value, value_small};
    let (acc, inside, moved) = match (kick, fast) {
        (false, true) => correct_predict::<false>(c, sfx, sfy, svx, svy, sx, sy, sjx, sjy, vx, vy, ax, ay, xr1, yr1, xr2, yr2, value_small),
        (false, false) => correct_predict::<false>(c, sfx, sfy, svx, svy, sx, sy, sjx, sjy, vx, vy, ax, ay, xr1, yr1, xr2, yr2, value),
        (true, true) => correct_predict::<true>(c, sfx, sfy, svx, svy, sx, sy, sjx, sjy, vx, vy, ax, ay, xr1, yr1, xr2, yr2, value_small),
        (true, false) => correct_predict::<true>(c, sfx, sfy, svx, svy, sx, sy, sjx, sjy, vx, vy, ax, ay, xr1, yr1, xr2, yr2, value),
    };
    CorrectPredict { finite: !any_non_finite(acc), inside: inside == n, moved }
}
}

/// The constants of [`correct_predict`].
#[derive(Clone, Copy)]
struct Consts {
    b: BodyTerms,
    dt: f64,
    m: f64,
    inv: f64,
    l0: f64,
    h0: f64,
    lim1: f64,
    lim2: f64,
}

/// The loop of [`verlet_correct_predict_monomers_lean`], one per case (impulses or not, the
/// sums read by `value`), over one block's slices (each a separate argument, so that the
/// compiler knows they do not overlap and the loop vectorises); the or of the corrected
/// velocities' [`finite_word`]s, how many predicted x lie in the range and the two motion
/// tests.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn correct_predict<const KICK: bool>(
    c: Consts,
    sfx: &mut [f64],
    sfy: &mut [f64],
    svx: &mut [f64],
    svy: &mut [f64],
    sx: &mut [f64],
    sy: &mut [f64],
    sjx: &mut [f64],
    sjy: &mut [f64],
    vx: &mut [f64],
    vy: &mut [f64],
    ax: &mut [f64],
    ay: &mut [f64],
    xr1: &[f64],
    yr1: &[f64],
    xr2: &[f64],
    yr2: &[f64],
    value: impl Fn(f64) -> f64,
) -> (u64, usize, (bool, bool)) {
    let n = vx.len();
    let Consts { b, dt, m, inv, l0, h0, lim1, lim2 } = c;
    let (h, hh) = (0.5 * dt, 0.5 * dt * dt);
    let (sfx, sfy, svx, svy, sx, sy, sjx, sjy) = (&mut sfx[..n], &mut sfy[..n], &mut svx[..n], &mut svy[..n], &mut sx[..n], &mut sy[..n], &mut sjx[..n], &mut sjy[..n]);
    let (vy, ax, ay) = (&mut vy[..n], &mut ax[..n], &mut ay[..n]);
    let (xr1, yr1, xr2, yr2) = (&xr1[..n], &yr1[..n], &xr2[..n], &yr2[..n]);
    // (The motion tests as integer ors: a `bool` or-ed per element is packed into bytes
    // every iteration.)
    let (mut acc, mut inside, mut m1, mut m2) = (0u64, 0u64, 0u64, 0u64);
    for k in 0..n {
        let (j, jy) = if KICK { (sjx[k], sjy[k]) } else { (0.0, 0.0) };
        let c = lean_correct_one::<KICK>(b, h, m, inv, value(sfx[k]), value(sfy[k]), svx[k], svy[k], vx[k], vy[k], ax[k], ay[k], j, jy, &value);
        acc |= c.finite;
        if KICK {
            sjx[k] = 0.0;
            sjy[k] = 0.0;
        }
        (vx[k], vy[k], ax[k], ay[k]) = (c.vx, c.vy, c.ax, c.ay);
        sfx[k] = 0.0;
        sfy[k] = 0.0;
        // The prediction (`predict_dof_in_place`) from the corrected state.
        let (xn, pxn) = predict_one(sx[k], c.vx, c.ax, dt, hh);
        let (yn, pyn) = predict_one(sy[k], c.vy, c.ay, dt, hh);
        (sx[k], svx[k]) = (xn, pxn);
        (sy[k], svy[k]) = (yn, pyn);
        inside += ((l0 <= xn) & (xn <= h0)) as u64;
        m1 |= strayed(xn, yn, xr1[k], yr1[k], lim1) as u64;
        m2 |= strayed(xn, yn, xr2[k], yr2[k], lim2) as u64;
    }
    (acc, inside as usize, (m1 != 0, m2 != 0))
}

/// One degree of freedom of [`verlet_correct`] (separate slice arguments: see
/// [`verlet_predict_dof`]); true if any new velocity is not finite.
#[inline(always)]
fn correct_dof(v: &mut [f64], a: &mut [f64], f: &[f64], inv: &[f64], h: f64) -> bool {
    let n = v.len();
    let (a, f, inv) = (&mut a[..n], &f[..n], &inv[..n]);
    let mut bad = false;
    for k in 0..n {
        let an = f[k] * inv[k];
        v[k] += (a[k] + an) * h;
        a[k] = an;
        bad |= non_finite(v[k]);
    }
    bad
}

/// Gear's fifth-order predictor–corrector (six values per degree of freedom: x, v, a and
/// the third to fifth derivatives), as used with the Gallas/Luding granular model family.
/// Predict by Taylor series, evaluate the force at the predicted positions and velocities,
/// correct every value by c_i times the acceleration error Δa = a(F) − a_pred, with Gear's
/// coefficients for second-order equations (Allen & Tildesley, Table E.2; c0 = 3/20 rather
/// than 3/16 because the forces depend on velocity):
///
/// ```text
/// x += c0 Δa dt²/2,  v = v_pred + c1 Δa dt/2,  a = a(F),
/// b += c3 Δa (3/dt),  c += c4 Δa (12/dt²),  d += c5 Δa (60/dt³)
/// c0..c5 = 3/20, 251/360, 1, 11/18, 1/6, 1/60
/// ```
///
/// The higher derivatives are initialised by finite differences of the force along the
/// trajectory's Taylor expansion (`World::refresh`); starting them at zero would leave a
/// global O(dt²) error from the first steps.
#[derive(Clone, Debug, Default)]
pub struct Gear5 {
    /// Third, fourth and fifth derivatives of x, y and θ.
    pub(crate) b: [Vec<f64>; 3],
    pub(crate) c: [Vec<f64>; 3],
    pub(crate) d: [Vec<f64>; 3],
}

const GEAR_C0: f64 = 3.0 / 20.0;
const GEAR_C1: f64 = 251.0 / 360.0;
const GEAR_C3: f64 = 11.0 / 18.0;
const GEAR_C4: f64 = 1.0 / 6.0;
const GEAR_C5: f64 = 1.0 / 60.0;

impl Gear5 {
    pub fn new(n: usize) -> Self {
        let z = || [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        Self { b: z(), c: z(), d: z() }
    }

    /// Forget the higher derivatives (after the state was set by hand).
    pub fn reset(&mut self) {
        for v in self.b.iter_mut().chain(self.c.iter_mut()).chain(self.d.iter_mut()) {
            v.fill(0.0);
        }
    }

    /// Predict x, v (into the predicted-velocity arrays), a, b, c for all grains.
    pub fn predict(&mut self, g: &mut Grains, dt: f64, rotating: bool) {
        let dofs = if rotating { 3 } else { 2 };
        for dof in 0..dofs {
            let (x, v, pv, a) = match dof {
                0 => (&mut g.x, &g.vx, &mut g.pvx, &mut g.ax),
                1 => (&mut g.y, &g.vy, &mut g.pvy, &mut g.ay),
                _ => (&mut g.theta, &g.omega, &mut g.pomega, &mut g.alpha),
            };
            predict_dof(x, v, pv, a, &mut self.b[dof], &mut self.c[dof], &self.d[dof], dt);
        }
    }

    /// Correct from the new forces. Returns false if any state component is not finite.
    pub fn correct(&mut self, g: &mut Grains, dt: f64, rotating: bool) -> bool {
        let mut acc = 0.0f64;
        let dofs = if rotating { 3 } else { 2 };
        for dof in 0..dofs {
            let (x, v, pv, a, f, inv) = match dof {
                0 => (&mut g.x, &mut g.vx, &g.pvx, &mut g.ax, &g.fx, &g.inv_mass),
                1 => (&mut g.y, &mut g.vy, &g.pvy, &mut g.ay, &g.fy, &g.inv_mass),
                _ => (&mut g.theta, &mut g.omega, &g.pomega, &mut g.alpha, &g.torque, &g.inv_inertia),
            };
            let (b, c, d) = (&mut self.b[dof], &mut self.c[dof], &mut self.d[dof]);
            let (k0, k1) = (GEAR_C0 * dt * dt / 2.0, GEAR_C1 * dt / 2.0);
            let (k3, k4, k5) = (GEAR_C3 * 3.0 / dt, GEAR_C4 * 12.0 / (dt * dt), GEAR_C5 * 60.0 / (dt * dt * dt));
            for k in 0..x.len() {
                let an = f[k] * inv[k];
                let da = an - a[k];
                x[k] += k0 * da;
                v[k] = pv[k] + k1 * da;
                a[k] = an;
                b[k] += k3 * da;
                c[k] += k4 * da;
                d[k] += k5 * da;
                acc += x[k] * 0.0 + v[k] * 0.0;
            }
        }
        acc == 0.0
    }
}

#[allow(clippy::too_many_arguments)]
#[inline]
fn predict_dof(x: &mut [f64], v: &[f64], pv: &mut [f64], a: &mut [f64], b: &mut [f64], c: &mut [f64], d: &[f64], dt: f64) {
    let (h2, h3, h4, h5) = (dt * dt / 2.0, dt * dt * dt / 6.0, dt.powi(4) / 24.0, dt.powi(5) / 120.0);
    for k in 0..x.len() {
        x[k] += v[k] * dt + a[k] * h2 + b[k] * h3 + c[k] * h4 + d[k] * h5;
        pv[k] = v[k] + a[k] * dt + b[k] * h2 + c[k] * h3 + d[k] * h4;
        a[k] += b[k] * dt + c[k] * h2 + d[k] * h3;
        b[k] += c[k] * dt + d[k] * h2;
        c[k] += d[k] * dt;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::fixed;

    /// The lean corrector on fixed-point sums, against the same arithmetic written out per
    /// grain with the exact conversion (`fixed::value`): the same bits when every sum is small
    /// (the vector path) and when one is not (the exact path), on grains `lo..hi` only; and a
    /// non-finite velocity is reported.
    #[test]
    fn the_lean_corrector_reads_small_and_large_fixed_sums_alike() {
        let n = 37;
        let (lo, hi) = (3, 35);
        let b = BodyTerms { grav: 0.05, c: 0.3, v_frame: 0.02 };
        let (dt, m, inv) = (0.005, 2.0, 0.5);
        for case in 0..3 {
            let mut g = Grains::default();
            g.vx = (0..n).map(|k| 0.1 * k as f64 - 1.0).collect();
            g.vy = (0..n).map(|k| 0.5 - 0.03 * k as f64).collect();
            g.ax = (0..n).map(|k| 0.01 * (k % 7) as f64).collect();
            g.ay = (0..n).map(|k| -0.02 * (k % 5) as f64).collect();
            let mut qx: Vec<i64> = (0..n).map(|k| (k as i64 - 18) * 123_456_789_011).collect();
            let qy: Vec<i64> = (0..n).map(|k| (7 - k as i64) * 98_765_432_109).collect();
            if case == 1 {
                // Past the vector path's range (2⁵¹): four or more of the largest terms (each
                // below 2⁵⁰) summed, far past any force short of a blow-up.
                qx[10] = 1 << 52;
                qx[20] = -(1 << 53) - 1;
            }
            let slots = |q: &[i64]| -> Vec<f64> { q.iter().map(|&v| f64::from_bits(v as u64)).collect() };
            let (mut sfx, mut sfy) = (slots(&qx), slots(&qy));
            let svx: Vec<f64> = (0..n).map(|k| 0.2 - 0.01 * k as f64).collect();
            let svy: Vec<f64> = (0..n).map(|k| 0.01 * k as f64).collect();
            if case == 2 {
                g.vy[17] = f64::INFINITY;
            }
            let mut want = g.clone();
            let (mut wfx, mut wfy) = (sfx.clone(), sfy.clone());
            let h = 0.5 * dt;
            for k in lo..hi {
                wfx[k] = fixed::value(wfx[k]);
                wfy[k] = fixed::value(wfy[k]);
                let (fx, fy) = b.force(wfx[k], wfy[k], m, svx[k], svy[k]);
                let (anx, any) = (fx * inv, fy * inv);
                want.vx[k] += (want.ax[k] + anx) * h;
                want.ax[k] = anx;
                want.vy[k] += (want.ay[k] + any) * h;
                want.ay[k] = any;
            }
            let ok = verlet_body_correct_monomers_lean(&mut g, &mut sfx, &mut sfy, &svx, &svy, None, b, dt, m, inv, true, lo, hi);
            assert_eq!(ok, case != 2, "case {case}");
            let same = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(p, q)| p.to_bits() == q.to_bits());
            assert!(same(&sfx, &wfx) && same(&sfy, &wfy), "case {case}: values");
            assert!(same(&g.vx, &want.vx) && same(&g.vy, &want.vy), "case {case}: velocities");
            assert!(same(&g.ax, &want.ax) && same(&g.ay, &want.ay), "case {case}: accelerations");
        }
    }

    /// A block of the corrector tests: grains `lo..hi` of `n`, their velocities and
    /// accelerations, the sub-grains' predicted velocities, force sums and impulse sums (k % 4
    /// == 0 none, 1 along x, 2 along y, 3 both, outside the block too), and the constants.
    struct Fixture {
        g: Grains,
        s: Subs,
        lo: usize,
        hi: usize,
        b: BodyTerms,
        dt: f64,
        m: f64,
        inv: f64,
    }

    fn slot(q: i64) -> f64 {
        f64::from_bits(q as u64)
    }

    fn fixture() -> Fixture {
        let n = 41;
        let mut g = Grains::default();
        g.x = (0..n).map(|k| 0.3 * k as f64 - 0.7).collect();
        g.y = (0..n).map(|k| 1.0 + 0.05 * (k % 7) as f64).collect();
        g.vx = (0..n).map(|k| 0.07 * k as f64 - 1.3).collect();
        g.vy = (0..n).map(|k| 0.2 - 0.01 * k as f64).collect();
        g.ax = (0..n).map(|k| 0.03 * (k % 3) as f64).collect();
        g.ay = (0..n).map(|k| -0.01 * (k % 4) as f64).collect();
        (g.pvx, g.pvy) = (vec![0.0; n], vec![0.0; n]);
        let mut s = Subs { x: g.x.clone(), y: g.y.clone(), ..Subs::default() };
        s.vx = (0..n).map(|k| 0.1 - 0.02 * k as f64).collect();
        s.vy = (0..n).map(|k| 0.03 * k as f64).collect();
        s.fx = (0..n).map(|k| slot((k as i64 - 20) * 111_111_111_111)).collect();
        s.fy = (0..n).map(|k| slot((3 - k as i64) * 77_777_777_777)).collect();
        s.jx = (0..n).map(|k| slot(if k % 4 == 1 || k % 4 == 3 { (k as i64 - 17) * 5_432_109_876 + 1 } else { 0 })).collect();
        s.jy = (0..n).map(|k| slot(if k % 4 >= 2 { (11 - k as i64) * 3_210_987_654 - 1 } else { 0 })).collect();
        let b = BodyTerms { grav: 0.05, c: 0.3, v_frame: -0.01 };
        Fixture { g, s, lo: 5, hi: 38, b, dt: 0.001, m: 4.0, inv: 0.25 }
    }

    fn same(a: &[f64], b: &[f64]) -> bool {
        a.iter().zip(b).all(|(p, q)| p.to_bits() == q.to_bits())
    }

    /// The corrector with the impulses in its pass gives what the corrector and then
    /// `World::apply_impulses` give (written out here): the same velocities, accelerations and
    /// force values to the bit, and its block's impulse sums zeroed, others untouched. Grains
    /// with an impulse along x alone, y alone, both or neither, with small sums and with an
    /// impulse sum past the vector path's range, and with a non-finite velocity (reported as
    /// before the impulses).
    #[test]
    fn the_corrector_applies_impulses_as_the_plain_step_does() {
        for case in 0..3 {
            let Fixture { mut g, mut s, lo, hi, b, dt, m, inv } = fixture();
            if case == 1 {
                s.jx[13] = slot(1 << 53);
            }
            if case == 2 {
                g.vy[22] = f64::NAN;
            }
            let (mut want, mut w) = (g.clone(), s.clone());
            let want_ok = verlet_body_correct_monomers_lean(&mut want, &mut w.fx, &mut w.fy, &w.vx, &w.vy, None, b, dt, m, inv, true, lo, hi);
            for k in lo..hi {
                let (jx, jy) = (fixed::value(w.jx[k]), fixed::value(w.jy[k]));
                w.jx[k] = 0.0;
                w.jy[k] = 0.0;
                if jx == 0.0 && jy == 0.0 {
                    continue;
                }
                want.vx[k] += jx * inv;
                want.vy[k] += jy * inv;
            }
            let ok = verlet_body_correct_monomers_lean(&mut g, &mut s.fx, &mut s.fy, &s.vx, &s.vy, Some((&mut s.jx, &mut s.jy)), b, dt, m, inv, true, lo, hi);
            assert_eq!((ok, want_ok), (case != 2, case != 2), "case {case}");
            assert!(same(&s.fx, &w.fx) && same(&s.fy, &w.fy), "case {case}: values");
            assert!(same(&g.vx, &want.vx) && same(&g.vy, &want.vy), "case {case}: velocities");
            assert!(same(&g.ax, &want.ax) && same(&g.ay, &want.ay), "case {case}: accelerations");
            assert!(same(&s.jx, &w.jx) && same(&s.jy, &w.jy), "case {case}: impulse sums");
            assert!(s.jx[..lo].iter().chain(&s.jx[hi..]).any(|&v| v != 0.0), "case {case}: the test has impulses outside the block");
        }
    }

    /// The skewed block's fused corrector and prediction gives, to the bit, what the
    /// corrector (with or without impulses), the prediction and the two motion tests give
    /// one after the other: with small and large sums (the exact path), a non-finite velocity,
    /// sub-grains outside the range and sub-grains past either list's limit.
    #[test]
    fn the_fused_corrector_and_prediction_are_the_three_passes() {
        for case in 0..8 {
            let (kick, large, nan, far) = (case & 1 != 0, case & 2 != 0, case == 4, case & 4 != 0);
            let Fixture { mut g, mut s, lo, hi, b, dt, m, inv } = fixture();
            if large {
                s.fy[17] = slot(1 << 53);
            }
            if nan {
                g.vy[22] = f64::NAN;
            }
            // References behind the predicted positions, by more than the second list's limit
            // for the first list and less for the second; with `far`, one sub-grain past the
            // first list's limit and another past the second's but not the first's (each test
            // by its own limit).
            let m0 = hi - lo;
            let mut xr1: Vec<f64> = (lo..hi).map(|k| g.x[k] - 0.15).collect();
            let yr1: Vec<f64> = (lo..hi).map(|k| g.y[k]).collect();
            let xr2: Vec<f64> = (lo..hi).map(|k| g.x[k] - 0.001).collect();
            let mut yr2 = yr1.clone();
            if far {
                xr1[3] -= 0.2;
                yr2[m0 - 2] += 0.141;
            }
            let (lim1, lim2) = (0.05, 0.01);
            let (l0, h0) = (0.0, if far { 9.0 } else { 100.0 });
            let (mut wg, mut ws) = (g.clone(), s.clone());
            let impulses = kick.then_some((&mut ws.jx[..], &mut ws.jy[..]));
            let want_ok = verlet_body_correct_monomers_lean(&mut wg, &mut ws.fx, &mut ws.fy, &ws.vx, &ws.vy, impulses, b, dt, m, inv, true, lo, hi);
            let want_inside = predict_monomers_block_skew(&mut wg, &mut ws, dt, lo, hi, l0, h0);
            let moved = |xr: &[f64], yr: &[f64], lim: f64| {
                (lo..hi).any(|k| {
                    let (dx, dy) = (ws.x[k] - xr[k - lo], ws.y[k] - yr[k - lo]);
                    !(dx * dx + dy * dy <= lim)
                })
            };
            let want = CorrectPredict { finite: want_ok, inside: want_inside, moved: (moved(&xr1, &yr1, lim1), moved(&xr2, &yr2, lim2)) };
            let refs = Refs { xr1: &xr1, yr1: &yr1, lim1, xr2: &xr2, yr2: &yr2, lim2 };
            let got = verlet_correct_predict_monomers_lean(&mut g, &mut s, kick, b, dt, m, inv, lo, hi, l0, h0, refs);
            assert_eq!(got, want, "case {case}");
            assert_eq!((want.finite, want.inside, want.moved), (!nan, !far, (far, far)), "case {case}: the case tests what it says");
            for (name, a, w) in [
                ("x", &g.x, &wg.x),
                ("y", &g.y, &wg.y),
                ("vx", &g.vx, &wg.vx),
                ("vy", &g.vy, &wg.vy),
                ("ax", &g.ax, &wg.ax),
                ("ay", &g.ay, &wg.ay),
                ("sx", &s.x, &ws.x),
                ("sy", &s.y, &ws.y),
                ("svx", &s.vx, &ws.vx),
                ("svy", &s.vy, &ws.vy),
                ("sfx", &s.fx, &ws.fx),
                ("sfy", &s.fy, &ws.fy),
                ("sjx", &s.jx, &ws.jx),
                ("sjy", &s.jy, &ws.jy),
            ] {
                assert!(same(a, w), "case {case}: {name}");
            }
        }
    }
}
