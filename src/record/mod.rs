//! Recording: the core feeds read-only frames to a [`Sink`]. Nothing here knows about rerun;
//! the rerun sink is in [`rerun`] (cargo feature `rerun`, on by default).
//!
//! A [`Recorder`] is an [`Observer`]: it owns an event detector ([`Events`]) and a layer
//! observer ([`Layers`]) and, every `every` steps inside the time window, hands the sink a
//! [`FrameView`] of the world (sub-grain positions, grain poses, the base's displacement,
//! borrowed, not copied; and the per-species drift), with the events as they are detected and
//! the per-layer ⟨v_L⟩ and ⟨m_L⟩ at the end of every block. A run without a recorder does
//! none of this.

#[cfg(feature = "rerun")]
pub mod rerun;
#[cfg(feature = "rerun")]
pub mod rrd;

use crate::error::{Error, Result};
use crate::model::grain::species_name;
use crate::observe::Observer;
use crate::observe::events::{Event, Events};
use crate::observe::layers::{LayerBlock, Layers};
use crate::sim::World;
use glam::DVec2;

/// Default frame interval in simulation time: 0.1 time units (0.65 ms), 22 frames per drive
/// period at 69 Hz, enough to follow a launch and a tip strike (a contact lasts about 0.7
/// time units), and cheap (docs/PERFORMANCE.md).
pub const DEFAULT_FRAME_TIME: f64 = 0.1;

/// Default stride in steps for a time step dt: a frame every [`DEFAULT_FRAME_TIME`] (20
/// steps at the default dt 0.005, 100 at the paper's 0.001).
pub fn default_every(dt: f64) -> u64 {
    ((DEFAULT_FRAME_TIME / dt).round() as u64).max(1)
}


/// The part of a run to record, in simulation time, both ends included.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Window {
    pub t0: f64,
    pub t1: f64,
}

impl Window {
    /// Parse "T0..T1" (simulation time units, 0 ≤ T0 < T1, finite).
    pub fn parse(s: &str) -> std::result::Result<Window, String> {
        let allowed = "allowed T0..T1 with 0 ≤ T0 < T1 (simulation time units)";
        let (a, b) = s.split_once("..").ok_or_else(|| format!("`{s}`: {allowed}"))?;
        let t0: f64 = a.trim().parse().map_err(|_| format!("`{s}`: {allowed}"))?;
        let t1: f64 = b.trim().parse().map_err(|_| format!("`{s}`: {allowed}"))?;
        if !(t0.is_finite() && t1.is_finite() && t0 >= 0.0 && t1 > t0) {
            return Err(format!("`{s}`: {allowed}"));
        }
        Ok(Window { t0, t1 })
    }

    /// First and last step of the window for time step dt.
    pub fn steps(&self, dt: f64) -> (u64, u64) {
        ((self.t0 / dt - 1e-9).ceil() as u64, (self.t1 / dt + 1e-9).floor() as u64)
    }
}

/// What to record.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RecordOptions {
    /// Steps between frames (≥ 1).
    pub every: u64,
    /// Only this part of the run (default: all of it).
    pub window: Option<Window>,
}

impl Default for RecordOptions {
    fn default() -> Self {
        Self { every: default_every(crate::scene::RunParams::default().dt), window: None }
    }
}

impl RecordOptions {
    /// Steps at which frames are recorded in a run of `total` steps of `dt`: every multiple
    /// of `every` in the window (step 0, the initial state, included).
    pub fn frame_steps(&self, total: u64, dt: f64) -> impl Iterator<Item = u64> {
        let (s0, s1) = self.window.map(|w| w.steps(dt)).unwrap_or((0, total));
        let s1 = s1.min(total);
        let every = self.every.max(1);
        let first = s0.div_ceil(every) * every;
        (first..=s1).step_by(every as usize).filter(move |_| first <= s1)
    }
}

