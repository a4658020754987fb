//! Initial placement: grains dropped one at a time, in a seeded random species order, at
//! random x and orientation, each resting just above everything already placed beneath it
//! (a rain deposit), all above the reach of the base at any drive phase. No two sub-grains of
//! different grains start closer than r_g. The grains start at rest and fall onto the
//! vibrating base during the transient. Large scenes ([`super::neighbors::is_large`]: 4096
//! sub-grains or more) are numbered in x order after the drop (the same placement), so that
//! neighbours lie near each other in memory; smaller ones by species (the same placement), so
//! that the step handles each species' grains together.

use super::rng::SplitMix64;
use crate::model::grain;
use crate::scene::Scene;
use glam::DVec2;
use super::neighbors::is_large;

/// A placed grain: species index, sub-grain count, centre of mass and angle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placed {
    pub species: usize,
    pub n: usize,
    pub x: f64,
    pub y: f64,
    pub theta: f64,
}

/// Random extra gap above the pile, as a fraction of r_g.
const GAP: f64 = 0.05;

pub fn place(scene: &Scene) -> Vec<Placed> {
    let m = &scene.model;
    let r = m.r_g;
    let width = scene.container.width;
    let mut rng = SplitMix64::new(scene.run.seed);
    let mut order: Vec<usize> = scene
        .species
        .iter()
        .enumerate()
        .flat_map(|(i, s)| std::iter::repeat_n(i, s.count))
        .collect();
    rng.shuffle(&mut order);

    let nb = ((width / (r / 4.0)).ceil() as usize).max(1);
    let bw = width / nb as f64;
    let floor = scene.drive.amplitude + scene.base.tooth_height + m.wall_range.max(r) + 0.5 * r;
    // tops[b]: highest centre of any placed sub-grain within r_g horizontally of bin b.
    let mut tops = vec![floor - r; nb];
    let bin = |x: f64| -> usize {
        let xw = x - (x / width).floor() * width;
        ((xw / bw) as usize).min(nb - 1)
    };
    let mut out = Vec::with_capacity(order.len());
    for sp in order {
        let n = scene.species[sp].n;
        let x = rng.uniform() * width;
        let theta = if n > 1 { rng.uniform() * std::f64::consts::PI } else { 0.0 };
        let axis = DVec2::from_angle(theta);
        let arm = |k: usize| axis * grain::arm(n, k, r);
        let mut y = f64::NEG_INFINITY;
        for k in 0..n {
            let a = arm(k);
            y = y.max(tops[bin(x + a.x)] + r - a.y);
        }
        y += GAP * r * rng.uniform();
        for k in 0..n {
            let p = DVec2::new(x, y) + arm(k);
            let (xk, yk) = (p.x, p.y);
            let lo = ((xk - r) / bw).floor() as i64;
            let hi = ((xk + r) / bw).floor() as i64;
            for b in lo..=hi {
                let b = b.rem_euclid(nb as i64) as usize;
                tops[b] = tops[b].max(yk);
            }
        }
        out.push(Placed { species: sp, n, x, y, theta });
    }
    if is_large(scene.sub_grains()) {
        out.sort_by(|a, b| a.x.total_cmp(&b.x));
    } else {
        // Numbered by species (in the drop's order within each): the step then runs over
        // each species' grains with loops of fixed length (`World`'s runs).
        out.sort_by_key(|p| p.species);
    }
    out
}
