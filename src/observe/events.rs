//! Mechanism events detected in the core, without any visualisation: launches (a grain leaves
//! contact with the base), tip strikes (a sub-grain hits a tooth tip) and cell crossings.
//!
//! [`Events`] is an [`Observer`] that asks for the base-contact bookkeeping
//! (`World::touch`), so a run pays for it only when events are asked for. The definitions
//! (docs/MODEL.md, "Events"):
//!
//! - **Launch**: a grain that touched the base (a face, a tip or a tip grain) in one step and
//!   touches it no more in the next; confirmed once it has stayed off the base for
//!   [`EventParams::min_flight`] (shorter separations are chatter inside one contact and are
//!   not launches). The event's time is the last step of contact; it carries the grain's
//!   centre-of-mass velocity at the first step off the base.
//! - **Tip strike**: a contact of one sub-grain with one tip (the tip vertex of the virtual
//!   wall or the tip grain there) that starts after at least [`EventParams::strike_gap`]
//!   without that contact. Reported when the contact ends, with its start time, the sub-grain
//!   (0..n along the axis), the tip (0..N_s), the impact speed (normal speed into the tip at
//!   the first step of contact), the peak torque about the grain's centre (signed, largest
//!   magnitude) and the angular impulse ∫τ dt the tip gave during the contact.
//! - **Cell crossing**: the grain's unwrapped centre of mass passes a tip's x (checked every
//!   0.01 time units, as the drift's crossings): one event per tip passed, left or right.

use super::Observer;
use crate::sim::World;
use super::drift::Drift;
use super::range_filter::RangeFilter;
use crate::sim::bits;
use crate::sim::world::TipContact;
use serde::Serialize;
use std::fmt::Write as _;

/// Thresholds of the event detector.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EventParams {
    /// Time off the base that makes a separation a launch (default 0.1 time units).
    pub min_flight: f64,
    /// Time without contact that separates two strikes of the same sub-grain on the same tip
    /// (default 0.01 time units).
    pub strike_gap: f64,
}

impl Default for EventParams {
    fn default() -> Self {
        Self { min_flight: 0.1, strike_gap: 0.01 }
    }
}

/// What happened.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EventKind {
    /// The grain left the base with this centre-of-mass velocity.
    Launch { vx: f64, vy: f64 },
    /// Sub-grain `sub` (0..n along the axis) struck tip `tip` (0..N_s).
    TipStrike { sub: u8, tip: i64, speed: f64, torque: f64, angular_impulse: f64 },
    /// The centre of mass crossed tip `tip` (0..N_s) to the right or to the left.
    Crossing { right: bool, tip: i64 },
}

/// One event, at a step of the run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Event {
    pub step: u64,
    pub time: f64,
    pub grain: u32,
    pub species: u8,
    pub kind: EventKind,
}

impl Event {
    pub fn kind_name(&self) -> &'static str {
        match self.kind {
            EventKind::Launch { .. } => "launch",
            EventKind::TipStrike { .. } => "tip_strike",
            EventKind::Crossing { right: true, .. } => "crossing_right",
            EventKind::Crossing { right: false, .. } => "crossing_left",
        }
    }

    /// One line for a log: "t = 12.345 launch grain 3 (dimer) vy = 0.81".
    pub fn describe(&self, species_names: &[String]) -> String {
        let sp = species_names.get(self.species as usize).map(String::as_str).unwrap_or("?");
        // One string written in place (this runs for every recorded event).
        let mut s = String::with_capacity(112);
        let _ = write!(s, "t = {:.3} grain {} ({sp})", self.time, self.grain);
        let _ = match self.kind {
            EventKind::Launch { vx, vy } => write!(s, ": launch, v = ({vx:+.3}, {vy:+.3})"),
            EventKind::TipStrike { sub, tip, speed, torque, angular_impulse } => write!(
                s,
                ": sub-grain {sub} strikes tip {tip} at {speed:.3}, peak torque {torque:+.4}, \
                 angular impulse {angular_impulse:+.4}"
            ),
            EventKind::Crossing { right, tip } => {
                write!(s, ": crosses tip {tip} to the {}", if right { "right" } else { "left" })
            }
        };
        s
    }
}

