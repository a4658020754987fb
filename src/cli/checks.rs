//! `ratchet checks`: the paper's side checks (single grain against one layer, Λ = 5, 10, 40
//! against 20, 4- and 5-mers), for any reading; checks.csv, checks.svg and a table with a
//! verdict per case.

use crate::analysis::checks::{self, Case, agree};
use crate::analysis::golden::class;
use crate::analysis::readings;
use crate::analysis::sweep::{Point, SetValue};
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
pub struct ChecksArgs {
    /// Reading of the model (`ratchet signmap --list`).
    #[arg(long, default_value = "default")]
    pub reading: String,
    /// Extra assignments on top of the reading, PATH=VALUE (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE", value_parser = crate::analysis::sweep::parse_assignment)]
    pub set: Vec<(String, SetValue)>,
    /// Simulated time per run.
    #[arg(long, default_value_t = 2000.0, value_parser = super::finite_f64)]
    pub duration: f64,
    /// Seeds per case (their results are combined).
    #[arg(long, default_value_t = 4, value_parser = super::positive_u64)]
    pub seeds: u64,
    /// Output directory (default out/checks-<reading>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    #[arg(long)]
    pub quiet: bool,
}

pub fn execute(a: ChecksArgs) -> Result<()> {
    let prepare = |preset: &str| -> Result<Scene> {
        let mut s = readings::prepare(&Scene::load(preset)?, &a.reading, &a.set)?;
        s.run.duration = a.duration;
        s.validate()?;
        Ok(s)
    };
    let cases = checks::cases(&prepare)?;
    let out = a.out.clone().unwrap_or_else(|| PathBuf::from("out").join(format!("checks-{}", a.reading)));
    std::fs::create_dir_all(&out).map_err(|e| Error::io(&out, e))?;
    let bar = super::run::progress_bar_of(a.quiet, cases.len() as u64 * a.seeds, "runs");
    let points = checks::run(&cases, a.seeds as usize, &|| bar.inc(1))?;
    bar.finish_and_clear();
    let verdicts = verdicts(&cases, &points);
    let mut csv = String::from("group,species,n,lambda,count,layers,v_sim,se_sim,v_cm_s,se_cm_s,compared_with,verdict\n");
    let mut table = format!("{:<7} {:<9} {:>5} {:>5} {:>6} {:>16}  verdict\n", "check", "species", "Λ", "count", "L", "<v> cm/s");
    for ((c, p), (with, verdict)) in cases.iter().zip(&points).zip(&verdicts) {
        let (v, se) = p.v[0];
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{:.3},{:.6e},{:.6e},{:.5},{:.5},{},{}",
            c.group,
            species_name(c.n),
            c.n,
            c.lambda,
            c.count,
            p.layers,
            v,
            se,
            units::to_cm_s(v),
            units::to_cm_s(se),
            with,
            verdict
        );
        let _ = writeln!(
            table,
            "{:<7} {:<9} {:>5} {:>5} {:>6.2} {:>+8.3} ± {:<5.3}  {verdict}{}",
            c.group,
            species_name(c.n),
            c.lambda,
            c.count,
            p.layers,
            units::to_cm_s(v),
            units::to_cm_s(se),
            if with.is_empty() { String::new() } else { format!(" (vs {with})") }
        );
    }
    write_atomic(&out.join("checks.csv"), &csv)?;
    plot(&out, &a, &cases, &points)?;
    if !a.quiet {
        print!("{table}");
        println!("({} seeds × {} time units per case; agreement: within 2 combined SE)", a.seeds, a.duration);
        println!("wrote {}/checks.csv and checks.svg", out.display());
    }
    Ok(())
}

