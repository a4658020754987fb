//! `ratchet figure N`: one command per figure of the paper (2, 3, 6, 7), each writing CSV and
//! an SVG plot, for any reading of the model.

use crate::analysis::readings;
use crate::analysis::sweep::{self, Point, SetValue};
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
pub struct FigureArgs {
    /// Which figure: 2 (<v> against layers), 3 (<v> against amplitude), 6 (<v_L> against
    /// height per species), 7 (mixture <v_L> and <m_L>).
    pub number: u32,
    /// Reading of the model (`ratchet signmap --list`).
    #[arg(long, default_value = "default")]
    pub reading: String,
    /// Extra assignments on top of the reading, PATH=VALUE (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE", value_parser = crate::analysis::sweep::parse_assignment)]
    pub set: Vec<(String, SetValue)>,
    /// Simulated time per run.
    #[arg(long, default_value_t = 2000.0, value_parser = super::finite_f64)]
    pub duration: f64,
    /// Seeds per point.
    #[arg(long, default_value_t = 2, value_parser = super::positive_u64)]
    pub seeds: u64,
    /// Output directory (default out/figN-<reading>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    #[arg(long)]
    pub quiet: bool,
}

const SPECIES: [(&str, usize, usize); 3] = [("table1-1-monomers", 1, 200), ("table1-2-dimers", 2, 100), ("table1-3-trimers", 3, 70)];

pub fn execute(a: FigureArgs) -> Result<()> {
    let prepare = |preset: &str| -> Result<Scene> {
        let mut s = readings::prepare(&Scene::load(preset)?, &a.reading, &a.set)?;
        s.run.duration = a.duration;
        s.validate()?;
        Ok(s)
    };
    let out = a.out.clone().unwrap_or_else(|| PathBuf::from("out").join(format!("fig{}-{}", a.number, a.reading)));
    std::fs::create_dir_all(&out).map_err(|e| Error::io(&out, e))?;
    let mut scenes: Vec<(f64, Scene)> = vec![];
    let mut tags: Vec<(usize, f64)> = vec![];
    match a.number {
        2 => {
            // Pile size from one grain to 600 sub-grains per species.
            for &(preset, n, _) in &SPECIES {
                for subs in [1usize, 25, 50, 100, 150, 200, 300, 400, 600] {
                    let count = if subs == 1 { 1 } else { (subs / n).max(1) };
                    let s = sweep::set_param(&prepare(preset)?, "count", count as f64)?;
                    tags.push((n, count as f64));
                    scenes.push((count as f64, s));
                }
            }
        }
        3 => {
            for &(preset, n, _) in &SPECIES {
                for amp in [0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 2.5] {
                    let s = sweep::set_param(&prepare(preset)?, "amplitude", amp)?;
                    tags.push((n, amp));
                    scenes.push((amp, s));
                }
            }
        }
        6 => {
            for &(preset, n, _) in &SPECIES {
                tags.push((n, 0.0));
                scenes.push((n as f64, prepare(preset)?));
            }
        }
        7 => {
            tags.push((0, 0.0));
            scenes.push((0.0, prepare("table1-5-mono-di")?));
        }
        other => return Err(Error::input("figure", other, "2, 3, 6 or 7")),
    }
    let bar = super::run::progress_bar_of(a.quiet, scenes.len() as u64 * a.seeds, "runs");
    let points = sweep::sweep(&scenes, a.seeds as usize, &|| bar.inc(1))?;
    bar.finish_and_clear();
    let title = format!("Fig. {} — reading `{}`, {} seeds × {} time units", a.number, a.reading, a.seeds, a.duration);
    let (csv, panels) = match a.number {
        2 | 3 => curves(a.number, &tags, &points),
        6 => layer_profiles(&tags, &points),
        _ => mixture_layers(&scenes[0].1, &points[0]),
    };
    write_atomic(&out.join(format!("fig{}.csv", a.number)), &csv)?;
    svg_grid(&out.join(format!("fig{}.svg", a.number)), &title, &panels, panels.len().min(3), (480, 380))?;
    if !a.quiet {
        print!("{csv}");
        println!("wrote {}/fig{}.csv and fig{}.svg", out.display(), a.number, a.number);
    }
    Ok(())
}

