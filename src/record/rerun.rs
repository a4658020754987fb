//! The rerun sink: writes a .rrd file (rerun 0.36) with a default blueprint.
//!
//! Timelines: `step` (sequence) and `sim_time` (a duration in physical seconds, by the
//! paper's conversion, [`crate::units::to_seconds`]). Entities (y is flipped when logging,
//! because rerun's 2D views draw y downwards: gravity points down on screen):
//!
//! | path | what | when |
//! | --- | --- | --- |
//! | `world` | `AnnotationContext`: class id = species index, its name and colour | static |
//! | `world/base` | `Transform3D`, translation (0, −y_b): the drive | every frame |
//! | `world/base/profile` | `LineStrips2D`, the sawtooth in the base frame | static |
//! | `world/base/tips` | `Points2D`, the tip grains | static |
//! | `world/subgrains` | `Points2D` of radius r_g/2, class id = species | positions every frame, radii and class ids static |
//! | `world/bonds` | `LineStrips2D`, one strip per n-mer (n > 1) through its sub-grains | strips every frame, class ids static |
//! | `plots/drift/<species>` | `Scalars`: mean horizontal velocity since the previous frame | every frame but the first |
//! | `plots/drift_mean/<species>` | `Scalars`: its running mean since the first frame | same |
//! | `plots/layers/v/<species>`, `plots/layers/m/<species>` | `BarChart` of ⟨v_L⟩ and ⟨m_L⟩ (L = 1, 2, …) over the completed blocks | at the end of every block |
//! | `events` | `TextLog`: launches (INFO), tip strikes (WARN), crossings (DEBUG) | at the event's own time |
//! | `events/notes` | `TextLog`: annotations of a guided tour ([`RerunSink::with_notes`]) | at their times |
//!
//! Frames are batched: every [`RerunSink::batch`] frames one columnar chunk per entity
//! (`send_columns`), built on a writer thread of the sink's own (the events' text too), so
//! the per-frame cost in the simulation's loop is copying the positions.

use super::{FrameView, Sink, StaticScene};
use crate::error::{Error, Result};
use crate::observe::events::{Event, EventKind};
use crate::observe::layers::LayerBlock;
use crate::units;
use rerun::blueprint::components::PanelState;
use rerun::blueprint::{
    BarChartView, Blueprint, BlueprintActivation, BlueprintPanel, ContainerLike, Grid, Horizontal, SelectionPanel,
    Spatial2DView, TextLogView, TimePanel, TimeSeriesView, Vertical,
};
use rerun::datatypes::{TensorBuffer, TensorData};
use rerun::log::ChunkBatcherConfig;
use rerun::{
    AnnotationContext, BarChart, EntityPath, LineStrips2D, Points2D, RecordingStream, RecordingStreamBuilder,
    Rgba32, Scalars, SeriesLines, TextLog, TimeColumn, Transform3D,
};
use std::path::{Path, PathBuf};

/// The application id of every recording (what `rerun rrd compare` checks first).
pub const APP_ID: &str = "grain_ratchet";

/// Frames per columnar chunk: about 1 MiB of positions (128 Ki sub-grain positions), at
/// least 64 frames and at most 4096. Every chunk carries a few kB of schema, so small
/// scenes need many frames per chunk to keep files small.
pub fn batch_for(sub_grains: usize) -> usize {
    (131_072 / sub_grains.max(1)).clamp(64, 4096)
}

/// Colour of species k (monomer orange, dimer blue, trimer green, then purple, brown, pink,
/// grey, olive).
pub fn species_color(k: usize) -> [u8; 3] {
    const C: [[u8; 3]; 8] = [
        [230, 120, 30],
        [40, 110, 220],
        [40, 170, 80],
        [150, 80, 190],
        [140, 90, 60],
        [220, 90, 160],
        [120, 120, 120],
        [160, 160, 40],
    ];
    C[k % C.len()]
}

fn rgba(c: [u8; 3]) -> Rgba32 {
    Rgba32::from_rgb(c[0], c[1], c[2])
}

fn err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::io(path, format!("rerun: {e}"))
}

