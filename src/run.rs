//! Running a scene: the step loop with its observers, progress reporting, and the summary.

use crate::error::Result;
use crate::observe::Observer;
use crate::observe::drift::Drift;
use crate::report::Summary;
use crate::scene::Scene;
use crate::sim::World;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// A finished run.
pub struct Finished {
    pub world: World,
    pub drift: Drift,
    pub wall: Duration,
}

impl Finished {
    pub fn summary(&self) -> Summary {
        Summary::complete(&self.world, &self.drift, self.wall)
    }
}

/// How often the progress callback is called: about every 1/200 of the run.
fn progress_every(total: u64) -> u64 {
    (total / 200).max(1)
}

/// Run a scene to its end. `extra` observers see the world after every step; `progress`
/// gets (step, total) now and then.
pub fn simulate(
    scene: &Scene,
    extra: &mut [&mut dyn Observer],
    progress: impl FnMut(u64, u64),
) -> Result<Finished> {
    let start = Instant::now();
    let (mut world, mut drift) = start_run(scene, extra)?;
    run_loop(&mut world, &mut drift, extra, &mut Control::default(), progress)?;
    Ok(Finished { world, drift, wall: start.elapsed() })
}

/// The world of a scene at step 0 with its drift observer, both (and `extra`) having
/// observed the initial state, as [`run_loop`] expects.
pub fn start_run(scene: &Scene, extra: &mut [&mut dyn Observer]) -> Result<(World, Drift)> {
    let world = World::new(scene)?;
    let mut drift = Drift::new(&world);
    drift.observe(&world);
    for o in extra.iter_mut() {
        o.observe_after(&world, &drift);
    }
    Ok((world, drift))
}

/// What a checkpoint callback gets: the world, the drift observer and the extra observers.
pub type CheckpointFn<'a> = dyn FnMut(&World, &Drift, &[&mut dyn Observer]) -> Result<()> + 'a;

/// What the step loop does besides stepping and observing.
#[derive(Default)]
pub struct Control<'a> {
    /// Stop at the next step boundary once this is true (set by a signal handler).
    pub stop: Option<&'a AtomicBool>,
    /// Call `checkpoint` after every step that is a multiple of this, before the last.
    pub checkpoint_every: Option<u64>,
    pub checkpoint: Option<&'a mut CheckpointFn<'a>>,
}

/// How [`run_loop`] ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ended {
    /// The world reached the scene's last step.
    Finished,
    /// `Control::stop` was set: the world stopped after a whole step, before the end.
    Interrupted,
}

/// Step `world` from wherever it is (step 0, or a restored checkpoint) to the scene's end,
/// observing after every step. Observers must already have seen the current step.
pub fn run_loop(
    world: &mut World,
    drift: &mut Drift,
    extra: &mut [&mut dyn Observer],
    ctl: &mut Control,
    mut progress: impl FnMut(u64, u64),
) -> Result<Ended> {
    world.track_contacts = extra.iter().any(|o| o.wants_contacts());
    let total = world.scene.steps();
    let every = progress_every(total);
    while world.step < total {
        if ctl.stop.is_some_and(|s| s.load(Ordering::Relaxed)) {
            return Ok(Ended::Interrupted);
        }
        world.step()?;
        drift.observe(world);
        for o in extra.iter_mut() {
            o.observe_after(world, drift);
        }
        if world.step % every == 0 {
            progress(world.step, total);
        }
        if let (Some(n), Some(save)) = (ctl.checkpoint_every, ctl.checkpoint.as_mut())
            && world.step % n == 0
            && world.step < total
        {
            save(world, drift, extra)?;
        }
    }
    Ok(Ended::Finished)
}
