//! Throughput measurement of the core, for `ratchet bench` and the benches in benches/: the
//! scenes of issue 6 (the Table I piles, a 600-sub-grain box and wide boxes up to 10⁵
//! sub-grains), settled, then stepped with the stage timer off (steps per second) and on
//! (time per stage of `World::step`).

use crate::error::{Error, Result};
use crate::observe::Observer;
use crate::observe::drift::Drift;
use crate::observe::events::Events;
use crate::observe::layers::Layers;
use crate::scene::Scene;
use crate::sim::World;
use crate::sim::world::StageTimes;
use std::time::Instant;

/// Sub-grains per unit of box width in the Table I piles (200 in Λ = 20).
pub const TABLE1_DENSITY: f64 = 10.0;

/// A monomer pile of `subs` sub-grains at the Table I density: Λ = subs / 10, 16 teeth per
/// 20 units of width (the teeth keep their size), everything else the 200-monomer preset's.
/// Named `wide-N`.
pub fn wide_scene(subs: usize) -> Result<Scene> {
    let mut s = Scene::load("table1-1-monomers")?;
    let width = subs as f64 / TABLE1_DENSITY;
    let tooth = s.container.width / s.base.teeth as f64;
    s.name = format!("wide-{subs}");
    s.description = format!("{subs} monomers at the Table I density, box {width} wide");
    s.species[0].count = subs;
    s.container.width = width;
    s.base.teeth = ((width / tooth).round() as usize).max(1);
    s.validate()?;
    Ok(s)
}

/// A scene by name: a preset, a .toml file, or `wide-N` ([`wide_scene`]).
pub fn bench_scene(name: &str) -> Result<Scene> {
    if let Some(n) = name.strip_prefix("wide-") {
        let subs: usize = n
            .parse()
            .ok()
            .filter(|&v| v >= 2)
            .ok_or_else(|| Error::input("scene", name, "wide-N with N ≥ 2 sub-grains"))?;
        return wide_scene(subs);
    }
    Scene::load(name)
}

/// Observers a bench can step with (each adds its cost to the `observe` column).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ObserverKind {
    /// The drift and crossings, as every `ratchet run` has.
    Drift,
    /// Per-layer drift (what sweeps and `table1` add).
    Layers,
    /// Launches, tip strikes and crossings (with the core's contact bookkeeping).
    Events,
}

impl ObserverKind {
    pub fn parse(s: &str) -> Result<Self, String> {
        match s.trim() {
            "drift" => Ok(Self::Drift),
            "layers" => Ok(Self::Layers),
            "events" => Ok(Self::Events),
            other => Err(format!("`{other}`: allowed drift, layers, events")),
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Self::Drift => "drift",
            Self::Layers => "layers",
            Self::Events => "events",
        }
    }
}

/// The drive's period in steps of the scene's dt (infinite without a drive frequency).
pub fn drive_period_steps(scene: &Scene) -> f64 {
    std::f64::consts::TAU / (scene.drive.omega() * scene.run.dt)
}

/// The scene settled: run for `settle` time units from its drop. Its measurement window is
/// set to start there (so that observers measure during the timed steps).
pub fn settled(scene: &Scene, settle: f64, timed_steps: u64) -> Result<World> {
    let mut s = scene.clone();
    s.run.transient = Some(settle);
    s.run.duration = settle + (WARM_STEPS + timed_steps.max(1)) as f64 * s.run.dt;
    let mut w = World::new(&s)?;
    let n = (settle / s.run.dt).round() as u64;
    w.run(n)?;
    Ok(w)
}

