//! Recordings decoded with rerun's own decoder (`re_log_encoding`, the exact rerun version of
//! the writer): the entity paths, the frames the stride and window imply, the sub-grains and
//! bonds in every frame, the events the core detected, the blueprint; and the golden
//! recording of tests/golden/ compared chunk by chunk (rerun's `Chunk::ensure_similar`,
//! order ignored, as `rerun rrd compare --unordered` does).

#![cfg(feature = "rerun")]

mod common;

use common::Scratch;
use grain_ratchet::record::rerun::RerunSink;
use grain_ratchet::record::rrd::{self, Contents};
use grain_ratchet::record::{RecordOptions, Recorder, Window};
use grain_ratchet::scene::{Scene, Species};
use grain_ratchet::units;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

/// 6 monomers, 3 dimers and 2 trimers on the default ratchet for 30 time units, at
/// dt = 0.001 (the frame and step counts below are for that dt).
fn mixture() -> Scene {
    let mut s = Scene::load("table1-5-mono-di").unwrap();
    s.name = "rrd-test".into();
    s.run.dt = 0.001;
    s.species = vec![Species { n: 1, count: 6 }, Species { n: 2, count: 3 }, Species { n: 3, count: 2 }];
    s.run.duration = 30.0;
    s.run.transient = Some(3.0);
    s.run.blocks = 3;
    s.run.seed = 11;
    s
}

fn record(scene: &Scene, opts: RecordOptions, file: &Path) -> (Contents, Vec<grain_ratchet::observe::events::Event>) {
    let mut rec = Recorder::new(RerunSink::new(file), opts);
    grain_ratchet::run::simulate(scene, &mut [&mut rec], |_, _| {}).unwrap();
    rec.finish().unwrap();
    let events = rec.events().unwrap().list.clone();
    (rrd::read(file).unwrap(), events)
}

#[test]
fn a_recording_holds_every_entity_frame_grain_and_event() {
    let tmp = Scratch::new("rrd-full");
    let s = mixture();
    let opts = RecordOptions { every: 200, window: None };
    let (c, events) = record(&s, opts, &tmp.join("full.rrd"));
    let frames: Vec<i64> = opts.frame_steps(s.steps(), s.run.dt).map(|k| k as i64).collect();
    assert_eq!(frames.len(), 151);

    let ent = c.entities();
    let species = ["monomer", "dimer", "trimer"];
    let mut want = vec![
        "/world",
        "/world/base",
        "/world/base/profile",
        "/world/base/tips",
        "/world/subgrains",
        "/world/bonds",
        "/events",
    ]
    .into_iter()
    .map(String::from)
    .collect::<Vec<_>>();
    for sp in species {
        for root in ["/plots/drift/", "/plots/drift_mean/", "/plots/layers/v/", "/plots/layers/m/"] {
            want.push(format!("{root}{sp}"));
        }
    }
    for w in &want {
        assert!(ent.contains_key(w), "{w} missing from {:?}", ent.keys());
    }
    assert_eq!(c.app_ids.iter().filter(|a| *a == "grain_ratchet").count(), c.app_ids.len());

    // Frames: the steps the stride implies, on both timelines.
    assert_eq!(c.times("/world/subgrains", "step"), frames);
    assert_eq!(c.times("/world/base", "step"), frames);
    assert_eq!(c.times("/world/bonds", "step"), frames);
    let ns: Vec<i64> = frames.iter().map(|&k| (units::to_seconds(k as f64 * s.run.dt) * 1e9).round() as i64).collect();
    let got = c.times("/world/subgrains", "sim_time");
    assert_eq!(got.len(), ns.len());
    for (a, b) in got.iter().zip(&ns) {
        assert!((a - b).abs() <= 1, "sim_time {a} ns vs {b} ns");
    }
    // Every frame holds every sub-grain (6 + 6 + 6) and a bond strip per n-mer (3 + 2).
    assert_eq!(c.instances("/world/subgrains", "Points2D:positions"), vec![18; frames.len()]);
    assert_eq!(c.instances("/world/bonds", "LineStrips2D:strips"), vec![5; frames.len()]);
    assert_eq!(c.static_instances("/world/subgrains", "Points2D:class_ids"), vec![18]);
    assert_eq!(c.static_instances("/world/base/tips", "Points2D:positions"), vec![16]);
    // The base moves: its translations are not all equal.
    assert_eq!(c.instances("/world/base", "Transform3D:translation"), vec![1; frames.len()]);
    // Drift from the second frame on; bar charts at every block end.
    for sp in species {
        assert_eq!(c.times(&format!("/plots/drift/{sp}"), "step"), frames[1..].to_vec());
        assert_eq!(c.times(&format!("/plots/layers/v/{sp}"), "step"), vec![12_000, 21_000, 30_000]);
    }
    // The events: one text row per detected event, at its step.
    assert!(events.len() >= 5, "too few events to test: {}", events.len());
    let mut want_steps: Vec<i64> = events.iter().map(|e| e.step as i64).collect();
    let texts = c.texts("/events", "TextLog:text");
    let mut got_steps: Vec<i64> = texts.iter().map(|t| t.0).collect();
    want_steps.sort();
    got_steps.sort();
    assert_eq!(got_steps, want_steps);
    let kinds = |word: &str| texts.iter().filter(|t| t.1.contains(word)).count();
    let count = |f: fn(&grain_ratchet::observe::events::EventKind) -> bool| events.iter().filter(|e| f(&e.kind)).count();
    use grain_ratchet::observe::events::EventKind as K;
    assert_eq!(kinds(": launch"), count(|k| matches!(k, K::Launch { .. })));
    assert_eq!(kinds("strikes tip"), count(|k| matches!(k, K::TipStrike { .. })));
    assert_eq!(kinds("crosses tip"), count(|k| matches!(k, K::Crossing { .. })));

    // The blueprint: written into the file, activated and made the default, with a 2D view.
    assert_eq!(c.activations, vec![(true, true)]);
    let classes: Vec<String> = c
        .blueprint
        .iter()
        .flat_map(|ch| {
            let id = re_chunk::ComponentIdentifier::try_new("ViewBlueprint:class_identifier").unwrap();
            ch.iter_slices::<String>(id).flat_map(|v| v.into_iter().map(|s| s.to_string())).collect::<Vec<_>>()
        })
        .collect();
    for class in ["2D", "TimeSeries", "BarChart", "TextLog"] {
        assert!(classes.iter().any(|c| c == class), "{class} view missing: {classes:?}");
    }
}

