//! The paper's layers: which layer each grain is in, the per-layer velocity ⟨v_L⟩ and mass
//! ⟨m_L⟩ per species, block by block, and the number of layers L.
//!
//! The paper: "The layer in which a particular grain is located is determined by counting the
//! number of grains in the region bounded vertically by the height of the grain and the
//! height of the ratchet below, and horizontally by half the length of the grain both to the
//! left and the right." and, for L, "the number of layers in the z direction that were
//! occupied by grains for more than 80% of the time, and add the fraction of time the next
//! highest layer was filled". The exact reading (docs/MODEL.md, "Layers"):
//!
//! - Grain g, of n sub-grains, has length ℓ = n r_g (end to end of its contact diameters) and
//!   centre of mass (x_g, y_g). The region is |x − x_g| ≤ ℓ/2 (periodic in x) and
//!   b(x_g) ≤ y < y_g, where b(x_g) is the height of the ratchet surface directly below the
//!   centre of mass (profile plus the base's displacement at that instant), whatever teeth the
//!   grain spans. A grain h counts if its **centre of mass** lies in the region. The layer of
//!   g is 1 + that count (the bottom layer is 1).
//! - Layers are sampled every [`LayerParams::interval`]. Over each interval [t_k, t_{k+1}]
//!   every grain contributes its displacement x(t_{k+1}) − x(t_k) divided by the interval
//!   (unwrapped centre of mass, not the instantaneous velocity) to the layer it occupied at
//!   t_k. ⟨v_L⟩ of a species is the mean of these contributions over the block; ⟨m_L⟩ is the
//!   mean, over the block's intervals, of the total mass of the species' grains in layer L.
//! - Layer L is occupied in an interval if some grain (any species) is in it at the interval's
//!   start. With f_L the fraction of intervals of the measurement window in which L is
//!   occupied, the number of layers is k + f_{k+1}, k the number of consecutive layers from
//!   the bottom with f_L > 0.8.

use super::Observer;
use crate::observe::drift::block_boundaries;
use crate::sim::World;

/// Sampling of the layer observer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LayerParams {
    /// Time between layer samples (default 1 time unit: 0.45 of a drive period at 69 Hz, so
    /// the sampling phase drifts from one sample to the next and layers are seen at every
    /// phase of the drive; 90 samples of every grain per block of the default run).
    pub interval: f64,
    /// Occupancy above which a layer counts as filled for L (default 0.8, the paper's).
    pub filled: f64,
}

impl Default for LayerParams {
    fn default() -> Self {
        Self { interval: 1.0, filled: 0.8 }
    }
}

/// Layer index (1-based) of every grain at the world's current state, by the rule in the
/// module docs, into `out` (resized to the number of grains).
pub fn layer_indices(world: &World, out: &mut Vec<u32>) {
    layer_indices_with(world, out, &mut LayerScratch::default());
}

/// Buffers of [`layer_indices_with`], kept between samples: the grains in x order of the last
/// sample (nearly the order of the next one, which an insertion sort then finds in about n
/// steps), their x and y in that order, and every grain's x taken into [0, Λ).
#[derive(Clone, Debug, Default)]
pub struct LayerScratch {
    order: Vec<u32>,
    wx: Vec<f64>,
    xs: Vec<f64>,
    ys: Vec<f64>,
}

/// [`layer_indices`] with reusable buffers. The result depends only on the positions: the
/// count of grains below in each window does not depend on how grains of equal x are ordered.
///
/// The grains are visited in x order; the ones in a grain's window are its neighbours in that
/// order, found by walking left and right from it until x leaves the window (and from the
/// ends of the order where the window wraps), so a grain costs the grains in its window, not
/// a search.
pub fn layer_indices_with(world: &World, out: &mut Vec<u32>, scratch: &mut LayerScratch) {
    let at = LayerInput::of_world(world);
    layer_indices_at(&LayerGeometry::of_world(world), &at, out, scratch);
}

/// What does not change between layer samples: the box, the profile, the grains' lengths.
#[derive(Clone, Debug)]
pub struct LayerGeometry {
    width: f64,
    r_g: f64,
    profile: crate::model::base::Profile,
    /// Sub-grains per grain.
    n: Vec<u8>,
}

impl LayerGeometry {
    pub fn of_world(world: &World) -> Self {
        LayerGeometry { width: world.width(), r_g: world.model.r_g, profile: world.profile.clone(), n: world.grains.n.clone() }
    }
}

