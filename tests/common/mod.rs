//! Helpers shared by the integration tests.
#![allow(dead_code)]

use grain_ratchet::Scene;
use grain_ratchet::sim::init::Placed;
use std::path::PathBuf;

/// `rel` inside the checkout cargo runs the test from (CARGO_MANIFEST_DIR at run time), not
/// the one the test was compiled in: a target directory shared between checkouts can hold a
/// test binary built in another one.
pub fn repo_path(rel: &str) -> PathBuf {
    std::env::var_os("CARGO_MANIFEST_DIR").map_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")), PathBuf::from).join(rel)
}

/// A scene of the given species in mid-air far above a still, flat base: gravity, drag and
/// the base are out of the picture unless a test puts them back.
pub fn free_space(species: &[(usize, usize)]) -> Scene {
    let mut s = Scene::load("single-monomer").unwrap();
    s.name = "free-space".into();
    s.species = species.iter().map(|&(n, count)| grain_ratchet::scene::Species { n, count }).collect();
    s.base.tooth_height = 0.0;
    s.drive.amplitude = 0.0;
    s.model.gravity = 0.0;
    s.model.drag = 0.0;
    s
}

pub fn placed(species: usize, n: usize, x: f64, y: f64, theta: f64) -> Placed {
    Placed { species, n, x, y, theta }
}

/// A scratch directory under the system's temp dir, named by `tag` and the test process:
/// removed when the test that made it ends, kept (and named on stderr) when it fails, for a
/// look at what the run left. (Each test run used to leave about thirty behind.)
pub struct Scratch(PathBuf);

impl Scratch {
    pub fn new(tag: &str) -> Self {
        let d = std::env::temp_dir().join(format!("ratchet-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        Scratch(d)
    }
}

impl std::ops::Deref for Scratch {
    type Target = std::path::Path;
    fn deref(&self) -> &std::path::Path {
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        if std::thread::panicking() {
            eprintln!("kept for inspection: {}", self.0.display());
        } else {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}
