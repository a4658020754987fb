//! The observers `ratchet run` adds on request: `--events` (the event detector) and
//! `--rrd FILE [--every K] [--window T0..T1]` (the rerun recorder, which detects events too).
//! Without either, a run has no extra observer at all.

use super::run::RunArgs;
use crate::error::{Error, Result};
use crate::observe::events::{EventCounts, Events};
use crate::observe::{Observer, OnFirst};
use crate::record::{RecordOptions, default_every};
use crate::scene::Scene;

/// What the extra observers found: event counts and the events as CSV.
pub struct Found {
    pub counts: EventCounts,
    pub csv: String,
}

pub struct Extras {
    #[cfg(feature = "rerun")]
    recorder: Option<crate::record::Recorder<crate::record::rerun::RerunSink>>,
    events: Option<OnFirst<Events>>,
}

impl Extras {
    /// The observers the options ask for, after checking them against the scene.
    pub fn new(a: &RunArgs, scene: &Scene) -> Result<Extras> {
        if a.rrd.is_none() {
            if let Some(k) = a.every {
                return Err(Error::input("--every", k, "only with --rrd FILE"));
            }
            if let Some(w) = a.window {
                return Err(Error::input("--window", format!("{}..{}", w.t0, w.t1), "only with --rrd FILE"));
            }
        }
        let opts = RecordOptions { every: a.every.unwrap_or_else(|| default_every(scene.run.dt)), window: a.window };
        if let Some(w) = a.window {
            let d = scene.run.duration;
            if w.t0 >= d {
                return Err(Error::input(
                    "--window",
                    format!("{}..{}", w.t0, w.t1),
                    format!("T0..T1 with 0 ≤ T0 < T1 and T0 < the run's duration {d}"),
                ));
            }
        }
        let want_events = a.events || a.print_events;
        let mut x = Extras {
            #[cfg(feature = "rerun")]
            recorder: None,
            events: None,
        };
        match &a.rrd {
            #[cfg(feature = "rerun")]
            Some(path) => {
                if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
                    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
                }
                let sink = crate::record::rerun::RerunSink::new(path);
                x.recorder = Some(crate::record::Recorder::new(sink, opts));
            }
            #[cfg(not(feature = "rerun"))]
            Some(path) => {
                return Err(Error::input(
                    "--rrd",
                    path.display(),
                    "a file, in a build with the `rerun` cargo feature (this one has it off)",
                ));
            }
            None => {
                let _ = opts;
                if want_events {
                    x.events = Some(OnFirst::new(Events::new, true));
                }
            }
        }
        Ok(x)
    }

    /// The observers, for [`crate::run::simulate`].
    pub fn observers(&mut self) -> Vec<&mut dyn Observer> {
        let mut v: Vec<&mut dyn Observer> = Vec::new();
        #[cfg(feature = "rerun")]
        if let Some(r) = self.recorder.as_mut() {
            v.push(r);
        }
        if let Some(e) = self.events.as_mut() {
            v.push(e);
        }
        v
    }

    /// Close the recording (also after a failed run: what was recorded is kept) and return
    /// the events, if any observer detected them.
    pub fn finish(&mut self) -> Result<Option<Found>> {
        #[cfg(feature = "rerun")]
        if let Some(r) = self.recorder.as_mut() {
            r.finish()?;
            return Ok(r.events().zip(r.events_csv()).map(|(e, csv)| Found { counts: e.counts(), csv }));
        }
        if let Some(e) = self.events.as_mut().and_then(|o| o.inner.as_mut()) {
            e.finish();
            return Ok(Some(Found { counts: e.counts(), csv: e.csv() }));
        }
        Ok(None)
    }
}