/// One species, as the sinks label it.
#[derive(Clone, Debug, PartialEq)]
pub struct SpeciesInfo {
    pub n: usize,
    pub name: String,
    pub count: usize,
}

/// What does not change during a run: the base, the tip grains, who is who.
#[derive(Clone, Debug, PartialEq)]
pub struct StaticScene {
    pub name: String,
    pub seed: u64,
    pub width: f64,
    pub dt: f64,
    /// The profile from x = 0 to Λ in the base frame (lab orientation), as a polyline.
    pub profile: Vec<DVec2>,
    /// Tip grain centres in the base frame (none on a flat base or without tip grains).
    pub tips: Vec<DVec2>,
    /// Drawn radius of a sub-grain: r_g / 2, the effective radius.
    pub radius: f64,
    pub species: Vec<SpeciesInfo>,
    /// Species of every sub-grain, and of every grain.
    pub sub_species: Vec<u8>,
    pub grain_species: Vec<u8>,
    /// Sub-grains of grain g: grain_first[g] .. grain_first[g] + grain_n[g].
    pub grain_first: Vec<u32>,
    pub grain_n: Vec<u8>,
}

impl StaticScene {
    pub fn from_world(world: &World) -> Self {
        let p = &world.profile;
        let w = world.width();
        let mut profile = Vec::new();
        if p.is_flat() {
            profile.extend([DVec2::new(0.0, 0.0), DVec2::new(w, 0.0)]);
        } else {
            // Tooth k rises from (k w, 0) to its tip (k w + a_s w, h_s) and falls to
            // ((k + 1) w, 0) in the mirrored frame; a reversed base is its mirror image.
            let teeth = world.scene.base.teeth;
            let (tw, a, h) = (p.tooth_width, p.asymmetry, p.height);
            for k in 0..teeth {
                let x0 = k as f64 * tw;
                profile.extend([DVec2::new(x0, 0.0), DVec2::new(x0 + a * tw, h)]);
            }
            profile.push(DVec2::new(w, 0.0));
            if p.reversed {
                profile = profile.into_iter().rev().map(|q| DVec2::new(w - q.x, q.y)).collect();
            }
        }
        let tips = if p.tip_grains {
            (0..world.scene.base.teeth as i64)
                .map(|k| DVec2::new(p.tip_x(k).rem_euclid(w), p.height))
                .collect()
        } else {
            Vec::new()
        };
        let g = &world.grains;
        StaticScene {
            name: world.scene.name.clone(),
            seed: world.scene.run.seed,
            width: w,
            dt: world.dt,
            profile,
            tips,
            radius: 0.5 * world.model.r_g,
            species: world
                .scene
                .species
                .iter()
                .map(|s| SpeciesInfo { n: s.n, name: species_name(s.n), count: s.count })
                .collect(),
            sub_species: world.subs.grain.iter().map(|&k| g.species[k as usize]).collect(),
            grain_species: g.species.clone(),
            grain_first: g.first.clone(),
            grain_n: g.n.clone(),
        }
    }

    pub fn species_names(&self) -> Vec<String> {
        self.species.iter().map(|s| s.name.clone()).collect()
    }
}

/// One instant of the run, copied from the world (what [`MemorySink`] keeps; sinks are
/// handed a borrowed [`FrameView`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Frame {
    pub step: u64,
    /// Simulation time.
    pub time: f64,
    /// The base's displacement y_b.
    pub base_y: f64,
    /// Sub-grain centres (lab frame, x of each grain's centre of mass near [0, Λ): wrapped when the neighbour lists are rebuilt).
    pub subs: Vec<DVec2>,
    /// Grain centres of mass and angles.
    pub grains: Vec<DVec2>,
    pub theta: Vec<f64>,
    /// Per species: mean horizontal velocity since the previous frame (from unwrapped
    /// displacements), and the running mean since the first recorded frame. Empty on the
    /// first frame.
    pub drift: Vec<f64>,
    pub drift_mean: Vec<f64>,
}

