//! Events detected in the core (no rerun involved): hand-placed grains whose launch, tip
//! strike and crossings are known, the recorder's stride and window with an in-memory sink,
//! and `ratchet events` / `ratchet run --events` through the binary.

mod common;

use common::placed;
use grain_ratchet::World;
use grain_ratchet::observe::Observer;
use grain_ratchet::observe::events::{EventKind, Events};
use grain_ratchet::record::{MemorySink, RecordOptions, Recorder, Window};
use grain_ratchet::scene::Scene;
use std::process::Command;

fn run(w: &mut World, obs: &mut dyn Observer, steps: u64) {
    w.track_contacts = obs.wants_contacts();
    obs.observe(w);
    for _ in 0..steps {
        w.step().unwrap();
        obs.observe(w);
    }
}

/// The default ratchet, standing still (no drive).
fn still_ratchet(species: &[(usize, usize)]) -> Scene {
    let mut s = Scene::load("single-monomer").unwrap();
    s.species = species.iter().map(|&(n, count)| grain_ratchet::scene::Species { n, count }).collect();
    s.drive.amplitude = 0.0;
    s
}

#[test]
fn a_monomer_dropped_on_a_tip_strikes_it_head_on() {
    // Tip 1 of the default teeth is at (1.25, 1.25); drop a monomer 0.5 above it.
    let s = still_ratchet(&[(1, 1)]);
    let mut w = World::with_placement(&s, &[placed(0, 1, 1.25, 1.75, 0.0)]).unwrap();
    let mut ev = Events::new(&w);
    run(&mut w, &mut ev, 6000);
    ev.finish();
    let strikes: Vec<_> = ev.list.iter().filter(|e| matches!(e.kind, EventKind::TipStrike { .. })).collect();
    assert!(!strikes.is_empty(), "{:?}", ev.list);
    let EventKind::TipStrike { sub, tip, speed, torque, .. } = strikes[0].kind else { unreachable!() };
    assert_eq!((sub, tip), (0, 1));
    // Fall from 0.5 − 0.4 = 0.1 above contact with drag 0.25: v ≈ 0.09 (free fall √(2 g h) = 0.1).
    assert!(speed > 0.07 && speed < 0.1, "impact speed {speed}");
    assert_eq!(torque, 0.0, "a monomer takes no torque");
    // The first strike starts when the gap closes: 0.1 to fall, t ≈ √(2·0.1/0.05) = 2 (a bit
    // more with drag).
    assert!(strikes[0].time > 1.9 && strikes[0].time < 2.3, "t = {}", strikes[0].time);
}

#[test]
fn a_dimer_landing_with_its_left_sub_grain_on_a_tip_is_turned_clockwise() {
    // Horizontal dimer, sub-grain 0 (arm −0.2, the left one) straight above tip 1.
    let s = still_ratchet(&[(2, 1)]);
    let mut w = World::with_placement(&s, &[placed(0, 2, 1.25 + 0.2, 1.75, 0.0)]).unwrap();
    let mut ev = Events::new(&w);
    run(&mut w, &mut ev, 2600);
    ev.finish();
    let first = ev.list.iter().find(|e| matches!(e.kind, EventKind::TipStrike { .. })).expect("a strike");
    let EventKind::TipStrike { sub, tip, torque, angular_impulse, .. } = first.kind else { unreachable!() };
    assert_eq!((sub, tip), (0, 1));
    // The tip pushes up at the left end: torque (−0.2, 0) × (0, F) = −0.2 F < 0.
    assert!(torque < 0.0 && angular_impulse < 0.0, "torque {torque}, impulse {angular_impulse}");
}