/// Event counts, per species and in total (what summary.json holds).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct EventCounts {
    pub launches: u64,
    pub tip_strikes: u64,
    pub crossings_left: u64,
    pub crossings_right: u64,
    /// The same counts per species, in scene order.
    pub species: Vec<SpeciesEventCounts>,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct SpeciesEventCounts {
    pub n: usize,
    pub launches: u64,
    pub tip_strikes: u64,
    pub crossings_left: u64,
    pub crossings_right: u64,
}

/// An open contact of one sub-grain with one tip.
#[derive(Clone, Copy, Debug)]
struct Strike {
    sub: u32,
    tip: i64,
    grain: u32,
    start: u64,
    last: u64,
    speed: f64,
    torque: f64,
    impulse: f64,
}

/// A new strike from its first contact.
fn fresh(c: &TipContact, step: u64, dt: f64) -> Strike {
    Strike {
        sub: c.sub,
        tip: c.tip,
        grain: c.grain,
        start: step,
        last: step,
        speed: c.speed,
        torque: c.torque,
        impulse: c.torque * dt,
    }
}

/// A strike continued by one more contact: in a later step, or a second contact of the same
/// pair in this step (the tip vertex and the tip grain both push).
fn absorb(s: &mut Strike, c: &TipContact, step: u64, dt: f64) {
    s.impulse += c.torque * dt;
    if c.torque.abs() > s.torque.abs() {
        s.torque = c.torque;
    }
    if s.start == step {
        s.speed = s.speed.max(c.speed);
    }
    s.last = step;
}

/// A change of a grain's base contact at a step: (grain, touching now, vx, vy at the step).
pub type TouchChange = (u32, bool, f64, f64);
/// A grain's move to another cell at a crossing check: (grain, old cell, new cell).
pub type CellMove = (u32, i64, i64);

/// The half of the detector that reads the world's arrays at every step: which grains
/// changed their base contact (with their velocity then) and which changed cell. What it
/// finds is all the other half (`Events::apply`) needs, so a recorder can run that half on
/// another thread from a log of these.
#[derive(Clone, Debug, Default)]
pub(crate) struct EventFeed {
    crossing_stride: u64,
    /// No crossing check before this step (derived, not saved: a division per step saved).
    next_check: u64,
    /// Grains touching at the last step, as `BaseTouch::touching` (one bit each).
    touching: Vec<u64>,
    cell: Vec<i64>,
    /// The x range [lo, hi) of each grain's cell (a little narrower, so that no rounding
    /// hides a crossing).
    bounds: Vec<(f64, f64)>,
    /// The pre-filter of the crossing check (derived from `bounds`, not saved).
    fast: RangeFilter,
    /// Scratch: the grains the pre-filter flagged.
    flagged: Vec<u32>,
    started: bool,
    /// Whether the last check took the drift observer's (see `follow`), and the count of
    /// its checks then (not saved: a resumed detector checks for itself until it is in step
    /// again).
    following: bool,
    consumed: u64,
    /// Crossing checks taken from the drift observer so far (diagnostics, tests).
    followed_checks: u64,
}

/// The event detector (an [`Observer`]).
#[derive(Clone, Debug)]
pub struct Events {
    pub params: EventParams,
    /// Every event so far, in the order detected (launches appear `min_flight` after their
    /// time, strikes when they end: sort by step for a time-ordered list, as [`Events::csv`]
    /// does).
    pub list: Vec<Event>,
    species: Vec<u8>,
    species_n: Vec<usize>,
    first_sub: Vec<u32>,
    teeth: i64,
    dt: f64,
    flight_steps: u64,
    gap_steps: u64,
    /// Grains off the base since a step of contact, with their velocity at the first step
    /// off, while a launch is being confirmed: (grain, last step of contact, vx, vy).
    pending: Vec<(u32, u64, f64, f64)>,
    open: Vec<Strike>,
    /// Scratch: strikes begun this step, with their places in `open`.
    fresh_at: Vec<(usize, Strike)>,
    feed: EventFeed,
    /// Scratch: what the feed found this step.
    changes: Vec<TouchChange>,
    moves: Vec<CellMove>,
}

