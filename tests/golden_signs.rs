//! Golden drift signs (issue 5): the monomer, dimer and trimer drift of the default model at
//! A_d = 0.75 and 1.5, teeth as they are and reversed, re-run from the seed and duration
//! stored in tests/golden/drift_signs.toml (made by running the simulator:
//! `cargo run --release -- golden --write --file tests/golden/drift_signs.toml`); every case
//! must keep its sign with significance (|<v>| ≥ 3 SE over 10 blocks; "0": ≤ 2 SE and below
//! 0.1 cm/s), and reversing the teeth must flip every sign. The cases run in parallel on all
//! cores.

mod common;

use grain_ratchet::analysis::golden::{self, GoldenFile};

fn load() -> GoldenFile {
    let path = common::repo_path("tests/golden/drift_signs.toml");
    toml::from_str(&std::fs::read_to_string(path).expect("golden file")).expect("golden file parses")
}

#[test]
fn drift_signs_hold_with_significance_and_flip_under_reversal() {
    let file = load();
    assert_eq!(file.case.len(), 12, "3 species × 2 amplitudes × 2 orientations");
    let res = golden::run_all(&file.case).unwrap();
    let mut report = String::new();
    let mut bad = vec![];
    for (c, &(v, se)) in file.case.iter().zip(&res) {
        let got = golden::class(v, se);
        report += &format!("{} A={} reversed={}: golden {} now {:.3e} ± {:.1e} → {:?}\n", c.preset, c.amplitude, c.reversed, c.sign, v, se, got);
        if got != Some(c.sign) {
            bad.push(format!("{} A={} reversed={}", c.preset, c.amplitude, c.reversed));
        }
    }
    eprint!("{report}");
    assert!(bad.is_empty(), "signs changed: {bad:?}\n{report}");
    // Reversing the teeth reverses the drift: the golden signs of each pair are opposite
    // (or both 0).
    for c in file.case.iter().filter(|c| !c.reversed) {
        let r = file.case.iter().find(|r| r.reversed && r.preset == c.preset && r.amplitude == c.amplitude).expect("reversed twin");
        assert_eq!(r.sign, -c.sign, "{} A={}: reversal does not flip the sign", c.preset, c.amplitude);
    }
}

#[test]
fn golden_cases_are_the_default_model() {
    // The cases are plain presets with only the amplitude and the orientation changed.
    for c in load().case {
        let s = golden::scene(&c).unwrap();
        let mut p = grain_ratchet::Scene::load(&c.preset).unwrap();
        p.drive.amplitude = c.amplitude;
        p.base.reversed = c.reversed;
        assert_eq!(s.model, p.model);
        assert_eq!((s.run.dt, s.run.integrator), (p.run.dt, p.run.integrator));
    }
}
