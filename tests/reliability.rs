//! Reliability, in process (docs/RELIABILITY.md): the stress matrix (short), checkpoint and
//! restore bit for bit for every integrator, per-part state hashes that name what diverged,
//! results independent of the thread count, checkpoints of another version or corrupted
//! refused clearly, and fuzzing of the scene parser and validation (proptest; longer with
//! PROPTEST_CASES=100000).

use grain_ratchet::checkpoint::{self, RunOptions};
use grain_ratchet::observe::drift::Drift;
use grain_ratchet::observe::events::Events;
use grain_ratchet::observe::layers::Layers;
use grain_ratchet::observe::stress::{run_stressed, stress_matrix};
use grain_ratchet::observe::{Observer, OnFirst};
use grain_ratchet::record::{MemorySink, RecordOptions, Recorder};
use grain_ratchet::run::{Control, Ended, run_loop, start_run};
use grain_ratchet::scene::{IntegratorKind, Scene, Species};
use grain_ratchet::sim::World;
use grain_ratchet::{Error, Result};
use proptest::prelude::*;
use std::path::Path;

#[test]
fn stress_matrix_short() {
    // Every case of the long matrix (scripts/stress.sh) for 40 time units: 8000 steps at
    // the default dt, 600 at the largest.
    let mut failed = Vec::new();
    for case in stress_matrix(40.0) {
        match run_stressed(&case.scene) {
            Ok((st, done)) => {
                assert_eq!(done.world.step, case.scene.steps(), "{}", case.name);
                assert!(st.deepest > -case.scene.model.wall_backstop - 1e-9, "{}: {st:?}", case.name);
                assert!(st.spacing_error < 1e-12, "{}: {st:?}", case.name);
                if !st.ok() {
                    failed.push(format!("{}: {:?}", case.name, st.first_violation));
                }
            }
            Err(e) => failed.push(format!("{}: {e}", case.name)),
        }
    }
    assert!(failed.is_empty(), "stress cases failed:\n{}", failed.join("\n"));
}

/// A small mixture on the default ratchet with the given integrator and dt.
fn mixture(integrator: IntegratorKind, dt: f64, steps: u64) -> Scene {
    let mut s = Scene::load("table1-5-mono-di").unwrap();
    s.name = "ckpt".into();
    s.species = vec![Species { n: 1, count: 30 }, Species { n: 2, count: 15 }, Species { n: 3, count: 10 }];
    s.drive.amplitude = 1.5;
    s.run.integrator = integrator;
    s.run.dt = dt;
    s.run.duration = steps as f64 * dt;
    s.run.transient = Some(0.2 * s.run.duration);
    s.run.seed = 5;
    s
}

/// The observers `ratchet run --rrd` has (a recorder, with its events and layers), in memory.
struct Obs {
    rec: Recorder<MemorySink>,
    ev: OnFirst<Events>,
    ly: OnFirst<Layers>,
}

impl Obs {
    fn new() -> Self {
        Obs {
            rec: Recorder::new(MemorySink::default(), RecordOptions { every: 37, window: None }),
            ev: OnFirst::new(Events::new, true),
            ly: OnFirst::new(Layers::new, false),
        }
    }
    fn all(&mut self) -> Vec<&mut dyn Observer> {
        vec![&mut self.rec, &mut self.ev, &mut self.ly]
    }
}

/// What must come out identical: per-part hashes, drift, events, layers, frames recorded.
fn outcome(w: &World, d: &Drift, o: &Obs) -> String {
    let ev = o.ev.inner.as_ref().unwrap();
    let ly = o.ly.inner.as_ref().unwrap();
    let bits = |v: &[(f64, f64)]| v.iter().map(|p| (p.0.to_bits(), p.1.to_bits())).collect::<Vec<_>>();
    format!(
        "{:?}\ndrift {:?} {:?}\nevents {} {:?}\nlayers {:?} L {}\nrecorder events {:?}",
        w.part_hashes(),
        bits(&d.result()),
        d.crossings,
        ev.csv().len(),
        ev.counts(),
        ly.cumulative(),
        ly.number_of_layers(),
        o.rec.events().expect("the recorder's events, after finish").counts(),
    )
}