/// What a layer sample reads of the world at one step: the grains' centres of mass, their
/// periodic images and the base's displacement.
#[derive(Clone, Copy, Debug)]
pub struct LayerInput<'a> {
    pub step: u64,
    pub x: &'a [f64],
    pub y: &'a [f64],
    pub image: &'a [i64],
    pub base_y: f64,
}

impl<'a> LayerInput<'a> {
    pub fn of_world(world: &'a World) -> Self {
        let g = &world.grains;
        LayerInput { step: world.step, x: &g.x, y: &g.y, image: &g.image, base_y: world.drive_now().y }
    }

    fn x_unwrapped(&self, k: usize, w: f64) -> f64 {
        self.x[k] + self.image[k] as f64 * w
    }
}

/// [`layer_indices_with`] of a sample taken out of the world.
pub fn layer_indices_at(geo: &LayerGeometry, at: &LayerInput, out: &mut Vec<u32>, scratch: &mut LayerScratch) {
    let n = at.x.len();
    let w = geo.width;
    let r_g = geo.r_g;
    let base_y = at.base_y;
    // Centres between two re-wraps of the box can be a little outside [0, Λ): the rule is
    // periodic, so take them into it first.
    let wx = &mut scratch.wx;
    wx.clear();
    wx.extend(at.x.iter().map(|&x| {
        if (0.0..w).contains(&x) {
            return x;
        }
        let u = x.rem_euclid(w);
        if u < w { u } else { 0.0 }
    }));
    sort_by_x(wx, &mut scratch.order);
    let order = &scratch.order;
    let (xs, ys) = (&mut scratch.xs, &mut scratch.ys);
    xs.clear();
    xs.extend(order.iter().map(|&k| wx[k as usize]));
    ys.clear();
    ys.extend(order.iter().map(|&k| at.y[k as usize]));
    out.clear();
    out.resize(n, 1);
    for p in 0..n {
        let i = order[p] as usize;
        let (xi, yi) = (xs[p], ys[p]);
        let half = 0.5 * geo.n[i] as f64 * r_g;
        let floor = geo.profile.surface(xi) + base_y;
        let below = |y: f64| (y < yi && y >= floor) as u32;
        let (lo, hi) = (xi - half, xi + half);
        let mut count = 0u32;
        // The window [lo, hi] ∩ [0, Λ] holds xi: its grains sit next to p in the order.
        let (lo0, hi0) = (lo.max(0.0), hi.min(w));
        let mut q = p;
        while q > 0 && xs[q - 1] >= lo0 {
            q -= 1;
            count += below(ys[q]);
        }
        let mut q = p + 1;
        while q < n && xs[q] <= hi0 {
            count += below(ys[q]);
            q += 1;
        }
        // The window may wrap at either edge: [lo + Λ, Λ) at the end of the order, [0, hi − Λ]
        // at its start (these can reach p itself only in a box narrower than the grain).
        if lo < 0.0 {
            let mut q = n;
            while q > 0 && xs[q - 1] >= lo + w {
                q -= 1;
                count += below(ys[q]) * (q != p) as u32;
            }
        }
        if hi >= w {
            let mut q = 0;
            while q < n && xs[q] <= hi - w {
                count += below(ys[q]) * (q != p) as u32;
                q += 1;
            }
        }
        out[i] = 1 + count;
    }
}

/// Grain indices in order of x (`total_cmp`), updated from the last order: an insertion sort
/// (grains move little between samples); past a budget of moves, a full sort of what is left.
fn sort_by_x(x: &[f64], order: &mut Vec<u32>) {
    let n = x.len();
    let by_x = |a: &u32, b: &u32| x[*a as usize].total_cmp(&x[*b as usize]);
    if order.len() != n {
        order.clear();
        order.extend(0..n as u32);
        order.sort_by(by_x);
        return;
    }
    let mut budget = 8 * n + 64;
    for i in 1..n {
        let k = order[i];
        let xk = x[k as usize];
        let mut j = i;
        while j > 0 && budget > 0 && x[order[j - 1] as usize].total_cmp(&xk).is_gt() {
            order[j] = order[j - 1];
            j -= 1;
            budget -= 1;
        }
        order[j] = k;
        if budget == 0 {
            order.sort_by(by_x);
            break;
        }
    }
}