/// Fig. 2 (x = the measured number of layers L) and Fig. 3 (x = A_d).
fn curves(number: u32, tags: &[(usize, f64)], points: &[Point]) -> (String, Vec<Panel>) {
    let xname = if number == 2 { "count" } else { "amplitude" };
    let mut csv = format!("species,n,{xname},layers,v_sim,se_sim,v_cm_s,se_cm_s\n");
    let mut series = vec![];
    for &(_, n, _) in &SPECIES {
        let mut s = Series { name: format!("{}s", species_name(n)), ..Default::default() };
        for (t, p) in tags.iter().zip(points).filter(|(t, _)| t.0 == n) {
            let (v, se) = p.v[0];
            let _ = writeln!(csv, "{},{n},{},{:.4},{v:.6e},{se:.6e},{:.5},{:.5}", species_name(n), t.1, p.layers, units::to_cm_s(v), units::to_cm_s(se));
            let x = if number == 2 { p.layers } else { t.1 };
            s.points.push((x, units::to_cm_s(v)));
            s.err.push(units::to_cm_s(se));
        }
        series.push(s);
    }
    let panel = Panel {
        title: if number == 2 { "<v> against the number of layers L (A_d = 0.75)".into() } else { "<v> against the drive amplitude".into() },
        x_label: if number == 2 { "L".into() } else { "A_d".into() },
        y_label: "<v> (cm/s)".into(),
        series,
        hlines: vec![(0.0, "0".into())],
        ..Default::default()
    };
    (csv, vec![panel])
}

/// Fig. 6: ⟨v_L⟩ against layer for each pure species.
fn layer_profiles(tags: &[(usize, f64)], points: &[Point]) -> (String, Vec<Panel>) {
    let mut csv = String::from("species,n,layer,v_sim,se_sim,v_cm_s,se_cm_s,blocks,mean_mass,occupancy\n");
    let mut panels = vec![];
    for (t, p) in tags.iter().zip(points) {
        let rows = sweep::by_layer(&p.runs, 0);
        let occ: Vec<f64> = (0..rows.len())
            .map(|l| p.runs.iter().map(|r| r.occupancy.get(l).copied().unwrap_or(0.0)).sum::<f64>() / p.runs.len() as f64)
            .collect();
        let mut s = Series { name: format!("{}s", species_name(t.0)), ..Default::default() };
        for (l, v, se, k, m) in &rows {
            let _ = writeln!(csv, "{},{},{l},{v:.6e},{se:.6e},{:.5},{:.5},{k},{m:.4},{:.4}", species_name(t.0), t.0, units::to_cm_s(*v), units::to_cm_s(*se), occ[l - 1]);
            if *k >= 2 {
                s.points.push((*l as f64, units::to_cm_s(*v)));
                s.err.push(units::to_cm_s(*se));
            }
        }
        panels.push(Panel {
            title: format!("{}s: <v_L> by layer", species_name(t.0)),
            x_label: "layer (1 = bottom)".into(),
            y_label: "<v_L> (cm/s)".into(),
            series: vec![s],
            hlines: vec![(0.0, "0".into())],
            ..Default::default()
        });
    }
    (csv, panels)
}

/// Fig. 7: the 100 + 50 mixture's ⟨v_L⟩ and ⟨m_L⟩ per species against layer.
fn mixture_layers(scene: &Scene, p: &Point) -> (String, Vec<Panel>) {
    let mut csv = String::from("species,n,layer,v_sim,se_sim,v_cm_s,se_cm_s,blocks,mean_mass\n");
    let (mut vs, mut ms) = (vec![], vec![]);
    for (sp, spec) in scene.species.iter().enumerate() {
        let rows = sweep::by_layer(&p.runs, sp);
        let name = format!("{}s", species_name(spec.n));
        let mut v = Series { name: name.clone(), ..Default::default() };
        let mut m = Series { name, ..Default::default() };
        for (l, vv, se, k, mass) in &rows {
            let _ = writeln!(csv, "{},{},{l},{vv:.6e},{se:.6e},{:.5},{:.5},{k},{mass:.4}", species_name(spec.n), spec.n, units::to_cm_s(*vv), units::to_cm_s(*se));
            if *k >= 2 {
                v.points.push((*l as f64, units::to_cm_s(*vv)));
                v.err.push(units::to_cm_s(*se));
            }
            m.points.push((*l as f64, *mass));
        }
        vs.push(v);
        ms.push(m);
    }
    let pv = Panel {
        title: "(a) <v_L> by layer".into(),
        x_label: "layer (1 = bottom)".into(),
        y_label: "<v_L> (cm/s)".into(),
        series: vs,
        hlines: vec![(0.0, "0".into())],
        ..Default::default()
    };
    let pm = Panel { title: "(b) <m_L> by layer".into(), x_label: "layer (1 = bottom)".into(), y_label: "<m_L>".into(), series: ms, ..Default::default() };
    (csv, vec![pv, pm])
}
