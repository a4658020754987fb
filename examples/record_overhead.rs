//! Recording overhead, robust to a busy machine: the 200-monomer Table I scene, settled,
//! stepped N times with its drift observer (as `ratchet run` does) and without and with the
//! recorder at the default stride, the two back to back in each of R rounds, in alternating
//! order (and in each round also the event detector alone, which the recorder runs, and the
//! recorder into its in-memory sink, without rerun); prints the fastest and the median of
//! each and their ratios. (The divan bench `cargo bench --bench record` measures the first two loops, one
//! after the other.)
//!
//! cargo run --release --example record_overhead [-- STEPS REPEATS]

#[path = "common/overhead.rs"]
mod common;

use grain_ratchet::World;
use grain_ratchet::observe::Observer;
use grain_ratchet::record::rerun::RerunSink;
use grain_ratchet::record::{RecordOptions, Recorder};
use std::time::Instant;

/// CPU time of the calling thread so far, in seconds (Linux: `/proc/thread-self/schedstat`,
/// which leaves out the time the hypervisor gave the core to someone else; None elsewhere).
fn thread_cpu() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    Some(s.split_whitespace().next()?.parse::<u64>().ok()? as f64 * 1e-9)
}

/// Wall and simulation-thread CPU time since `start`.
struct Clock(Instant, Option<f64>);

impl Clock {
    fn start() -> Self {
        Clock(Instant::now(), thread_cpu())
    }
    fn stop(&self) -> (f64, f64) {
        let cpu = match (self.1, thread_cpu()) {
            (Some(a), Some(b)) => b - a,
            _ => f64::NAN,
        };
        (self.0.elapsed().as_secs_f64(), cpu)
    }
}

fn run(mut w: World, steps: u64, extra: &mut [&mut dyn Observer]) -> (f64, f64) {
    let t = Clock::start();
    common::step_observed(&mut w, steps, extra);
    t.stop()
}

fn main() {
    let args: Vec<u64> = std::env::args().skip(1).map(|a| a.parse().expect("STEPS REPEATS")).collect();
    let (steps, repeats) = (args.first().copied().unwrap_or(100_000), args.get(1).copied().unwrap_or(9));
    let w = common::settled(steps);
    let path = std::env::temp_dir().join(format!("record-overhead-{}.rrd", std::process::id()));
    let (mut plain, mut rec, mut ev, mut ms) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    // The simulation thread's CPU time of the plain and the recorded loops.
    let (mut plain_cpu, mut rec_cpu, mut finish) = (Vec::new(), Vec::new(), Vec::new());
    for round in 0..repeats {
        // The plain and the recorded loop back to back, their order alternating from round to
        // round (a machine slowing down or speeding up within a round favours neither).
        let recorded = |rec: &mut Vec<f64>, rec_cpu: &mut Vec<f64>, finish: &mut Vec<f64>| {
            let t = Clock::start();
            let mut r = Recorder::new(RerunSink::new(&path), RecordOptions::default());
            run(w.clone(), steps, &mut [&mut r]);
            let f = Instant::now();
            r.finish().unwrap();
            finish.push(f.elapsed().as_secs_f64());
            let (wall, cpu) = t.stop();
            rec.push(wall);
            rec_cpu.push(cpu);
        };
        if round % 2 == 1 {
            recorded(&mut rec, &mut rec_cpu, &mut finish);
        }
        let (wall, cpu) = run(w.clone(), steps, &mut []);
        plain.push(wall);
        plain_cpu.push(cpu);
        if round % 2 == 0 {
            recorded(&mut rec, &mut rec_cpu, &mut finish);
        }
        // The event detection alone (the recorder runs the same detector).
        let mut e = grain_ratchet::observe::events::Events::new(&w);
        ev.push(run(w.clone(), steps, &mut [&mut e]).0);
        // The recorder without rerun: its in-memory sink (which keeps a copy of the last frame).
        let t = Clock::start();
        let mut m = Recorder::new(grain_ratchet::record::MemorySink::default(), RecordOptions::default());
        run(w.clone(), steps, &mut [&mut m]);
        m.finish().unwrap();
        ms.push(t.stop().0);
    }
    let mut cpu_ratios: Vec<f64> = rec_cpu.iter().zip(&plain_cpu).map(|(r, p)| r / p).collect();
    cpu_ratios.sort_by(f64::total_cmp);
    // Each round runs its loops back to back: the ratio within a round is robust to the
    // machine's speed drifting between rounds.
    let mut ratios: Vec<f64> = rec.iter().zip(&plain).map(|(r, p)| r / p).collect();
    ratios.sort_by(f64::total_cmp);
    let size = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
    std::fs::remove_file(&path).ok();
    let stats = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        (v[0], v[v.len() / 2])
    };
    let ((pf, pm), (rf, rm), (ef, em)) = (stats(&mut plain), stats(&mut rec), stats(&mut ev));
    println!("{steps} steps x {repeats}, alternating; recording at the default stride (every {} steps):", RecordOptions::default().every);
    println!("  without: fastest {:.1} ms, median {:.1} ms ({:.2} us/step)", pf * 1e3, pm * 1e3, pm / steps as f64 * 1e6);
    println!("  with:    fastest {:.1} ms, median {:.1} ms ({:.2} us/step)", rf * 1e3, rm * 1e3, rm / steps as f64 * 1e6);
    println!("  events only: fastest {:.1} ms, median {:.1} ms ({:+.1}%, {:+.1}%)", ef * 1e3, em * 1e3, 100.0 * (ef / pf - 1.0), 100.0 * (em / pm - 1.0));
    let (mf, mm) = stats(&mut ms);
    println!("  recorder into memory, no rerun: fastest {:.1} ms, median {:.1} ms ({:+.1}%, {:+.1}%)", mf * 1e3, mm * 1e3, 100.0 * (mf / pf - 1.0), 100.0 * (mm / pm - 1.0));
    println!("  overhead: fastest {:+.1}%, median {:+.1}%; file {:.2} MB", 100.0 * (rf / pf - 1.0), 100.0 * (rm / pm - 1.0), size as f64 / 1e6);
    println!(
        "  per round (recorded / plain, same round): median {:+.1}%, lower quartile {:+.1}%, upper quartile {:+.1}%",
        100.0 * (ratios[ratios.len() / 2] - 1.0),
        100.0 * (ratios[ratios.len() / 4] - 1.0),
        100.0 * (ratios[(3 * ratios.len()) / 4] - 1.0)
    );
    let ((pcf, pcm), (rcf, rcm)) = (stats(&mut plain_cpu), stats(&mut rec_cpu));
    let (ff, fm) = stats(&mut finish);
    println!("  closing the recording (Recorder::finish, in the recorded time): fastest {:.1} ms, median {:.1} ms", ff * 1e3, fm * 1e3);
    println!(
        "  simulation thread's CPU time (without the time the hypervisor took): plain fastest {:.1} ms, median {:.1} ms; recorded {:.1} ms, {:.1} ms; overhead fastest {:+.1}%, median {:+.1}%, per-round median {:+.1}%",
        pcf * 1e3,
        pcm * 1e3,
        rcf * 1e3,
        rcm * 1e3,
        100.0 * (rcf / pcf - 1.0),
        100.0 * (rcm / pcm - 1.0),
        100.0 * (cpu_ratios[cpu_ratios.len() / 2] - 1.0)
    );
}
