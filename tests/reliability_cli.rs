//! Reliability through the binary (docs/RELIABILITY.md): checkpoint and resume in a new
//! process, bit-identical to a run never interrupted; SIGINT and SIGTERM stop a run at a
//! step boundary with its recording finished and a summary marked interrupted (exit 130);
//! stale outputs removed, no partial file under a final name; bad checkpoints and fuzzed
//! command-line values refused with one clear line (exit 2).

mod common;

use common::Scratch;
use proptest::prelude::*;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_ratchet"))
}

fn ratchet(args: &[&str]) -> Output {
    bin().args(args).output().expect("binary runs")
}

fn tmp(tag: &str) -> Scratch {
    Scratch::new(&format!("rel-{tag}"))
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn ok(o: &Output) {
    assert!(o.status.success(), "exit {:?}: {}", o.status.code(), String::from_utf8_lossy(&o.stderr));
}

fn summary(dir: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

/// The summary without what a resumed run may differ in (its wall time).
fn results(dir: &Path) -> Value {
    let mut v = summary(dir);
    for k in ["wall_seconds", "steps_per_second"] {
        v.as_object_mut().unwrap().remove(k);
    }
    v
}

fn no_tmp_files(dir: &Path) {
    for e in std::fs::read_dir(dir).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.ends_with(".tmp"), "{name} left in {}", dir.display());
    }
}

/// A mixture of 30 + 15 + 10 grains; `extra` is appended to the [run] table.
fn scene_file(dir: &Path, extra: &str) -> String {
    let p = dir.join("scene.toml");
    std::fs::write(
        &p,
        format!(
            "name = \"rel\"\nspecies = [{{ n = 1, count = 30 }}, {{ n = 2, count = 15 }}, {{ n = 3, count = 10 }}]\n\
             [drive]\namplitude = 1.5\n[run]\nseed = 4\n{extra}"
        ),
    )
    .unwrap();
    p.display().to_string()
}

#[test]
fn resume_in_a_new_process_is_bit_identical() {
    let root = tmp("resume");
    for (tag, extra, steps, every) in [
        ("ec", "", "8000", "4000"),
        ("gear", "integrator = \"gear5\"\ndt = 0.002\n", "9000", "4501"),
        ("verlet", "integrator = \"verlet\"\ndt = 0.002\n", "6000", "3100"),
    ] {
        let dir = root.join(tag);
        std::fs::create_dir_all(&dir).unwrap();
        let scene = scene_file(&dir, extra);
        let (a, b, c) = (dir.join("straight"), dir.join("checkpointed"), dir.join("resumed"));
        let common = ["run", "--scene", &scene, "--steps", steps, "--quiet", "--events", "--every", "50"];
        let rrd = |d: &Path| d.join("rec.rrd").display().to_string();
        let mut args: Vec<String> = common.iter().map(|x| x.to_string()).collect();
        args.extend(["--out".into(), s(&a).into(), "--rrd".into(), rrd(&a)]);
        ok(&bin().args(&args).output().unwrap());
        let mut args: Vec<String> = common.iter().map(|x| x.to_string()).collect();
        args.extend(["--out".into(), s(&b).into(), "--rrd".into(), rrd(&b), "--checkpoint-every".into(), every.into()]);
        ok(&bin().args(&args).output().unwrap());
        // Checkpointing does not perturb the run.
        assert_eq!(results(&a), results(&b), "{tag}: checkpointing changed the run");
        // The checkpoint holds the last multiple of N before the end; resume it elsewhere.
        ok(&ratchet(&["run", "--resume", s(&b.join("checkpoint")), "--out", s(&c), "--quiet"]));
        let (ra, rc) = (results(&a), results(&c));
        if ra != rc {
            panic!(
                "{tag}: resumed run differs: state hashes {} vs {}",
                ra["state_hashes"], rc["state_hashes"]
            );
        }
        assert_eq!(rc["status"], "complete");
        for f in ["events.csv", "blocks.csv"] {
            assert_eq!(std::fs::read(a.join(f)).unwrap(), std::fs::read(c.join(f)).unwrap(), "{tag}: {f}");
        }
        #[cfg(feature = "rerun")]
        {
            use grain_ratchet::record::rrd;
            let cut: i64 = every.parse().unwrap();
            let seg = b.join(format!("rec.from-{cut}.rrd"));
            let straight = rrd::read(Path::new(&rrd(&a))).unwrap().times("/world/subgrains", "step");
            let resumed = rrd::read(&seg).unwrap().times("/world/subgrains", "step");
            let after: Vec<i64> = straight.into_iter().filter(|&k| k > cut).collect();
            assert_eq!(resumed, after, "{tag}: the resumed recording holds the frames after the cut");
        }
        no_tmp_files(&b);
    }
}

