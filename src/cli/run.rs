//! `ratchet run`: run a scene, print the drift table, write summary.json and blocks.csv.

use super::finite_f64;
use crate::checkpoint::{self, RunOptions};
use crate::error::{Error, Result};
use crate::observe::Observer;
use crate::observe::drift::Drift;
use crate::report::{Summary, write_atomic};
use crate::run::{Control, Ended, run_loop};
use crate::scene::{Scene, default_scene_name};
use crate::sim::World;
use clap::Args;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::{Arc, OnceLock};
use std::time::{Duration, Instant};

#[derive(Args, Debug, Default)]
pub struct RunArgs {
    /// Preset name (see `ratchet scenes`) or a scene file ending in .toml.
    #[arg(long, value_name = "NAME|FILE.toml")]
    pub scene: Option<String>,
    /// Number of steps (sets run.duration = steps × dt).
    #[arg(long, value_name = "N", value_parser = super::positive_u64, allow_hyphen_values = true)]
    pub steps: Option<u64>,
    /// Seed of the initial placement (run.seed).
    #[arg(long, value_name = "S", value_parser = super::seed_u64)]
    pub seed: Option<u64>,
    /// Drive amplitude A_d in simulation length units (drive.amplitude).
    #[arg(long, value_name = "A", value_parser = finite_f64, allow_hyphen_values = true)]
    pub amplitude: Option<f64>,
    /// Drive frequency in Hz, converted with the paper's time unit (drive.frequency_hz).
    #[arg(long, value_name = "F", value_parser = finite_f64, allow_hyphen_values = true)]
    pub frequency_hz: Option<f64>,
    /// Drive angular frequency in simulation units (drive.omega).
    #[arg(long, value_name = "W", value_parser = finite_f64, allow_hyphen_values = true, conflicts_with = "frequency_hz")]
    pub omega: Option<f64>,
    /// Time step (run.dt).
    #[arg(long, value_name = "DT", value_parser = finite_f64, allow_hyphen_values = true)]
    pub dt: Option<f64>,
    /// Transient discarded before measuring, in simulation time (run.transient).
    #[arg(long, value_name = "T", value_parser = finite_f64, allow_hyphen_values = true)]
    pub transient: Option<f64>,
    /// Set any scene field, PATH=VALUE (repeatable): e.g. --set model.wall_model=mirror
    /// --set base.tip_grains=false --set species.0.count=50 (VALUE read as TOML).
    #[arg(long = "set", value_name = "PATH=VALUE", value_parser = crate::analysis::sweep::parse_assignment)]
    pub set: Vec<(String, crate::analysis::sweep::SetValue)>,
    /// Output directory (default out/<scene name>).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// No progress bar and no table.
    #[arg(long)]
    pub quiet: bool,
    /// Detect launches, tip strikes and cell crossings: writes events.csv beside
    /// summary.json, and the counts into it.
    #[arg(long)]
    pub events: bool,
    /// Write a rerun recording of the run to FILE (.rrd; detects the events too).
    #[arg(long, value_name = "FILE")]
    pub rrd: Option<PathBuf>,
    /// Record a frame every K steps (default: every 0.1 time units, 20 steps at the default
    /// dt 0.005: 22 frames per drive period at 69 Hz).
    #[arg(long, value_name = "K", value_parser = super::positive_u64, allow_hyphen_values = true)]
    pub every: Option<u64>,
    /// Record only simulation times T0..T1 (simulation time units, 0 ≤ T0 < T1).
    #[arg(long, value_name = "T0..T1", value_parser = crate::record::Window::parse, allow_hyphen_values = true)]
    pub window: Option<crate::record::Window>,
    /// Write a checkpoint to DIR/checkpoint every N steps (replacing the previous one), and
    /// at an interruption (SIGINT, SIGTERM), for --resume.
    #[arg(long, value_name = "N", value_parser = super::positive_u64, allow_hyphen_values = true)]
    pub checkpoint_every: Option<u64>,
    /// Go on with the run saved in this checkpoint (scene and options from the file;
    /// outputs in its directory unless --out): bit-identical to a run never interrupted.
    #[arg(long, value_name = "FILE", allow_hyphen_values = true)]
    pub resume: Option<PathBuf>,
    /// Set by `ratchet events`: print the events as CSV on stdout instead of the table.
    #[arg(skip)]
    pub print_events: bool,
}