/// One bench result.
#[derive(Clone, Debug)]
pub struct Measurement {
    pub scene: String,
    pub grains: usize,
    pub subs: usize,
    pub dt: f64,
    /// Steps per timed sample.
    pub steps: u64,
    pub repeats: usize,
    /// Wall time per step of each sample (timer off), seconds.
    pub samples: Vec<f64>,
    /// Time per step and stage (timer on, all samples together), nanoseconds.
    pub stages: [(&'static str, f64); 7],
    /// Time per step in the observers (timer on), nanoseconds.
    pub observe: f64,
    /// Steps per neighbour-list build in the timed steps.
    pub steps_per_build: f64,
    pub pairs: usize,
    /// Sub-grains tested against the base (within reach of the profile).
    pub near_base: usize,
    pub rotating: bool,
}

impl Measurement {
    /// Fastest sample's time per step.
    pub fn best(&self) -> f64 {
        self.samples.iter().copied().fold(f64::INFINITY, f64::min)
    }
    pub fn median(&self) -> f64 {
        let mut v = self.samples.clone();
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    }
    pub fn steps_per_s(&self) -> f64 {
        1.0 / self.best()
    }
    pub fn ns_per_sub_step(&self) -> f64 {
        self.best() * 1e9 / self.subs as f64
    }
}

fn observers(w: &World, kinds: &[ObserverKind]) -> Vec<Box<dyn Observer>> {
    kinds
        .iter()
        .map(|k| -> Box<dyn Observer> {
            match k {
                ObserverKind::Drift => Box::new(Drift::new(w)),
                ObserverKind::Layers => Box::new(Layers::new(w)),
                ObserverKind::Events => Box::new(Events::new(w)),
            }
        })
        .collect()
}

/// Steps a bench sample takes at least, by default, in a world that takes time-skewed windows
/// (`World::takes_windows`): 7 wrap periods of 256 steps, 4.0 periods of the paper's drive at
/// dt 0.005, as `examples/settled_scaling.rs`'s samples. A window (at most
/// `World::skew_window`, 2048 steps; 1024 until the twenty-sixth session) starts and ends at
/// least once per `run`, at about 335 ns per sub-grain at 10⁵ sub-grains: a long run pays that
/// every 2048 steps, 0.16 ns per sub-grain-step; a sample of one drive period (447 steps, the
/// 4·10⁷ sub-grain-steps of the default) paid it over 447 steps, 0.75 ns; a sample of 1792
/// steps pays it once, 0.19 ns (twice with windows of 1024; docs/PERFORMANCE.md,
/// twenty-third session).
pub const WINDOWED_SAMPLE_STEPS: u64 = 7 * 256;

/// Untimed steps each sample takes from the settled world before its timed ones: one wrap
/// period. A world's copy pays once for storage that a long run reuses (a time-skewed window's
/// saved state, lists and scratch: page faults, about 0.5 ns per sub-grain-step over 1792
/// steps at 10⁵ sub-grains, so about 2 ns over a 447-step sample; docs/PERFORMANCE.md,
/// eighteenth session); the timed steps are a long run's.
pub const WARM_STEPS: u64 = 256;

/// Step `steps` from the settled world (after [`WARM_STEPS`] untimed ones): returns the world
/// after, (step time, observe time) in seconds and the neighbour-list builds in the timed steps.
fn sample(w: &World, steps: u64, kinds: &[ObserverKind], timing: bool) -> Result<(World, f64, f64, u64)> {
    let mut w = w.clone();
    w.run(WARM_STEPS)?;
    let builds = w.neighbors.builds;
    w.timing = timing;
    w.times = StageTimes::default();
    let mut obs = observers(&w, kinds);
    w.track_contacts = obs.iter().any(|o| o.wants_contacts());
    for o in obs.iter_mut() {
        o.observe(&w);
    }
    let mut observe = 0.0;
    let t = Instant::now();
    if obs.is_empty() {
        w.run(steps)?;
    } else if timing {
        for _ in 0..steps {
            w.step()?;
            let t = Instant::now();
            for o in obs.iter_mut() {
                o.observe(&w);
            }
            observe += t.elapsed().as_secs_f64();
        }
    } else {
        for _ in 0..steps {
            w.step()?;
            for o in obs.iter_mut() {
                o.observe(&w);
            }
        }
    }
    let total = t.elapsed().as_secs_f64();
    let builds = w.neighbors.builds - builds;
    Ok((w, total, observe, builds))
}

/// Samples of one settled scene, taken one at a time ([`Sampler::take`]) so that several
/// scenes' samples can be interleaved (`ratchet bench --interleave`), then summed up
/// ([`Sampler::finish`]).
pub struct Sampler {
    w: World,
    steps: u64,
    kinds: Vec<ObserverKind>,
    samples: Vec<f64>,
    stages: StageTimes,
    observe: f64,
    builds: u64,
}

impl Sampler {
    /// Samples of `steps` steps (at least 1) from the settled world `w`, with `kinds`.
    pub fn new(w: World, steps: u64, kinds: &[ObserverKind]) -> Self {
        Sampler { w, steps: steps.max(1), kinds: kinds.to_vec(), samples: Vec::new(), stages: StageTimes::default(), observe: 0.0, builds: 0 }
    }

    /// One sample with the stage timer off (the steps-per-second figure), then one with it
    /// on (the stage times, which the timer itself inflates a little); each from the same
    /// settled state.
    pub fn take(&mut self) -> Result<()> {
        let (w, steps) = (&self.w, self.steps);
        let (_, t, _, _) = sample(w, steps, &self.kinds, false)?;
        self.samples.push(t / steps as f64);
        let (after, _, o, builds) = sample(w, steps, &self.kinds, true)?;
        let s = after.times;
        let st = &mut self.stages;
        for (a, b) in [
            (&mut st.predict, s.predict),
            (&mut st.subgrains, s.subgrains),
            (&mut st.neighbours, s.neighbours),
            (&mut st.pairs, s.pairs),
            (&mut st.base, s.base),
            (&mut st.body, s.body),
            (&mut st.correct, s.correct),
        ] {
            *a += b;
        }
        self.observe += o;
        self.builds += builds;
        Ok(())
    }

    /// The samples taken so far (at least one) summed up.
    pub fn finish(&self) -> Measurement {
        let w = &self.w;
        let repeats = self.samples.len();
        assert!(repeats > 0, "a measurement needs a sample");
        let per = (repeats as u64 * self.steps) as f64;
        let named = self.stages.named().map(|(k, v)| (k, v as f64 / per));
        Measurement {
            scene: w.scene.name.clone(),
            grains: w.grains.len(),
            subs: w.subs.len(),
            dt: w.dt,
            steps: self.steps,
            repeats,
            samples: self.samples.clone(),
            stages: named,
            observe: self.observe * 1e9 / per,
            steps_per_build: if self.builds > 0 { per / self.builds as f64 } else { f64::INFINITY },
            pairs: w.neighbors.len(),
            near_base: w.near_base_count(),
            rotating: w.is_rotating(),
        }
    }
}

/// CSV header and rows of [`Measurement`]s.
pub fn csv(ms: &[Measurement]) -> String {
    let mut out = String::from(
        "scene,grains,sub_grains,dt,steps,repeats,steps_per_s,median_steps_per_s,ns_per_sub_grain_step,us_per_step",
    );
    for (k, _) in StageTimes::default().named() {
        out += &format!(",{k}_us");
    }
    out += ",observe_us,steps_per_build,pairs,near_base,rotating\n";
    for m in ms {
        out += &format!(
            "{},{},{},{},{},{},{:.1},{:.1},{:.3},{:.4}",
            m.scene,
            m.grains,
            m.subs,
            m.dt,
            m.steps,
            m.repeats,
            m.steps_per_s(),
            1.0 / m.median(),
            m.ns_per_sub_step(),
            m.best() * 1e6
        );
        for (_, v) in m.stages {
            out += &format!(",{:.4}", v / 1e3);
        }
        out += &format!(",{:.4},{:.2},{},{},{}\n", m.observe / 1e3, m.steps_per_build, m.pairs, m.near_base, m.rotating);
    }
    out
}