/// Start a run, wait for it to begin recording, send `signal`, wait for the exit.
fn interrupted_run(dir: &Path, scene: &str, signal: &str) -> (Output, PathBuf) {
    let rrd = dir.join("rec.rrd");
    let child = bin()
        .args(["run", "--scene", scene, "--steps", "1000000", "--quiet", "--every", "100"])
        .args(["--out", s(dir), "--rrd", s(&rrd), "--checkpoint-every", "10000000"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let tmp = dir.join("rec.rrd.tmp");
    let t = Instant::now();
    while !tmp.exists() && t.elapsed() < Duration::from_secs(20) {
        std::thread::sleep(Duration::from_millis(5));
    }
    std::thread::sleep(Duration::from_millis(200));
    let k = Command::new("kill").args([signal, &child.id().to_string()]).status().unwrap();
    assert!(k.success());
    (child.wait_with_output().unwrap(), rrd)
}

#[test]
fn sigint_stops_the_run_finishes_the_recording_and_the_run_resumes() {
    let dir = tmp("sigint");
    let scene = scene_file(&dir, "");
    let (o, rrd) = interrupted_run(&dir, &scene, "-INT");
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(err.trim_end().ends_with(&format!("error: interrupted at step {}", summary(&dir)["steps_done"])), "{err}");
    assert!(err.contains("--resume"), "{err}");
    let v = summary(&dir);
    assert_eq!(v["status"], "interrupted");
    let done = v["steps_done"].as_u64().unwrap();
    assert!(done > 0 && done < 1_000_000, "{v}");
    assert_eq!(v["species"].as_array().unwrap().len(), 0, "an interrupted summary holds no results");
    assert!(!dir.join("blocks.csv").exists() && !dir.join("events.csv").exists(), "nothing partial passes for finished");
    no_tmp_files(&dir);
    // The recording was finished: it decodes, up to the last frame before the interruption.
    #[cfg(feature = "rerun")]
    {
        let frames = grain_ratchet::record::rrd::read(&rrd).unwrap().times("/world/subgrains", "step");
        assert_eq!(*frames.last().unwrap() as u64, done - done % 100, "{frames:?}");
        assert_eq!(frames.len() as u64, done / 100 + 1);
    }
    let _ = rrd;
    // The checkpoint of the step reached: resumed to the end, the run is the one a run
    // never interrupted makes (10⁶ steps of 55 grains: a few seconds each).
    let ck = dir.join("checkpoint");
    let resumed = dir.join("resumed");
    ok(&ratchet(&["run", "--resume", s(&ck), "--out", s(&resumed), "--quiet"]));
    let straight = dir.join("straight");
    ok(&ratchet(&[
        "run", "--scene", &scene, "--steps", "1000000", "--quiet", "--every", "100", "--out", s(&straight), "--rrd",
        s(&straight.join("rec.rrd")),
    ]));
    assert_eq!(results(&straight), results(&resumed));
    assert!(dir.join(format!("rec.from-{done}.rrd")).exists());
}

#[test]
fn sigterm_stops_the_run_too() {
    let dir = tmp("sigterm");
    let scene = scene_file(&dir, "");
    let (o, _) = interrupted_run(&dir, &scene, "-TERM");
    assert_eq!(o.status.code(), Some(130), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(summary(&dir)["status"], "interrupted");
    no_tmp_files(&dir);
}

#[test]
fn stale_outputs_are_removed_before_a_run() {
    let dir = tmp("stale");
    for f in ["summary.json", "blocks.csv", "events.csv", "checkpoint", "rec.rrd", "summary.json.tmp", "rec.rrd.tmp"] {
        std::fs::write(dir.join(f), "{\"status\": \"complete\"} stale").unwrap();
    }
    // A run that blows up (the soft wall alone, its backstop at the leak depth, A_d = 3).
    let scene = dir.join("blow.toml");
    std::fs::write(
        &scene,
        "name = \"b\"\nspecies = [{ n = 1, count = 200 }]\n[drive]\namplitude = 3.0\n[model]\nwall_backstop = 0.4\n",
    )
    .unwrap();
    let o = ratchet(&["run", "--scene", s(&scene), "--steps", "50000", "--quiet", "--out", s(&dir), "--rrd", s(&dir.join("rec.rrd"))]);
    assert_eq!(o.status.code(), Some(1), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(summary(&dir)["status"], "failed");
    for f in ["blocks.csv", "events.csv", "checkpoint"] {
        assert!(!dir.join(f).exists(), "stale {f} left");
    }
    no_tmp_files(&dir);
    // The recording is this run's, up to the blow-up.
    #[cfg(feature = "rerun")]
    assert!(!grain_ratchet::record::rrd::read(&dir.join("rec.rrd")).unwrap().times("/world/subgrains", "step").is_empty());
}

/// Exit code 2 and one stderr line containing every needle.
fn bad_input(o: &Output, needles: &[&str]) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "one line expected: {err}");
    for n in needles {
        assert!(err.contains(n), "`{n}` missing from: {err}");
    }
}

#[test]
fn bad_checkpoints_and_resume_options_are_refused() {
    let dir = tmp("badck");
    let f = dir.join("checkpoint");
    std::fs::write(&f, "not a checkpoint").unwrap();
    bad_input(&ratchet(&["run", "--resume", s(&f)]), &["--resume", "allowed", "not one"]);
    bad_input(&ratchet(&["run", "--resume", s(&dir.join("none"))]), &["--resume", "allowed a checkpoint file"]);
    let scene = scene_file(&dir, "");
    ok(&ratchet(&["run", "--scene", &scene, "--steps", "3000", "--quiet", "--out", s(&dir), "--checkpoint-every", "1000"]));
    let mut bytes = std::fs::read(&f).unwrap();
    bad_input(&ratchet(&["run", "--resume", s(&f), "--seed", "3"]), &["--seed", "only without --resume"]);
    bad_input(&ratchet(&["run", "--resume", s(&f), "--rrd", "x.rrd"]), &["--rrd", "a run that recorded"]);
    let n = bytes.len();
    bytes[n - 9] ^= 1;
    let broken = dir.join("broken");
    std::fs::write(&broken, &bytes).unwrap();
    bad_input(&ratchet(&["run", "--resume", s(&broken)]), &["--resume", "corrupted or truncated"]);
    std::fs::write(&broken, &bytes[..n / 3]).unwrap();
    bad_input(&ratchet(&["run", "--resume", s(&broken)]), &["--resume", "corrupted or truncated"]);
}

// ---- Fuzzed command-line values ----

fn cases(default: u32) -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(default);
    ProptestConfig { cases, failure_persistence: None, ..ProptestConfig::default() }
}

fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::sample::select(vec![
            "", " ", "-", "--", "nan", "NaN", "inf", "-inf", "1e400", "-1e400", "1e-400", "0", "-0", "-1", "1", "2",
            "0.5", "1e6", "18446744073709551615", "18446744073709551616", "-9223372036854775808", "0x10", "1_000",
            "1..2", "5..1", "0..1e9", "..", "a..b", "-1..2", "1\n2", "1\r", "é", "1,5", "0.004",
        ])
        .prop_map(String::from),
        (-1e4f64..1e4).prop_map(|v| v.to_string()),
        (0u64..30000).prop_map(|v| v.to_string()),
        "\\PC{0,12}",
    ]
}

