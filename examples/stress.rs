//! The long reliability checks (docs/RELIABILITY.md): the whole stress matrix and the soak
//! of the standard scene, with the stability checks of `observe::stress` after every step.
//!
//! ```sh
//! cargo run --release --example stress -- matrix 5000     # 24 cases, 5000 time units each
//! cargo run --release --example stress -- soak 10000000   # Table I row 1, 10^7 steps
//! scripts/stress.sh                                       # both, as in RELIABILITY.md
//! ```
//!
//! Writes out/stress/matrix.csv, out/stress/soak.csv (kinetic energy per 10^5 steps) and
//! prints the tables that RELIABILITY.md quotes. Exits 1 if any check failed.

use grain_ratchet::observe::Observer;
use grain_ratchet::observe::stress::{Stress, run_stressed, stress_matrix};
use grain_ratchet::scene::Scene;
use grain_ratchet::sim::World;
use std::fmt::Write as _;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let what = args.first().map(String::as_str).unwrap_or("both");
    let out = std::path::Path::new("out/stress");
    std::fs::create_dir_all(out).expect("out/stress");
    let mut ok = true;
    if what == "matrix" || what == "both" {
        let duration: f64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(5000.0);
        ok &= matrix(duration, out);
    }
    if what == "soak" || what == "both" {
        let steps: u64 = args.get(if what == "soak" { 1 } else { 2 }).and_then(|s| s.parse().ok()).unwrap_or(10_000_000);
        ok &= soak(steps, out);
    }
    std::process::exit(if ok { 0 } else { 1 });
}

fn matrix(duration: f64, out: &std::path::Path) -> bool {
    let mut csv = String::from(
        "case,integrator,dt,amplitude,width,sub_grains,steps,status,deepest,backstops,spacing_error,max_speed,speed_bound,max_ke_per_mass,max_total_ke,wall_s\n",
    );
    println!("| case | dt | steps | status | deepest centre | backstops | spacing error | max speed / bound | max KE/M | wall s |");
    println!("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |");
    let mut all_ok = true;
    for case in stress_matrix(duration) {
        let s = &case.scene;
        let t = Instant::now();
        let (status, row) = match run_stressed(s) {
            Ok((st, done)) => {
                let status = if st.ok() { "ok".to_string() } else { format!("FAIL {:?}", st.first_violation) };
                (status, Some((st, done.world.backstops, done.world.step)))
            }
            Err(e) => (format!("FAIL {e}"), None),
        };
        let wall = t.elapsed().as_secs_f64();
        all_ok &= status == "ok";
        let (st, backstops, steps) = match row {
            Some((st, b, n)) => (st, b, n),
            None => (Stress::new(&World::new(s).unwrap()), 0, 0),
        };
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{steps},{status},{:.4},{backstops},{:.2e},{:.3},{:.2},{:.3},{:.2},{wall:.1}",
            case.name,
            s.run.integrator.name(),
            s.run.dt,
            s.drive.amplitude,
            s.container.width,
            s.sub_grains(),
            st.deepest,
            st.spacing_error,
            st.max_speed,
            st.speed_bound,
            st.max_ke_per_mass,
            st.max_total_ke,
        );
        println!(
            "| {} | {:.4} | {steps} | {status} | {:.4} | {backstops} | {:.1e} | {:.2} / {:.1} | {:.2} | {wall:.1} |",
            case.name, s.run.dt, st.deepest, st.spacing_error, st.max_speed, st.speed_bound, st.max_ke_per_mass
        );
    }
    std::fs::write(out.join("matrix.csv"), csv).expect("matrix.csv");
    all_ok
}

/// Mean kinetic energy over windows of `every` steps.
struct KeSeries {
    every: u64,
    sum: f64,
    n: u64,
    rows: Vec<(u64, f64)>,
}

impl Observer for KeSeries {
    fn observe(&mut self, w: &World) {
        self.sum += w.kinetic_energy();
        self.n += 1;
        if w.step.is_multiple_of(self.every) && self.n > 0 {
            self.rows.push((w.step, self.sum / self.n as f64));
            self.sum = 0.0;
            self.n = 0;
        }
    }
}

fn soak(steps: u64, out: &std::path::Path) -> bool {
    let mut scene = Scene::load("table1-1-monomers").unwrap();
    scene.run.duration = steps as f64 * scene.run.dt;
    let t = Instant::now();
    let mut stress = grain_ratchet::observe::OnFirst::new(Stress::new, false);
    let mut ke = KeSeries { every: 100_000, sum: 0.0, n: 0, rows: Vec::new() };
    let total = scene.steps();
    let mut last = Instant::now();
    let result = grain_ratchet::run::simulate(&scene, &mut [&mut stress, &mut ke], |step, _| {
        if last.elapsed().as_secs() >= 30 {
            eprintln!("soak: step {step} of {total} ({:.0} s)", t.elapsed().as_secs_f64());
            last = Instant::now();
        }
    });
    let wall = t.elapsed().as_secs_f64();
    let mut csv = String::from("step,time,mean_kinetic_energy\n");
    for (s, e) in &ke.rows {
        let _ = writeln!(csv, "{s},{},{e:.6e}", *s as f64 * scene.run.dt);
    }
    std::fs::write(out.join("soak.csv"), csv).expect("soak.csv");
    let st = stress.inner.expect("observed");
    match result {
        Ok(done) => {
            let w = &done.world;
            let half = ke.rows.len() / 2;
            let range = |r: &[(u64, f64)]| {
                r.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, x| (a.0.min(x.1), a.1.max(x.1)))
            };
            let (a, b) = (range(&ke.rows[1.min(half)..half]), range(&ke.rows[half..]));
            let v = done.drift.result()[0];
            println!("| soak figure | value |");
            println!("| --- | --- |");
            println!("| scene | {} (200 monomers, A_d = {}, dt = {}, {}) |", scene.name, scene.drive.amplitude, scene.run.dt, scene.run.integrator.name());
            println!("| steps | {} ({} time units) |", w.step, w.time());
            println!("| wall time | {wall:.1} s ({:.2} µs/step with the checks) |", wall * 1e6 / w.step as f64);
            println!("| checks | {} |", if st.ok() { "all passed".to_string() } else { format!("FAILED {:?}", st.first_violation) });
            println!("| non-finite state | {} |", st.non_finite);
            println!("| deepest centre | {:.4} (backstop at −{}) |", st.deepest, scene.model.wall_backstop);
            println!("| backstop events | {} |", w.backstops);
            println!("| spacing error | {:.1e} |", st.spacing_error);
            println!("| max sub-grain speed | {:.3} (bound {:.1}) |", st.max_speed, st.speed_bound);
            println!("| max KE per unit mass of a grain | {:.3} |", st.max_ke_per_mass);
            println!("| max total KE | {:.2} |", st.max_total_ke);
            println!("| mean KE per 10^5 steps, first half (after the first window) | {:.2} .. {:.2} |", a.0, a.1);
            println!("| mean KE per 10^5 steps, second half | {:.2} .. {:.2} |", b.0, b.1);
            println!("| drift ⟨v⟩ | {:.4e} ± {:.1e} (sim units) |", v.0, v.1);
            println!("| state hash | {:016x} |", w.state_hash());
            st.ok()
        }
        Err(e) => {
            println!("soak FAILED after {wall:.0} s: {e}");
            false
        }
    }
}