/// Writes frames to a .rrd file.
pub struct RerunSink {
    path: PathBuf,
    rec: Option<RecordingStream>,
    /// Frames per chunk (0: [`batch_for`] the scene's sub-grains).
    pub batch: usize,
    scene: Option<StaticScene>,
    /// First sub-grain and length of every n-mer with n > 1 (the bonds to draw).
    bonded: Vec<(usize, usize)>,
    names: Vec<String>,
    /// Frames, drift samples and events not yet handed to the writer thread.
    buf: Batch,
    notes: Vec<(f64, String)>,
    /// The writer thread: full batches go to it, so that building Arrow columns (and the
    /// events' text) runs beside the simulation instead of in its loop.
    tx: Option<std::sync::mpsc::SyncSender<Batch>>,
    /// Batches the writer has sent and emptied, back for reuse (their buffers keep their
    /// capacity: no fresh megabyte allocation, and its page faults, per batch).
    back: Option<std::sync::mpsc::Receiver<Batch>>,
    worker: Option<std::thread::JoinHandle<std::result::Result<(), String>>>,
}

/// Buffered frames, drift samples (frames after the first) and events, handed to the
/// writer thread as one batch.
#[derive(Default)]
struct Batch {
    steps: Vec<i64>,
    secs: Vec<f64>,
    positions: Vec<[f32; 2]>,
    bonds: Vec<Vec<[f32; 2]>>,
    bonds_per_frame: usize,
    base: Vec<[f32; 3]>,
    drift_steps: Vec<i64>,
    drift_secs: Vec<f64>,
    drift: Vec<Vec<f64>>,
    drift_mean: Vec<Vec<f64>>,
    events: Vec<Event>,
}

impl Batch {
    /// An empty batch for `species` species and `bonds_per_frame` bonded grains.
    fn empty(species: usize, bonds_per_frame: usize) -> Self {
        Batch { drift: vec![Vec::new(); species], drift_mean: vec![Vec::new(); species], bonds_per_frame, ..Default::default() }
    }

    /// Empty every buffer, keeping its capacity.
    fn clear(&mut self) {
        self.steps.clear();
        self.secs.clear();
        self.positions.clear();
        self.bonds.clear();
        self.base.clear();
        self.drift_steps.clear();
        self.drift_secs.clear();
        self.drift.iter_mut().chain(self.drift_mean.iter_mut()).for_each(Vec::clear);
        self.events.clear();
    }
}

impl RerunSink {
    /// A sink that will write `path` (created on [`Sink::begin`]).
    pub fn new(path: impl Into<PathBuf>) -> Self {
        RerunSink {
            path: path.into(),
            rec: None,
            batch: 0,
            scene: None,
            bonded: Vec::new(),
            names: Vec::new(),
            buf: Batch::default(),
            notes: Vec::new(),
            tx: None,
            back: None,
            worker: None,
        }
    }

    /// Add annotations, shown in the events log at their simulation times (entity
    /// `events/notes`): for guided tours.
    pub fn with_notes(mut self, notes: impl IntoIterator<Item = (f64, String)>) -> Self {
        self.notes.extend(notes);
        self
    }

    /// Where the file is written until [`Sink::finish`] renames it to its path: a file under
    /// its final name is always a complete recording.
    pub fn tmp_path(&self) -> PathBuf {
        let mut name = self.path.file_name().map(|n| n.to_os_string()).unwrap_or_default();
        name.push(".tmp");
        self.path.with_file_name(name)
    }

    fn rec(&self) -> &RecordingStream {
        self.rec.as_ref().expect("begin() called")
    }

    fn time_columns(steps: &[i64], secs: &[f64]) -> [TimeColumn; 2] {
        [
            TimeColumn::new_sequence("step", steps.iter().copied()),
            TimeColumn::new_duration_secs("sim_time", secs.iter().copied()),
        ]
    }

    fn species_path(root: &str, name: &str) -> EntityPath {
        let mut parts: Vec<rerun::EntityPathPart> = EntityPath::from(root).iter().cloned().collect();
        parts.push(rerun::EntityPathPart::new(name));
        EntityPath::new(parts)
    }