impl Frame {
    /// The world's current state (no drift).
    pub fn from_world(world: &World) -> Self {
        FrameView::of_world(world, &[], &[]).to_frame()
    }
}

/// One instant of the run as the sink sees it: the world's own arrays, borrowed for the
/// duration of [`Sink::frame`] (no copy per frame; a sink that keeps a frame makes a
/// [`Frame`] of it, [`FrameView::to_frame`]).
#[derive(Clone, Copy, Debug)]
pub struct FrameView<'a> {
    pub step: u64,
    /// Simulation time.
    pub time: f64,
    /// The base's displacement y_b.
    pub base_y: f64,
    /// Sub-grain centres (lab frame, x of each grain's centre of mass near [0, Λ), as in [`Frame::subs`]).
    pub sub_x: &'a [f64],
    pub sub_y: &'a [f64],
    /// Grain centres of mass and angles.
    pub grain_x: &'a [f64],
    pub grain_y: &'a [f64],
    pub theta: &'a [f64],
    /// As [`Frame::drift`] and [`Frame::drift_mean`] (empty on the first frame).
    pub drift: &'a [f64],
    pub drift_mean: &'a [f64],
}

impl FrameView<'_> {
    /// The world's state at this instant (the drift lists as given).
    pub fn of_world<'a>(world: &'a World, drift: &'a [f64], drift_mean: &'a [f64]) -> FrameView<'a> {
        let (s, g) = (&world.subs, &world.grains);
        FrameView {
            step: world.step,
            time: world.time(),
            base_y: world.drive_now().y,
            sub_x: &s.x,
            sub_y: &s.y,
            grain_x: &g.x,
            grain_y: &g.y,
            theta: &g.theta,
            drift,
            drift_mean,
        }
    }

    /// An owned copy.
    pub fn to_frame(&self) -> Frame {
        Frame {
            step: self.step,
            time: self.time,
            base_y: self.base_y,
            subs: self.sub_x.iter().zip(self.sub_y).map(|(&x, &y)| DVec2::new(x, y)).collect(),
            grains: self.grain_x.iter().zip(self.grain_y).map(|(&x, &y)| DVec2::new(x, y)).collect(),
            theta: self.theta.to_vec(),
            drift: self.drift.to_vec(),
            drift_mean: self.drift_mean.to_vec(),
        }
    }
}

/// Where frames go. Every method may fail (a full disk); the recorder keeps the first error
/// and stops feeding the sink.
pub trait Sink {
    /// Called once, before the first frame.
    fn begin(&mut self, scene: &StaticScene) -> Result<()>;
    fn frame(&mut self, frame: &FrameView) -> Result<()>;
    /// Newly detected events (each with its own step and time, which may be before the
    /// current frame's: a launch is confirmed after the flight has lasted a while).
    fn events(&mut self, events: &[Event]) -> Result<()>;
    /// ⟨v_L⟩ and ⟨m_L⟩ over the completed blocks so far, at the end of a block.
    fn layers(&mut self, step: u64, time: f64, layers: &LayerBlock) -> Result<()>;
    /// Flush and close.
    fn finish(&mut self) -> Result<()>;
}

/// A sink that keeps counts and the last frame in memory (tests, and runs that only want the
/// recorder's bookkeeping).
#[derive(Clone, Debug, Default)]
pub struct MemorySink {
    pub begun: bool,
    pub finished: bool,
    pub frame_steps: Vec<u64>,
    pub first: Option<Frame>,
    pub last: Option<Frame>,
    pub events: Vec<Event>,
    pub layer_updates: Vec<(u64, LayerBlock)>,
}

