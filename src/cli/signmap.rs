//! `ratchet signmap`: the sign of the monomer, dimer and trimer drift over amplitude ×
//! frequency for one reading of the model (docs/REPRODUCTION.md); signmap.csv, signmap.svg.

use crate::analysis::readings;
use crate::analysis::signmap::{self, Cell};
use crate::analysis::sweep::SetValue;
use crate::error::{Error, Result};
use crate::model::grain::species_name;
use crate::report::plot::{Heatmap, svg_heatmaps};
use crate::report::write_atomic;
use crate::units;
use clap::Args;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
pub struct SignmapArgs {
    /// Reading of the model (see `ratchet signmap --list`).
    #[arg(long, default_value = "default")]
    pub reading: String,
    /// Extra assignments on top of the reading, PATH=VALUE (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE", value_parser = crate::analysis::sweep::parse_assignment)]
    pub set: Vec<(String, SetValue)>,
    /// Drive amplitudes A_d.
    #[arg(long, value_delimiter = ',', default_value = "0.25,0.5,0.75,1,1.5,2", value_parser = super::finite_f64)]
    pub amplitudes: Vec<f64>,
    /// Angular frequencies ω (simulation units; 2.813 is the paper's 69 Hz).
    #[arg(long, value_delimiter = ',', default_value = "0.5,0.75,1,1.5,2,2.813,4", value_parser = super::finite_f64)]
    pub omegas: Vec<f64>,
    /// Species (sub-grains per grain), each as its pure Table I pile.
    #[arg(long, value_delimiter = ',', default_value = "1,2,3")]
    pub species: Vec<usize>,
    /// Simulated time per run.
    #[arg(long, default_value_t = 1000.0, value_parser = super::finite_f64)]
    pub duration: f64,
    /// Seeds per cell.
    #[arg(long, default_value_t = 2, value_parser = super::positive_u64)]
    pub seeds: u64,
    /// Output directory (default out/signmap-<reading>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// List the readings and exit.
    #[arg(long)]
    pub list: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

pub fn execute(a: SignmapArgs) -> Result<()> {
    if a.list {
        for (name, what, sets) in readings::READINGS {
            let s: Vec<String> = sets.iter().map(|(p, v)| format!("{p}={v}")).collect();
            println!("{name:<18} {what}{}", if s.is_empty() { String::new() } else { format!(" [{}]", s.join(", ")) });
        }
        return Ok(());
    }
    for &n in &a.species {
        if !(1..=3).contains(&n) {
            return Err(Error::input("--species", n, "1, 2 or 3"));
        }
    }
    let reading = |s: &crate::scene::Scene| readings::prepare(s, &a.reading, &a.set);
    reading(&crate::scene::preset("table1-1-monomers").expect("preset"))?;
    let out = a.out.clone().unwrap_or_else(|| PathBuf::from("out").join(format!("signmap-{}", a.reading)));
    std::fs::create_dir_all(&out).map_err(|e| Error::io(&out, e))?;
    let runs = (a.species.len() * a.amplitudes.len() * a.omegas.len()) as u64 * a.seeds;
    let bar = super::run::progress_bar_of(a.quiet, runs, "runs");
    let cells = signmap::run(reading, &a.species, &a.amplitudes, &a.omegas, a.duration, a.seeds as usize, &|| bar.inc(1))?;
    bar.finish_and_clear();
    let title = format!("reading `{}`: sign of <v> ({} seeds × {} time units per cell; + > 2σ right, − > 2σ left)", a.reading, a.seeds, a.duration);
    write(&out, &title, &a.species, &a.amplitudes, &a.omegas, &cells)?;
    if !a.quiet {
        print!("{}", table(&a.species, &a.amplitudes, &a.omegas, &cells));
        println!("wrote {}/signmap.csv and signmap.svg", out.display());
    }
    Ok(())
}

fn sign_char(c: &Cell) -> &'static str {
    match c.sign() {
        1 => "+",
        -1 => "−",
        _ => "0",
    }
}

pub fn write(out: &Path, title: &str, species: &[usize], amps: &[f64], omegas: &[f64], cells: &[Cell]) -> Result<()> {
    let mut csv = String::from("species,n,amplitude,omega,frequency_hz,gamma,v_sim,se_sim,v_cm_s,se_cm_s,sign,layers\n");
    for c in cells {
        let _ = writeln!(
            csv,
            "{},{},{},{},{:.2},{:.3},{:.6e},{:.6e},{:.5},{:.5},{},{:.3}",
            species_name(c.n),
            c.n,
            c.amplitude,
            c.omega,
            units::hz_from_omega(c.omega),
            c.amplitude * c.omega * c.omega / 0.05,
            c.v,
            c.se,
            units::to_cm_s(c.v),
            units::to_cm_s(c.se),
            c.sign(),
            c.layers
        );
    }
    write_atomic(&out.join("signmap.csv"), &csv)?;
    let maps: Vec<Heatmap> = species
        .iter()
        .map(|&n| {
            let get = |a: f64, w: f64| cells.iter().find(|c| c.n == n && c.amplitude == a && c.omega == w);
            Heatmap {
                title: format!("{}s", species_name(n)),
                x_label: "ω (69 Hz = 2.813)".into(),
                y_label: "A_d".into(),
                xs: omegas.iter().map(|w| format!("{w}")).collect(),
                ys: amps.iter().map(|a| format!("{a}")).collect(),
                z: amps.iter().map(|&a| omegas.iter().map(|&w| get(a, w).map_or(f64::NAN, |c| c.v / c.se.max(1e-12))).collect()).collect(),
                labels: amps
                    .iter()
                    .map(|&a| omegas.iter().map(|&w| get(a, w).map_or(String::new(), |c| format!("{} {:.2}", sign_char(c), units::to_cm_s(c.v)))).collect())
                    .collect(),
                z_max: 6.0,
            }
        })
        .collect();
    svg_heatmaps(&out.join("signmap.svg"), title, &maps, maps.len().min(3), (480, 420))
}

fn table(species: &[usize], amps: &[f64], omegas: &[f64], cells: &[Cell]) -> String {
    let mut t = String::new();
    for &n in species {
        let _ = writeln!(t, "{}s: sign of <v> (rows A_d, columns ω)", species_name(n));
        let _ = write!(t, "{:>6}", "A\\ω");
        for w in omegas {
            let _ = write!(t, " {w:>6}");
        }
        t.push('\n');
        for &a in amps {
            let _ = write!(t, "{a:>6}");
            for &w in omegas {
                let c = cells.iter().find(|c| c.n == n && c.amplitude == a && c.omega == w);
                let _ = write!(t, " {:>6}", c.map_or("?", sign_char));
            }
            t.push('\n');
        }
    }
    t
}