    fn blueprint(scene: &StaticScene) -> Blueprint {
        let mut bars: Vec<ContainerLike> = Vec::new();
        for s in &scene.species {
            let v = Self::species_path("plots/layers/v", &s.name);
            let m = Self::species_path("plots/layers/m", &s.name);
            // Plain ASCII names: the viewer's font has no angle brackets.
            bars.push(BarChartView::new(format!("<v_L> {} by layer", s.name)).with_origin(v).into());
            bars.push(BarChartView::new(format!("<m_L> {} by layer", s.name)).with_origin(m).into());
        }
        let plots = Vertical::new([
            TimeSeriesView::new("drift per frame (sim units)").with_origin("plots/drift").into(),
            TimeSeriesView::new("running mean of the drift").with_origin("plots/drift_mean").into(),
            Grid::new(bars).with_grid_columns(2).into(),
            TextLogView::new("events").with_origin("events").into(),
        ]);
        let root = Horizontal::new([
            Spatial2DView::new("ratchet (gravity down)").with_origin("world").into(),
            plots.into(),
        ])
        .with_column_shares([1.6, 1.0]);
        Blueprint::new(root)
            .with_time_panel(TimePanel::new().with_timeline("sim_time"))
            .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
            .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
    }

    fn send_statics(&self, scene: &StaticScene) -> rerun::RecordingStreamResult<()> {
        let rec = self.rec();
        let classes: Vec<(u16, String, Rgba32)> = scene
            .species
            .iter()
            .enumerate()
            .map(|(k, s)| (k as u16, s.name.clone(), rgba(species_color(k))))
            .collect();
        rec.log_static(
            "world",
            &AnnotationContext::new(classes.iter().map(|(k, n, c)| (*k, n.as_str(), *c))),
        )?;
        let flip = |p: &glam::DVec2| [p.x as f32, -p.y as f32];
        rec.log_static(
            "world/base/profile",
            &LineStrips2D::new([scene.profile.iter().map(flip).collect::<Vec<_>>()])
                .with_colors([Rgba32::from_rgb(90, 90, 90)])
                .with_radii([0.03]),
        )?;
        if !scene.tips.is_empty() {
            rec.log_static(
                "world/base/tips",
                &Points2D::new(scene.tips.iter().map(flip))
                    .with_radii([scene.radius as f32])
                    .with_colors([Rgba32::from_rgb(90, 90, 90)]),
            )?;
        }
        rec.log_static(
            "world/subgrains",
            &Points2D::update_fields()
                .with_radii([scene.radius as f32])
                .with_class_ids(scene.sub_species.iter().map(|&s| s as u16)),
        )?;
        let bonded: Vec<u16> = scene
            .grain_n
            .iter()
            .zip(&scene.grain_species)
            .filter(|(n, _)| **n > 1)
            .map(|(_, &s)| s as u16)
            .collect();
        if !bonded.is_empty() {
            // Drawn on top of the sub-grains (whose disks cover the whole bond), in a light
            // grey; class ids give the species' label on hover, no label text on screen.
            rec.log_static(
                "world/bonds",
                &LineStrips2D::update_fields()
                    .with_class_ids(bonded)
                    .with_colors([Rgba32::from_rgb(235, 235, 235)])
                    .with_radii([0.04])
                    .with_draw_order(40.0)
                    .with_show_labels(false),
            )?;
        }
        for (k, s) in scene.species.iter().enumerate() {
            for root in ["plots/drift", "plots/drift_mean"] {
                rec.log_static(
                    Self::species_path(root, &s.name),
                    &SeriesLines::new().with_names([s.name.as_str()]).with_colors([rgba(species_color(k))]),
                )?;
            }
        }
        Ok(())
    }

    /// Hand the buffered frames, drift samples and events to the writer thread (which
    /// blocks this one only when two batches are already waiting).
    fn flush_frames(&mut self) -> std::result::Result<(), String> {
        let b = &self.buf;
        if b.steps.is_empty() && b.drift_steps.is_empty() && b.events.is_empty() {
            return Ok(());
        }
        let fresh = match self.back.as_ref().and_then(|r| r.try_recv().ok()) {
            Some(mut used) => {
                used.clear();
                used
            }
            None => Batch::empty(self.names.len(), b.bonds_per_frame),
        };
        let batch = std::mem::replace(&mut self.buf, fresh);
        let tx = self.tx.as_ref().expect("begin() called");
        if tx.send(batch).is_err() {
            // The writer stopped on an error: report it.
            return Err(self.join_worker().err().unwrap_or_else(|| "the writer thread stopped".into()));
        }
        Ok(())
    }

    /// Close the channel and wait for the writer thread; its first error, if any.
    fn join_worker(&mut self) -> std::result::Result<(), String> {
        self.tx = None;
        self.back = None;
        match self.worker.take() {
            Some(h) => h.join().unwrap_or_else(|_| Err("the writer thread panicked".into())),
            None => Ok(()),
        }
    }