impl Sink for MemorySink {
    fn begin(&mut self, _: &StaticScene) -> Result<()> {
        self.begun = true;
        Ok(())
    }
    fn frame(&mut self, frame: &FrameView) -> Result<()> {
        self.frame_steps.push(frame.step);
        let f = frame.to_frame();
        if self.first.is_none() {
            self.first = Some(f.clone());
        }
        self.last = Some(f);
        Ok(())
    }
    fn events(&mut self, events: &[Event]) -> Result<()> {
        self.events.extend_from_slice(events);
        Ok(())
    }
    fn layers(&mut self, step: u64, _: f64, layers: &LayerBlock) -> Result<()> {
        self.layer_updates.push((step, layers.clone()));
        Ok(())
    }
    fn finish(&mut self) -> Result<()> {
        self.finished = true;
        Ok(())
    }
}

/// The recording observer.
pub struct Recorder<S: Sink> {
    pub sink: S,
    pub opts: RecordOptions,
    events: Option<Events>,
    layers: Option<Layers>,
    /// The drift lists of the current frame (per species).
    drift_now: Vec<f64>,
    drift_mean_now: Vec<f64>,
    /// Unwrapped x of every grain at the previous and the first recorded frame, and when.
    prev_x: Vec<f64>,
    first_x: Vec<f64>,
    prev_t: f64,
    first_t: f64,
    counts: Vec<usize>,
    species: Vec<u8>,
    window: (u64, u64),
    events_sent: usize,
    blocks_sent: usize,
    frames: u64,
    error: Option<Error>,
}

impl<S: Sink> Recorder<S> {
    pub fn new(sink: S, opts: RecordOptions) -> Self {
        Recorder {
            sink,
            opts: RecordOptions { every: opts.every.max(1), ..opts },
            events: None,
            layers: None,
            drift_now: Vec::new(),
            drift_mean_now: Vec::new(),
            prev_x: Vec::new(),
            first_x: Vec::new(),
            prev_t: 0.0,
            first_t: 0.0,
            counts: Vec::new(),
            species: Vec::new(),
            window: (0, u64::MAX),
            events_sent: 0,
            blocks_sent: 0,
            frames: 0,
            error: None,
        }
    }

    /// Frames handed to the sink so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// The event detector (None before the first step was observed).
    pub fn events(&self) -> Option<&Events> {
        self.events.as_ref()
    }

    pub fn layers(&self) -> Option<&Layers> {
        self.layers.as_ref()
    }

    fn in_window(&self, step: u64) -> bool {
        (self.window.0..=self.window.1).contains(&step)
    }

    fn try_observe(&mut self, world: &World, drift: Option<&crate::observe::drift::Drift>) -> Result<()> {
        if self.events.is_none() {
            self.events = Some(Events::new(world));
            self.layers = Some(Layers::new(world));
            self.window = self.opts.window.map(|w| w.steps(world.dt)).unwrap_or((0, u64::MAX));
            self.species = world.grains.species.clone();
            self.counts = vec![0; world.scene.species.len()];
            for &s in &self.species {
                self.counts[s as usize] += 1;
            }
            self.sink.begin(&StaticScene::from_world(world))?;
        }
        let (events, layers) = (self.events.as_mut().unwrap(), self.layers.as_mut().unwrap());
        match drift {
            Some(d) => events.observe_after(world, d),
            None => events.observe(world),
        }
        layers.observe(world);
        let step = world.step;
        if step.is_multiple_of(self.opts.every) && self.in_window(step) {
            self.drift(world);
            self.sink.frame(&FrameView::of_world(world, &self.drift_now, &self.drift_mean_now))?;
            self.frames += 1;
        }
        self.send_events()?;
        let layers = self.layers.as_ref().unwrap();
        if layers.blocks.len() > self.blocks_sent {
            self.blocks_sent = layers.blocks.len();
            if self.in_window(step) {
                self.sink.layers(step, world.time(), &layers.cumulative())?;
            }
        }
        Ok(())
    }