#[test]
fn crossings_of_a_grain_gliding_right_then_left() {
    // Free flight far above a flat base (cells 1.25 wide from x = 0), no gravity or drag.
    let mut s = common::free_space(&[(1, 1)]);
    s.base.tooth_height = 0.0;
    s.run.dt = 0.001;
    let mut w = World::with_placement(&s, &[placed(0, 1, 0.6, 10.0, 0.0)]).unwrap();
    w.set_velocity(0, 1.0, 0.0, 0.0);
    w.refresh().unwrap();
    let mut ev = Events::new(&w);
    // 0.6 → 5.6 in 5 time units: crosses 1.25, 2.5, 3.75, 5.0.
    run(&mut w, &mut ev, 5000);
    let c = ev.counts();
    assert_eq!((c.crossings_right, c.crossings_left, c.launches, c.tip_strikes), (4, 0, 0, 0));
    let tips: Vec<i64> = ev
        .list
        .iter()
        .map(|e| match e.kind {
            EventKind::Crossing { right: true, tip } => tip,
            _ => panic!("{e:?}"),
        })
        .collect();
    assert_eq!(tips, vec![1, 2, 3, 4]);
    // Crossing times within one check stride (0.01) after the exact ones.
    for (e, x) in ev.list.iter().zip([1.25, 2.5, 3.75, 5.0]) {
        let exact = x - 0.6;
        assert!(e.time >= exact && e.time < exact + 0.0101, "{} vs {exact}", e.time);
    }
    // Back left across 5.0 and 3.75.
    w.set_velocity(0, -1.0, 0.0, 0.0);
    w.refresh().unwrap();
    for _ in 0..2000 {
        w.step().unwrap();
        ev.observe(&w);
    }
    let c = ev.counts();
    assert_eq!((c.crossings_right, c.crossings_left), (4, 2));
}

#[test]
fn a_bouncing_monomer_launches_once_per_flight() {
    // One monomer on the vibrating default ratchet: every launch is followed by a landing, so
    // launches and contacts alternate; and a launch needs the grain to have touched first.
    let mut s = Scene::load("single-monomer").unwrap();
    s.run.dt = 0.001;
    let mut w = World::new(&s).unwrap();
    let mut ev = Events::new(&w);
    run(&mut w, &mut ev, 100_000);
    let launches: Vec<_> = ev.list.iter().filter(|e| matches!(e.kind, EventKind::Launch { .. })).collect();
    assert!(launches.len() >= 3, "{} launches in 100 time units", launches.len());
    for pair in launches.windows(2) {
        assert!(pair[1].step - pair[0].step >= 100, "launches {} and {} closer than min_flight", pair[0].step, pair[1].step);
    }
    let csv = ev.csv();
    assert_eq!(csv.lines().count(), ev.list.len() + 1);
    assert!(csv.starts_with("kind,step,time,time_s,grain,species,n,sub,tip,speed,torque,angular_impulse,vx,vy\n"));
}