/// The scene after the command-line overrides, validated.
pub fn scene_from_args(a: &RunArgs) -> Result<Scene> {
    let mut s = Scene::load(a.scene.as_deref().unwrap_or(default_scene_name()))?;
    // --set first, so that the dedicated options (and --steps with the final dt) win.
    for (path, value) in &a.set {
        s = crate::analysis::sweep::set_value(&s, path, value.clone(), "--set")?;
    }
    if let Some(v) = a.seed {
        s.run.seed = v;
    }
    if let Some(v) = a.amplitude {
        s.drive.amplitude = v;
    }
    if let Some(v) = a.frequency_hz {
        s.drive.frequency_hz = Some(v);
        s.drive.omega = None;
    }
    if let Some(v) = a.omega {
        s.drive.omega = Some(v);
        s.drive.frequency_hz = None;
    }
    if let Some(v) = a.dt {
        s.run.dt = v;
    }
    if let Some(n) = a.steps {
        s.run.duration = n as f64 * s.run.dt;
    }
    if let Some(v) = a.transient {
        s.run.transient = Some(v);
    }
    s.validate()?;
    Ok(s)
}

/// The options of a run that the checkpoint keeps, from the command line.
fn options_of(a: &RunArgs) -> RunOptions {
    RunOptions {
        events: a.events || a.print_events,
        rrd: a.rrd.as_ref().map(|p| p.display().to_string()),
        every: a.every,
        window: a.window.map(|w| (w.t0, w.t1)),
        checkpoint_every: a.checkpoint_every,
    }
}

/// With --resume the scene and the observers come from the checkpoint: refuse the options
/// that would change them.
fn refuse_with_resume(a: &RunArgs) -> Result<()> {
    let given: [(&str, Option<String>); 12] = [
        ("--scene", a.scene.clone()),
        ("--set", a.set.first().map(|(p, _)| p.clone())),
        ("--steps", a.steps.map(|v| v.to_string())),
        ("--seed", a.seed.map(|v| v.to_string())),
        ("--amplitude", a.amplitude.map(|v| v.to_string())),
        ("--frequency-hz", a.frequency_hz.map(|v| v.to_string())),
        ("--omega", a.omega.map(|v| v.to_string())),
        ("--dt", a.dt.map(|v| v.to_string())),
        ("--transient", a.transient.map(|v| v.to_string())),
        ("--events", a.events.then(|| "given".to_string())),
        ("--every", a.every.map(|v| v.to_string())),
        ("--window", a.window.map(|w| format!("{}..{}", w.t0, w.t1))),
    ];
    match given.into_iter().find_map(|(name, v)| v.map(|v| (name, v))) {
        Some((name, v)) => Err(Error::input(
            name,
            v,
            "only without --resume (the scene and the run's options come from the checkpoint)",
        )),
        None => Ok(()),
    }
}

/// The resumed recording's file: `NAME.from-STEP.rrd` beside the original `NAME.rrd`.
pub fn segment_path(rrd: &Path, step: u64) -> PathBuf {
    let stem = rrd.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let name = match rrd.extension() {
        Some(ext) => format!("{stem}.from-{step}.{}", ext.to_string_lossy()),
        None => format!("{stem}.from-{step}"),
    };
    rrd.with_file_name(name)
}

fn remove_stale(p: &Path) -> Result<()> {
    for q in [p.to_path_buf(), checkpoint::tmp_path(p)] {
        if q.exists() {
            std::fs::remove_file(&q).map_err(|e| Error::io(&q, e))?;
        }
    }
    Ok(())
}

