//! Open-boundary separation (issue 5, item 7; the paper's proposal of a device): a mixture
//! fed in the middle of a long ratchet, each grain collected when it reaches either end.
//!
//! The box stays periodic in the core; the ends are made open here. The mixture starts as a
//! heap over the middle `feed_width` (placed as the scene's own drop over that width, shifted
//! by a whole number of teeth so the profile under it is the same). Every `interval` steps a
//! grain whose centre is within `margin` of x = 0 or x = Λ is counted as collected at that
//! end (with its species and the time) and fed back in: moved to a random x in the feed
//! window, above everything there, at rest ([`World::relocate`]). The feed therefore delivers
//! each species at the rate it leaves, and the box holds the same mixture throughout: the
//! measurement is the steady separating flux. Grains never cross the periodic seam: they are
//! collected before (a grain moves ≪ `margin` in `interval` steps; checked).

use crate::error::{Error, Result};
use crate::scene::Scene;
use crate::sim::World;
use crate::sim::init;
use crate::sim::rng::SplitMix64;

/// Parameters of the open-boundary scene. Defaults in [`SeparationParams::default`].
#[derive(Clone, Debug)]
pub struct SeparationParams {
    /// Length of the ratchet Λ (simulation units; default 60, 48 teeth of 1.25).
    pub width: f64,
    /// Width of the feed window in the middle (default 20, the paper's Λ).
    pub feed_width: f64,
    /// Distance from either end within which a grain is collected (default 2.5, two teeth).
    pub margin: f64,
    /// Steps between collection checks (default 20: 0.1 time units at dt 0.005).
    pub interval: u64,
    /// Times at which the cumulative counts are sampled for the output (default every 50
    /// time units).
    pub sample_every: f64,
}

impl Default for SeparationParams {
    fn default() -> Self {
        SeparationParams { width: 60.0, feed_width: 20.0, margin: 2.5, interval: 20, sample_every: 50.0 }
    }
}

/// One collected grain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Collected {
    pub time: f64,
    pub species: usize,
    /// 0: the left end (x → 0), 1: the right end (x → Λ).
    pub end: usize,
}

/// The outcome: every collected grain and the cumulative counts sampled over time.
#[derive(Clone, Debug)]
pub struct Separation {
    pub collected: Vec<Collected>,
    /// (time, counts[species][end]) at every sample time.
    pub samples: Vec<(f64, Vec<[u64; 2]>)>,
    pub steps: u64,
    pub state_hash: u64,
}

/// The long scene: `scene` with its box stretched to `p.width` (same tooth width, so
/// `teeth` grows) and its grain counts kept (they start as a heap over the feed window).
pub fn long_scene(scene: &Scene, p: &SeparationParams) -> Result<Scene> {
    let w = scene.container.width / scene.base.teeth as f64;
    let check = |field: &str, v: f64, ok: bool, allowed: String| if ok { Ok(()) } else { Err(Error::input(field, v, allowed)) };
    check("--width", p.width, p.width.is_finite() && (p.width / w).fract().abs() < 1e-9 && p.width >= 4.0 * w, format!("a multiple of the tooth width {w} of at least {}", 4.0 * w))?;
    check("--feed-width", p.feed_width, p.feed_width.is_finite() && (p.feed_width / w).fract().abs() < 1e-9 && p.feed_width >= w && p.feed_width + 4.0 * p.margin <= p.width, format!("a multiple of the tooth width {w}, at most --width − 4 × --margin"))?;
    check("--margin", p.margin, p.margin.is_finite() && p.margin >= scene.model.r_g, format!("at least r_g = {}", scene.model.r_g))?;
    check("--interval", p.interval as f64, p.interval >= 1, "at least 1 step".into())?;
    check("--sample-every", p.sample_every, p.sample_every.is_finite() && p.sample_every > 0.0, "a positive time".into())?;
    let mut s = scene.clone();
    s.container.width = p.width;
    s.base.teeth = (p.width / w).round() as usize;
    s.validate()?;
    Ok(s)
}

/// The feed window's offset: (Λ − feed width)/2 rounded down to whole teeth.
fn feed_offset(s: &Scene, p: &SeparationParams) -> f64 {
    let w = s.container.width / s.base.teeth as f64;
    ((p.width - p.feed_width) / 2.0 / w).floor() * w
}

