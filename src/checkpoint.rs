//! Checkpoint files: everything a run needs to go on bit for bit from a step, in one
//! versioned, checksummed binary file (`ratchet run --checkpoint-every N`, `--resume FILE`).
//!
//! Layout (little-endian):
//!
//! ```text
//! magic     8 bytes  "GRCKPT\r\n"
//! format    u32      FORMAT_VERSION
//! version   string   the crate version that wrote it (u64 length + UTF-8)
//! scene     u64      FNV-1a of the scene TOML in the payload
//! length    u64      payload bytes
//! checksum  u64      FNV-1a of the payload
//! payload:  the scene as TOML, the run's options (events, recording, stride, window,
//!           checkpoint interval), the step, the wall time so far, the world
//!           (`World::save_state`), the drift observer, and each extra observer in order
//! ```
//!
//! A file of another format or crate version, or whose length, checksum or scene hash does
//! not match, is refused with one error line naming `--resume` (exit code 2). Files are
//! written through a temporary name, flushed to disk and renamed, so `checkpoint` is always a
//! complete checkpoint, also after a crash while writing.

use crate::error::{Error, Result};
use crate::observe::Observer;
use crate::observe::drift::Drift;
use crate::persist::{Dec, DecResult, Enc, fnv1a};
use crate::scene::Scene;
use crate::sim::World;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// 3 since d729cca: a small mixture's grains are numbered by species after the drop, and the
/// world of a checkpoint is rebuilt from its scene in that numbering (`World::load_state`), so
/// the grain arrays of a format-2 file (numbered in drop order) would land on other grains.
pub const FORMAT_VERSION: u32 = 3;
const MAGIC: &[u8; 8] = b"GRCKPT\r\n";
/// The file name inside the output directory.
pub const FILE_NAME: &str = "checkpoint";

/// The options of a run that its observers and outputs depend on.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RunOptions {
    /// Events detected (`--events`, or `ratchet events`).
    pub events: bool,
    /// The recording's file (`--rrd`).
    pub rrd: Option<String>,
    pub every: Option<u64>,
    pub window: Option<(f64, f64)>,
    pub checkpoint_every: Option<u64>,
}

crate::persist_fields!(RunOptions { events, rrd, every, window, checkpoint_every });

/// A checkpoint read back and checked: the scene, the options, and the state to restore.
pub struct Checkpoint {
    pub path: PathBuf,
    pub scene: Scene,
    pub options: RunOptions,
    pub step: u64,
    /// Wall time of the run up to the checkpoint.
    pub wall_seconds: f64,
    /// Everything after the header fields above (world, drift, observers).
    state: Vec<u8>,
}

/// The bytes of a checkpoint of this run at the world's current step.
pub fn encode(
    scene: &Scene,
    options: &RunOptions,
    wall_seconds: f64,
    world: &World,
    drift: &Drift,
    extra: &[&mut dyn Observer],
) -> Vec<u8> {
    let toml = scene.to_toml();
    let mut p = Enc::new();
    p.put(&toml);
    p.put(options);
    p.put(&world.step);
    p.put(&wall_seconds);
    world.save_state(&mut p);
    drift.save_state(&mut p);
    p.put(&(extra.len() as u32));
    for o in extra {
        o.save_state(&mut p);
    }
    let mut h = Enc::new();
    h.buf.extend_from_slice(MAGIC);
    h.put(&FORMAT_VERSION);
    h.put(&env!("CARGO_PKG_VERSION").to_string());
    h.put(&fnv1a(toml.as_bytes()));
    h.put(&(p.buf.len() as u64));
    h.put(&fnv1a(&p.buf));
    h.buf.extend_from_slice(&p.buf);
    h.buf
}

/// `path` + ".tmp": where a file is written before it is renamed to `path`.
pub fn tmp_path(path: &Path) -> PathBuf {
    let mut name = path.file_name().map(|n| n.to_os_string()).unwrap_or_default();
    name.push(".tmp");
    path.with_file_name(name)
}

/// Write `bytes` to `path` through a temporary name: written, flushed to disk, renamed.
pub fn write(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = tmp_path(path);
    let mut f = std::fs::File::create(&tmp).map_err(|e| Error::io(&tmp, e))?;
    f.write_all(bytes).and_then(|_| f.sync_all()).map_err(|e| Error::io(&tmp, e))?;
    drop(f);
    std::fs::rename(&tmp, path).map_err(|e| Error::io(path, e))
}