pub fn execute(a: RunArgs) -> Result<()> {
    // From here on SIGINT/SIGTERM only set the flag: the run stops at a step boundary.
    let stop = stop_flag();
    let resumed = match &a.resume {
        Some(path) => {
            refuse_with_resume(&a)?;
            let ck = checkpoint::read(path)?;
            if a.rrd.is_some() && ck.options.rrd.is_none() {
                return Err(Error::input(
                    "--rrd",
                    a.rrd.as_ref().unwrap().display(),
                    "only when resuming a run that recorded (this checkpoint's run did not)",
                ));
            }
            if a.print_events && !ck.options.events {
                return Err(Error::input("--resume", path.display(), "a checkpoint of a run that detected events"));
            }
            Some(ck)
        }
        None => None,
    };
    let (scene, mut options) = match &resumed {
        Some(ck) => (ck.scene.clone(), ck.options.clone()),
        None => (scene_from_args(&a)?, options_of(&a)),
    };
    if a.checkpoint_every.is_some() {
        options.checkpoint_every = a.checkpoint_every;
    }
    let out = match (&a.out, &a.resume) {
        (Some(o), _) => o.clone(),
        (None, Some(ck)) => ck.parent().filter(|d| !d.as_os_str().is_empty()).map_or_else(|| PathBuf::from("."), Path::to_path_buf),
        (None, None) => PathBuf::from("out").join(&scene.name),
    };
    let summary_path = out.join("summary.json");
    let blocks_path = out.join("blocks.csv");
    let events_path = out.join("events.csv");
    let ck_path = out.join(checkpoint::FILE_NAME);
    // The recording: the run's own file, or a new segment of it when resuming.
    let rrd = match (&resumed, &options.rrd) {
        (_, None) => None,
        (None, Some(p)) => Some(PathBuf::from(p)),
        (Some(ck), Some(p)) => Some(a.rrd.clone().unwrap_or_else(|| segment_path(Path::new(p), ck.step))),
    };
    let observer_args = RunArgs {
        events: options.events,
        rrd: rrd.clone(),
        every: options.every,
        window: options.window.map(|(t0, t1)| crate::record::Window { t0, t1 }),
        print_events: a.print_events,
        ..RunArgs::default()
    };
    let mut extras = super::record::Extras::new(&observer_args, &scene)?;
    // (After the recording options are checked: a refused run leaves no output directory.)
    std::fs::create_dir_all(&out).map_err(|e| Error::io(&out, e))?;
    let start = Instant::now();
    let prior_wall = resumed.as_ref().map_or(0.0, |ck| ck.wall_seconds);
    // Never leave the outputs of an earlier run beside this one.
    let mut stale = vec![summary_path.clone(), blocks_path.clone(), events_path.clone()];
    stale.extend(rrd.clone());
    if resumed.is_none() {
        stale.push(ck_path.clone());
    }
    for p in &stale {
        remove_stale(p)?;
    }
    let begun = match &resumed {
        Some(ck) => Ok(ck.restore(&mut extras.observers())?),
        None => crate::run::start_run(&scene, &mut extras.observers()),
    };
    let bar = progress_bar(a.quiet, scene.steps());
    let mut state = None;
    let result = begun.and_then(|(mut world, mut drift)| {
        if let Some(ck) = &resumed {
            bar.set_position(ck.step);
        }
        let mut save = |w: &World, d: &Drift, obs: &[&mut dyn Observer]| -> Result<()> {
            let bytes = checkpoint::encode(&scene, &options, prior_wall + start.elapsed().as_secs_f64(), w, d, obs);
            checkpoint::write(&ck_path, &bytes)
        };
        let ended = {
            let mut ctl =
                Control { stop: Some(stop), checkpoint_every: options.checkpoint_every, checkpoint: Some(&mut save) };
            run_loop(&mut world, &mut drift, &mut extras.observers(), &mut ctl, |step, _| bar.set_position(step))
        };
        let saved = match ended {
            Ok(Ended::Interrupted) if options.checkpoint_every.is_some() => {
                save(&world, &drift, &extras.observers())?;
                true
            }
            _ => false,
        };
        state = Some((world, drift, saved));
        ended
    });
    bar.finish_and_clear();
    let found = extras.finish()?;
    let wall = Duration::from_secs_f64(prior_wall + start.elapsed().as_secs_f64());
    match (result, state) {
        (Ok(Ended::Finished), Some((world, drift, _))) => {
            let mut summary = Summary::complete(&world, &drift, wall);
            write_atomic(&blocks_path, &summary.blocks_csv(&drift))?;
            if let Some(f) = &found {
                write_atomic(&events_path, &f.csv)?;
                summary.events = Some(f.counts.clone());
            }
            write_atomic(&summary_path, &summary.to_json())?;
            if a.print_events {
                print!("{}", found.map(|f| f.csv).unwrap_or_default());
            } else if !a.quiet {
                println!("{}", summary.table());
                println!("wrote {} and {}", summary_path.display(), blocks_path.display());
            }
            Ok(())
        }
        (Ok(_), Some((world, _, saved))) => {
            // Interrupted: a summary that says so, with the step reached and no results.
            let e = Error::Interrupted { step: world.step };
            let mut s = Summary::unfinished(&scene, "interrupted", world.step, &e);
            s.state_hash = format!("{:016x}", world.state_hash());
            s.backstops = world.backstops;
            s.wall_seconds = wall.as_secs_f64();
            write_atomic(&summary_path, &s.to_json())?;
            if saved {
                eprintln!(
                    "checkpoint of step {} in {}: go on with `ratchet run --resume {}`",
                    world.step,
                    ck_path.display(),
                    ck_path.display()
                );
            }
            Err(e)
        }
        (Ok(_), None) => unreachable!("a run that ended without error keeps its state"),
        (Err(e), _) => {
            let step = match &e {
                Error::BlowUp { step, .. } | Error::Interrupted { step } => *step,
                _ => 0,
            };
            let status = if matches!(e, Error::Interrupted { .. }) { "interrupted" } else { "failed" };
            let s = Summary::unfinished(&scene, status, step, &e);
            write_atomic(&summary_path, &s.to_json())?;
            Err(e)
        }
    }
}

