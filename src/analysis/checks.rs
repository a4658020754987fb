//! The checks the paper states in passing (issue 5, item 6): a single grain (N_n = 1) drifts
//! as a pile of one layer (L = 1) does; Λ = 5, 10, 40 give the same ⟨v⟩ as Λ = 20 within
//! error (grain counts ∝ Λ, so the number of layers is kept); grains of 4 and 5 sub-grains
//! drift little or not at all. `ratchet checks` runs them (docs/REPRODUCTION.md).

use super::sweep::{self, Point};
use crate::error::Result;
use crate::scene::Scene;

/// One case of a check.
#[derive(Clone, Debug)]
pub struct Case {
    /// "single", "lambda" or "n-mer".
    pub group: &'static str,
    /// Sub-grains per grain.
    pub n: usize,
    /// Box width Λ.
    pub lambda: f64,
    /// Number of grains.
    pub count: usize,
    pub scene: Scene,
}

/// The pure piles of Table I rows 1–3, by sub-grains per grain.
pub const PILES: [(&str, usize); 3] = [("table1-1-monomers", 1), ("table1-2-dimers", 2), ("table1-3-trimers", 3)];
/// Box widths compared with the paper's Λ = 20.
pub const LAMBDAS: [f64; 4] = [5.0, 10.0, 20.0, 40.0];
/// Sub-grains of one full layer over Λ = 20 (20 / r_g): the pile compared with a single grain.
pub const ONE_LAYER_SUBS: usize = 50;

/// Every case, each scene passed through `prepare` (the reading, extra settings, duration)
/// before its counts and width are set.
pub fn cases(prepare: &dyn Fn(&str) -> Result<Scene>) -> Result<Vec<Case>> {
    let mut out = vec![];
    for &(preset, n) in &PILES {
        let base = prepare(preset)?;
        let count0 = base.species[0].count;
        for (count, group) in [(1, "single"), (ONE_LAYER_SUBS.div_ceil(n), "single")] {
            let s = sweep::set_param(&base, "count", count as f64)?;
            out.push(Case { group, n, lambda: s.container.width, count, scene: s });
        }
        for &l in &LAMBDAS {
            let s = sweep::set_param(&base, "lambda", l)?;
            let count = ((count0 as f64 * l / base.container.width).round() as usize).max(1);
            let s = sweep::set_param(&s, "count", count as f64)?;
            out.push(Case { group: "lambda", n, lambda: l, count, scene: s });
        }
    }
    for (preset, n) in [("table1-1-monomers", 1), ("4-mers", 4), ("5-mers", 5)] {
        let s = prepare(preset)?;
        out.push(Case { group: "n-mer", n, lambda: s.container.width, count: s.species[0].count, scene: s });
    }
    Ok(out)
}

/// Run every case with `seeds` seeds, all in parallel.
pub fn run(cases: &[Case], seeds: usize, done: &(dyn Fn() + Sync)) -> Result<Vec<Point>> {
    let scenes: Vec<(f64, Scene)> = cases.iter().enumerate().map(|(i, c)| (i as f64, c.scene.clone())).collect();
    sweep::sweep(&scenes, seeds, done)
}

/// Whether two drifts agree within `k` combined standard errors.
pub fn agree(a: (f64, f64), b: (f64, f64), k: f64) -> bool {
    (a.0 - b.0).abs() <= k * (a.1 * a.1 + b.1 * b.1).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_scale_with_the_box_and_the_tooth_width_is_kept() {
        let c = cases(&|p| Scene::load(p)).unwrap();
        let l5 = c.iter().find(|c| c.group == "lambda" && c.n == 2 && c.lambda == 5.0).unwrap();
        assert_eq!((l5.count, l5.scene.base.teeth, l5.scene.container.width), (25, 4, 5.0));
        let l40 = c.iter().find(|c| c.group == "lambda" && c.n == 3 && c.lambda == 40.0).unwrap();
        assert_eq!((l40.count, l40.scene.base.teeth), (140, 32));
        let one = c.iter().filter(|c| c.group == "single" && c.n == 3).map(|c| c.count).collect::<Vec<_>>();
        assert_eq!(one, vec![1, 17]);
        assert_eq!(c.iter().filter(|c| c.group == "n-mer").map(|c| c.scene.species[0].n * c.count).collect::<Vec<_>>(), vec![200, 200, 200]);
    }

    #[test]
    fn agreement_is_within_combined_errors() {
        assert!(agree((1.0, 0.3), (1.8, 0.4), 2.0));
        assert!(!agree((1.0, 0.3), (2.1, 0.4), 2.0));
    }
}
