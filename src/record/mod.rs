//! Recording: the core feeds read-only frames to a [`Sink`]. Nothing here knows about rerun;
//! the rerun sink is in [`rerun`] (cargo feature `rerun`, on by default).
//!
//! A [`Recorder`] is an [`Observer`] in two halves. On the simulation's thread it logs what
//! each step changed (base touches and cell changes found by the `EventFeed`, the tip
//! contacts) and copies the world's arrays at frame and layer-sample steps; a worker thread
//! replays that log in step order through the event detector (`Events::apply`), the layer
//! observer ([`Layers`]) and the frames' drift, and, every `every` steps inside the time
//! window, hands the sink a [`FrameView`] (sub-grain positions, grain poses, the base's
//! displacement, the per-species drift), with the events as they are detected and the
//! per-layer ⟨v_L⟩ and ⟨m_L⟩ at the end of every block: the same calls, in the same order, as
//! a recorder in the step loop would make. A run without a recorder does none of this.

#[cfg(feature = "rerun")]
pub mod rerun;
#[cfg(feature = "rerun")]
pub mod rrd;

use crate::error::{Error, Result};
use crate::model::grain::species_name;
use crate::observe::Observer;
use crate::observe::events::{CellMove, CsvRows, Event, EventFeed, Events, TouchChange};
use crate::observe::layers::{LayerBlock, LayerInput, LayerSchedule, Layers};
use crate::sim::world::TipContact;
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
    /// First and last step recorded, for time step dt (the whole run without a window).
    pub fn window_steps(&self, dt: f64) -> (u64, u64) {
        self.window.map(|w| w.steps(dt)).unwrap_or((0, u64::MAX))
    }

    /// Steps at which frames are recorded in a run of `total` steps of `dt`: every multiple
    /// of `every` in the window (step 0, the initial state, included).
    pub fn frame_steps(&self, total: u64, dt: f64) -> impl Iterator<Item = u64> {
        let (s0, s1) = self.window_steps(dt);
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

/// What the simulation's thread logs of one step for the recorder's worker: where the step's
/// entries end in the batch's lists, and whether it carries a frame or a layer sample.
#[derive(Clone, Copy, Debug)]
struct StepMark {
    step: u64,
    changes: u32,
    tips: u32,
    moves: u32,
    frame: bool,
    sample: bool,
}

/// The world's arrays at a frame step (owned copies: the worker reads them later).
#[derive(Clone, Debug, Default)]
struct FrameSnap {
    step: u64,
    time: f64,
    /// The sub-grain centres are the grain centres (monomers: then `sub_x`, `sub_y` are not
    /// filled), and the angles those of the last frame that copied them (`theta` not filled).
    subs_are_grains: bool,
    same_theta: bool,
    base_y: f64,
    sub_x: Vec<f64>,
    sub_y: Vec<f64>,
    grain_x: Vec<f64>,
    grain_y: Vec<f64>,
    theta: Vec<f64>,
    image: Vec<i64>,
}

/// The grains' centres at a layer-sample step.
#[derive(Clone, Debug, Default)]
struct SampleSnap {
    step: u64,
    base_y: f64,
    x: Vec<f64>,
    y: Vec<f64>,
    image: Vec<i64>,
}

/// Consecutive steps of the log, handed to the worker as one message. Its buffers come back
/// for reuse (no allocation per batch once they have grown).
#[derive(Debug, Default)]
struct Batch {
    steps: Vec<StepMark>,
    changes: Vec<TouchChange>,
    tips: Vec<TipContact>,
    moves: Vec<CellMove>,
    frames: Vec<FrameSnap>,
    nframes: usize,
    samples: Vec<SampleSnap>,
    nsamples: usize,
    /// Numbers held in the snapshots (a batch is sent early when they grow large).
    held: usize,
}

impl Batch {
    fn clear(&mut self) {
        self.steps.clear();
        self.changes.clear();
        self.tips.clear();
        self.moves.clear();
        self.nframes = 0;
        self.nsamples = 0;
        self.held = 0;
    }
}

/// Steps per batch, and the snapshot size past which a batch goes before that.
const BATCH_STEPS: usize = 256;
const BATCH_HELD: usize = 1 << 20;
/// How long the worker sleeps when there is no batch (about the time of one batch).
const POLL: std::time::Duration = std::time::Duration::from_millis(1);
/// Batches the simulation may run ahead of the worker before it waits.
const QUEUE: usize = 8;

enum Msg {
    Batch(Box<Batch>),
    /// Reply with a copy of the worker's state (for a checkpoint).
    Snapshot(std::sync::mpsc::Sender<Box<Saved>>),
    /// Close the events and the sink and hand everything back.
    Finish,
}

/// What of the worker's state a checkpoint holds (the event detector still without its feed).
struct Saved {
    events: Events,
    layers: Layers,
    prev_x: Vec<f64>,
    first_x: Vec<f64>,
    prev_t: f64,
    first_t: f64,
    events_sent: usize,
    blocks_sent: usize,
}

/// The recorder's half that runs beside the simulation: the event detector's event-making half,
/// the layer observer, the frames' drift and the sink.
#[derive(Debug)]
struct Back<S> {
    sink: S,
    events: Events,
    layers: Layers,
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
    width: f64,
    dt: f64,
    window: (u64, u64),
    events_sent: usize,
    blocks_sent: usize,
    /// events.csv, formatted as the events come (derived, not saved).
    csv: CsvRows,
    /// The grains' angles at the last frame that sent them.
    theta: Vec<f64>,
    error: Option<Error>,
}

impl<S: Sink> Back<S> {
    fn new(sink: S, world: &World, window: (u64, u64)) -> Self {
        let species = world.grains.species.clone();
        let mut counts = vec![0; world.scene.species.len()];
        for &s in &species {
            counts[s as usize] += 1;
        }
        Back {
            sink,
            events: Events::new(world),
            layers: Layers::new(world),
            drift_now: Vec::new(),
            drift_mean_now: Vec::new(),
            prev_x: Vec::new(),
            first_x: Vec::new(),
            prev_t: 0.0,
            first_t: 0.0,
            counts,
            species,
            width: world.width(),
            dt: world.dt,
            window,
            events_sent: 0,
            blocks_sent: 0,
            csv: CsvRows::default(),
            theta: Vec::new(),
            error: None,
        }
    }

    /// A copy of what a checkpoint holds.
    fn saved(&self) -> Saved {
        Saved {
            events: self.events.clone(),
            layers: self.layers.clone(),
            prev_x: self.prev_x.clone(),
            first_x: self.first_x.clone(),
            prev_t: self.prev_t,
            first_t: self.first_t,
            events_sent: self.events_sent,
            blocks_sent: self.blocks_sent,
        }
    }

    fn in_window(&self, step: u64) -> bool {
        (self.window.0..=self.window.1).contains(&step)
    }

    /// The steps of a batch, in order, as the recorder once did them in the step loop.
    fn run(&mut self, b: &Batch) {
        let (mut c0, mut t0, mut m0) = (0, 0, 0);
        let (mut f, mut smp) = (0, 0);
        for mark in &b.steps {
            let (c1, t1, m1) = (mark.changes as usize, mark.tips as usize, mark.moves as usize);
            if self.error.is_none() {
                let frame = mark.frame.then(|| &b.frames[f]);
                let sample = mark.sample.then(|| &b.samples[smp]);
                if let Err(e) = self.step(mark.step, &b.changes[c0..c1], &b.tips[t0..t1], &b.moves[m0..m1], frame, sample) {
                    self.error = Some(e);
                }
            }
            f += mark.frame as usize;
            smp += mark.sample as usize;
            (c0, t0, m0) = (c1, t1, m1);
        }
    }

    fn step(
        &mut self,
        step: u64,
        changes: &[TouchChange],
        tips: &[TipContact],
        moves: &[CellMove],
        frame: Option<&FrameSnap>,
        sample: Option<&SampleSnap>,
    ) -> Result<()> {
        self.events.apply(step, changes, tips, moves);
        if let Some(s) = sample {
            self.layers.observe_at(&LayerInput { step: s.step, x: &s.x, y: &s.y, image: &s.image, base_y: s.base_y });
        }
        if let Some(fr) = frame {
            self.drift(fr);
            if !fr.same_theta {
                self.theta.clone_from(&fr.theta);
            }
            let (sub_x, sub_y) = if fr.subs_are_grains { (&fr.grain_x, &fr.grain_y) } else { (&fr.sub_x, &fr.sub_y) };
            let view = FrameView {
                step: fr.step,
                time: fr.time,
                base_y: fr.base_y,
                sub_x,
                sub_y,
                grain_x: &fr.grain_x,
                grain_y: &fr.grain_y,
                theta: &self.theta,
                drift: &self.drift_now,
                drift_mean: &self.drift_mean_now,
            };
            self.sink.frame(&view)?;
        }
        self.send_events()?;
        if self.layers.blocks.len() > self.blocks_sent {
            self.blocks_sent = self.layers.blocks.len();
            if self.in_window(step) {
                self.sink.layers(step, step as f64 * self.dt, &self.layers.cumulative())?;
            }
        }
        Ok(())
    }

    /// Hand the sink the events detected since the last call (the test inlined: most steps
    /// have none).
    #[inline(always)]
    fn send_events(&mut self) -> Result<()> {
        if self.events.list.len() > self.events_sent { self.send_new_events() } else { Ok(()) }
    }

    fn send_new_events(&mut self) -> Result<()> {
        let list = &self.events.list;
        self.csv.extend(list, self.events.species_n());
        let (lo, hi) = self.window;
        let new: Vec<Event> = list[self.events_sent..].iter().filter(|e| (lo..=hi).contains(&e.step)).copied().collect();
        self.events_sent = list.len();
        if !new.is_empty() {
            self.sink.events(&new)?;
        }
        Ok(())
    }

    fn drift(&mut self, fr: &FrameSnap) {
        let w = self.width;
        let t = fr.time;
        let ns = self.counts.len();
        let (drift, drift_mean) = (&mut self.drift_now, &mut self.drift_mean_now);
        drift.clear();
        drift_mean.clear();
        let x = fr.grain_x.iter().zip(&fr.image).map(|(&x, &i)| x + i as f64 * w);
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

    /// The end of the run: strikes still open become events, the sink is closed.
    fn finish(&mut self) {
        if self.error.is_none() {
            self.events.finish();
            if let Err(e) = self.send_events() {
                self.error = Some(e);
            }
            if let Err(e) = self.sink.finish() {
                self.error.get_or_insert(e);
            }
        }
    }
}

fn worker_panicked() -> Error {
    Error::Io { path: "recording".into(), message: "the recorder's worker thread panicked".into() }
}

/// The next of the `n` slots in use of a list kept between batches (its buffers reused).
fn next_slot<'a, T: Default>(slots: &'a mut Vec<T>, n: &mut usize) -> &'a mut T {
    if slots.len() == *n {
        slots.push(T::default());
    }
    *n += 1;
    &mut slots[*n - 1]
}