#[test]
fn recorder_frames_follow_stride_and_window() {
    let mut s = Scene::load("single-dimer").unwrap();
    s.run.dt = 0.001;
    s.run.duration = 12.0;
    s.run.transient = Some(2.0);
    s.run.blocks = 5;
    for (opts, expect) in [
        (RecordOptions { every: 100, window: None }, (0..=12_000).step_by(100).collect::<Vec<u64>>()),
        (RecordOptions { every: 250, window: Some(Window { t0: 3.1, t1: 6.0 }) }, vec![3250, 3500, 3750, 4000, 4250, 4500, 4750, 5000, 5250, 5500, 5750, 6000]),
    ] {
        assert_eq!(opts.frame_steps(s.steps(), s.run.dt).collect::<Vec<_>>(), expect);
        let mut rec = Recorder::new(MemorySink::default(), opts);
        let done = grain_ratchet::run::simulate(&s, &mut [&mut rec], |_, _| {}).unwrap();
        rec.finish().unwrap();
        assert!(rec.sink().begun && rec.sink().finished);
        assert_eq!(rec.sink().frame_steps, expect);
        let last = rec.sink().last.as_ref().unwrap();
        assert_eq!(last.subs.len(), 2);
        assert_eq!(last.drift.len(), 1);
        // Events handed to the sink are exactly the detected ones inside the window.
        let (lo, hi) = opts.window.map(|w| w.steps(s.run.dt)).unwrap_or((0, u64::MAX));
        let mut want: Vec<_> = rec.events().unwrap().list.iter().filter(|e| (lo..=hi).contains(&e.step)).copied().collect();
        let mut got = rec.sink().events.clone();
        want.sort_by_key(|e| (e.step, e.grain));
        got.sort_by_key(|e| (e.step, e.grain));
        assert_eq!(got, want);
        // A layer update at every block end inside the window.
        let ends: Vec<u64> = rec.sink().layer_updates.iter().map(|u| u.0).collect();
        let all = [4000, 6000, 8000, 10_000, 12_000];
        assert_eq!(ends, all.iter().copied().filter(|s| (lo..=hi).contains(s)).collect::<Vec<_>>());
        // The running mean of the last frame is the grain's mean velocity since the first frame
        // (the dimer moves far less than a box width in 12 time units: no wrap to undo).
        let first = rec.sink().first.as_ref().unwrap();
        let v = (last.grains[0].x - first.grains[0].x) / (last.time - first.time);
        assert!((last.drift_mean[0] - v).abs() < 1e-9, "{} vs {v}", last.drift_mean[0]);
        assert!(first.drift.is_empty());
        assert_eq!(done.world.step, 12_000);
    }
}

/// The recorder's worker builds frames from what the simulation's thread sent: only the
/// arrays that changed (monomers' sub-grains are their grains, their angles never change).
/// Every frame must still be the world's state at its step, and the CSV the worker formatted
/// the detector's own.
#[test]
fn recorded_frames_are_the_world_at_their_steps() {
    use grain_ratchet::record::Frame;
    use grain_ratchet::scene::IntegratorKind;
    for (name, integrator) in [
        ("table1-1-monomers", IntegratorKind::VerletEc),
        ("table1-1-monomers", IntegratorKind::Gear5),
        ("table1-5-mono-di", IntegratorKind::VerletEc),
        ("single-trimer", IntegratorKind::VerletEc),
    ] {
        let mut s = Scene::load(name).unwrap();
        s.run.integrator = integrator;
        if integrator == IntegratorKind::Gear5 {
            s.run.dt = 0.002;
        }
        let steps = 3_003u64;
        s.run.duration = steps as f64 * s.run.dt;
        s.run.transient = Some(0.3 * s.run.duration);
        // Frames at every 7th step; the last step is one of them.
        let mut rec = Recorder::new(MemorySink::default(), RecordOptions { every: 7, window: None });
        let done = grain_ratchet::run::simulate(&s, &mut [&mut rec], |_, _| {}).unwrap();
        rec.finish().unwrap();
        let mut want = Frame::from_world(&done.world);
        let got = rec.sink().last.clone().unwrap();
        assert_eq!(got.step, steps, "{name}");
        (want.drift, want.drift_mean) = (got.drift.clone(), got.drift_mean.clone());
        assert_eq!(got, want, "{name} {integrator:?}");
        let ev = rec.events().unwrap();
        assert!(!ev.list.is_empty(), "{name}: events to format");
        assert_eq!(rec.events_csv().unwrap(), ev.csv(), "{name}");
    }
}