/// ⟨v_L⟩ and ⟨m_L⟩ of one block, per species; index 0 is layer 1.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LayerBlock {
    pub step_start: u64,
    pub step_end: u64,
    /// v[species][layer − 1]: mean horizontal velocity (NaN where no grain of the species was
    /// in the layer).
    pub v: Vec<Vec<f64>>,
    /// m[species][layer − 1]: mean mass of the species in the layer.
    pub m: Vec<Vec<f64>>,
    /// Grain-intervals behind each v[species][layer − 1].
    pub samples: Vec<Vec<u64>>,
    /// Sampling intervals in the block.
    pub intervals: u64,
}

#[derive(Clone, Debug, Default)]
struct Acc {
    v: Vec<Vec<f64>>,
    m: Vec<Vec<f64>>,
    n: Vec<Vec<u64>>,
    intervals: u64,
}

impl Acc {
    fn new(ns: usize) -> Self {
        Acc { v: vec![Vec::new(); ns], m: vec![Vec::new(); ns], n: vec![Vec::new(); ns], intervals: 0 }
    }
    /// Add `k` grain-intervals of summed velocity `v` and summed mass `mass`.
    fn add(&mut self, sp: usize, layer: usize, v: f64, mass: f64, k: u64) {
        if self.v[sp].len() <= layer {
            self.v[sp].resize(layer + 1, 0.0);
            self.m[sp].resize(layer + 1, 0.0);
            self.n[sp].resize(layer + 1, 0);
        }
        self.v[sp][layer] += v;
        self.m[sp][layer] += mass;
        self.n[sp][layer] += k;
    }
}

/// The layer observer: samples layers over the measurement window (the drift's blocks).
#[derive(Clone, Debug)]
pub struct Layers {
    pub params: LayerParams,
    schedule: LayerSchedule,
    dt: f64,
    next_block: usize,
    species: Vec<u8>,
    mass: Vec<f64>,
    ns: usize,
    prev_step: Option<u64>,
    prev_x: Vec<f64>,
    prev_layer: Vec<u32>,
    acc: Acc,
    /// Completed blocks.
    pub blocks: Vec<LayerBlock>,
    /// occupied[L − 1]: intervals of the window in which layer L was occupied.
    occupied: Vec<u64>,
    intervals: u64,
    scratch: Vec<u32>,
    geometry: LayerGeometry,
    /// The sort order and x of the last sample (scratch, not saved).
    sort_scratch: LayerScratch,
    seen: Vec<bool>,
    /// No step before this one needs a look (derived, not saved: 0 after a load).
    next_due: u64,
}

impl Layers {
    pub fn new(world: &World) -> Self {
        Self::with_params(world, LayerParams::default())
    }

    pub fn with_params(world: &World, params: LayerParams) -> Self {
        let ns = world.scene.species.len();
        Layers {
            params,
            schedule: LayerSchedule {
                every: ((params.interval / world.dt).round() as u64).max(1),
                boundaries: block_boundaries(&world.scene.run),
            },
            dt: world.dt,
            next_block: 1,
            species: world.grains.species.clone(),
            mass: world.grains.mass.clone(),
            ns,
            prev_step: None,
            prev_x: Vec::new(),
            prev_layer: Vec::new(),
            acc: Acc::new(ns),
            blocks: Vec::new(),
            occupied: Vec::new(),
            intervals: 0,
            scratch: Vec::new(),
            sort_scratch: LayerScratch::default(),
            geometry: LayerGeometry::of_world(world),
            seen: Vec::new(),
            next_due: 0,
        }
    }

    /// Steps between samples.
    pub fn every(&self) -> u64 {
        self.schedule.every
    }

    /// Fraction of the window's intervals in which each layer was occupied (index 0: layer 1).
    pub fn occupancy(&self) -> Vec<f64> {
        let n = self.intervals.max(1) as f64;
        self.occupied.iter().map(|&c| c as f64 / n).collect()
    }

    /// The number of layers L (NaN before the first interval).
    pub fn number_of_layers(&self) -> f64 {
        if self.intervals == 0 {
            return f64::NAN;
        }
        number_of_layers(&self.occupancy(), self.params.filled)
    }

