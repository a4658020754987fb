//! `ratchet bench`: steps per second, nanoseconds per sub-grain-step and the time per stage
//! of `World::step` for the Table I piles, a 600-sub-grain box and wide boxes (monomer piles
//! of the Table I density), each settled first; a table on stdout and optionally CSV.

use crate::error::{Error, Result};
use crate::perf::{self, Measurement, ObserverKind};
use crate::report::write_atomic;
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Scenes (presets, .toml files or wide-N), comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "table1-1-monomers,table1-2-dimers,table1-3-trimers,wide-600")]
    pub scenes: Vec<String>,
    /// Wide boxes: monomer piles of this many sub-grains at the Table I density (Λ = N/10,
    /// teeth scaled with Λ), comma-separated; `--wide ''` for none.
    #[arg(long, value_delimiter = ',', default_value = "1000,10000,100000")]
    pub wide: Vec<String>,
    /// Steps per timed sample (default: about 4·10⁷ sub-grain-steps, at least 200 steps, and
    /// at least 1792 in a scene that takes time-skewed windows, so that a sample pays for
    /// its windows' starts and ends about as a long run does; rounded to a whole number of
    /// drive periods, at least one).
    #[arg(long, value_parser = super::positive_u64)]
    pub steps: Option<u64>,
    /// Simulated time per timed sample instead of --steps.
    #[arg(long, value_parser = super::finite_f64, conflicts_with = "steps")]
    pub duration: Option<f64>,
    /// Time units each scene runs from its drop before it is timed.
    #[arg(long, default_value_t = 100.0, value_parser = super::finite_f64)]
    pub settle: f64,
    /// Timed samples per scene (each also repeated with the stage timer on).
    #[arg(long, default_value_t = 3, value_parser = super::positive_u64)]
    pub repeats: u64,
    /// Time step (default: the scenes').
    #[arg(long, value_parser = super::finite_f64)]
    pub dt: Option<f64>,
    /// Scene assignments PATH=VALUE applied to every scene (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE", value_parser = crate::analysis::sweep::parse_assignment)]
    pub set: Vec<(String, crate::analysis::sweep::SetValue)>,
    /// Observers to step with (drift, layers, events; comma-separated); their time is the
    /// `observe` column. Default none: the bare step.
    #[arg(long, value_delimiter = ',', value_parser = ObserverKind::parse)]
    pub observers: Vec<ObserverKind>,
    /// Take the samples round-robin across the scenes (every scene settled first, the table
    /// printed at the end), so that on a machine whose speed drifts every scene's fastest
    /// sample comes from the same spells: the way to compare scenes, e.g. ns per
    /// sub-grain-step against N. Also prints each scene's ns per sub-grain-step over the
    /// first scene's in the same round, the median over the rounds.
    #[arg(long)]
    pub interleave: bool,
    /// Write the table as CSV to this file.
    #[arg(long)]
    pub csv: Option<PathBuf>,
}