const OPTIONS: [&str; 12] = [
    "--steps", "--seed", "--amplitude", "--frequency-hz", "--omega", "--dt", "--transient", "--every", "--window",
    "--checkpoint-every", "--resume", "--scene",
];

proptest! {
    #![proptest_config(cases(60))]

    #[test]
    fn fuzzed_cli_values_never_panic_and_refusals_are_one_clear_line(
        opt in prop::sample::select(OPTIONS.to_vec()),
        v in value(),
        rrd in any::<bool>(),
    ) {
        let dir = Scratch::new("rel-fuzz");
        let mut args: Vec<String> = vec!["run".into(), "--quiet".into(), "--out".into(), dir.display().to_string()];
        if opt != "--scene" && opt != "--resume" {
            args.extend(["--scene".into(), "single-monomer".into()]);
        }
        if opt != "--steps" && opt != "--resume" {
            args.extend(["--steps".into(), "3000".into()]);
        }
        if rrd {
            args.extend(["--rrd".into(), dir.join("f.rrd").display().to_string()]);
        }
        args.extend([opt.to_string(), v.clone()]);
        let o = bin().args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        let code = o.status.code();
        prop_assert!(matches!(code, Some(0) | Some(1) | Some(2)), "{opt} {v:?}: exit {code:?}: {err}");
        prop_assert!(!err.contains("blew up"), "{opt} {v:?}: accepted, then blew up: {err}");
        if code == Some(2) {
            let lines: Vec<&str> = err.trim_end().lines().collect();
            prop_assert_eq!(lines.len(), 1, "{} {:?}: {}", opt, v, err);
            prop_assert!(lines[0].starts_with("error: "), "{opt} {v:?}: {err}");
            prop_assert!(lines[0].contains("allowed") || lines[0].contains("possible values"), "{opt} {v:?}: {err}");
            prop_assert!(lines[0].contains("--") || lines[0].contains('.'), "{opt} {v:?}: names no option or field: {err}");
        }
    }
}