/// Straight run against: run to `cut`, checkpoint, restore into fresh observers, run on.
fn straight_vs_resumed(scene: &Scene, cut: u64) {
    let mut o = Obs::new();
    let (mut w, mut d) = start_run(scene, &mut o.all()).unwrap();
    let mut bytes = None;
    {
        let mut save = |w: &World, d: &Drift, obs: &[&mut dyn Observer]| -> Result<()> {
            if w.step == cut {
                bytes = Some(checkpoint::encode(scene, &RunOptions::default(), 0.0, w, d, obs));
            }
            Ok(())
        };
        let mut ctl = Control { stop: None, checkpoint_every: Some(cut), checkpoint: Some(&mut save) };
        assert_eq!(run_loop(&mut w, &mut d, &mut o.all(), &mut ctl, |_, _| {}).unwrap(), Ended::Finished);
    }
    o.rec.finish().unwrap();
    let straight = outcome(&w, &d, &o);
    let ck = checkpoint::decode(Path::new("mem"), &bytes.expect("checkpoint at the cut")).unwrap();
    assert_eq!(ck.step, cut);
    let mut o2 = Obs::new();
    let (mut w2, mut d2) = ck.restore(&mut o2.all()).unwrap();
    run_loop(&mut w2, &mut d2, &mut o2.all(), &mut Control::default(), |_, _| {}).unwrap();
    o2.rec.finish().unwrap();
    assert!(o2.rec.sink().begun, "the resumed recorder begins a new recording");
    let resumed = outcome(&w2, &d2, &o2);
    if straight != resumed {
        let diverged = w.part_hashes().diverging(&w2.part_hashes());
        panic!("{}: resumed run differs (parts {diverged:?}):\n{straight}\nvs\n{resumed}", scene.run.integrator.name());
    }
    // The resumed recording holds the frames after the cut, as the straight one does.
    let after: Vec<u64> = o.rec.sink().frame_steps.iter().copied().filter(|&s| s > cut).collect();
    assert_eq!(o2.rec.sink().frame_steps, after);
    assert_eq!(o2.rec.sink().last, o.rec.sink().last);
}

#[test]
fn checkpoint_and_restore_are_bit_identical_for_every_integrator() {
    straight_vs_resumed(&mixture(IntegratorKind::VerletEc, 0.005, 6000), 2600);
    straight_vs_resumed(&mixture(IntegratorKind::Verlet, 0.002, 6000), 3001);
    straight_vs_resumed(&mixture(IntegratorKind::Gear5, 0.002, 6000), 2999);
}

#[test]
fn checkpoint_holds_the_model_options_state_too() {
    // Shear at the contact point with spinning disks and a mirror-image wall (the paper's
    // readings as options): their per-step torques are scratch, nothing else is new state.
    let s = mixture(IntegratorKind::VerletEc, 0.005, 4000);
    let mut v = toml::Value::try_from(&s).unwrap();
    let m = v.get_mut("model").unwrap().as_table_mut().unwrap();
    for (k, x) in [("shear_at", "contact"), ("wall_model", "mirror"), ("inertia", "disks")] {
        m.insert(k.into(), toml::Value::String(x.into()));
    }
    let s: Scene = v.try_into().unwrap();
    straight_vs_resumed(&s, 1999);
}