    /// ⟨v_L⟩ and ⟨m_L⟩ over all completed blocks (each block weighted by its samples for v,
    /// by its intervals for m), as one [`LayerBlock`].
    pub fn cumulative(&self) -> LayerBlock {
        let mut acc = Acc::new(self.ns);
        for b in &self.blocks {
            for sp in 0..self.ns {
                for l in 0..b.v[sp].len() {
                    let k = b.samples[sp][l];
                    let v_sum = if k > 0 { b.v[sp][l] * k as f64 } else { 0.0 };
                    acc.add(sp, l, v_sum, b.m[sp][l] * b.intervals as f64, k);
                }
            }
            acc.intervals += b.intervals;
        }
        let (s0, s1) = match (self.blocks.first(), self.blocks.last()) {
            (Some(a), Some(b)) => (a.step_start, b.step_end),
            _ => (0, 0),
        };
        finish_block(&acc, s0, s1)
    }

    fn sample(&mut self, at: &LayerInput) {
        layer_indices_at(&self.geometry, at, &mut self.scratch, &mut self.sort_scratch);
        std::mem::swap(&mut self.prev_layer, &mut self.scratch);
        let w = self.geometry.width;
        self.prev_x.clear();
        self.prev_x.extend((0..at.x.len()).map(|k| at.x_unwrapped(k, w)));
        self.prev_step = Some(at.step);
    }

    fn close_interval(&mut self, at: &LayerInput, prev: u64) {
        let span = (at.step - prev) as f64 * self.dt;
        let w = self.geometry.width;
        // Every species' sums reach the highest layer of the interval (a species that never
        // reached it reads as no sample there, as a shorter list would).
        let top = self.prev_layer.iter().copied().max().unwrap_or(0) as usize;
        self.seen.clear();
        self.seen.resize(top, false);
        for sp in 0..self.ns {
            if self.acc.v[sp].len() < top {
                self.acc.v[sp].resize(top, 0.0);
                self.acc.m[sp].resize(top, 0.0);
                self.acc.n[sp].resize(top, 0);
            }
        }
        for k in 0..at.x.len() {
            let layer = self.prev_layer[k] as usize - 1;
            let v = (at.x_unwrapped(k, w) - self.prev_x[k]) / span;
            let sp = self.species[k] as usize;
            self.acc.v[sp][layer] += v;
            self.acc.m[sp][layer] += self.mass[k];
            self.acc.n[sp][layer] += 1;
            self.seen[layer] = true;
        }
        // Mass sums were added per grain; layers a species did not visit keep m = 0.
        self.acc.intervals += 1;
        self.intervals += 1;
        if self.occupied.len() < self.seen.len() {
            self.occupied.resize(self.seen.len(), 0);
        }
        for (l, &s) in self.seen.iter().enumerate() {
            self.occupied[l] += s as u64;
        }
    }

    /// A step at or past `next_due`: sample, close an interval, end a block as the step asks.
    fn observe_due(&mut self, at: &LayerInput) {
        let step = at.step;
        let (start, end, every) = (self.schedule.start(), self.schedule.end(), self.schedule.every);
        if step < start || step > end {
            return;
        }
        let boundaries = &self.schedule.boundaries;
        let at_boundary = self.next_block < boundaries.len() && step == boundaries[self.next_block];
        if !(step - start).is_multiple_of(every) && !at_boundary && step != start {
            return;
        }
        if let Some(prev) = self.prev_step
            && prev < step
        {
            self.close_interval(at, prev);
        }
        if at_boundary {
            let s0 = self.schedule.boundaries[self.next_block - 1];
            self.blocks.push(finish_block(&self.acc, s0, step));
            self.acc = Acc::new(self.ns);
            self.next_block += 1;
        }
        if step < end {
            self.sample(at);
        } else {
            self.prev_step = None;
        }
    }

    /// [`Observer::observe`] of a sample taken out of the world (every step of the run must
    /// come, in order, or at least every step [`LayerSchedule::is_due`] names).
    pub fn observe_at(&mut self, at: &LayerInput) {
        if at.step < self.next_due {
            return;
        }
        self.observe_due(at);
        self.next_due = self.schedule.next_due_from(at.step);
    }

    /// When samples are taken and blocks end.
    pub fn schedule(&self) -> &LayerSchedule {
        &self.schedule
    }
}

/// The steps at which the layer observer has something to do: every `every` steps from the
/// start of the measurement window, and the blocks' boundaries, up to the window's end.
#[derive(Clone, Debug)]
pub struct LayerSchedule {
    every: u64,
    /// The drift's block boundaries (`block_boundaries`): the window's start, ..., its end.
    boundaries: Vec<u64>,
}