/// A sink that cannot begin (a file that cannot be opened) or that fails at a frame: the
/// recorder's worker reports the first error at finish and feeds the sink nothing after it.
#[test]
fn a_failing_sink_is_reported_at_finish_and_fed_no_more() {
    use grain_ratchet::error::{Error, Result};
    use grain_ratchet::observe::events::Event;
    use grain_ratchet::observe::layers::LayerBlock;
    use grain_ratchet::record::{FrameView, Sink, StaticScene};
    #[derive(Default)]
    struct Failing {
        fail_begin: bool,
        fail_at_frame: usize,
        frames: usize,
        calls_after_error: usize,
        failed: bool,
    }
    impl Failing {
        fn after(&mut self) {
            self.calls_after_error += self.failed as usize;
        }
    }
    impl Sink for Failing {
        fn begin(&mut self, _: &StaticScene) -> Result<()> {
            if self.fail_begin {
                self.failed = true;
                return Err(Error::io("begin.rrd", "cannot open"));
            }
            Ok(())
        }
        fn frame(&mut self, _: &FrameView) -> Result<()> {
            self.after();
            self.frames += 1;
            if self.frames == self.fail_at_frame {
                self.failed = true;
                return Err(Error::io("frame.rrd", "disk full"));
            }
            Ok(())
        }
        fn events(&mut self, _: &[Event]) -> Result<()> {
            self.after();
            Ok(())
        }
        fn layers(&mut self, _: u64, _: f64, _: &LayerBlock) -> Result<()> {
            self.after();
            Ok(())
        }
        fn finish(&mut self) -> Result<()> {
            self.after();
            Ok(())
        }
    }
    let mut s = Scene::load("table1-5-mono-di").unwrap();
    s.run.duration = 3_000.0 * s.run.dt;
    s.run.transient = Some(0.3 * s.run.duration);
    for (sink, want) in [
        (Failing { fail_begin: true, ..Default::default() }, "begin.rrd"),
        (Failing { fail_at_frame: 40, ..Default::default() }, "frame.rrd"),
    ] {
        let mut rec = Recorder::new(sink, RecordOptions { every: 10, window: None });
        grain_ratchet::run::simulate(&s, &mut [&mut rec], |_, _| {}).unwrap();
        let e = rec.finish().unwrap_err();
        assert!(e.to_string().contains(want), "{e}");
        assert_eq!(rec.sink().calls_after_error, 0);
        assert_eq!(rec.sink().frames, if want == "begin.rrd" { 0 } else { 40 });
    }
}