/// Whether two lists hold the same numbers, bit for bit (no early exit: the loop vectorises,
/// and the lists are a few kilobytes).
fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).fold(0, |acc, (x, y)| acc | (x.to_bits() ^ y.to_bits())) == 0
}

/// The CPUs the calling thread may run on, but the one it runs on now: where the recorder's
/// threads go, so that they never take the simulation's CPU from it (on a two-core machine
/// they preempted it hundreds of times per 10⁵ steps, tens of milliseconds in all). Empty
/// (no pinning) when that leaves none, off Linux, or with GRAIN_RATCHET_RECORDER_ANYWHERE set.
fn cpus_but_this_one() -> Vec<usize> {
    #[cfg(target_os = "linux")]
    {
        if std::env::var_os("GRAIN_RATCHET_RECORDER_ANYWHERE").is_some() {
            return Vec::new();
        }
        let mut set = [0u64; 16];
        // SAFETY: glibc's calls on the calling thread (pid 0), given a 1024-bit set that
        // they read or write within its size.
        let (ok, here) = unsafe { (affinity::sched_getaffinity(0, size_of_val(&set), set.as_mut_ptr()) == 0, affinity::sched_getcpu()) };
        if !ok || here < 0 {
            return Vec::new();
        }
        (0..1024).filter(|&c| set[c / 64] >> (c % 64) & 1 == 1 && c != here as usize).collect()
    }
    #[cfg(not(target_os = "linux"))]
    Vec::new()
}

