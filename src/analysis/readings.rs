//! Named readings of the paper's open points (docs/REPRODUCTION.md): each a list of scene
//! assignments applied on top of a preset.

use super::sweep::{SetValue, set_value};
use crate::error::{Error, Result};
use crate::scene::Scene;

/// (name, what it reads differently, assignments).
pub const READINGS: &[(&str, &str, &[(&str, &str)])] = &[
    ("default", "the presets: virtual grain at the closest point of each face within r_g, shear at the sub-grain centres, tip grains, point-mass inertia, drag on rotation, lab-frame drag", &[]),
    ("mirror", "mirror-image wall: the image at 2s with the reflected velocity, pair law (range r_g/2 in s, doubled normal damping, no shear)", &[("model.wall_model", "\"mirror\"")]),
    ("no-wall-shear", "the wall gives a normal force only (no tangential damping)", &[("model.wall_shear", "false")]),
    ("half-range", "the wall acts within r_g/2 = r_eff of the surface", &[("model.wall_range", "0.2")]),
    ("no-tips", "no fixed grain at the tooth tips", &[("base.tip_grains", "false")]),
    ("disks", "sub-grains with their own disk inertia m r_eff²/2", &[("model.inertia", "\"disks\"")]),
    ("contact-shear", "shear at the contact point, with disk inertia (so that monomers spin too)", &[("model.shear_at", "\"contact\""), ("model.inertia", "\"disks\"")]),
    ("no-rotation-drag", "the wall drag acts on the centre of mass only", &[("model.rotation_drag", "false")]),
    ("base-drag", "the drag acts on the velocity relative to the shaken cell", &[("model.drag_frame", "\"base\"")]),
    ("mirror-no-tips", "mirror-image wall and no tip grains", &[("model.wall_model", "\"mirror\""), ("base.tip_grains", "false")]),
];

pub fn names() -> Vec<&'static str> {
    READINGS.iter().map(|r| r.0).collect()
}

/// Apply a reading (by name) to a scene.
pub fn apply(scene: &Scene, name: &str) -> Result<Scene> {
    let r = READINGS
        .iter()
        .find(|r| r.0 == name)
        .ok_or_else(|| Error::input("--reading", name, format!("one of {}", names().join(", "))))?;
    let mut s = scene.clone();
    for &(path, value) in r.2 {
        let v: toml::Value = toml::from_str::<toml::Table>(&format!("v = {value}")).expect("reading values are TOML")["v"].clone();
        let v = match v {
            toml::Value::Integer(i) => SetValue::Number(i as f64),
            toml::Value::Float(f) => SetValue::Number(f),
            other => SetValue::Toml(other),
        };
        s = set_value(&s, path, v, "--reading")?;
    }
    Ok(s)
}

/// A scene under a reading, then the command line's `--set PATH=VALUE` assignments in order
/// (what every analysis command with `--reading` and `--set` does first).
pub fn prepare(scene: &Scene, name: &str, sets: &[(String, SetValue)]) -> Result<Scene> {
    let mut s = apply(scene, name)?;
    for (p, v) in sets {
        s = set_value(&s, p, v.clone(), "--set")?;
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_reading_applies_and_changes_something() {
        let base = crate::scene::preset("table1-2-dimers").unwrap();
        for name in names() {
            let s = apply(&base, name).unwrap_or_else(|e| panic!("{name}: {e}"));
            s.validate().unwrap();
            assert_eq!(name == "default", s == base, "{name}");
        }
        assert!(apply(&base, "nonsense").is_err());
    }
}