/// Run the open-boundary scene for `scene.run.duration` (after no transient: the heap's
/// spreading is part of the experiment). `progress(step)` is called every interval.
pub fn run(scene: &Scene, p: &SeparationParams, progress: &dyn Fn(u64)) -> Result<Separation> {
    let long = long_scene(scene, p)?;
    let mut narrow = scene.clone();
    let w = scene.container.width / scene.base.teeth as f64;
    narrow.container.width = p.feed_width;
    narrow.base.teeth = (p.feed_width / w).round() as usize;
    let off = feed_offset(&long, p);
    let placed: Vec<init::Placed> = init::place(&narrow).into_iter().map(|q| init::Placed { x: q.x + off, ..q }).collect();
    let mut world = World::with_placement(&long, &placed)?;
    let mut rng = SplitMix64::new(long.run.seed ^ 0x5e9a_7a71_0000_0001);
    let steps = long.steps();
    let ns = long.species.len();
    let mut counts = vec![[0u64; 2]; ns];
    let mut collected = vec![];
    let mut samples = vec![(0.0, counts.clone())];
    let mut next_sample = p.sample_every;
    let r = long.model.r_g;
    // The fastest a grain may move between checks before it could skip the margin.
    let max_move = p.margin / 2.0;
    let mut last_x: Vec<f64> = world.grains.x.clone();
    while world.step < steps {
        let n = p.interval.min(steps - world.step);
        world.run(n)?;
        let mut moved = false;
        for g in 0..world.grains.len() {
            let x = world.grains.x[g] + world.grains.image[g] as f64 * p.width;
            if (x - last_x[g]).abs() > max_move {
                return Err(Error::input("--interval", p.interval, format!("fewer steps: grain {g} moved {:.3} in one interval, more than margin/2 = {max_move}", (x - last_x[g]).abs())));
            }
            let end = if x < p.margin {
                0
            } else if x > p.width - p.margin {
                1
            } else {
                last_x[g] = x;
                continue;
            };
            let sp = world.grains.species[g] as usize;
            counts[sp][end] += 1;
            collected.push(Collected { time: world.time(), species: sp, end });
            // Feed it back: a random x in the window, above every sub-grain within reach.
            let nx = off + rng.uniform() * p.feed_width;
            let theta = rng.uniform() * std::f64::consts::PI;
            let half = 0.5 * (world.grains.n[g] as f64 - 1.0) * r;
            let top = (0..world.subs.x.len())
                .filter(|&q| world.subs.grain[q] as usize != g && (world.subs.x[q] - nx).abs() <= half + 2.0 * r)
                .map(|q| world.subs.y[q])
                .fold(world.drive_now().y + long.base.tooth_height, f64::max);
            world.relocate(g, nx, top + half + 2.0 * r, theta);
            last_x[g] = world.grains.x[g];
            moved = true;
        }
        if moved {
            world.refresh()?;
        }
        while world.time() >= next_sample - 1e-9 {
            samples.push((next_sample, counts.clone()));
            next_sample += p.sample_every;
        }
        progress(world.step);
    }
    Ok(Separation { collected, samples, steps: world.step, state_hash: world.state_hash() })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene() -> Scene {
        let mut s = Scene::load("table1-5-mono-di").unwrap();
        s.run.duration = 100.0;
        s
    }

    #[test]
    fn the_long_scene_keeps_the_teeth_and_the_heap_sits_in_the_middle() {
        let p = SeparationParams::default();
        let l = long_scene(&scene(), &p).unwrap();
        assert_eq!((l.container.width, l.base.teeth), (60.0, 48));
        assert_eq!(feed_offset(&l, &p), 20.0);
        assert!(long_scene(&scene(), &SeparationParams { width: 61.0, ..p.clone() }).is_err());
        assert!(long_scene(&scene(), &SeparationParams { feed_width: 58.0, ..p }).is_err());
    }

    #[test]
    fn grains_reaching_an_end_are_counted_and_fed_back() {
        // A short box: the heap's edges are within the margins at once.
        let p = SeparationParams { width: 25.0, feed_width: 20.0, margin: 1.0, interval: 20, sample_every: 25.0 };
        let a = run(&scene(), &p, &|_| {}).unwrap();
        assert!(!a.collected.is_empty(), "grains at the heap's edges reach the margins");
        let total: u64 = a.samples.last().unwrap().1.iter().map(|c| c[0] + c[1]).sum();
        assert_eq!(total as usize, a.collected.len());
        assert_eq!(a.samples.len(), 5);
        assert!(a.collected.iter().any(|c| c.end == 0) && a.collected.iter().any(|c| c.end == 1), "both ends");
        // deterministic
        assert_eq!(run(&scene(), &p, &|_| {}).unwrap().state_hash, a.state_hash);
    }
}
