//! `ratchet table1`: the eight rows of the paper's Table I, run in parallel, printed beside
//! the paper's values in cm/s, with agreement in sign and within 2σ marked per cell.

use crate::analysis::paper::{TABLE1, agreement};
use crate::analysis::sweep::{self, Point};
use crate::error::{Error, Result};
use crate::model::grain::species_name;
use crate::report::plot::{Panel, Series, svg_grid};
use crate::report::write_atomic;
use crate::scene::Scene;
use crate::units;
use clap::Args;
use std::fmt::Write as _;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct Table1Args {
    /// Simulated time per run (default 10⁴, the paper's longest: 10⁷ steps of 0.001).
    #[arg(long, default_value_t = 10_000.0, value_parser = super::finite_f64)]
    pub duration: f64,
    /// Seeds per row (their results are combined).
    #[arg(long, default_value_t = 1, value_parser = super::positive_u64)]
    pub seeds: u64,
    /// Seed of the first run.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Time step (default: the presets').
    #[arg(long, value_parser = super::finite_f64, allow_hyphen_values = true)]
    pub dt: Option<f64>,
    /// Reading of the model (`ratchet signmap --list`).
    #[arg(long, default_value = "default")]
    pub reading: String,
    /// Extra assignments on top of the reading, PATH=VALUE (repeatable), e.g.
    /// --set base.reversed=true.
    #[arg(long = "set", value_name = "PATH=VALUE", value_parser = crate::analysis::sweep::parse_assignment)]
    pub set: Vec<(String, crate::analysis::sweep::SetValue)>,
    /// Output directory (default out/table1-<reading>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

/// The presets of Table I with a reading, assignments and the run options applied.
pub fn table1_scenes(
    reading: &str,
    set: &[(String, crate::analysis::sweep::SetValue)],
    duration: f64,
    dt: Option<f64>,
    seed: u64,
) -> Result<Vec<(f64, Scene)>> {
    TABLE1
        .iter()
        .enumerate()
        .map(|(i, row)| {
            let mut s = crate::analysis::readings::prepare(&Scene::load(row.preset)?, reading, set)?;
            if let Some(dt) = dt {
                s.run.dt = dt;
            }
            s.run.duration = duration;
            s.run.seed = seed;
            s.validate()?;
            Ok((i as f64 + 1.0, s))
        })
        .collect()
}

pub fn execute(a: Table1Args) -> Result<()> {
    let scenes = table1_scenes(&a.reading, &a.set, a.duration, a.dt, a.seed)?;
    let out = a.out.clone().unwrap_or_else(|| PathBuf::from("out").join(format!("table1-{}", a.reading)));
    std::fs::create_dir_all(&out).map_err(|e| Error::io(&out, e))?;
    let bar = super::run::progress_bar_of(a.quiet, scenes.len() as u64 * a.seeds, "runs");
    let start = std::time::Instant::now();
    let points = sweep::sweep(&scenes, a.seeds as usize, &|| bar.inc(1))?;
    bar.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();
    let (text, csv, md, panel) = render(&points);
    write_atomic(&out.join("table1.csv"), &csv)?;
    write_atomic(&out.join("table1.md"), &md)?;
    svg_grid(&out.join("table1.svg"), &format!("Table I: this project (reading `{}`) against the paper (cm/s)", a.reading), &[panel], 1, (900, 420))?;
    if !a.quiet {
        print!("{text}");
        println!(
            "{} runs of {} time units (dt {}) in {wall:.1} s; wrote {}/table1.csv, table1.md, table1.svg",
            scenes.len() as u64 * a.seeds,
            a.duration,
            scenes[0].1.run.dt,
            out.display()
        );
    }
    Ok(())
}

/// (printed table, CSV, markdown, plot panel).
pub fn render(points: &[Point]) -> (String, String, String, Panel) {
    let mut text = String::from("row  A_d  N1  N2  N3 | species | this project (cm/s) | paper (cm/s) | sign | 2σ\n");
    let mut csv = String::from("row,amplitude,species,n,count,v_cm_s,se_cm_s,paper_v_cm_s,paper_se_cm_s,same_sign,within_2sigma\n");
    let mut md = String::from("| row | A_d | species | this project (cm/s) | paper (cm/s) | sign | within 2σ |\n| --- | --- | --- | --- | --- | --- | --- |\n");
    let (mut ours, mut paper) = (Series { name: "this project".into(), ..Default::default() }, Series { name: "paper".into(), ..Default::default() });
    let mut cell = 0.0;
    for (i, (row, p)) in TABLE1.iter().zip(points).enumerate() {
        let count = |n: usize| row.species.iter().find(|s| s.0 == n).map_or("-".to_string(), |s| s.1.to_string());
        for (k, &(n, c)) in row.species.iter().enumerate() {
            let o = (units::to_cm_s(p.v[k].0), units::to_cm_s(p.v[k].1));
            let pv = row.v_cm_s[k];
            let (sign_ok, within) = agreement(o, pv);
            let mark = |b: bool| if b { "yes" } else { "NO" };
            let _ = writeln!(
                text,
                "{:>3} {:>4} {:>3} {:>3} {:>3} | {:<7} | {:>8.3} ± {:<7.3} | {:>7.3} ± {:<7.4} | {:<4} | {}",
                i + 1,
                row.amplitude,
                count(1),
                count(2),
                count(3),
                species_name(n),
                o.0,
                o.1,
                pv.0,
                pv.1,
                mark(sign_ok),
                mark(within)
            );
            let _ = writeln!(csv, "{},{},{},{n},{c},{:.6},{:.6},{},{},{sign_ok},{within}", i + 1, row.amplitude, species_name(n), o.0, o.1, pv.0, pv.1);
            let _ = writeln!(
                md,
                "| {} | {} | {} ({c}) | {:.3} ± {:.3} | {} ± {} | {} | {} |",
                i + 1,
                row.amplitude,
                species_name(n),
                o.0,
                o.1,
                pv.0,
                pv.1,
                mark(sign_ok),
                mark(within)
            );
            cell += 1.0;
            ours.points.push((cell - 0.1, o.0));
            ours.err.push(2.0 * o.1);
            paper.points.push((cell + 0.1, pv.0));
            paper.err.push(2.0 * pv.1);
        }
    }
    let panel = Panel {
        title: "<v> per cell of Table I (rows in order), ±2σ".into(),
        x_label: "cell".into(),
        y_label: "<v> (cm/s)".into(),
        series: vec![ours, paper],
        hlines: vec![(0.0, "0".into())],
        ..Default::default()
    };
    (text, csv, md, panel)
}
