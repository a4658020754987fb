//! Golden drift signs (issue 5): the sign of the monomer, dimer and trimer drift of the
//! default model at A_d = 0.75 and 1.5, with the teeth as they are and reversed, each with
//! statistical significance. The values come from running the simulator
//! (`ratchet golden --write --file tests/golden/drift_signs.toml`) and are stored with the seeds and
//! duration that made them; tests/golden_signs.rs re-runs every case and checks the sign.

use super::sweep;
use crate::error::{Error, Result};
use crate::scene::Scene;
use crate::units;
use serde::{Deserialize, Serialize};

/// A nonzero sign needs |⟨v⟩| ≥ 3 SE over the 10 blocks.
pub const SIGNIFICANT: f64 = 3.0;
/// "≈ 0" needs |⟨v⟩| ≤ 2 SE and below this bound (cm/s).
pub const ZERO_BOUND_CM_S: f64 = 0.1;
/// Longest run the regeneration tries before calling a case unresolved.
pub const MAX_DURATION: f64 = 16_000.0;

/// Sign class of a drift: +1, −1, 0 (≈ 0), or None if neither significant nor ≈ 0.
pub fn class(v: f64, se: f64) -> Option<i32> {
    if v.abs() >= SIGNIFICANT * se {
        Some(if v > 0.0 { 1 } else { -1 })
    } else if v.abs() <= 2.0 * se && units::to_cm_s(v.abs()) < ZERO_BOUND_CM_S {
        Some(0)
    } else {
        None
    }
}

/// One golden case.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    pub preset: String,
    pub amplitude: f64,
    pub reversed: bool,
    /// Independent runs; their drifts are combined (mean, √(Σ SE²)/K as in sweeps).
    pub seeds: Vec<u64>,
    pub duration: f64,
    /// Expected sign class: 1, −1 or 0.
    pub sign: i32,
    /// Combined ⟨v⟩ and SE (simulation units) of the runs that made the case, for the record.
    pub v: f64,
    pub se: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoldenFile {
    /// How the file was made.
    pub command: String,
    pub case: Vec<Case>,
}

/// Seeds of a new case.
pub const SEEDS: [u64; 2] = [1, 2];

/// The scene of a case, with its first seed.
pub fn scene(c: &Case) -> Result<Scene> {
    let mut s = Scene::load(&c.preset)?;
    s.drive.amplitude = c.amplitude;
    s.base.reversed = c.reversed;
    s.run.seed = *c.seeds.first().ok_or_else(|| Error::input(format!("golden case {}", c.preset), "seeds = []", "at least one seed"))?;
    s.run.duration = c.duration;
    s.validate()?;
    Ok(s)
}

/// Combined ⟨v⟩ and SE of every case: all (case, seed) runs in parallel on all cores.
pub fn run_all(cases: &[Case]) -> Result<Vec<(f64, f64)>> {
    let mut jobs = vec![];
    for (i, c) in cases.iter().enumerate() {
        let s = scene(c)?;
        for &seed in &c.seeds {
            let mut s = s.clone();
            s.run.seed = seed;
            jobs.push((i, s));
        }
    }
    let runs: Vec<(usize, sweep::RunResult)> = sweep::longest_first(&jobs, |(_, s)| sweep::cost(s), |(i, s)| Ok((*i, sweep::run_one(s)?)))?;
    Ok((0..cases.len())
        .map(|i| {
            let mine: Vec<sweep::RunResult> = runs.iter().filter(|r| r.0 == i).map(|r| r.1.clone()).collect();
            sweep::combine(&mine).0[0]
        })
        .collect())
}

/// The cases of the golden file: pure Table I piles at A_d = 0.75 and 1.5, teeth as they are
/// and reversed, seeds [`SEEDS`], with the shortest duration (doubling from 2000) that
/// resolves the sign class; `note` reports progress.
pub fn regenerate(note: &dyn Fn(&str)) -> Result<Vec<Case>> {
    let mut cases: Vec<Case> = vec![];
    for preset in ["table1-1-monomers", "table1-2-dimers", "table1-3-trimers"] {
        for amplitude in [0.75, 1.5] {
            for reversed in [false, true] {
                cases.push(Case { preset: preset.into(), amplitude, reversed, seeds: SEEDS.to_vec(), duration: 2000.0, sign: 0, v: 0.0, se: 0.0 });
            }
        }
    }
    let mut open: Vec<usize> = (0..cases.len()).collect();
    while !open.is_empty() {
        let batch: Vec<Case> = open.iter().map(|&i| cases[i].clone()).collect();
        let res = run_all(&batch)?;
        let mut still = vec![];
        for (&i, &(v, se)) in open.iter().zip(&res) {
            let c = &mut cases[i];
            c.v = v;
            c.se = se;
            match class(v, se) {
                Some(k) => {
                    c.sign = k;
                    note(&format!("{} A={} reversed={}: {:+.3} ± {:.3} cm/s → {k} at duration {}", c.preset, c.amplitude, c.reversed, units::to_cm_s(v), units::to_cm_s(se), c.duration));
                }
                None if c.duration * 2.0 <= MAX_DURATION => {
                    c.duration *= 2.0;
                    still.push(i);
                }
                None => {
                    return Err(Error::input(
                        format!("golden case {} A={} reversed={}", c.preset, c.amplitude, c.reversed),
                        format!("{:+.4} ± {:.4} cm/s", units::to_cm_s(v), units::to_cm_s(se)),
                        format!("a resolved sign (|v| ≥ {SIGNIFICANT} SE, or ≤ 2 SE and < {ZERO_BOUND_CM_S} cm/s) within {MAX_DURATION} time units"),
                    ));
                }
            }
        }
        open = still;
    }
    Ok(cases)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classes() {
        assert_eq!(class(1.0, 0.3), Some(1));
        assert_eq!(class(-1.0, 0.3), Some(-1));
        assert_eq!(class(1e-4, 1e-4), Some(0));
        assert_eq!(class(2.5e-4, 1e-4), None);
        // ≈ 0 within 2 SE but above the bound: unresolved.
        assert_eq!(class(1e-3, 6e-4), None);
    }
}