    /// Log one batch as columnar chunks (on the writer thread).
    fn send_batch(rec: &RecordingStream, names: &[String], b: &mut Batch) -> rerun::RecordingStreamResult<()> {
        if !b.steps.is_empty() {
            let n = b.steps.len();
            let subs = b.positions.len() / n;
            let times = Self::time_columns(&b.steps, &b.secs);
            rec.send_columns(
                "world/subgrains",
                times.clone(),
                Points2D::update_fields().with_positions(b.positions.iter().copied()).columns(std::iter::repeat_n(subs, n))?,
            )?;
            if b.bonds_per_frame > 0 {
                rec.send_columns(
                    "world/bonds",
                    times.clone(),
                    LineStrips2D::update_fields()
                        .with_strips(std::mem::take(&mut b.bonds))
                        .columns(std::iter::repeat_n(b.bonds_per_frame, n))?,
                )?;
            }
            rec.send_columns(
                "world/base",
                times,
                Transform3D::update_fields().with_many_translation(b.base.iter().copied()).columns_of_unit_batches()?,
            )?;
        }
        if !b.drift_steps.is_empty() {
            let times = Self::time_columns(&b.drift_steps, &b.drift_secs);
            for (k, name) in names.iter().enumerate() {
                for (root, v) in [("plots/drift", &b.drift[k]), ("plots/drift_mean", &b.drift_mean[k])] {
                    rec.send_columns(
                        Self::species_path(root, name),
                        times.clone(),
                        Scalars::new(v.iter().copied()).columns_of_unit_batches()?,
                    )?;
                }
            }
        }
        if !b.events.is_empty() {
            // In time order (stable: same-step events keep detection order), which is how
            // rerun stores the chunk's rows anyway; sorted here, rerun has nothing to shuffle.
            b.events.sort_by_key(|e| e.step);
            let steps: Vec<i64> = b.events.iter().map(|e| e.step as i64).collect();
            let secs: Vec<f64> = b.events.iter().map(|e| units::to_seconds(e.time)).collect();
            let text: Vec<String> = b.events.iter().map(|e| e.describe(names)).collect();
            let level = b.events.iter().map(|e| match e.kind {
                EventKind::Launch { .. } => "INFO",
                EventKind::TipStrike { .. } => "WARN",
                EventKind::Crossing { .. } => "DEBUG",
            });
            rec.send_columns(
                "events",
                Self::time_columns(&steps, &secs),
                TextLog::update_fields().with_many_text(text).with_many_level(level).columns_of_unit_batches()?,
            )?;
        }
        Ok(())
    }
}

impl Sink for RerunSink {
    fn begin(&mut self, scene: &StaticScene) -> Result<()> {
        let path = self.path.clone();
        let rec = RecordingStreamBuilder::new(APP_ID)
            .recording_id(format!("{}-seed-{}", scene.name, scene.seed))
            .send_properties(false)
            // One chunk per logged row: the few row-logged entities (statics) then always
            // come out the same, and the bulk goes through send_columns anyway.
            .batcher_config(ChunkBatcherConfig { flush_num_rows: 1, ..ChunkBatcherConfig::DEFAULT })
            .save(self.tmp_path())
            .map_err(|e| err(&path, e))?;
        rec.set_log_time_enabled(false);
        rec.set_log_tick_enabled(false);
        Self::blueprint(scene)
            .send(&rec, BlueprintActivation { make_active: true, make_default: true })
            .map_err(|e| err(&path, e))?;
        self.rec = Some(rec);
        self.names = scene.species_names();
        self.buf = Batch::empty(self.names.len(), scene.grain_n.iter().filter(|&&n| n > 1).count());
        if self.batch == 0 {
            self.batch = batch_for(scene.sub_species.len());
        }
        self.send_statics(scene).map_err(|e| err(&path, e))?;
        if !self.notes.is_empty() {
            let steps: Vec<i64> = self.notes.iter().map(|n| (n.0 / scene.dt).round() as i64).collect();
            let secs: Vec<f64> = self.notes.iter().map(|n| units::to_seconds(n.0)).collect();
            let texts: Vec<String> = self.notes.iter().map(|n| n.1.clone()).collect();
            self.rec()
                .send_columns(
                    "events/notes",
                    Self::time_columns(&steps, &secs),
                    TextLog::update_fields()
                        .with_many_text(texts)
                        .with_many_level(std::iter::repeat_n("NOTE", steps.len()))
                        .columns_of_unit_batches()
                        .map_err(|e| err(&path, e))?,
                )
                .map_err(|e| err(&path, e))?;
        }
        self.scene = Some(scene.clone());
        self.bonded = (0..scene.grain_n.len())
            .filter(|&g| scene.grain_n[g] > 1)
            .map(|g| (scene.grain_first[g] as usize, scene.grain_n[g] as usize))
            .collect();
        let (tx, rx) = std::sync::mpsc::sync_channel::<Batch>(2);
        let (back_tx, back_rx) = std::sync::mpsc::sync_channel::<Batch>(2);
        let (rec, names) = (self.rec().clone(), self.names.clone());
        let worker = std::thread::Builder::new()
            .name("rrd-writer".into())
            .spawn(move || {
                for mut b in rx {
                    Self::send_batch(&rec, &names, &mut b).map_err(|e| e.to_string())?;
                    // Back for reuse; dropped if the simulation has not taken the last one.
                    let _ = back_tx.try_send(b);
                }
                Ok(())
            })
            .map_err(|e| err(&path, e))?;
        self.tx = Some(tx);
        self.back = Some(back_rx);
        self.worker = Some(worker);
        Ok(())
    }