/// Keep the calling thread, and the threads it starts from now on, to these CPUs (nothing
/// if empty).
fn keep_to(cpus: &[usize]) {
    #[cfg(target_os = "linux")]
    if !cpus.is_empty() {
        let mut set = [0u64; 16];
        for &c in cpus.iter().filter(|&&c| c < 1024) {
            set[c / 64] |= 1 << (c % 64);
        }
        // SAFETY: as in `cpus_but_this_one`. A failure leaves the thread where it was.
        unsafe {
            affinity::sched_setaffinity(0, size_of_val(&set), set.as_ptr());
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = cpus;
}

#[cfg(target_os = "linux")]
mod affinity {
    // glibc, which every Linux build links: sched_getaffinity(2), sched_setaffinity(2),
    // sched_getcpu(3), with cpu_set_t as an array of 64-bit words.
    unsafe extern "C" {
        pub fn sched_getaffinity(pid: i32, size: usize, set: *mut u64) -> i32;
        pub fn sched_setaffinity(pid: i32, size: usize, set: *const u64) -> i32;
        pub fn sched_getcpu() -> i32;
    }
}

/// The worker's loop: batches in order until told to finish.
fn work<S: Sink>(mut back: Back<S>, rx: std::sync::mpsc::Receiver<Msg>, spent: std::sync::mpsc::Sender<Box<Batch>>) -> Back<S> {
    // A closed channel without `Finish` (a recorder dropped, or one restored from a
    // checkpoint) leaves the sink unfinished. The worker polls instead of blocking: a sender
    // never has to wake it (a wake-up costs the simulation's thread tens of microseconds
    // on a virtual machine), and a batch waits at most a millisecond.
    loop {
        let msg = match rx.try_recv() {
            Ok(m) => m,
            Err(std::sync::mpsc::TryRecvError::Empty) => {
                std::thread::sleep(POLL);
                continue;
            }
            Err(std::sync::mpsc::TryRecvError::Disconnected) => break,
        };
        match msg {
            Msg::Batch(mut b) => {
                back.run(&b);
                b.clear();
                let _ = spent.send(b);
            }
            Msg::Snapshot(reply) => {
                let _ = reply.send(Box::new(back.saved()));
            }
            Msg::Finish => {
                back.finish();
                break;
            }
        }
    }
    back
}

/// The simulation thread's half: the event feed, the log being filled, the worker's channel.
struct Front<S> {
    feed: EventFeed,
    /// When layer samples are due (the layer observer's schedule), and the next frame and
    /// sample steps (a comparison per step instead of two divisions).
    schedule: LayerSchedule,
    next_frame: u64,
    next_sample: u64,
    /// The angles of the last frame that sent them.
    theta: Vec<f64>,
    batch: Box<Batch>,
    tx: std::sync::mpsc::SyncSender<Msg>,
    spent: std::sync::mpsc::Receiver<Box<Batch>>,
    worker: std::thread::JoinHandle<Back<S>>,
}

impl<S: Sink> Front<S> {
    fn send(&mut self) {
        if self.batch.steps.is_empty() {
            return;
        }
        let fresh = self.spent.try_recv().unwrap_or_default();
        let full = std::mem::replace(&mut self.batch, fresh);
        // A send fails only when the worker has gone (it panicked): finish reports that.
        let _ = self.tx.send(Msg::Batch(full));
    }
}

/// The recording observer. The simulation's thread only logs what changed at each step (base
/// touches, tip contacts, cell changes: a few dozen bytes) and copies the arrays at frame and
/// layer-sample steps; a worker thread turns the log into events, layers, drift and sink
/// calls, in step order, exactly as if they ran in the step loop.
pub struct Recorder<S: Sink + Send + 'static> {
    pub opts: RecordOptions,
    /// The sink before the first step.
    idle: Option<S>,
    /// After [`Recorder::finish`]: the sink and the detectors.
    back: Option<Back<S>>,
    front: std::cell::RefCell<Option<Front<S>>>,
    window: (u64, u64),
    frames: u64,
    finished: bool,
    error: Option<Error>,
}

impl<S: Sink + Send + 'static> Recorder<S> {
    pub fn new(sink: S, opts: RecordOptions) -> Self {
        Recorder {
            opts: RecordOptions { every: opts.every.max(1), ..opts },
            idle: Some(sink),
            back: None,
            front: std::cell::RefCell::new(None),
            window: (0, u64::MAX),
            frames: 0,
            finished: false,
            error: None,
        }
    }

    /// Frames handed to the sink so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// The sink: before the first step, and after [`Recorder::finish`] (in between it is the
    /// worker's).
    pub fn sink(&self) -> &S {
        match (&self.idle, &self.back) {
            (Some(s), _) => s,
            (None, Some(b)) => &b.sink,
            _ => panic!("the sink is with the recorder's worker until Recorder::finish"),
        }
    }

    /// The event detector, after [`Recorder::finish`] (None before, and for a recorder that
    /// saw no step).
    pub fn events(&self) -> Option<&Events> {
        self.back.as_ref().filter(|_| self.finished).map(|b| &b.events)
    }

    /// events.csv (as [`Events::csv`] writes it), after [`Recorder::finish`]: formatted by the
    /// worker while the run went on.
    pub fn events_csv(&self) -> Option<String> {
        self.back.as_ref().filter(|_| self.finished).map(|b| {
            if b.csv.len() == b.events.list.len() { b.csv.csv() } else { b.events.csv() }
        })
    }

    /// The layer observer, after [`Recorder::finish`].
    pub fn layers(&self) -> Option<&Layers> {
        self.back.as_ref().filter(|_| self.finished).map(|b| &b.layers)
    }

    /// Start the worker with this state of the detectors; it begins the sink on its own
    /// thread (opening a recording takes milliseconds, which the simulation need not wait
    /// for). With `wait`, this returns what beginning gave; without, an error there is
    /// [`Recorder::finish`]'s.
    fn start(&mut self, mut back: Back<S>, world: &World, wait: bool) -> Result<()> {
        let feed = back.events.take_feed();
        let schedule = back.layers.schedule().clone();
        let scene = StaticScene::from_world(world);
        let (tx, rx) = std::sync::mpsc::sync_channel(QUEUE);
        let (spent_tx, spent) = std::sync::mpsc::channel();
        let (begun_tx, begun) = std::sync::mpsc::channel();
        let away = cpus_but_this_one();
        let worker = std::thread::Builder::new()
            .name("recorder".into())
            .spawn(move || {
                // Before the sink begins: the threads it starts stay on these CPUs too.
                keep_to(&away);
                let r = back.sink.begin(&scene);
                let _ = begun_tx.send(r.clone());
                if let Err(e) = r {
                    back.error = Some(e);
                }
                work(back, rx, spent_tx)
            })
            .expect("a thread for the recorder");
        let r = if wait {
            begun.recv().unwrap_or_else(|_| Err(worker_panicked()))
        } else {
            Ok(())
        };
        *self.front.get_mut() = Some(Front { feed, schedule, next_frame: 0, next_sample: 0, theta: Vec::new(), batch: Box::default(), tx, spent, worker });
        r
    }

    fn log(&mut self, world: &World, drift: Option<&crate::observe::drift::Drift>) {
        if self.finished {
            return;
        }
        if self.front.get_mut().is_none() {
            let Some(sink) = self.idle.take() else { return };
            self.window = self.opts.window_steps(world.dt);
            let back = Back::new(sink, world, self.window);
            // A sink that fails to begin records nothing; finish reports the error.
            let _ = self.start(back, world, false);
        }
        let step = world.step;
        let (every, window) = (self.opts.every, self.window);
        let f = self.front.get_mut().as_mut().unwrap();
        let frame = step >= f.next_frame && {
            f.next_frame = step - step % every + every;
            step.is_multiple_of(every) && (window.0..=window.1).contains(&step)
        };
        let sample = step >= f.next_sample && {
            f.next_sample = f.schedule.next_due_from(step);
            f.schedule.is_due(step)
        };
        self.frames += frame as u64;
        let b = &mut *f.batch;
        f.feed.gather(world, drift, &mut b.changes, &mut b.moves);
        b.tips.extend_from_slice(&world.touch.tips);
        let (g, s) = (&world.grains, &world.subs);
        if frame {
            let fr = next_slot(&mut b.frames, &mut b.nframes);
            fr.step = step;
            fr.time = world.time();
            fr.base_y = world.drive_now().y;
            // Only what differs from what the worker has: monomers' sub-grains sit at their
            // grains' centres, and their angles do not change (both checked exactly: a read
            // costs the simulation less than a write to memory the worker has read).
            fr.subs_are_grains = same_bits(&s.x, &g.x) && same_bits(&s.y, &g.y);
            if !fr.subs_are_grains {
                fr.sub_x.clone_from(&s.x);
                fr.sub_y.clone_from(&s.y);
            }
            fr.same_theta = same_bits(&f.theta, &g.theta);
            if !fr.same_theta {
                f.theta.clone_from(&g.theta);
                fr.theta.clone_from(&g.theta);
            }
            fr.grain_x.clone_from(&g.x);
            fr.grain_y.clone_from(&g.y);
            fr.image.clone_from(&g.image);
            b.held += 2 * s.x.len() + 4 * g.len();
        }
        if sample {
            let sm = next_slot(&mut b.samples, &mut b.nsamples);
            sm.step = step;
            sm.base_y = world.drive_now().y;
            sm.x.clone_from(&g.x);
            sm.y.clone_from(&g.y);
            sm.image.clone_from(&g.image);
            b.held += 3 * g.len();
        }
        b.steps.push(StepMark {
            step,
            changes: b.changes.len() as u32,
            tips: b.tips.len() as u32,
            moves: b.moves.len() as u32,
            frame,
            sample,
        });
        if b.steps.len() >= BATCH_STEPS || b.held >= BATCH_HELD {
            f.send();
        }
    }

    /// Stop the worker and take back its state: the sink, and the detectors with their feed.
    fn join(&mut self, finish: bool) -> Option<Back<S>> {
        let mut f = self.front.get_mut().take()?;
        f.send();
        if finish {
            let _ = f.tx.send(Msg::Finish);
        }
        drop(f.tx);
        match f.worker.join() {
            Ok(mut back) => {
                back.events.put_feed(f.feed);
                Some(back)
            }
            Err(_) => {
                self.error.get_or_insert(worker_panicked());
                None
            }
        }
    }

    /// Close the recording: flush the events still open at the end of the run and the sink.
    /// Returns the first error the sink gave, if any.
    pub fn finish(&mut self) -> Result<()> {
        if !self.finished {
            if let Some(back) = self.join(true) {
                if let Some(e) = back.error.clone() {
                    self.error.get_or_insert(e);
                }
                self.back = Some(back);
            }
            self.finished = true;
        }
        match self.error.take() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

impl<S: Sink + Send + 'static> Drop for Recorder<S> {
    /// A recorder dropped unfinished still stops its worker (the sink is dropped unfinished).
    fn drop(&mut self) {
        if let Some(f) = self.front.get_mut().take() {
            drop(f.tx);
            let _ = f.worker.join();
        }
    }
}

impl<S: Sink + Send + 'static> Observer for Recorder<S> {
    fn observe(&mut self, world: &World) {
        self.log(world, None);
    }

    fn observe_after(&mut self, world: &World, drift: &crate::observe::drift::Drift) {
        self.log(world, Some(drift));
    }

    fn wants_contacts(&self) -> bool {
        true
    }

    /// The detectors' state and the frames' drift bookkeeping (the worker is brought up to
    /// the last observed step first). The sink is not saved: a resumed recorder begins a new
    /// recording (a new file) at [`Observer::load_state`], which holds what is recorded from
    /// the resumed step on.
    fn save_state(&self, e: &mut crate::persist::Enc) {
        let mut front = self.front.borrow_mut();
        let Some(f) = front.as_mut() else {
            e.put(&false);
            e.put(&Vec::<f64>::new());
            e.put(&Vec::<f64>::new());
            e.put(&(0.0f64, 0.0f64));
            e.put(&(0usize, 0usize, self.frames));
            return;
        };
        f.send();
        let (reply, answer) = std::sync::mpsc::channel();
        let back = match f.tx.send(Msg::Snapshot(reply)).ok().and_then(|_| answer.recv().ok()) {
            Some(b) => b,
            None => panic!("the recorder's worker is gone: no checkpoint of its state"),
        };
        let mut events = back.events;
        events.put_feed(f.feed.clone());
        e.put(&true);
        events.save_state(e);
        back.layers.save_state(e);
        e.put(&back.prev_x);
        e.put(&back.first_x);
        e.put(&(back.prev_t, back.first_t));
        e.put(&(back.events_sent, back.blocks_sent, self.frames));
    }

    fn load_state(&mut self, world: &World, d: &mut crate::persist::Dec) -> crate::persist::DecResult<()> {
        let sink = match (self.join(false), self.idle.take(), self.back.take()) {
            (Some(b), _, _) | (None, None, Some(b)) => b.sink,
            (None, Some(s), _) => s,
            (None, None, None) => return Err("a recorder without its sink".into()),
        };
        self.finished = false;
        self.window = self.opts.window_steps(world.dt);
        let mut back = Back::new(sink, world, self.window);
        let started = d.get::<bool>()?;
        if started {
            back.events.load_state(world, d)?;
            back.layers.load_state(world, d)?;
        }
        d.into(&mut back.prev_x)?;
        d.into(&mut back.first_x)?;
        (back.prev_t, back.first_t) = d.get()?;
        let frames;
        (back.events_sent, back.blocks_sent, frames) = d.get()?;
        self.frames = frames;
        let ng = world.grains.len();
        if !(back.prev_x.is_empty() || back.prev_x.len() == ng)
            || back.first_x.len() != back.prev_x.len()
            || back.events_sent > back.events.list.len()
            || back.blocks_sent > back.layers.blocks.len()
        {
            return Err("recorder state of another scene".into());
        }
        if started {
            self.start(back, world, true).map_err(|e| e.to_string())?;
        } else {
            self.idle = Some(back.sink);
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