    /// Hand the sink the events detected since the last call (the test inlined: most steps
    /// have none).
    #[inline(always)]
    fn send_events(&mut self) -> Result<()> {
        if self.events.as_ref().is_some_and(|e| e.list.len() > self.events_sent) {
            self.send_new_events()
        } else {
            Ok(())
        }
    }

    fn send_new_events(&mut self) -> Result<()> {
        let list = &self.events.as_ref().unwrap().list;
        let (lo, hi) = self.window;
        let new: Vec<Event> = list[self.events_sent..].iter().filter(|e| (lo..=hi).contains(&e.step)).copied().collect();
        self.events_sent = list.len();
        if !new.is_empty() {
            self.sink.events(&new)?;
        }
        Ok(())
    }

    fn drift(&mut self, world: &World) {
        let w = world.width();
        let t = world.time();
        let ns = self.counts.len();
        let (drift, drift_mean) = (&mut self.drift_now, &mut self.drift_mean_now);
        drift.clear();
        drift_mean.clear();
        let x = world.grains.x_unwrapped_all(w);
        if self.prev_x.is_empty() {
            self.prev_x.extend(x);
            self.first_x.clone_from(&self.prev_x);
            self.prev_t = t;
            self.first_t = t;
            return;
        }
        // Sums of displacements per species, in the frame's own lists, then divided.
        drift.resize(ns, 0.0);
        drift_mean.resize(ns, 0.0);
        for ((x, &s), (prev, &first)) in x.zip(&self.species).zip(self.prev_x.iter_mut().zip(&self.first_x)) {
            drift[s as usize] += x - *prev;
            drift_mean[s as usize] += x - first;
            *prev = x;
        }
        for s in 0..ns {
            let c = self.counts[s].max(1) as f64;
            drift[s] /= c * (t - self.prev_t);
            drift_mean[s] /= c * (t - self.first_t);
        }
        self.prev_t = t;
    }