    fn frame(&mut self, f: &FrameView) -> Result<()> {
        debug_assert!(self.scene.is_some(), "begin() called first");
        self.buf.steps.push(f.step as i64);
        let secs = units::to_seconds(f.time);
        self.buf.secs.push(secs);
        let flat = |(&x, &y): (&f64, &f64)| [x as f32, -y as f32];
        self.buf.positions.extend(f.sub_x.iter().zip(f.sub_y).map(flat));
        for &(a, n) in &self.bonded {
            self.buf.bonds.push(f.sub_x[a..a + n].iter().zip(&f.sub_y[a..a + n]).map(flat).collect());
        }
        self.buf.base.push([0.0, -f.base_y as f32, 0.0]);
        if !f.drift.is_empty() {
            self.buf.drift_steps.push(f.step as i64);
            self.buf.drift_secs.push(secs);
            for k in 0..self.names.len() {
                self.buf.drift[k].push(f.drift[k]);
                self.buf.drift_mean[k].push(f.drift_mean[k]);
            }
        }
        if self.buf.steps.len() >= self.batch {
            let path = self.path.clone();
            self.flush_frames().map_err(|e| err(&path, e))?;
        }
        Ok(())
    }

    fn events(&mut self, events: &[Event]) -> Result<()> {
        self.buf.events.extend_from_slice(events);
        Ok(())
    }

    fn layers(&mut self, step: u64, time: f64, layers: &LayerBlock) -> Result<()> {
        let path = self.path.clone();
        let times = Self::time_columns(&[step as i64], &[units::to_seconds(time)]);
        let send = || -> rerun::RecordingStreamResult<()> {
            for (k, name) in self.names.iter().enumerate() {
                let v: Vec<f64> = layers.v[k].iter().map(|&x| if x.is_finite() { x } else { 0.0 }).collect();
                let m = layers.m[k].clone();
                for (root, vals) in [("plots/layers/v", v), ("plots/layers/m", m)] {
                    let n = vals.len() as u64;
                    let chart = BarChart::new(TensorData::new(vec![n], TensorBuffer::F64(vals.into())))
                        .with_color(rgba(species_color(k)));
                    self.rec().send_columns(Self::species_path(root, name), times.clone(), chart.columns([1])?)?;
                }
            }
            Ok(())
        };
        send().map_err(|e| err(&path, e))
    }

    fn finish(&mut self) -> Result<()> {
        let path = self.path.clone();
        if self.rec.is_some() {
            self.flush_frames().map_err(|e| err(&path, e))?;
            self.join_worker().map_err(|e| err(&path, e))?;
            let rec = self.rec.take().unwrap();
            rec.flush_blocking().map_err(|e| err(&path, e))?;
            // Dropping the last handle joins rerun's file writer: the file is complete.
            drop(rec);
            std::fs::rename(self.tmp_path(), &path).map_err(|e| Error::io(&path, e))?;
        }
        Ok(())
    }
}