/// Per case: what it is compared with and the verdict.
fn verdicts(cases: &[Case], points: &[Point]) -> Vec<(String, String)> {
    let find = |f: &dyn Fn(&Case) -> bool| cases.iter().position(f);
    cases
        .iter()
        .zip(points)
        .map(|(c, p)| {
            let cmp = |j: Option<usize>, what: String| match j {
                Some(j) => (what, if agree(p.v[0], points[j].v[0], 2.0) { "agrees".to_string() } else { "differs".to_string() }),
                None => (String::new(), String::new()),
            };
            match c.group {
                "single" if c.count == 1 => {
                    let j = find(&|d| d.group == "single" && d.n == c.n && d.count > 1);
                    cmp(j, format!("{} grains (L = {:.2})", j.map_or(0, |j| cases[j].count), j.map_or(0.0, |j| points[j].layers)))
                }
                "lambda" if c.lambda != 20.0 => cmp(find(&|d| d.group == "lambda" && d.n == c.n && d.lambda == 20.0), "Λ = 20".into()),
                "n-mer" => {
                    let (v, se) = p.v[0];
                    let mono = find(&|d| d.group == "n-mer" && d.n == 1).map(|j| points[j].v[0].0.abs()).unwrap_or(0.0);
                    let cls = match class(v, se) {
                        Some(1) => "right",
                        Some(-1) => "left",
                        Some(_) => "≈ 0",
                        None => "unresolved",
                    };
                    if c.n == 1 {
                        (String::new(), cls.to_string())
                    } else {
                        ("monomers".into(), format!("{cls}, |v| = {:.2} of the monomers'", v.abs() / mono.max(1e-300)))
                    }
                }
                _ => (String::new(), String::new()),
            }
        })
        .collect()
}

fn plot(out: &std::path::Path, a: &ChecksArgs, cases: &[Case], points: &[Point]) -> Result<()> {
    let cm = |p: &Point| (units::to_cm_s(p.v[0].0), units::to_cm_s(p.v[0].1));
    let series = |name: String, sel: &dyn Fn(&Case) -> Option<f64>| {
        let mut s = Series { name, ..Default::default() };
        for (c, p) in cases.iter().zip(points) {
            if let Some(x) = sel(c) {
                let (v, e) = cm(p);
                s.points.push((x, v));
                s.err.push(e);
            }
        }
        s
    };
    let single = Panel {
        title: "one grain against one layer (50 sub-grains)".into(),
        x_label: "sub-grains per grain".into(),
        y_label: "<v> (cm/s)".into(),
        series: vec![
            series("one grain".into(), &|c| (c.group == "single" && c.count == 1).then_some(c.n as f64)),
            series("one layer".into(), &|c| (c.group == "single" && c.count > 1).then_some(c.n as f64 + 0.05)),
        ],
        hlines: vec![(0.0, String::new())],
        ..Default::default()
    };
    let lambda = Panel {
        title: "box width Λ (grain counts ∝ Λ)".into(),
        x_label: "Λ".into(),
        y_label: "<v> (cm/s)".into(),
        series: checks::PILES
            .iter()
            .map(|&(_, n)| series(format!("{}s", species_name(n)), &move |c| (c.group == "lambda" && c.n == n).then_some(c.lambda)))
            .collect(),
        hlines: vec![(0.0, String::new())],
        ..Default::default()
    };
    let nmer = Panel {
        title: "200 sub-grains as n-mers".into(),
        x_label: "sub-grains per grain".into(),
        y_label: "<v> (cm/s)".into(),
        series: vec![
            series("Table I piles".into(), &|c| (c.group == "lambda" && c.lambda == 20.0).then_some(c.n as f64)),
            series("1-, 4-, 5-mers".into(), &|c| (c.group == "n-mer").then_some(c.n as f64)),
        ],
        hlines: vec![(0.0, String::new())],
        ..Default::default()
    };
    let title = format!("reading `{}`: the paper's side checks ({} seeds × {} time units)", a.reading, a.seeds, a.duration);
    svg_grid(&out.join("checks.svg"), &title, &[single, lambda, nmer], 3, (480, 380))
}