pub fn execute(a: BenchArgs) -> Result<()> {
    if !(a.settle >= 0.0) {
        return Err(Error::input("--settle", a.settle, "a time ≥ 0"));
    }
    let mut names: Vec<String> = a.scenes.iter().filter(|s| !s.is_empty()).cloned().collect();
    for w in a.wide.iter().filter(|s| !s.trim().is_empty()) {
        let n: usize = w.trim().parse().map_err(|_| Error::input("--wide", w, "sub-grain counts ≥ 2, comma-separated"))?;
        names.push(format!("wide-{n}"));
    }
    println!(
        "{:<20} {:>7} {:>10} {:>9} | µs/step: {:>7} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7} {:>7} | {:>6} {:>7} {:>7} {:>3}",
        "scene", "subs", "steps/s", "ns/sub", "predict", "subgr", "neigh", "pairs", "base", "body", "correct", "observe", "build", "pairs", "near", "rot"
    );
    let mut all: Vec<Measurement> = Vec::new();
    let mut samplers = Vec::new();
    for name in &names {
        let mut s = perf::bench_scene(name)?;
        for (p, v) in &a.set {
            s = crate::analysis::sweep::set_value(&s, p, v.clone(), "--set")?;
        }
        if let Some(dt) = a.dt {
            s.run.dt = dt;
        }
        s.validate()?;
        let subs = s.sub_grains();
        let steps = match (a.steps, a.duration) {
            (Some(n), _) => n,
            (None, Some(t)) => ((t / s.run.dt).round() as u64).max(1),
            (None, None) => {
                let least = if crate::World::new(&s)?.takes_windows() { perf::WINDOWED_SAMPLE_STEPS } else { 200 };
                whole_periods(&s, ((4e7 / subs as f64).round() as u64).max(least))
            }
        };
        let w = perf::settled(&s, a.settle, steps)?;
        let mut sampler = perf::Sampler::new(w, steps, &a.observers);
        if a.interleave {
            eprintln!("settled {name}");
            samplers.push(sampler);
            continue;
        }
        for _ in 0..a.repeats {
            sampler.take()?;
        }
        let m = sampler.finish();
        print_row(&m);
        all.push(m);
    }
    if a.interleave {
        for round in 0..a.repeats {
            for s in samplers.iter_mut() {
                s.take()?;
            }
            eprintln!("round {} of {} taken", round + 1, a.repeats);
        }
        for s in &samplers {
            let m = s.finish();
            print_row(&m);
            all.push(m);
        }
        if all.len() > 1 {
            // A round's samples run one after the other, so a spell of the machine falls on
            // all of them: the ratio within a round resolves what the fastest samples do not
            // (as `examples/settled_scaling.rs`'s `/row 1`).
            let per = |m: &Measurement, r: usize| m.samples[r] / m.subs as f64;
            let ratios: Vec<String> = all[1..]
                .iter()
                .map(|m| {
                    let mut q: Vec<f64> = (0..m.samples.len().min(all[0].samples.len())).map(|r| per(m, r) / per(&all[0], r)).collect();
                    q.sort_by(f64::total_cmp);
                    format!("{} {:.3}", m.scene, q[q.len() / 2])
                })
                .collect();
            println!("ns/sub over {}'s in the same round, median of the {} rounds: {}", all[0].scene, a.repeats, ratios.join(", "));
        }
    }
    println!(
        "steps/s and ns/sub: fastest of {} samples{}, each after {} untimed steps (by default each a whole number of drive periods, at least 1792 steps where time-skewed windows are taken), stage timer off; µs per stage: stage timer on (it adds ~0.03 µs per stage; monomer-only Verlet scenes do the body stage in the corrector's pass, timed as correct, and the rebuild test's pass in the prediction's, timed as predict; monomer piles of 30 000 sub-grains or more take time-skewed windows with the timer off, the plain step with it on, which the stage columns show); build: steps per neighbour-list build; pairs: listed pairs; near: sub-grains tested against the base; rot: any rotational degree of freedom",
        a.repeats,
        if a.interleave {
            " (taken round-robin across the scenes)"
        } else if names.len() > 1 {
            " (scene after scene: to compare scenes on a machine whose speed drifts, --interleave)"
        } else {
            ""
        },
        perf::WARM_STEPS
    );
    if let Some(path) = &a.csv {
        write_atomic(path, &perf::csv(&all))?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

/// One scene's line of the table.
fn print_row(m: &Measurement) {
    let st = |k: usize| m.stages[k].1 / 1e3;
    println!(
        "{:<20} {:>7} {:>10.0} {:>9.2} | µs/step: {:>7.3} {:>7.3} {:>7.3} {:>7.3} {:>7.3} {:>7.3} {:>7.3} {:>7.3} | {:>6.1} {:>7} {:>7} {:>3}",
        m.scene,
        m.subs,
        m.steps_per_s(),
        m.ns_per_sub_step(),
        st(0),
        st(1),
        st(2),
        st(3),
        st(4),
        st(5),
        st(6),
        m.observe / 1e3,
        m.steps_per_build,
        m.pairs,
        m.near_base,
        if m.rotating { "yes" } else { "no" }
    );
}

/// `steps` rounded to a whole number of drive periods, at least one (as they are if the drive
/// has no period). A step's cost follows the drive's phase: a settled 10⁵-sub-grain pile's
/// 256-step samples cost 28–41 ns per sub-grain-step by where in the period they started
/// (docs/PERFORMANCE.md, eighteenth session). A sample of part of a period, every sample
/// starting at the same phase, would weigh some phases over others; at 10³ the default sample
/// spans 90 periods, at 10⁵ it would have spanned 0.9.
fn whole_periods(s: &crate::scene::Scene, steps: u64) -> u64 {
    let period = perf::drive_period_steps(s);
    if !(period.is_finite() && period >= 1.0) {
        return steps;
    }
    let k = (steps as f64 / period).round().max(1.0);
    ((k * period).round() as u64).max(1)
}
