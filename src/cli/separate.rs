//! `ratchet separate`: the open-boundary separation scene (analysis::separation): a mixture
//! fed in the middle of a long ratchet, the grains of each species collected at either end
//! over time; collected.csv, separation.csv, separation.svg.

use crate::analysis::readings;
use crate::analysis::separation::{self, Separation, SeparationParams};
use crate::analysis::sweep::SetValue;
use crate::error::{Error, Result};
use crate::model::grain::species_name;
use crate::report::plot::{Panel, Series, svg_grid};
use crate::report::write_atomic;
use crate::scene::Scene;
use clap::Args;
use rayon::prelude::*;
use std::fmt::Write as _;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct SeparateArgs {
    /// Preset name or scene file of the mixture (its grain counts, drive and model).
    #[arg(long, default_value = "table1-5-mono-di")]
    pub scene: String,
    /// Reading of the model (`ratchet signmap --list`).
    #[arg(long, default_value = "default")]
    pub reading: String,
    /// Extra assignments on top of the reading, PATH=VALUE (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE", value_parser = crate::analysis::sweep::parse_assignment)]
    pub set: Vec<(String, SetValue)>,
    /// Simulated time per run.
    #[arg(long, default_value_t = 10000.0, value_parser = super::finite_f64)]
    pub duration: f64,
    /// Length of the ratchet Λ (a multiple of the tooth width).
    #[arg(long, default_value_t = 60.0, value_parser = super::finite_f64)]
    pub width: f64,
    /// Width of the feed window in the middle.
    #[arg(long, default_value_t = 20.0, value_parser = super::finite_f64)]
    pub feed_width: f64,
    /// Distance from either end within which a grain is collected.
    #[arg(long, default_value_t = 2.5, value_parser = super::finite_f64)]
    pub margin: f64,
    /// Independent runs (seeds), in parallel; their counts are added.
    #[arg(long, default_value_t = 2, value_parser = super::positive_u64)]
    pub seeds: u64,
    /// Output directory (default out/separation-<reading>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    #[arg(long)]
    pub quiet: bool,
}