/// The x range of the cell containing x, shrunk by 1e-9 on both sides (a grain found outside
/// it is looked up with `Profile::cell_of`, which decides).
fn cell_range(p: &crate::model::base::Profile, x: f64) -> (f64, f64) {
    let w = p.tooth_width;
    // Tips sit at (k + a) w, or at (k − a) w on a reversed base; cells of a flat base start at
    // multiples of w.
    let a = if p.is_flat() { 0.0 } else if p.reversed { -p.asymmetry } else { p.asymmetry };
    let lo = ((x / w - a).floor() + a) * w;
    (lo + 1e-9, lo + w - 1e-9)
}

impl Events {
    pub fn new(world: &World) -> Self {
        Self::with_params(world, EventParams::default())
    }

    pub fn with_params(world: &World, params: EventParams) -> Self {
        let dt = world.dt;
        Events {
            params,
            list: Vec::new(),
            species: world.grains.species.clone(),
            species_n: world.scene.species.iter().map(|s| s.n).collect(),
            first_sub: world.grains.first.clone(),
            teeth: world.scene.base.teeth as i64,
            dt,
            flight_steps: ((params.min_flight / dt).round() as u64).max(1),
            gap_steps: ((params.strike_gap / dt).round() as u64).max(1),
            pending: Vec::new(),
            open: Vec::new(),
            fresh_at: Vec::new(),
            feed: EventFeed::new(world),
            changes: Vec::new(),
            moves: Vec::new(),
        }
    }

    /// Crossing checks taken from the drift observer so far (diagnostics, tests).
    pub fn followed_checks(&self) -> u64 {
        self.feed.followed_checks
    }

    /// Take the feed out (a recorder keeps it on the simulation's thread and gives the rest
    /// to its worker); [`Events::put_feed`] puts it back.
    pub(crate) fn take_feed(&mut self) -> EventFeed {
        std::mem::take(&mut self.feed)
    }

    pub(crate) fn put_feed(&mut self, feed: EventFeed) {
        self.feed = feed;
    }

    fn push(&mut self, step: u64, grain: u32, kind: EventKind) {
        self.list.push(Event {
            step,
            time: step as f64 * self.dt,
            grain,
            species: self.species[grain as usize],
            kind,
        });
    }

    fn close_strike(&mut self, s: Strike) {
        let sub = s.sub - self.first_sub[s.grain as usize];
        let kind = EventKind::TipStrike {
            sub: sub as u8,
            tip: s.tip.rem_euclid(self.teeth.max(1)),
            speed: s.speed,
            torque: s.torque,
            angular_impulse: s.impulse,
        };
        self.push(s.start, s.grain, kind);
    }

    /// Emit what is still open at the end of a run: strikes in progress (ended by the run's
    /// end). Pending launches are dropped: the grain has not been off the base for
    /// `min_flight` yet.
    pub fn finish(&mut self) {
        let open = std::mem::take(&mut self.open);
        for s in open {
            self.close_strike(s);
        }
    }

    /// Counts per kind and species.
    pub fn counts(&self) -> EventCounts {
        let mut c = EventCounts {
            species: self.species_n.iter().map(|&n| SpeciesEventCounts { n, ..Default::default() }).collect(),
            ..Default::default()
        };
        for e in &self.list {
            let s = &mut c.species[e.species as usize];
            match e.kind {
                EventKind::Launch { .. } => {
                    c.launches += 1;
                    s.launches += 1;
                }
                EventKind::TipStrike { .. } => {
                    c.tip_strikes += 1;
                    s.tip_strikes += 1;
                }
                EventKind::Crossing { right: true, .. } => {
                    c.crossings_right += 1;
                    s.crossings_right += 1;
                }
                EventKind::Crossing { right: false, .. } => {
                    c.crossings_left += 1;
                    s.crossings_left += 1;
                }
            }
        }
        c
    }

    /// Events per species' n (the CSV's n column).
    pub fn species_n(&self) -> &[usize] {
        &self.species_n
    }