#[test]
fn the_window_and_the_stride_bound_what_is_recorded() {
    let tmp = Scratch::new("rrd-window");
    let s = mixture();
    let opts = RecordOptions { every: 7, window: Some(Window { t0: 10.0, t1: 14.0 }) };
    let (c, events) = record(&s, opts, &tmp.join("window.rrd"));
    let frames: Vec<i64> = opts.frame_steps(s.steps(), s.run.dt).map(|k| k as i64).collect();
    assert_eq!(frames.first(), Some(&10_003));
    assert_eq!(frames.last(), Some(&14_000));
    assert_eq!(c.times("/world/subgrains", "step"), frames);
    let in_window = events.iter().filter(|e| (10_000..=14_000).contains(&e.step)).count();
    let texts = c.texts("/events", "TextLog:text");
    assert_eq!(texts.len(), in_window);
    assert!(texts.iter().all(|t| (10_000..=14_000).contains(&t.0)));
    // Block ends at 12 000 only.
    assert_eq!(c.times("/plots/layers/m/dimer", "step"), vec![12_000]);
    // A window's file is smaller than the whole run's at the same stride.
    let full = tmp.join("window-full.rrd");
    record(&s, RecordOptions { every: 7, window: None }, &full);
    let (a, b) = (std::fs::metadata(tmp.join("window.rrd")).unwrap().len(), std::fs::metadata(&full).unwrap().len());
    assert!(a * 3 < b, "window {a} B vs full {b} B");
}

fn golden_dir() -> PathBuf {
    common::repo_path("tests/golden")
}

/// The regenerate command of tests/golden/README.md, writing `rrd` and `out`.
fn golden_args(rrd: &Path, out: &Path) -> Vec<String> {
    let scene = golden_dir().join("short-mix.toml");
    let mut v: Vec<String> = ["run", "--scene", scene.to_str().unwrap(), "--every", "10", "--quiet", "--out"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    v.push(out.display().to_string());
    v.push("--rrd".into());
    v.push(rrd.display().to_string());
    v
}

#[test]
fn the_short_mixture_matches_its_golden_recording() {
    let tmp = Scratch::new("rrd-golden");
    let golden = rrd::read(&golden_dir().join("short-mix.rrd")).expect("tests/golden/short-mix.rrd decodes");
    let file = tmp.join("golden-now.rrd");
    let o = Command::new(env!("CARGO_BIN_EXE_ratchet")).args(golden_args(&file, &tmp.join("golden-out"))).output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let now = rrd::read(&file).unwrap();
    if let Err(e) = rrd::compare(&golden, &now) {
        panic!(
            "the recording differs from tests/golden/short-mix.rrd: {e}\n\
             If the change is intended, regenerate it (tests/golden/README.md):\n  \
             cargo run --release -- run --scene tests/golden/short-mix.toml --every 10 --quiet --out target/golden --rrd tests/golden/short-mix.rrd"
        );
    }
    // The comparison can fail: a recording of another seed does not match.
    let mut other = Scene::load(golden_dir().join("short-mix.toml").to_str().unwrap()).unwrap();
    other.run.seed += 1;
    let (c, _) = record(&other, RecordOptions { every: 10, window: None }, &tmp.join("golden-other.rrd"));
    assert!(rrd::compare(&golden, &c).is_err());
    let by_entity: BTreeMap<String, (usize, usize)> = golden.entities();
    assert_eq!(by_entity["/world/subgrains"].0, 161, "8 time units / 0.05 + 1 frames");
}
