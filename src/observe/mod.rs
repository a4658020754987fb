//! Observables. Observers only read the world; a run pays only for the ones it asks for.

pub mod drift;
pub mod events;
pub mod layers;
pub mod range_filter;
pub mod stress;

use crate::sim::World;

/// Something that looks at the world after every step.
pub trait Observer {
    fn observe(&mut self, world: &World);

    /// [`Observer::observe`] called by a run loop right after its drift observer has seen the
    /// same step: an observer that can reuse the drift's work (its cell-crossing check) does.
    /// Same results as `observe`.
    fn observe_after(&mut self, world: &World, _drift: &drift::Drift) {
        self.observe(world);
    }

    /// True if this observer reads the base-contact bookkeeping (`World::touch`), which the
    /// core fills only when some observer asks for it.
    fn wants_contacts(&self) -> bool {
        false
    }

    /// Write the state that later observations depend on, for a checkpoint
    /// (`crate::checkpoint`). An observer that keeps state across steps must write all of it
    /// here, or a resumed run will not report what an uninterrupted one does.
    fn save_state(&self, _e: &mut crate::persist::Enc) {}

    /// Read what [`Observer::save_state`] wrote, given the world restored from the same
    /// checkpoint (already at the checkpoint's step, which was observed before the save).
    fn load_state(&mut self, _world: &World, _d: &mut crate::persist::Dec) -> crate::persist::DecResult<()> {
        Ok(())
    }
}

/// An observer built from the world the first time it sees it (the run loop creates the
/// world, so observers that need its grains are made on the first step). `contacts` is what
/// [`Observer::wants_contacts`] answers before then.
pub struct OnFirst<T: Observer> {
    build: fn(&World) -> T,
    contacts: bool,
    pub inner: Option<T>,
}

impl<T: Observer> OnFirst<T> {
    pub fn new(build: fn(&World) -> T, contacts: bool) -> Self {
        OnFirst { build, contacts, inner: None }
    }
}

impl<T: Observer> Observer for OnFirst<T> {
    fn observe(&mut self, world: &World) {
        self.inner.get_or_insert_with(|| (self.build)(world)).observe(world);
    }
    fn observe_after(&mut self, world: &World, drift: &drift::Drift) {
        self.inner.get_or_insert_with(|| (self.build)(world)).observe_after(world, drift);
    }
    fn wants_contacts(&self) -> bool {
        self.contacts
    }
    fn save_state(&self, e: &mut crate::persist::Enc) {
        e.put(&self.inner.is_some());
        if let Some(o) = &self.inner {
            o.save_state(e);
        }
    }
    fn load_state(&mut self, world: &World, d: &mut crate::persist::Dec) -> crate::persist::DecResult<()> {
        self.inner = None;
        if d.get::<bool>()? {
            let mut o = (self.build)(world);
            o.load_state(world, d)?;
            self.inner = Some(o);
        }
        Ok(())
    }
}

/// Mean and standard error of the mean of a sample (sample standard deviation / √n; zero
/// for a single value).
pub fn mean_se(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let mean = v.iter().sum::<f64>() / n;
    if v.len() < 2 {
        return (mean, 0.0);
    }
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_and_standard_error() {
        let (m, se) = mean_se(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(m, 2.5);
        // sample variance 5/3, se = sqrt(5/12)
        assert!((se - (5.0f64 / 12.0).sqrt()).abs() < 1e-15);
    }
}