    /// The events as CSV, sorted by step (stable: same-step events keep detection order).
    pub fn csv(&self) -> String {
        events_csv(&self.list, &self.species_n)
    }
}

/// CSV of events (header and one row each, sorted by step): kind, step, time (simulation
/// units), time_s (seconds), grain, species (index), n, then the kind's fields, empty where
/// they do not apply.
pub fn events_csv(events: &[Event], species_n: &[usize]) -> String {
    let mut sorted: Vec<&Event> = events.iter().collect();
    sorted.sort_by_key(|e| e.step);
    let mut out = String::from(EVENTS_CSV_HEADER);
    for e in sorted {
        write_csv_row(&mut out, e, species_n);
    }
    out
}

/// The header line of [`events_csv`].
pub const EVENTS_CSV_HEADER: &str = "kind,step,time,time_s,grain,species,n,sub,tip,speed,torque,angular_impulse,vx,vy\n";

/// One row of [`events_csv`] (with its newline) appended to `out`.
pub fn write_csv_row(out: &mut String, e: &Event, species_n: &[usize]) {
    let n = species_n.get(e.species as usize).copied().unwrap_or(0);
    let _ = write!(
        out,
        "{},{},{},{:.6e},{},{},{}",
        e.kind_name(),
        e.step,
        e.time,
        crate::units::to_seconds(e.time),
        e.grain,
        e.species,
        n
    );
    let _ = match e.kind {
        EventKind::Launch { vx, vy } => writeln!(out, ",,,,,,{vx:.6e},{vy:.6e}"),
        EventKind::TipStrike { sub, tip, speed, torque, angular_impulse } => {
            writeln!(out, ",{sub},{tip},{speed:.6e},{torque:.6e},{angular_impulse:.6e},,")
        }
        EventKind::Crossing { tip, .. } => writeln!(out, ",,{tip},,,,,"),
    };
}

/// [`events_csv`] built as the events come: rows formatted in detection order, put in step
/// order (stable) when the text is asked for.
#[derive(Clone, Debug, Default)]
pub struct CsvRows {
    text: String,
    /// (step, start of the row in `text`) of every row, in detection order.
    rows: Vec<(u64, usize)>,
}

impl CsvRows {
    /// Format the events of `list` not formatted yet.
    pub fn extend(&mut self, list: &[Event], species_n: &[usize]) {
        for e in &list[self.rows.len().min(list.len())..] {
            self.rows.push((e.step, self.text.len()));
            write_csv_row(&mut self.text, e, species_n);
        }
    }

    /// Rows formatted so far.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// The CSV of the rows so far: what [`events_csv`] gives for the same list.
    pub fn csv(&self) -> String {
        let mut order: Vec<usize> = (0..self.rows.len()).collect();
        order.sort_by_key(|&i| self.rows[i].0);
        let mut out = String::with_capacity(EVENTS_CSV_HEADER.len() + self.text.len());
        out.push_str(EVENTS_CSV_HEADER);
        for i in order {
            let end = self.rows.get(i + 1).map_or(self.text.len(), |r| r.1);
            out.push_str(&self.text[self.rows[i].1..end]);
        }
        out
    }
}

impl EventFeed {
    pub(crate) fn new(world: &World) -> Self {
        EventFeed {
            crossing_stride: super::drift::crossing_stride(world.dt),
            touching: vec![0; bits::words(world.grains.len())],
            ..Default::default()
        }
    }

    /// Refresh the crossing pre-filter of grain g from its `bounds` and current image.
    fn set_fast(&mut self, world: &World, g: usize) {
        self.fast.set(g, self.bounds[g], world.grains.image[g], world.width());
    }

    fn set_all_fast(&mut self, world: &World) {
        self.fast.resize(self.bounds.len());
        for g in 0..self.bounds.len() {
            self.set_fast(world, g);
        }
    }