impl LayerSchedule {
    fn start(&self) -> u64 {
        self.boundaries[0]
    }

    fn end(&self) -> u64 {
        *self.boundaries.last().unwrap()
    }

    /// Whether a sample at `step` does anything: a recorder sends the positions of exactly
    /// these steps to its worker.
    pub fn is_due(&self, step: u64) -> bool {
        let (start, end) = (self.start(), self.end());
        step >= start && step <= end && ((step - start).is_multiple_of(self.every) || self.boundaries.binary_search(&step).is_ok())
    }

    /// The first step after `step` that [`LayerSchedule::is_due`] names: a sample, a block's
    /// end, the window's start (u64::MAX past the window's end).
    pub fn next_due_from(&self, step: u64) -> u64 {
        let (start, end) = (self.start(), self.end());
        if step < start {
            return start;
        }
        let sample = start + ((step - start) / self.every + 1) * self.every;
        let boundary = self.boundaries.iter().copied().find(|&b| b > step).unwrap_or(u64::MAX);
        let due = sample.min(boundary);
        if due > end { u64::MAX } else { due }
    }
}

fn finish_block(acc: &Acc, s0: u64, s1: u64) -> LayerBlock {
    let ns = acc.v.len();
    let nl = acc.v.iter().map(Vec::len).max().unwrap_or(0);
    let mut b = LayerBlock {
        step_start: s0,
        step_end: s1,
        v: vec![vec![f64::NAN; nl]; ns],
        m: vec![vec![0.0; nl]; ns],
        samples: vec![vec![0; nl]; ns],
        intervals: acc.intervals,
    };
    for sp in 0..ns {
        for l in 0..acc.v[sp].len() {
            let k = acc.n[sp][l];
            b.samples[sp][l] = k;
            if k > 0 {
                b.v[sp][l] = acc.v[sp][l] / k as f64;
            }
            if acc.intervals > 0 {
                b.m[sp][l] = acc.m[sp][l] / acc.intervals as f64;
            }
        }
    }
    b
}

/// L = k + f_{k+1}, k the number of consecutive layers from the bottom with occupancy above
/// `filled` (occupancy[0] is layer 1).
pub fn number_of_layers(occupancy: &[f64], filled: f64) -> f64 {
    let k = occupancy.iter().take_while(|&&f| f > filled).count();
    k as f64 + occupancy.get(k).copied().unwrap_or(0.0)
}

impl Observer for Layers {
    fn observe(&mut self, world: &World) {
        if world.step >= self.next_due {
            self.observe_at(&LayerInput::of_world(world));
        }
    }

    fn save_state(&self, e: &mut crate::persist::Enc) {
        e.put(&(self.params.interval, self.params.filled));
        e.put(&(self.next_block, self.prev_step, self.intervals));
        e.put(&self.prev_x);
        e.put(&self.prev_layer);
        e.put(&self.acc);
        e.put(&self.blocks);
        e.put(&self.occupied);
    }

    fn load_state(&mut self, world: &World, d: &mut crate::persist::Dec) -> crate::persist::DecResult<()> {
        let (interval, filled) = d.get()?;
        *self = Layers::with_params(world, LayerParams { interval, filled });
        (self.next_block, self.prev_step, self.intervals) = d.get()?;
        d.into(&mut self.prev_x)?;
        d.into(&mut self.prev_layer)?;
        d.into(&mut self.acc)?;
        d.into(&mut self.blocks)?;
        d.into(&mut self.occupied)?;
        let ng = world.grains.len();
        let bad = (self.prev_step.is_some() && (self.prev_x.len() != ng || self.prev_layer.len() != ng))
            || self.prev_layer.iter().any(|&l| l == 0)
            || self.acc.v.len() != self.ns
            || self.acc.m.len() != self.ns
            || self.acc.n.len() != self.ns
            || (0..self.ns).any(|s| self.acc.m[s].len() != self.acc.v[s].len() || self.acc.n[s].len() != self.acc.v[s].len())
            || self.next_block == 0
            || self.next_block > self.schedule.boundaries.len();
        if bad { Err("layer state of another scene".into()) } else { Ok(()) }
    }
}

