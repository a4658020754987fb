//! Bad input through the binary: one error line naming the field and the allowed range,
//! exit code 2. A run that blows up: exit code 1 and no summary that looks finished.

mod common;

use common::Scratch;
use std::process::{Command, Output};

fn ratchet(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ratchet")).args(args).output().expect("binary runs")
}

fn tmpdir(tag: &str) -> Scratch {
    Scratch::new(&format!("cli-{tag}"))
}

/// The scene file, and its directory (removed when dropped: keep it for the test).
fn scene_file(tag: &str, body: &str) -> (Scratch, String) {
    let d = tmpdir(tag);
    let p = d.join("scene.toml");
    std::fs::write(&p, body).unwrap();
    (d, p.display().to_string())
}

/// Exit code 2, exactly one line on stderr, containing every `needles`.
fn assert_bad_input(out: &Output, needles: &[&str]) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "stderr: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "one line expected, got: {err}");
    for n in needles {
        assert!(err.contains(n), "`{n}` missing from: {err}");
    }
}

const HEAD: &str = "name = \"t\"\n";

#[test]
fn zero_count() {
    let (_dir, f) = scene_file("zero", &format!("{HEAD}species = [{{ n = 1, count = 0 }}]\n"));
    assert_bad_input(&ratchet(&["run", "--scene", &f, "--quiet"]), &["species[0].count", "1..="]);
}

#[test]
fn negative_count() {
    let (_dir, f) = scene_file("neg", &format!("{HEAD}species = [{{ n = 1, count = -3 }}]\n"));
    assert_bad_input(&ratchet(&["run", "--scene", &f, "--quiet"]), &["line 2", "count = -3", "non-negative integer"]);
}

#[test]
fn negative_steps() {
    assert_bad_input(&ratchet(&["run", "--steps", "-5", "--quiet"]), &["--steps"]);
    assert_bad_input(&ratchet(&["run", "--steps", "0", "--quiet"]), &["--steps", "≥ 1"]);
}

#[test]
fn sub_grain_count_out_of_range() {
    let (_dir, f) = scene_file("n9", &format!("{HEAD}species = [{{ n = 9, count = 3 }}]\n"));
    assert_bad_input(&ratchet(&["run", "--scene", &f, "--quiet"]), &["species[0].n", "1..=8"]);
}

#[test]
fn more_grains_than_the_box_holds() {
    let (_dir, f) = scene_file("full", &format!("{HEAD}species = [{{ n = 1, count = 5000 }}]\n"));
    assert_bad_input(&ratchet(&["run", "--scene", &f, "--quiet"]), &["total sub-grains", "at most"]);
}

#[test]
fn dt_beyond_the_stability_limit() {
    assert_bad_input(&ratchet(&["run", "--dt", "0.5", "--quiet"]), &["run.dt", "range (0,", "stability"]);
    assert_bad_input(&ratchet(&["run", "--dt", "-0.001", "--quiet"]), &["run.dt"]);
}

#[test]
fn non_finite_numbers() {
    assert_bad_input(&ratchet(&["run", "--amplitude", "nan", "--quiet"]), &["--amplitude", "finite"]);
    assert_bad_input(&ratchet(&["run", "--dt", "inf", "--quiet"]), &["--dt", "finite"]);
    let (_dir, f) = scene_file("nan", &format!("{HEAD}species = [{{ n = 1, count = 3 }}]\n[drive]\namplitude = nan\n"));
    assert_bad_input(&ratchet(&["run", "--scene", &f, "--quiet"]), &["drive.amplitude", "finite"]);
    let (_dir, f) = scene_file("inf", &format!("{HEAD}species = [{{ n = 1, count = 3 }}]\n[model]\nk = inf\n"));
    assert_bad_input(&ratchet(&["run", "--scene", &f, "--quiet"]), &["model.k", "finite"]);
}

#[test]
fn out_of_range_amplitude() {
    assert_bad_input(&ratchet(&["run", "--amplitude", "-1", "--quiet"]), &["drive.amplitude", "range [0,"]);
}

#[test]
fn unknown_scene() {
    assert_bad_input(&ratchet(&["run", "--scene", "no-such-scene", "--quiet"]), &["no-such-scene", "table1-1-monomers"]);
    assert_bad_input(&ratchet(&["scenes", "--show", "nope"]), &["nope"]);
}

#[test]
fn unknown_key() {
    let (_dir, f) = scene_file("key", &format!("{HEAD}species = [{{ n = 1, count = 3 }}]\n[drive]\namplitud = 0.5\n"));
    assert_bad_input(&ratchet(&["run", "--scene", &f, "--quiet"]), &["amplitud", "line 4", "expected one of"]);
    let (_dir, f) = scene_file("key2", &format!("{HEAD}colour = 3\nspecies = [{{ n = 1, count = 3 }}]\n"));
    assert_bad_input(&ratchet(&["run", "--scene", &f, "--quiet"]), &["colour"]);
}

#[test]
fn blow_up_exits_1_and_leaves_no_finished_summary() {
    // A drive of amplitude 10 at ω = 1000 would move the base by up to 10 per step, jumping
    // past sub-grains: refused (the base may move at most r_g/2 per step).
    let o = ratchet(&["run", "--amplitude", "10", "--omega", "1000", "--steps", "50000", "--quiet"]);
    assert_bad_input(&o, &["run.dt", "r_g/2 per step"]);
    // The paper's soft wall alone, its backstop moved down to the leak depth r_g: at
    // A_d = 3 a centre sinks past r_g into the base (a leak), caught as a blow-up.
    let out = tmpdir("blow");
    let (_dir, f) = scene_file(
        "blow-scene",
        &format!("{HEAD}species = [{{ n = 1, count = 200 }}]\n[drive]\namplitude = 3.0\n[model]\nwall_backstop = 0.4\n"),
    );
    std::fs::write(out.join("summary.json"), "{\"status\": \"complete\"}").unwrap();
    let o = ratchet(&["run", "--scene", &f, "--steps", "50000", "--out", out.to_str().unwrap(), "--quiet"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "stderr: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains("blew up at step") && err.contains("grain ") && err.contains("inside the base"), "{err}");
    let s = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(s.contains("\"status\": \"failed\""), "{s}");
    assert!(!s.contains("v_mean"), "a failed summary holds no results: {s}");
    assert!(!out.join("blocks.csv").exists());
}

#[test]
fn a_good_run_writes_summary_and_blocks() {
    let out = tmpdir("good");
    let o = ratchet(&["run", "--scene", "single-dimer", "--steps", "20000", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(table.contains("dimer") && table.contains("cm/s"), "{table}");
    let s = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(s.contains("\"status\": \"complete\"") && s.contains("v_mean_cm_s"));
    let csv = std::fs::read_to_string(out.join("blocks.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 10, "header + 10 blocks:\n{csv}");
}

#[test]
fn scenes_lists_presets_and_shows_toml() {
    let o = ratchet(&["scenes"]);
    assert!(o.status.success());
    let list = String::from_utf8_lossy(&o.stdout);
    for name in ["table1-1-monomers", "table1-8-di-tri-a1.5", "single-trimer", "flat-mono-di"] {
        assert!(list.contains(name), "{name} missing");
    }
    let o = ratchet(&["scenes", "--show", "table1-6-mono-tri"]);
    let toml = String::from_utf8_lossy(&o.stdout);
    assert!(toml.contains("amplitude = 0.75") && toml.contains("count = 35"), "{toml}");
}