    /// Close the recording: flush the events still open at the end of the run and the sink.
    /// Returns the first error the sink gave, if any.
    pub fn finish(&mut self) -> Result<()> {
        if self.error.is_none() {
            if let Some(e) = self.events.as_mut() {
                e.finish();
            }
            if self.events.is_some()
                && let Err(e) = self.send_events()
            {
                self.error = Some(e);
            }
            if let Err(e) = self.sink.finish() {
                self.error.get_or_insert(e);
            }
        }
        match self.error.take() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

impl<S: Sink> Observer for Recorder<S> {
    fn observe(&mut self, world: &World) {
        if self.error.is_some() {
            return;
        }
        if let Err(e) = self.try_observe(world, None) {
            self.error = Some(e);
        }
    }

    fn observe_after(&mut self, world: &World, drift: &crate::observe::drift::Drift) {
        if self.error.is_some() {
            return;
        }
        if let Err(e) = self.try_observe(world, Some(drift)) {
            self.error = Some(e);
        }
    }

    fn wants_contacts(&self) -> bool {
        true
    }

    /// The detectors' state and the frames' drift bookkeeping. The sink is not saved: a
    /// resumed recorder begins a new recording (a new file) at [`Observer::load_state`], which
    /// holds what is recorded from the resumed step on.
    fn save_state(&self, e: &mut crate::persist::Enc) {
        e.put(&self.events.is_some());
        if let (Some(ev), Some(ly)) = (&self.events, &self.layers) {
            ev.save_state(e);
            ly.save_state(e);
        }
        e.put(&self.prev_x);
        e.put(&self.first_x);
        e.put(&(self.prev_t, self.first_t));
        e.put(&(self.events_sent, self.blocks_sent, self.frames));
    }

    fn load_state(&mut self, world: &World, d: &mut crate::persist::Dec) -> crate::persist::DecResult<()> {
        if d.get::<bool>()? {
            let mut ev = Events::new(world);
            ev.load_state(world, d)?;
            let mut ly = Layers::new(world);
            ly.load_state(world, d)?;
            self.events = Some(ev);
            self.layers = Some(ly);
            self.window = self.opts.window.map(|w| w.steps(world.dt)).unwrap_or((0, u64::MAX));
            self.species = world.grains.species.clone();
            self.counts = vec![0; world.scene.species.len()];
            for &s in &self.species {
                self.counts[s as usize] += 1;
            }
        }
        d.into(&mut self.prev_x)?;
        d.into(&mut self.first_x)?;
        (self.prev_t, self.first_t) = d.get()?;
        (self.events_sent, self.blocks_sent, self.frames) = d.get()?;
        let ng = world.grains.len();
        let list = self.events.as_ref().map_or(0, |e| e.list.len());
        let blocks = self.layers.as_ref().map_or(0, |l| l.blocks.len());
        if !(self.prev_x.is_empty() || self.prev_x.len() == ng)
            || self.first_x.len() != self.prev_x.len()
            || self.events_sent > list
            || self.blocks_sent > blocks
        {
            return Err("recorder state of another scene".into());
        }
        if self.events.is_some() {
            self.sink.begin(&StaticScene::from_world(world)).map_err(|e| e.to_string())?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn window_parses_and_refuses_bad_ranges() {
        assert_eq!(Window::parse("1.5..3").unwrap(), Window { t0: 1.5, t1: 3.0 });
        for bad in ["3..1", "1..1", "-1..2", "a..2", "1-2", "1..inf", "nan..2"] {
            let e = Window::parse(bad).unwrap_err();
            assert!(e.contains("allowed T0..T1"), "{bad}: {e}");
        }
        assert_eq!(Window { t0: 0.1, t1: 0.3 }.steps(0.001), (100, 300));
    }

    #[test]
    fn the_static_profile_follows_the_surface_and_the_frame_the_world() {
        for reversed in [false, true] {
            let mut s = crate::scene::Scene::load("single-trimer").unwrap();
            s.base.reversed = reversed;
            s.base.asymmetry = 0.3;
            let w = World::new(&s).unwrap();
            let st = StaticScene::from_world(&w);
            assert_eq!(st.profile.first().unwrap().x, 0.0);
            assert_eq!(st.profile.last().unwrap().x, w.width());
            assert_eq!(st.profile.len(), 2 * s.base.teeth + 1);
            for p in &st.profile {
                let x = p.x.clamp(1e-9, w.width() - 1e-9);
                assert!((p.y - w.profile.surface(x)).abs() < 1e-6, "reversed {reversed}: {p:?}");
            }
            // Between vertices the polyline is the surface too (straight faces).
            for pair in st.profile.windows(2) {
                let m = 0.5 * (pair[0] + pair[1]);
                assert!((m.y - w.profile.surface(m.x)).abs() < 1e-9, "reversed {reversed}: {m:?}");
            }
            assert_eq!(st.tips.len(), 16);
            assert_eq!(st.sub_species, vec![0, 0, 0]);
            let f = Frame::from_world(&w);
            assert_eq!(f.subs.len(), 3);
            assert_eq!((f.subs[1].x, f.subs[1].y), (w.grains.x[0], w.grains.y[0]), "the middle sub-grain is the centre");
        }
    }

    #[test]
    fn frame_steps_follow_stride_and_window() {
        let o = RecordOptions { every: 100, window: None };
        assert_eq!(o.frame_steps(1000, 0.001).count(), 11);
        let o = RecordOptions { every: 100, window: Some(Window { t0: 0.15, t1: 0.5 }) };
        assert_eq!(o.frame_steps(1000, 0.001).collect::<Vec<_>>(), vec![200, 300, 400, 500]);
        let o = RecordOptions { every: 100, window: Some(Window { t0: 2.0, t1: 3.0 }) };
        assert_eq!(o.frame_steps(1000, 0.001).count(), 0);
    }
}