crate::persist_fields!(Acc { v, m, n, intervals });
crate::persist_fields!(LayerBlock { step_start, step_end, v, m, samples, intervals });

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Scene;
    use crate::sim::init::Placed;

    /// A still, flat base far below (surface at y = 0), no gravity: grains stay where put.
    fn still(species: &[(usize, usize)]) -> Scene {
        let mut s = Scene::load("single-monomer").unwrap();
        s.species = species.iter().map(|&(n, count)| crate::scene::Species { n, count }).collect();
        s.base.tooth_height = 0.0;
        s.drive.amplitude = 0.0;
        s.model.gravity = 0.0;
        s.model.drag = 0.0;
        s
    }

    fn p(species: usize, n: usize, x: f64, y: f64) -> Placed {
        Placed { species, n, x, y, theta: 0.0 }
    }

    fn layers_of(scene: &Scene, placed: &[Placed]) -> Vec<u32> {
        let w = World::with_placement(scene, placed).unwrap();
        let mut out = Vec::new();
        layer_indices(&w, &mut out);
        out
    }

    #[test]
    fn a_column_of_monomers_counts_up_from_the_base() {
        let s = still(&[(1, 4)]);
        let placed: Vec<_> = (0..4).map(|k| p(0, 1, 5.0 + 0.01 * k as f64, 1.0 + k as f64)).collect();
        assert_eq!(layers_of(&s, &placed), vec![1, 2, 3, 4]);
    }

    #[test]
    fn the_window_is_half_the_grain_length_each_side() {
        // Monomer length r_g = 0.4: window ±0.2. A dimer (length 0.8) sees ±0.4.
        let s = still(&[(1, 2), (2, 1)]);
        let placed = vec![p(0, 1, 5.0, 1.0), p(0, 1, 5.3, 1.0), p(1, 2, 5.0, 3.0)];
        // The monomers are 0.3 apart: neither sees the other (both at the same height anyway).
        // The dimer above sees the monomer under its centre and the one 0.3 away (< 0.4).
        assert_eq!(layers_of(&s, &placed), vec![1, 1, 3]);
        // A monomer on top at x = 5.0 sees only the monomer at 5.0 and the dimer's centre.
        let s = still(&[(1, 3), (2, 1)]);
        let placed = vec![p(0, 1, 5.0, 1.0), p(0, 1, 5.3, 1.0), p(1, 2, 5.0, 3.0), p(0, 1, 5.0, 5.0)];
        assert_eq!(layers_of(&s, &placed), vec![1, 1, 3, 3]);
    }

    #[test]
    fn the_window_wraps_around_the_periodic_box() {
        let s = still(&[(1, 2)]);
        let placed = vec![p(0, 1, 0.05, 1.0), p(0, 1, 19.9, 2.0)];
        assert_eq!(layers_of(&s, &placed), vec![1, 2]);
        let placed = vec![p(0, 1, 19.95, 1.0), p(0, 1, 0.1, 2.0)];
        assert_eq!(layers_of(&s, &placed), vec![1, 2]);
    }

    #[test]
    fn on_a_ratchet_only_grains_above_the_surface_below_the_centre_count() {
        // Default teeth: tip of tooth 1 at x = 1.25, height 1.25; valley floor at x → 1.25⁻.
        let mut s = still(&[(1, 2)]);
        s.base.tooth_height = 1.25;
        // A monomer resting in the valley just left of the vertical face (surface ≈ 0.1
        // there), and one perched on the tip just right of it, higher up but with the tip's
        // surface below it (1.2 at x = 1.3): the valley grain is below that, so it does not
        // count.
        let placed = vec![p(0, 1, 1.15, 0.5), p(0, 1, 1.3, 1.6)];
        assert_eq!(layers_of(&s, &placed), vec![1, 1]);
    }

    /// The layer rule by brute force over all pairs, from the centres as the world has them
    /// (some a little outside [0, Λ)): h counts for i if the periodic distance
    /// |x_h − x_i| ≤ ℓ_i / 2 and floor ≤ y_h < y_i.
    fn brute_force(world: &World) -> Vec<u32> {
        let g = &world.grains;
        let (w, r_g, base_y) = (world.width(), world.model.r_g, world.drive_now().y);
        (0..g.len())
            .map(|i| {
                let (xi, yi) = (g.x[i], g.y[i]);
                let half = 0.5 * g.n[i] as f64 * r_g;
                let floor = world.profile.surface(xi) + base_y;
                let near = |x: f64| {
                    let d = x - xi;
                    (d - w * (d / w).round()).abs() <= half
                };
                let count = (0..g.len()).filter(|&h| h != i && g.y[h] < yi && g.y[h] >= floor && near(g.x[h])).count();
                1 + count as u32
            })
            .collect()
    }

    #[test]
    fn the_walk_in_x_order_counts_what_the_rule_counts() {
        // Settled mixtures on the ratchet (grains resting on faces, tips and each other,
        // across the periodic edge), sampled as the layer observer does, the order kept from
        // sample to sample.
        let mut outside_seen = 0;
        for preset in ["table1-5-mono-di", "table1-7-di-tri", "table1-1-monomers"] {
            let mut w = World::new(&Scene::load(preset).unwrap()).unwrap();
            let (mut out, mut scratch) = (Vec::new(), LayerScratch::default());
            let (mut layered, mut outside) = (0, 0);
            for _ in 0..40 {
                w.run(200).unwrap();
                layer_indices_with(&w, &mut out, &mut scratch);
                assert_eq!(out, brute_force(&w), "{preset} at step {}", w.step);
                layered += out.iter().filter(|&&l| l > 1).count();
                outside += w.grains.x.iter().filter(|&&x| !(0.0..w.width()).contains(&x)).count();
            }
            assert!(layered > 0, "{preset}: no grain above another");
            outside_seen += outside;
        }
        assert!(outside_seen > 0, "no sample had a centre outside [0, Λ)");
        // Random piles in a narrow box: many windows wrap, many grains share a window; some
        // centres a little outside the box.
        let mut s = still(&[(1, 30), (2, 10), (3, 5)]);
        s.base.tooth_height = 1.25;
        let mut rng = crate::sim::rng::SplitMix64::new(7);
        let w0 = World::new(&s).unwrap();
        let width = w0.width();
        for _ in 0..20 {
            let placed: Vec<_> = (0..45)
                .map(|k| {
                    let (sp, n) = if k < 30 { (0, 1) } else if k < 40 { (1, 2) } else { (2, 3) };
                    p(sp, n, (1.02 * rng.uniform() - 0.01) * width, rng.uniform() * 6.0)
                })
                .collect();
            let w = World::with_placement(&s, &placed).unwrap();
            let mut out = Vec::new();
            layer_indices(&w, &mut out);
            assert_eq!(out, brute_force(&w));
        }
    }

    #[test]
    fn number_of_layers_from_occupancy() {
        assert_eq!(number_of_layers(&[1.0, 0.9, 0.3, 0.1], 0.8), 2.3);
        assert_eq!(number_of_layers(&[0.5], 0.8), 0.5);
        assert_eq!(number_of_layers(&[1.0, 1.0], 0.8), 2.0);
        assert_eq!(number_of_layers(&[], 0.8), 0.0);
    }

    #[test]
    fn velocity_and_mass_per_layer_from_displacements() {
        // Two monomers stacked, moving right at 0.1 (bottom) and 0.15 (top), no forces
        // (they are far apart vertically: no contact). One block of 2 time units.
        let mut s = still(&[(1, 2)]);
        s.run.duration = 2.0;
        s.run.transient = Some(0.0);
        s.run.blocks = 1;
        let placed = vec![p(0, 1, 5.0, 1.0), p(0, 1, 5.0, 3.0)];
        let mut w = World::with_placement(&s, &placed).unwrap();
        w.set_velocity(0, 0.1, 0.0, 0.0);
        w.set_velocity(1, 0.15, 0.0, 0.0);
        w.refresh().unwrap();
        let mut l = Layers::new(&w);
        l.observe(&w);
        while w.step < s.steps() {
            w.step().unwrap();
            l.observe(&w);
        }
        assert_eq!(l.blocks.len(), 1);
        let b = &l.blocks[0];
        assert_eq!(b.intervals, 2, "2.0 / 1.0 intervals");
        assert!((b.v[0][0] - 0.1).abs() < 1e-9, "{:?}", b.v);
        assert!((b.v[0][1] - 0.15).abs() < 1e-9, "{:?}", b.v);
        assert_eq!(b.m[0], vec![1.0, 1.0]);
        assert_eq!(b.samples[0], vec![2, 2]);
        assert_eq!(l.number_of_layers(), 2.0);
        let c = l.cumulative();
        assert!((c.v[0][1] - 0.15).abs() < 1e-9);
        assert_eq!(c.m[0], vec![1.0, 1.0]);
    }
}
