//! The `ratchet` command line. One file per subcommand; this module parses and dispatches.

mod accuracy;
mod bench;
mod checks;
mod events;
mod figure;
mod golden;
mod record;
mod run;
mod scenes;
mod separate;
mod signmap;
mod sweep;
mod table1;

use clap::{Parser, Subcommand};

#[derive(Parser, Debug)]
#[command(
    name = "ratchet",
    version,
    about = "2D granular MD of monomers, dimers and trimers on a vibrated sawtooth ratchet",
    long_about = "Simulates rigid rows of colinear sub-grains on a vertically vibrated sawtooth \
                  (Wambaugh, Reichhardt, Olson). Without a subcommand, runs the default scene \
                  (Table I row 1) and writes out/<scene>/summary.json and blocks.csv."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Run a scene and report each species' drift with error bars.
    Run(run::RunArgs),
    /// List the preset scenes, or print one as TOML.
    Scenes(scenes::ScenesArgs),
    /// Run time against error of the integrators: oracle cases and a drift study.
    Accuracy(accuracy::AccuracyArgs),
    /// The eight rows of Table I beside the paper's values.
    Table1(table1::Table1Args),
    /// The paper's side checks: one grain against one layer, Λ = 5, 10, 40, 4- and 5-mers.
    Checks(checks::ChecksArgs),
    /// Open-boundary separation: a mixture fed in the middle of a long ratchet, collected at the ends.
    Separate(separate::SeparateArgs),
    /// Check (or regenerate with --write) the golden drift signs.
    Golden(golden::GoldenArgs),
    /// One of the paper's figures (2, 3, 6, 7): CSV and SVG.
    Figure(figure::FigureArgs),
    /// Sign of the monomer, dimer and trimer drift over amplitude × frequency, per reading.
    Signmap(signmap::SignmapArgs),
    /// Sweep a scene parameter over a range, all points in parallel.
    Sweep(sweep::SweepArgs),
    /// dt swept past the stability limit: where each integrator first fails.
    Stability(accuracy::StabilityArgs),
    /// Steps per second, ns per sub-grain-step and µs per stage of the step, per scene.
    Bench(bench::BenchArgs),
    /// Run a scene (same options as `run`) and print its events as CSV on stdout.
    Events(events::EventsArgs),
}

/// Parse the arguments and run; returns the process exit code.
/// What `ratchet` (and `cargo run --release`) runs with no subcommand: the default scene into
/// out/<scene>/, with its recording out/<scene>/<scene>.rrd when rerun is built in.
fn default_run() -> run::RunArgs {
    #[cfg(feature = "rerun")]
    {
        let name = crate::scene::default_scene_name();
        run::RunArgs { rrd: Some(std::path::PathBuf::from("out").join(name).join(format!("{name}.rrd"))), ..Default::default() }
    }
    #[cfg(not(feature = "rerun"))]
    run::RunArgs::default()
}

pub fn main_with_args(args: impl IntoIterator<Item = std::ffi::OsString>) -> i32 {
    let cli = match Cli::try_parse_from(args) {
        Ok(c) => c,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                print!("{e}");
                return 0;
            }
            if matches!(e.kind(), ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand) {
                eprint!("{e}");
                return 2;
            }
            // One line: clap's message (before its blank line and tips) names the argument
            // and the problem, its lines joined; what is allowed, if it does not say.
            let text = e.render().to_string();
            let msg = text.split("\n\n").next().unwrap_or("").lines().map(str::trim).collect::<Vec<_>>().join(" ");
            let msg = if msg.is_empty() { "error: bad arguments".to_string() } else { msg };
            let hint = match e.kind() {
                _ if msg.contains("allowed") || msg.contains("possible values") => "",
                ErrorKind::ArgumentConflict => ": allowed only one of the two",
                _ => ": allowed the arguments `--help` lists",
            };
            eprintln!("{msg}{hint}");
            return 2;
        }
    };
    let result = match cli.command {
        None => run::execute(default_run()),
        Some(Command::Run(a)) => run::execute(a),
        Some(Command::Scenes(a)) => scenes::execute(a),
        Some(Command::Events(a)) => events::execute(a),
        Some(Command::Accuracy(a)) => accuracy::execute(a),
        Some(Command::Stability(a)) => accuracy::stability(a),
        Some(Command::Bench(a)) => bench::execute(a),
        Some(Command::Sweep(a)) => sweep::execute(a),
        Some(Command::Table1(a)) => table1::execute(a),
        Some(Command::Signmap(a)) => signmap::execute(a),
        Some(Command::Figure(a)) => figure::execute(a),
        Some(Command::Golden(a)) => golden::execute(a),
        Some(Command::Checks(a)) => checks::execute(a),
        Some(Command::Separate(a)) => separate::execute(a),
    };
    match result {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("error: {}", one_line(&e.to_string()));
            e.exit_code()
        }
    }
}

/// An error message on one line: line breaks (from a value given by the user, a path, a
/// library's message) escaped.
pub(crate) fn one_line(s: &str) -> String {
    s.replace('\r', "\\r").replace('\n', "\\n")
}

/// Parse an argument that must be a finite number (clap's f64 parser accepts NaN and inf).
pub(crate) fn finite_f64(s: &str) -> Result<f64, String> {
    let v: f64 = s.trim().parse().map_err(|_| format!("`{s}` is not a number: allowed a finite number"))?;
    if v.is_finite() { Ok(v) } else { Err(format!("`{s}` is not finite: allowed a finite number")) }
}

/// Parse a seed: any integer 0..=2^64 − 1.
pub(crate) fn seed_u64(s: &str) -> Result<u64, String> {
    s.trim().parse::<u64>().map_err(|_| format!("`{s}`: allowed an integer in 0..={}", u64::MAX))
}

/// Parse an integer ≥ 1.
pub(crate) fn positive_u64(s: &str) -> Result<u64, String> {
    match s.trim().parse::<u64>() {
        Ok(v) if v >= 1 => Ok(v),
        _ => Err(format!("`{s}`: allowed an integer ≥ 1")),
    }
}