    /// What changed at this step (appended to `changes` and `moves`, in the order found);
    /// `drift` is the run's drift observer, which has seen this step.
    pub(crate) fn gather(&mut self, world: &World, drift: Option<&Drift>, changes: &mut Vec<TouchChange>, moves: &mut Vec<CellMove>) {
        let step = world.step;
        let w = world.width();
        if !self.started {
            self.started = true;
            self.cell = (0..world.grains.len())
                .map(|g| world.profile.cell_of(world.grains.x_unwrapped(g, w)))
                .collect();
            self.bounds = (0..world.grains.len())
                .map(|g| cell_range(&world.profile, world.grains.x_unwrapped(g, w)))
                .collect();
            self.set_all_fast(world);
        }
        // Launches: only grains whose contact state changed.
        let touch = &world.touch.touching;
        if touch.len() == self.touching.len() {
            for (k, (&now, was)) in touch.iter().zip(self.touching.iter_mut()).enumerate() {
                let mut changed = now ^ *was;
                *was = now;
                while changed != 0 {
                    let bit = changed.trailing_zeros() as usize;
                    changed &= changed - 1;
                    let g = 64 * k + bit;
                    changes.push((g as u32, now >> bit & 1 == 1, world.grains.vx[g], world.grains.vy[g]));
                }
            }
        }
        // Crossings: a grain still inside its cell's x range has crossed nothing.
        // The drift observer's check of this very step is taken when it is in step with ours.
        let check = step >= self.next_check && {
            let stride = self.crossing_stride;
            self.next_check = step - step % stride + stride;
            step.is_multiple_of(stride)
        };
        if check && !drift.is_some_and(|d| self.follow(world, d, moves)) {
            self.following = false;
            if !self.fast.covers(self.bounds.len()) {
                self.set_all_fast(world);
            }
            // Only the grains the pre-filter flags: any other is inside its cell's range at
            // the image the range was set for (the exact test would do nothing for it).
            let mut flagged = std::mem::take(&mut self.flagged);
            self.fast.flagged_into(&world.grains.x, &world.grains.image, &mut flagged);
            for &g in &flagged {
                let g = g as usize;
                let x = world.grains.x_unwrapped(g, w);
                let (lo, hi) = self.bounds[g];
                if x >= lo && x < hi {
                    if world.grains.image[g] != self.fast.image(g) {
                        self.set_fast(world, g);
                    }
                    continue;
                }
                let c = world.profile.cell_of(x);
                let old = self.cell[g];
                self.bounds[g] = cell_range(&world.profile, x);
                self.set_fast(world, g);
                if c != old {
                    moves.push((g as u32, old, c));
                    self.cell[g] = c;
                }
            }
            self.flagged = flagged;
        }
    }

    /// Take this step's crossings from the drift observer's check of the same step, if it
    /// checked at this step, at our stride, and its cells before the check were ours (it
    /// checks the same cells, so both see the same changes; ours are kept in step with its
    /// every check from then on). Returns false, having changed nothing, otherwise.
    fn follow(&mut self, world: &World, d: &Drift, moves: &mut Vec<CellMove>) -> bool {
        let step = world.step;
        let n = self.cell.len();
        if d.checked_at != Some(step) || d.stride() != self.crossing_stride || d.cells().len() != n || !self.started {
            return false;
        }
        if !(self.following && d.checks == self.consumed + 1) {
            // In step only if the drift's cells before this check (its changes undone) are ours.
            let mut moves = d.moves.iter().peekable();
            for (g, (&now, &ours)) in d.cells().iter().zip(&self.cell).enumerate() {
                let before = moves.next_if(|m| m.0 as usize == g).map_or(now, |m| m.1);
                if before != ours {
                    return false;
                }
            }
        }
        let w = world.width();
        for &(g, old, c) in &d.moves {
            let g = g as usize;
            debug_assert_eq!(self.cell[g], old);
            // Our pre-filter's range follows, as our own check would have set it.
            self.bounds[g] = cell_range(&world.profile, world.grains.x_unwrapped(g, w));
            if self.fast.covers(n) {
                self.set_fast(world, g);
            }
            moves.push((g as u32, old, c));
            self.cell[g] = c;
        }
        self.following = true;
        self.consumed = d.checks;
        self.followed_checks += 1;
        true
    }
}