/// The flag SIGINT and SIGTERM set (installed once per process; cleared for each run). A
/// second signal while the first is being handled ends the process at once (exit 130).
fn stop_flag() -> &'static AtomicBool {
    static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();
    let f = FLAG.get_or_init(|| {
        let f = Arc::new(AtomicBool::new(false));
        #[cfg(unix)]
        for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
            // Registered first: exits if the flag is already set when the signal comes.
            let _ = signal_hook::flag::register_conditional_shutdown(sig, 130, Arc::clone(&f));
            let _ = signal_hook::flag::register(sig, Arc::clone(&f));
        }
        f
    });
    f.store(false, std::sync::atomic::Ordering::SeqCst);
    f
}

pub(crate) fn progress_bar(quiet: bool, total: u64) -> indicatif::ProgressBar {
    progress_bar_of(quiet, total, "steps")
}

/// A progress bar on stderr counting `unit`s (hidden when quiet or not a terminal).
pub(crate) fn progress_bar_of(quiet: bool, total: u64, unit: &str) -> indicatif::ProgressBar {
    if quiet {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::with_draw_target(Some(total), indicatif::ProgressDrawTarget::stderr_with_hz(4));
    bar.set_style(
        indicatif::ProgressStyle::with_template(&format!(
            "{{elapsed_precise}} [{{bar:40}}] {{pos}}/{{len}} {unit} ({{per_sec}}, eta {{eta}})"
        ))
        .expect("valid template")
        .progress_chars("=> "),
    );
    bar
}