#[test]
fn part_hashes_name_what_diverged() {
    let s = mixture(IntegratorKind::VerletEc, 0.005, 3000);
    let run = || {
        let mut w = World::new(&s).unwrap();
        w.run(1500).unwrap();
        w
    };
    let (a, mut b) = (run(), run());
    assert_eq!(a.part_hashes(), b.part_hashes(), "repeated runs: {:?}", a.part_hashes().diverging(&b.part_hashes()));
    assert_eq!(a.state_hash(), b.state_hash());
    // 1e-9 on one velocity: only the velocities differ, then everything downstream (a
    // single ulp can be rounded away by the next update).
    b.grains.vx[7] += 1e-9;
    assert_eq!(a.part_hashes().diverging(&b.part_hashes()), vec!["velocities"]);
    let (mut a2, mut b2) = (a.clone(), b.clone());
    a2.run(500).unwrap();
    b2.run(500).unwrap();
    let d = a2.part_hashes().diverging(&b2.part_hashes());
    assert!(d.contains(&"positions") && d.contains(&"velocities"), "{d:?}");
    // Other seeds: another placement.
    let mut s2 = s.clone();
    s2.run.seed += 1;
    let c = World::new(&s2).unwrap();
    assert!(c.part_hashes().diverging(&World::new(&s).unwrap().part_hashes()).contains(&"placement"));
}

#[test]
fn sweeps_do_not_depend_on_the_thread_count() {
    use grain_ratchet::analysis::sweep::sweep;
    let mut s = mixture(IntegratorKind::VerletEc, 0.005, 3000);
    s.species = vec![Species { n: 1, count: 20 }, Species { n: 2, count: 10 }];
    let scenes: Vec<(f64, Scene)> = [0.75, 1.5]
        .iter()
        .map(|&a| {
            let mut p = s.clone();
            p.drive.amplitude = a;
            (a, p)
        })
        .collect();
    let with = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let pts = pool.install(|| sweep(&scenes, 2, &|| {})).unwrap();
        pts.iter()
            .map(|p| {
                let runs: Vec<String> = p
                    .runs
                    .iter()
                    .map(|r| format!("{:?} {:?} {:?}", r.v.iter().map(|x| (x.0.to_bits(), x.1.to_bits())).collect::<Vec<_>>(), r.layers.to_bits(), r.by_layer))
                    .collect();
                format!("{} {:?} {}", p.value, p.v.iter().map(|x| x.0.to_bits()).collect::<Vec<_>>(), runs.join(";"))
            })
            .collect::<Vec<_>>()
    };
    let one = with(1);
    assert_eq!(one, with(2), "1 thread vs 2 threads");
    assert_eq!(one, with(2), "2 threads, repeated");
}

fn valid_checkpoint() -> Vec<u8> {
    let s = mixture(IntegratorKind::VerletEc, 0.005, 400);
    let (mut w, mut d) = start_run(&s, &mut []).unwrap();
    for _ in 0..100 {
        w.step().unwrap();
        d.observe(&w);
    }
    checkpoint::encode(&s, &RunOptions::default(), 0.0, &w, &d, &[])
}

/// The error is one line naming --resume and what is allowed, with exit code 2.
fn refused(bytes: &[u8], needle: &str) {
    let e = match checkpoint::decode(Path::new("out/x/checkpoint"), bytes).and_then(|ck| ck.restore(&mut []).map(|_| ())) {
        Ok(()) => panic!("accepted a bad checkpoint (wanted `{needle}`)"),
        Err(e) => e,
    };
    let msg = e.to_string();
    assert_eq!(e.exit_code(), 2, "{msg}");
    assert!(matches!(e, Error::Input { .. }), "{msg}");
    assert!(msg.starts_with("invalid --resume = out/x/checkpoint: allowed"), "{msg}");
    assert!(msg.contains(needle), "`{needle}` missing from: {msg}");
    assert!(!msg.contains('\n'), "{msg}");
}

#[test]
fn bad_checkpoints_are_refused_clearly() {
    let good = valid_checkpoint();
    checkpoint::decode(Path::new("x"), &good).unwrap().restore(&mut []).unwrap();
    refused(b"{\"status\": \"complete\"}", "not one");
    refused(&good[..good.len() / 2], "corrupted or truncated");
    refused(&good[..12], "corrupted or truncated");
    let mut flipped = good.clone();
    let k = good.len() - 100;
    flipped[k] ^= 0x40;
    refused(&flipped, "checksum mismatch");
    // The format and crate version sit in the header, before the checksummed payload.
    let mut other_format = good.clone();
    other_format[8] = 9;
    let want = format!("format {} (this one is format 9)", checkpoint::FORMAT_VERSION);
    refused(&other_format, &want);
    let version = env!("CARGO_PKG_VERSION");
    let at = good.windows(version.len()).position(|w| w == version.as_bytes()).unwrap();
    let mut other_version = good.clone();
    other_version[at + version.len() - 1] ^= 0x01;
    refused(&other_version, &format!("written by grain-ratchet {version} (this one was written by"));
    // A checkpoint restored with other observers than the run had.
    let ck = checkpoint::decode(Path::new("out/x/checkpoint"), &good).unwrap();
    let mut ev = OnFirst::new(Events::new, true);
    let e = ck.restore(&mut [&mut ev]).err().expect("observer count differs").to_string();
    assert!(e.contains("observers"), "{e}");
}