#[test]
fn ratchet_events_prints_the_csv_that_run_writes() {
    let out = common::Scratch::new("events");
    let args = ["--scene", "single-dimer", "--steps", "30000", "--quiet", "--out"];
    let o = Command::new(env!("CARGO_BIN_EXE_ratchet"))
        .arg("events")
        .args(args)
        .arg(&*out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let printed = String::from_utf8(o.stdout).unwrap();
    let written = std::fs::read_to_string(out.join("events.csv")).unwrap();
    assert_eq!(printed, written);
    assert!(printed.lines().count() > 2, "{printed}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let e = &summary["events"];
    let rows = |k: &str| printed.lines().filter(|l| l.starts_with(&format!("{k},"))).count() as u64;
    assert_eq!(e["launches"].as_u64(), Some(rows("launch")));
    assert_eq!(e["tip_strikes"].as_u64(), Some(rows("tip_strike")));
    assert_eq!(e["crossings_left"].as_u64(), Some(rows("crossing_left")));
    assert_eq!(e["crossings_right"].as_u64(), Some(rows("crossing_right")));
    // A run without --events has no events in its summary and no events.csv.
    let o = Command::new(env!("CARGO_BIN_EXE_ratchet"))
        .arg("run")
        .args(args)
        .arg(&*out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0));
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(!summary.contains("\"events\""));
    assert!(!out.join("events.csv").exists());
}

#[test]
fn recording_options_are_checked_with_one_line_errors() {
    // Every refused run is given an output directory, which it must not make.
    let never = std::env::temp_dir().join(format!("ratchet-bad-out-{}", std::process::id()));
    let bad = |args: &[&str], needles: &[&str]| {
        let o = Command::new(env!("CARGO_BIN_EXE_ratchet")).args(args).arg("--out").arg(&never).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        for n in needles {
            assert!(err.contains(n), "`{n}` missing from: {err}");
        }
    };
    let rrd = std::env::temp_dir().join(format!("ratchet-bad-{}.rrd", std::process::id()));
    let rrd = rrd.to_str().unwrap();
    bad(&["run", "--quiet", "--rrd", rrd, "--every", "0"], &["--every", "≥ 1"]);
    bad(&["run", "--quiet", "--rrd", rrd, "--window", "5..2"], &["--window", "allowed T0..T1"]);
    bad(&["run", "--quiet", "--rrd", rrd, "--window", "x"], &["--window", "allowed T0..T1"]);
    // 100 steps of the default dt 0.005.
    bad(&["run", "--quiet", "--scene", "single-dimer", "--steps", "100", "--rrd", rrd, "--window", "1..2"], &[
        "--window",
        "T0 < the run's duration 0.5",
    ]);
    bad(&["run", "--quiet", "--every", "10"], &["--every", "only with --rrd"]);
    bad(&["run", "--quiet", "--window", "1..2"], &["--window", "only with --rrd"]);
    assert!(!std::path::Path::new(rrd).exists());
    assert!(!never.exists(), "a refused run made {}", never.display());
}

#[cfg(not(feature = "rerun"))]
#[test]
fn without_the_rerun_feature_rrd_is_refused() {
    let o = Command::new(env!("CARGO_BIN_EXE_ratchet"))
        .args(["run", "--quiet", "--scene", "single-dimer", "--steps", "1000", "--rrd", "x.rrd"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("--rrd") && err.contains("`rerun` cargo feature"), "{err}");
    assert!(!std::path::Path::new("x.rrd").exists());
}

/// A drift observer made for a world already past the start of its measurement window never
/// starts: it observes without touching any grain and counts no crossing (the crossing check
/// once listed every grain to its exact test and indexed the observer's empty arrays).
#[test]
fn a_drift_made_after_its_window_started_counts_nothing() {
    use grain_ratchet::observe::drift::Drift;
    let s = Scene::load("table1-1-monomers").unwrap();
    let mut w = World::new(&s).unwrap();
    w.run(s.run.transient_steps() + 10).unwrap();
    let mut d = Drift::new(&w);
    run(&mut w, &mut d, 200);
    assert!(d.crossings.iter().all(|&(l, r)| l == 0 && r == 0), "{:?}", d.crossings);
}

/// The event detector takes the drift observer's crossing check when it runs after it at the
/// same steps (as in `ratchet run`), and finds exactly the events it finds on its own: the
/// 200 monomers, the 100 + 50 mixture and reversed teeth, with the measurement window (the
/// drift's checks) starting on and off the detector's check steps.
#[test]
fn events_taken_from_the_drift_check_are_the_events_found_alone() {
    use grain_ratchet::observe::drift::Drift;
    for (name, reversed, transient_steps, steps) in
        [("table1-1-monomers", false, 2000u64, 8000u64), ("table1-5-mono-di", true, 2000, 8000), ("table1-1-monomers", false, 2001, 6000)]
    {
        let mut s = Scene::load(name).unwrap();
        s.base.reversed = reversed;
        s.run.transient = Some(transient_steps as f64 * s.run.dt);
        s.run.duration = 20_000.0 * s.run.dt;
        let mut w = World::new(&s).unwrap();
        w.track_contacts = true;
        let (mut alone, mut after, mut drift) = (Events::new(&w), Events::new(&w), Drift::new(&w));
        alone.observe(&w);
        drift.observe(&w);
        after.observe_after(&w, &drift);
        for _ in 0..steps {
            w.step().unwrap();
            alone.observe(&w);
            drift.observe(&w);
            after.observe_after(&w, &drift);
        }
        assert!(alone.list.len() > 100, "{name}: {} events", alone.list.len());
        assert_eq!(alone.list, after.list, "{name}, transient {transient_steps}");
        assert_eq!(alone.followed_checks(), 0);
        if transient_steps % 2 == 0 {
            // Every check from the window's start on: (steps − transient) / 2 of them.
            assert_eq!(after.followed_checks(), (steps - transient_steps) / 2, "{name}");
        } else {
            assert_eq!(after.followed_checks(), 0, "drift checks on the other steps");
        }
    }
}
