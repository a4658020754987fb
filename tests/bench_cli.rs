//! `ratchet bench`: the interleaved samples (`--interleave`) give the table and CSV the plain
//! order gives, one row per scene with every sample counted.

mod common;

use common::Scratch;
use std::process::Command;

fn bench(dir: &Scratch, tag: &str, extra: &[&str]) -> Vec<Vec<String>> {
    let csv = dir.join(format!("{tag}.csv"));
    let mut args = vec!["bench", "--scenes", "table1-1-monomers,wide-600", "--wide", "", "--steps", "30", "--settle", "1", "--repeats", "2"];
    args.extend_from_slice(extra);
    let csv_s = csv.to_str().unwrap().to_string();
    args.extend_from_slice(&["--csv", &csv_s]);
    let out = Command::new(env!("CARGO_BIN_EXE_ratchet")).args(&args).output().expect("binary runs");
    assert!(out.status.success(), "bench failed: {}", String::from_utf8_lossy(&out.stderr));
    let text = std::fs::read_to_string(&csv).unwrap();
    text.lines().map(|l| l.split(',').map(str::to_string).collect()).collect()
}

#[test]
fn interleaved_samples_give_one_row_per_scene_with_every_sample() {
    let dir = Scratch::new("bench-interleave");
    let plain = bench(&dir, "plain", &[]);
    let inter = bench(&dir, "inter", &["--interleave"]);
    assert_eq!(plain[0], inter[0], "same header");
    assert_eq!(inter.len(), 3, "header and two scenes");
    let col = |name: &str| plain[0].iter().position(|h| h == name).unwrap();
    for (p, q) in plain[1..].iter().zip(&inter[1..]) {
        // Scene, sizes, steps and repeats alike; the same settled state, so the same pairs.
        for name in ["scene", "grains", "sub_grains", "steps", "repeats", "pairs", "near_base", "rotating"] {
            assert_eq!(p[col(name)], q[col(name)], "{name}");
        }
        assert_eq!(q[col("repeats")], "2");
        let rate: f64 = q[col("steps_per_s")].parse().unwrap();
        assert!(rate.is_finite() && rate > 0.0, "steps per second {rate}");
    }
}