// ---- Fuzzing the scene parser and validation ----

fn cases(default: u32) -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(default);
    ProptestConfig { cases, failure_persistence: None, ..ProptestConfig::default() }
}

/// Every error is one line; bad values name a field and what is allowed.
fn check_error(e: &Error) {
    let msg = e.to_string();
    assert!(!msg.is_empty() && !msg.contains('\n') && !msg.contains('\r'), "not one line: {msg:?}");
    assert_eq!(e.exit_code(), 2, "{msg}");
    match e {
        Error::Input { field, allowed, .. } => {
            assert!(!field.is_empty() && !allowed.is_empty(), "{msg}");
        }
        Error::Parse { message, .. } => assert!(!message.is_empty(), "{msg}"),
        other => panic!("unexpected error kind for bad scene text: {other:?}"),
    }
}

/// Parse, validate, and (small scenes only) build the world and take a few steps: never a
/// panic; a refusal is a clear error; a scene that validates builds and steps.
fn exercise(text: &str) -> Result<Option<Error>, String> {
    let s = match Scene::from_toml(text, "fuzz.toml").and_then(|s| s.validate().map(|_| s)) {
        Ok(s) => s,
        Err(e) => {
            check_error(&e);
            return Ok(Some(e));
        }
    };
    if s.sub_grains() <= 400 && s.run.dt >= 1e-4 {
        let mut w = World::new(&s).map_err(|e| format!("a valid scene fails to build: {e}"))?;
        w.run(20).map_err(|e| format!("a valid scene blows up within 20 steps: {e}"))?;
    }
    Ok(None)
}

/// Every numeric leaf of a scene's TOML, as a path.
fn leaves(v: &toml::Value, prefix: &str, out: &mut Vec<String>) {
    match v {
        toml::Value::Table(t) => {
            for (k, x) in t {
                let p = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
                leaves(x, &p, out);
            }
        }
        toml::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                leaves(x, &format!("{prefix}.{i}"), out);
            }
        }
        toml::Value::Integer(_) | toml::Value::Float(_) => out.push(prefix.to_string()),
        _ => {}
    }
}

fn set_leaf(v: &mut toml::Value, path: &str, new: toml::Value) {
    let mut cur = v;
    let parts: Vec<&str> = path.split('.').collect();
    for (i, p) in parts.iter().enumerate() {
        let last = i + 1 == parts.len();
        cur = match cur {
            toml::Value::Table(t) => {
                if last {
                    t.insert(p.to_string(), new);
                    return;
                }
                t.get_mut(*p).unwrap()
            }
            toml::Value::Array(a) => {
                let k: usize = p.parse().unwrap();
                if last {
                    a[k] = new;
                    return;
                }
                &mut a[k]
            }
            _ => unreachable!(),
        };
    }
}

/// The field name validation uses for a TOML path: `species.0.count` → `species[0].count`.
fn field_name(path: &str) -> String {
    let p: Vec<&str> = path.split('.').collect();
    if p[0] == "species" { format!("species[{}].{}", p[1], p[2]) } else { path.to_string() }
}