impl Events {
    /// One step of detection; `drift` is the run's drift observer, which has seen this step.
    fn observe_with(&mut self, world: &World, drift: Option<&Drift>) {
        let (mut changes, mut moves) = (std::mem::take(&mut self.changes), std::mem::take(&mut self.moves));
        changes.clear();
        moves.clear();
        self.feed.gather(world, drift, &mut changes, &mut moves);
        self.apply(world.step, &changes, &world.touch.tips, &moves);
        (self.changes, self.moves) = (changes, moves);
    }

    /// The events of one step from what the feed found at it ([`EventFeed::gather`]) and the
    /// step's tip contacts (`BaseTouch::tips`). Steps must come in order, every one of them.
    pub(crate) fn apply(&mut self, step: u64, changes: &[TouchChange], tips: &[TipContact], moves: &[CellMove]) {
        // Launches: a grain back on the base is no longer pending; one that left it is.
        for &(g, now, vx, vy) in changes {
            if now {
                self.pending.retain(|p| p.0 != g);
            } else {
                self.pending.push((g, step - 1, vx, vy));
            }
        }
        if !self.pending.is_empty() {
            let flight = self.flight_steps;
            let mut k = 0;
            while k < self.pending.len() {
                let (g, s0, vx, vy) = self.pending[k];
                if step - s0 >= flight {
                    self.pending.swap_remove(k);
                    self.push(s0, g, EventKind::Launch { vx, vy });
                } else {
                    k += 1;
                }
            }
        }
        // Tip strikes: merge this step's contacts into the open ones.
        // `open` is kept sorted by (sub-grain, tip). The base stage lists contacts by
        // sub-grain (and a sub-grain is near one tip at a time), so this step's contacts come
        // sorted too: merge the two lists; otherwise look each contact up.
        let dt = self.dt;
        if tips.windows(2).all(|p| (p[0].sub, p[0].tip) <= (p[1].sub, p[1].tip)) {
            // In place: a contact continues the open strike of its pair (most do: a contact
            // lasts many steps), or starts one, inserted at its place once the walk is done.
            let mut fresh_at = std::mem::take(&mut self.fresh_at);
            fresh_at.clear();
            let open = &mut self.open;
            let (mut i, mut j) = (0, 0);
            while j < tips.len() {
                let key = (tips[j].sub, tips[j].tip);
                while i < open.len() && (open[i].sub, open[i].tip) < key {
                    i += 1;
                }
                if i < open.len() && (open[i].sub, open[i].tip) == key {
                    while j < tips.len() && (tips[j].sub, tips[j].tip) == key {
                        absorb(&mut open[i], &tips[j], step, dt);
                        j += 1;
                    }
                    i += 1;
                } else {
                    let mut s = fresh(&tips[j], step, dt);
                    j += 1;
                    while j < tips.len() && (tips[j].sub, tips[j].tip) == key {
                        absorb(&mut s, &tips[j], step, dt);
                        j += 1;
                    }
                    fresh_at.push((i, s));
                }
            }
            // From the last: each insertion leaves the earlier places as they were.
            for &(i, s) in fresh_at.iter().rev() {
                open.insert(i, s);
            }
            self.fresh_at = fresh_at;
        } else {
            for c in tips {
                match self.open.binary_search_by(|s| (s.sub, s.tip).cmp(&(c.sub, c.tip))) {
                    Ok(i) => absorb(&mut self.open[i], c, step, dt),
                    Err(i) => self.open.insert(i, fresh(c, step, dt)),
                }
            }
        }
        let gap = self.gap_steps;
        if self.open.iter().any(|s| step - s.last > gap) {
            let mut k = 0;
            while k < self.open.len() {
                if step - self.open[k].last > gap {
                    let s = self.open.remove(k);
                    self.close_strike(s);
                } else {
                    k += 1;
                }
            }
        }
        // Crossings: one event per tip passed, in the order the cells changed.
        let teeth = self.teeth.max(1);
        for &(g, old, c) in moves {
            // Cell k lies between tip k and tip k + 1 (in increasing x).
            if c > old {
                for t in old + 1..=c {
                    self.push(step, g, EventKind::Crossing { right: true, tip: t.rem_euclid(teeth) });
                }
            } else {
                for t in (c + 1..=old).rev() {
                    self.push(step, g, EventKind::Crossing { right: false, tip: t.rem_euclid(teeth) });
                }
            }
        }
    }
}