fn refuse(path: &Path, allowed: impl Into<String>) -> Error {
    Error::input("--resume", path.display(), allowed)
}

/// Read and check a checkpoint file (header, versions, checksum, scene).
pub fn read(path: &Path) -> Result<Checkpoint> {
    let bytes = std::fs::read(path).map_err(|e| refuse(path, format!("a checkpoint file ({e})")))?;
    decode(path, &bytes)
}

/// [`read`] on bytes already in memory.
pub fn decode(path: &Path, bytes: &[u8]) -> Result<Checkpoint> {
    let corrupt = |why: &str| refuse(path, format!("an intact checkpoint ({why}: the file is corrupted or truncated)"));
    if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
        return Err(refuse(path, "a grain-ratchet checkpoint file (this file is not one)"));
    }
    let mut d = Dec::new(&bytes[MAGIC.len()..]);
    let format: u32 = d.get().map_err(|_| corrupt("header"))?;
    if format != FORMAT_VERSION {
        return Err(refuse(path, format!("a checkpoint of format {FORMAT_VERSION} (this one is format {format})")));
    }
    let version: String = d.get().map_err(|_| corrupt("header"))?;
    let ours = env!("CARGO_PKG_VERSION");
    if version != ours {
        return Err(refuse(
            path,
            format!("a checkpoint written by grain-ratchet {ours} (this one was written by {version})"),
        ));
    }
    let (scene_hash, len, sum): (u64, u64, u64) = d.get().map_err(|_| corrupt("header"))?;
    let head = bytes.len() - d.remaining();
    let payload = &bytes[head..];
    if payload.len() as u64 != len {
        return Err(corrupt(&format!("{} payload bytes where the header says {len}", payload.len())));
    }
    if fnv1a(payload) != sum {
        return Err(corrupt("checksum mismatch"));
    }
    let mut d = Dec::new(payload);
    let toml: String = d.get().map_err(|e| corrupt(&e))?;
    if fnv1a(toml.as_bytes()) != scene_hash {
        return Err(corrupt("scene hash mismatch"));
    }
    let scene = Scene::from_toml(&toml, &path.display().to_string())
        .and_then(|s| s.validate().map(|_| s))
        .map_err(|e| refuse(path, format!("a checkpoint of a valid scene ({e})")))?;
    if scene.to_toml() != toml {
        return Err(refuse(path, "a checkpoint whose scene reads back exactly (it does not)"));
    }
    let options: RunOptions = d.get().map_err(|e| corrupt(&e))?;
    let (step, wall_seconds): (u64, f64) = d.get().map_err(|e| corrupt(&e))?;
    if step > scene.steps() {
        return Err(corrupt(&format!("step {step} beyond the run's {}", scene.steps())));
    }
    let state = payload[payload.len() - d.remaining()..].to_vec();
    Ok(Checkpoint { path: path.to_path_buf(), scene, options, step, wall_seconds, state })
}

impl Checkpoint {
    /// The world and the drift observer at the checkpoint's step, and the extra observers'
    /// state (`extra` must be the observers the checkpointed run had, in the same order).
    pub fn restore(&self, extra: &mut [&mut dyn Observer]) -> Result<(World, Drift)> {
        self.restore_inner(extra).map_err(|e| {
            refuse(&self.path, format!("an intact checkpoint (state: {e}: the file is corrupted or truncated)"))
        })
    }

    fn restore_inner(&self, extra: &mut [&mut dyn Observer]) -> DecResult<(World, Drift)> {
        let mut d = Dec::new(&self.state);
        let world = World::load_state(&self.scene, &mut d)?;
        if world.step != self.step {
            return Err(format!("world at step {} in a checkpoint of step {}", world.step, self.step));
        }
        let mut drift = Drift::new(&world);
        drift.load_state(&world, &mut d)?;
        let n: u32 = d.get()?;
        if n as usize != extra.len() {
            return Err(format!("{n} observers saved, {} expected", extra.len()));
        }
        for o in extra.iter_mut() {
            o.load_state(&world, &mut d)?;
        }
        d.finish()?;
        Ok((world, drift))
    }
}