fn perturbation() -> impl Strategy<Value = toml::Value> {
    prop_oneof![
        Just(toml::Value::Float(f64::NAN)),
        Just(toml::Value::Float(f64::INFINITY)),
        Just(toml::Value::Float(f64::NEG_INFINITY)),
        Just(toml::Value::Float(-1.0)),
        Just(toml::Value::Float(0.0)),
        Just(toml::Value::Float(1e300)),
        Just(toml::Value::Float(-1e300)),
        Just(toml::Value::Float(5e-324)),
        Just(toml::Value::Float(1e-300)),
        Just(toml::Value::Integer(-1)),
        Just(toml::Value::Integer(0)),
        Just(toml::Value::Integer(i64::MAX)),
        Just(toml::Value::Integer(i64::MIN)),
        Just(toml::Value::String("x".into())),
        Just(toml::Value::Boolean(true)),
        Just(toml::Value::Array(vec![])),
        (-1e6f64..1e6).prop_map(toml::Value::Float),
        (0.0f64..4.0).prop_map(toml::Value::Float),
        (-10i64..2000).prop_map(toml::Value::Integer),
    ]
}

const PRESETS: [&str; 6] = ["table1-1-monomers", "table1-5-mono-di", "table1-8-di-tri-a1.5", "5-mers", "single-trimer", "flat-mono-di"];

proptest! {
    #![proptest_config(cases(300))]

    #[test]
    fn arbitrary_text_never_panics(text in "\\PC{0,200}") {
        let r = exercise(&text);
        prop_assert!(r.is_ok(), "{text:?}: {r:?}");
    }

    #[test]
    fn toml_shaped_text_never_panics(
        lines in prop::collection::vec(
            (
                prop::sample::select(vec![
                    "name", "species", "[box]", "[base]", "[drive]", "[model]", "[run]", "width", "height",
                    "teeth", "tooth_height", "asymmetry", "reversed", "tip_grains", "amplitude", "omega",
                    "frequency_hz", "phase", "k", "gamma", "gamma_s", "r_g", "r_eff", "mass", "gravity", "drag",
                    "wall_k", "wall_backstop", "wall_range", "dt", "duration", "transient", "blocks", "seed",
                    "integrator", "skin", "n", "count",
                ]),
                prop::sample::select(vec![
                    " = 1", " = 0", " = -1", " = nan", " = inf", " = 1e400", " = 0.005", " = \"verlet\"", " = true",
                    " = [{ n = 2, count = 3 }]", " = [{ n = 1, count = 1000000 }]", " = \"x\"", "", " = ",
                    " = 99999999999999999999", " = 2.5", " = [", " = { n = 1 }",
                ]),
            ),
            0..12,
        )
    ) {
        let text: String = lines.iter().map(|(k, v)| if k.starts_with('[') { format!("{k}\n") } else { format!("{k}{v}\n") }).collect();
        for t in [text.clone(), format!("name = \"f\"\nspecies = [{{ n = 1, count = 5 }}]\n{text}")] {
            let r = exercise(&t);
            prop_assert!(r.is_ok(), "{t:?}: {r:?}");
        }
    }

    #[test]
    fn near_valid_scenes_get_errors_that_name_the_field(
        preset in prop::sample::select(PRESETS.to_vec()),
        picks in prop::collection::vec((any::<prop::sample::Index>(), perturbation()), 1..3),
    ) {
        let scene = Scene::load(preset).unwrap();
        let mut v = toml::Value::try_from(&scene).unwrap();
        let mut paths = Vec::new();
        leaves(&v, "", &mut paths);
        let mut changed = Vec::new();
        for (i, new) in &picks {
            let p = i.get(&paths).clone();
            set_leaf(&mut v, &p, new.clone());
            changed.push((p, new.clone()));
        }
        let text = toml::to_string(&v).unwrap();
        let r = exercise(&text);
        prop_assert!(r.is_ok(), "{preset} with {changed:?}: {r:?}");
        if let Ok(Some(e)) = r {
            // A single non-finite number is refused by name.
            if let [(p, toml::Value::Float(x))] = changed.as_slice() && !x.is_finite() {
                let msg = e.to_string();
                prop_assert!(msg.contains(&field_name(p)) || msg.contains(p.rsplit('.').next().unwrap()), "{p} = {x}: {msg}");
            }
        }
    }
}