pub fn execute(a: SeparateArgs) -> Result<()> {
    let mut scene = readings::prepare(&Scene::load(&a.scene)?, &a.reading, &a.set)?;
    scene.run.duration = a.duration;
    scene.validate()?;
    let p = SeparationParams { width: a.width, feed_width: a.feed_width, margin: a.margin, ..Default::default() };
    separation::long_scene(&scene, &p)?;
    let out = a.out.clone().unwrap_or_else(|| PathBuf::from("out").join(format!("separation-{}", a.reading)));
    std::fs::create_dir_all(&out).map_err(|e| Error::io(&out, e))?;
    let steps = scene.steps();
    let bar = super::run::progress_bar_of(a.quiet, steps * a.seeds, "steps");
    let runs: Vec<Separation> = (0..a.seeds)
        .into_par_iter()
        .map(|k| {
            let mut s = scene.clone();
            s.run.seed = scene.run.seed + k;
            let last = std::sync::atomic::AtomicU64::new(0);
            separation::run(&s, &p, &|step| {
                let before = last.swap(step, std::sync::atomic::Ordering::Relaxed);
                bar.inc(step - before);
            })
        })
        .collect::<Result<_>>()?;
    bar.finish_and_clear();
    let names: Vec<String> = scene.species.iter().map(|s| species_name(s.n)).collect();
    let ns = names.len();
    // collected.csv: every grain collected.
    let mut csv = String::from("seed,time,species,end\n");
    for (k, r) in runs.iter().enumerate() {
        for c in &r.collected {
            let _ = writeln!(csv, "{},{:.3},{},{}", scene.run.seed + k as u64, c.time, names[c.species], ["left", "right"][c.end]);
        }
    }
    write_atomic(&out.join("collected.csv"), &csv)?;
    // separation.csv: counts summed over the runs at every sample time.
    let mut head = String::from("time");
    for n in &names {
        let _ = write!(head, ",{n}_left,{n}_right");
    }
    for n in &names {
        let _ = write!(head, ",{n}_fraction_of_left,{n}_fraction_of_right");
    }
    let mut csv = head + "\n";
    let times: Vec<f64> = runs[0].samples.iter().map(|s| s.0).collect();
    // Counts per species and end at every sample time, added over the runs.
    let totals: Vec<Vec<[u64; 2]>> = (0..times.len())
        .map(|i| {
            let mut c = vec![[0u64; 2]; ns];
            for r in &runs {
                for (sp, e) in r.samples[i].1.iter().enumerate() {
                    c[sp][0] += e[0];
                    c[sp][1] += e[1];
                }
            }
            c
        })
        .collect();
    let total = |i: usize| &totals[i];
    let frac = |c: &[[u64; 2]], sp: usize, end: usize| {
        let all: u64 = c.iter().map(|e| e[end]).sum();
        if all == 0 { f64::NAN } else { c[sp][end] as f64 / all as f64 }
    };
    for (i, t) in times.iter().enumerate() {
        let c = total(i);
        let _ = write!(csv, "{t}");
        for e in c.iter() {
            let _ = write!(csv, ",{},{}", e[0], e[1]);
        }
        for sp in 0..ns {
            let _ = write!(csv, ",{:.4},{:.4}", frac(c, sp, 0), frac(c, sp, 1));
        }
        csv.push('\n');
    }
    write_atomic(&out.join("separation.csv"), &csv)?;
    // The plot: cumulative counts per species and end; each end's composition over time.
    let mut counts = vec![];
    let mut comp = vec![];
    for (sp, n) in names.iter().enumerate() {
        for (end, side) in ["left", "right"].iter().enumerate() {
            counts.push(Series { name: format!("{n}s at the {side} end"), points: times.iter().enumerate().map(|(i, &t)| (t, total(i)[sp][end] as f64)).collect(), err: vec![] });
            let pts: Vec<(f64, f64)> = times.iter().enumerate().map(|(i, &t)| (t, frac(total(i), sp, end))).filter(|p| p.1.is_finite()).collect();
            comp.push(Series { name: format!("{n}s among the {side} end's"), points: pts, err: vec![] });
        }
    }
    let title = format!(
        "{} fed in the middle of a ratchet of Λ = {} ({} runs, reading `{}`, A_d = {}, {})",
        a.scene,
        a.width,
        a.seeds,
        a.reading,
        scene.drive.amplitude,
        if scene.base.reversed { "teeth reversed" } else { "teeth as printed" }
    );
    let panels = [
        Panel { title: "grains collected (cumulative)".into(), x_label: "time (simulation units)".into(), y_label: "grains".into(), series: counts, ..Default::default() },
        Panel { title: "composition of each end's collection".into(), x_label: "time (simulation units)".into(), y_label: "fraction".into(), series: comp, ..Default::default() },
    ];
    svg_grid(&out.join("separation.svg"), &title, &panels, 2, (560, 400))?;
    if !a.quiet {
        let c = total(times.len() - 1);
        println!("collected after {} time units ({} runs):", a.duration, a.seeds);
        for (sp, n) in names.iter().enumerate() {
            let (l, r) = (c[sp][0], c[sp][1]);
            let all = (l + r) as f64;
            let f = if all > 0.0 { r as f64 / all } else { f64::NAN };
            let se = if all > 0.0 { (f * (1.0 - f) / all).sqrt() } else { f64::NAN };
            println!("  {n:<8} left {l:>6}  right {r:>6}  fraction right {f:.3} ± {se:.3}");
        }
        for (end, side) in ["left", "right"].iter().enumerate() {
            let parts: Vec<String> = (0..ns).map(|sp| format!("{} {:.3}", names[sp], frac(c, sp, end))).collect();
            println!("  {side} end holds: {}", parts.join(", "));
        }
        println!("wrote {}/separation.csv, collected.csv and separation.svg", out.display());
    }
    Ok(())
}