impl Observer for Events {
    fn wants_contacts(&self) -> bool {
        true
    }

    fn observe(&mut self, world: &World) {
        self.observe_with(world, None);
    }

    fn observe_after(&mut self, world: &World, drift: &Drift) {
        self.observe_with(world, Some(drift));
    }

    fn save_state(&self, e: &mut crate::persist::Enc) {
        e.put(&(self.params.min_flight, self.params.strike_gap));
        e.put(&self.list);
        // As one bool per grain (the format of checkpoints before the bits).
        e.put(&bits::to_bools(&self.feed.touching, self.species.len()));
        e.put(&self.pending);
        e.put(&self.open);
        e.put(&self.feed.cell);
        e.put(&self.feed.bounds);
        e.put(&self.feed.started);
    }

    fn load_state(&mut self, world: &World, d: &mut crate::persist::Dec) -> crate::persist::DecResult<()> {
        let (min_flight, strike_gap) = d.get()?;
        *self = Events::with_params(world, EventParams { min_flight, strike_gap });
        d.into(&mut self.list)?;
        let mut bools: Vec<bool> = Vec::new();
        d.into(&mut bools)?;
        bits::fill_from(&mut self.feed.touching, bools.iter().copied());
        d.into(&mut self.pending)?;
        d.into(&mut self.open)?;
        d.into(&mut self.feed.cell)?;
        d.into(&mut self.feed.bounds)?;
        d.into(&mut self.feed.started)?;
        let (ng, nsub) = (world.grains.len(), world.subs.len());
        let bad = bools.len() != ng
            || (self.feed.started && (self.feed.cell.len() != ng || self.feed.bounds.len() != ng))
            || self.pending.iter().any(|p| p.0 as usize >= ng)
            || self.open.iter().any(|s| s.grain as usize >= ng || s.sub as usize >= nsub)
            || self.list.iter().any(|e| e.grain as usize >= ng || e.species as usize >= self.species_n.len());
        if bad {
            return Err("event state of another scene".into());
        }
        if self.feed.started {
            self.feed.set_all_fast(world);
        }
        Ok(())
    }
}

impl crate::persist::Persist for Event {
    fn put(&self, e: &mut crate::persist::Enc) {
        e.put(&(self.step, self.time, self.grain, self.species));
        match self.kind {
            EventKind::Launch { vx, vy } => e.put(&(0u8, vx, vy)),
            EventKind::TipStrike { sub, tip, speed, torque, angular_impulse } => {
                e.put(&(1u8, sub, tip));
                e.put(&(speed, torque, angular_impulse));
            }
            EventKind::Crossing { right, tip } => e.put(&(2u8, right, tip)),
        }
    }
    fn get(d: &mut crate::persist::Dec) -> crate::persist::DecResult<Self> {
        let (step, time, grain, species) = d.get()?;
        let kind = match d.get::<u8>()? {
            0 => {
                let (vx, vy) = d.get()?;
                EventKind::Launch { vx, vy }
            }
            1 => {
                let (sub, tip) = d.get()?;
                let (speed, torque, angular_impulse) = d.get()?;
                EventKind::TipStrike { sub, tip, speed, torque, angular_impulse }
            }
            2 => {
                let (right, tip) = d.get()?;
                EventKind::Crossing { right, tip }
            }
            k => return Err(format!("an event kind {k}")),
        };
        Ok(Event { step, time, grain, species, kind })
    }
}

impl crate::persist::Persist for Strike {
    fn put(&self, e: &mut crate::persist::Enc) {
        e.put(&(self.sub, self.tip, self.grain, self.start));
        e.put(&(self.last, self.speed, self.torque, self.impulse));
    }
    fn get(d: &mut crate::persist::Dec) -> crate::persist::DecResult<Self> {
        let (sub, tip, grain, start) = d.get()?;
        let (last, speed, torque, impulse) = d.get()?;
        Ok(Strike { sub, tip, grain, start, last, speed, torque, impulse })
    }
}
