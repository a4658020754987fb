//! One loop of the recording-overhead measurement, for profilers (perf stat, callgrind): the
//! 200-monomer Table I scene, settled 50 000 steps, then STEPS steps with the drift observer
//! and MODE's extra work: `plain` (nothing), `events` (the event detector), `memory` (the
//! recorder into its in-memory sink), `rerun` (the recorder writing a .rrd file),
//! `rerun-late` (the same, every frame held until the end: the writer idle during the run).
//!
//! cargo run --release --example record_modes -- MODE [STEPS]

#[path = "common/overhead.rs"]
mod common;

use grain_ratchet::observe::Observer;
use grain_ratchet::record::rerun::RerunSink;
use grain_ratchet::record::{MemorySink, RecordOptions, Recorder};

fn main() {
    let mode = std::env::args().nth(1).unwrap_or_else(|| "plain".into());
    let steps: u64 = std::env::args().nth(2).map(|s| s.parse().expect("STEPS")).unwrap_or(300_000);
    let mut w = common::settled(steps);
    let path = std::env::temp_dir().join(format!("record-modes-{}.rrd", std::process::id()));
    let mut events = grain_ratchet::observe::events::Events::new(&w);
    let mut memory = Recorder::new(MemorySink::default(), RecordOptions::default());
    let mut sink = RerunSink::new(&path);
    if mode == "rerun-late" {
        // Every frame held until the end: the writer thread idle while the simulation runs.
        sink.batch = usize::MAX;
    }
    let mut rerun = Recorder::new(sink, RecordOptions::default());
    let extra: Option<&mut dyn Observer> = match mode.as_str() {
        "plain" => None,
        "events" => Some(&mut events),
        "memory" => Some(&mut memory),
        "rerun" | "rerun-late" => Some(&mut rerun),
        m => panic!("mode {m}: allowed plain, events, memory, rerun"),
    };
    let mut extra: Vec<&mut dyn Observer> = extra.into_iter().collect();
    let t = std::time::Instant::now();
    common::step_observed(&mut w, steps, &mut extra);
    drop(extra);
    memory.finish().unwrap();
    rerun.finish().unwrap();
    let elapsed = t.elapsed().as_secs_f64() * 1e3;
    // This thread since its start (Linux): time on a CPU, time runnable but waiting for one,
    // and its voluntary (blocking) and involuntary (preempted) context switches.
    let sched = std::fs::read_to_string("/proc/thread-self/schedstat").unwrap_or_default();
    let f: Vec<f64> = sched.split_whitespace().filter_map(|x| x.parse().ok()).collect();
    let status = std::fs::read_to_string("/proc/thread-self/status").unwrap_or_default();
    let switches = |key: &str| status.lines().find(|l| l.starts_with(key)).and_then(|l| l.split_whitespace().nth(1)).unwrap_or("?").to_string();
    println!(
        "{mode}: {steps} steps in {elapsed:.1} ms; this thread since its start: on a CPU {:.1} ms, waiting for one {:.1} ms, {} blocking and {} preempted context switches",
        f.first().copied().unwrap_or(f64::NAN) * 1e-6,
        f.get(1).copied().unwrap_or(f64::NAN) * 1e-6,
        switches("voluntary_ctxt_switches"),
        switches("nonvoluntary_ctxt_switches")
    );
    std::fs::remove_file(&path).ok();
}
