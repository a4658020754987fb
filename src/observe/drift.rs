//! Horizontal drift per species from unwrapped centre-of-mass displacements, in equal blocks
//! of the measurement window; and cell crossings to the left and right.

use super::range_filter::RangeFilter;
use super::{Observer, mean_se};
use crate::scene::RunParams;
use crate::sim::World;

/// Step at which each block of the measurement window starts, and the window's last step:
/// `blocks + 1` boundaries from the end of the transient to the end of the run.
pub fn block_boundaries(run: &RunParams) -> Vec<u64> {
    let (t0, total) = (run.transient_steps(), run.steps());
    let nb = run.blocks as u64;
    (0..=nb).map(|b| t0 + ((total - t0) * b) / nb).collect()
}

/// Steps between crossing checks: about 0.01 time units, so that no grain can move a whole
/// tooth between two checks.
pub(crate) fn crossing_stride(dt: f64) -> u64 {
    ((0.01 / dt).floor() as u64).max(1)
}

#[derive(Clone, Debug)]
pub struct Drift {
    /// Step at which block b starts: boundaries[b], b = 0..=blocks.
    pub boundaries: Vec<u64>,
    /// Unwrapped x of each grain at the start of the current block.
    x0: Vec<f64>,
    /// velocities[b][species]: mean ⟨v⟩ over the grains of the species in block b.
    pub velocities: Vec<Vec<f64>>,
    species: Vec<u8>,
    counts: Vec<usize>,
    next_block: usize,
    stride: u64,
    cell: Vec<i64>,
    /// Interior of each grain's cell ([`crate::model::Profile::cell_interior`]): inside it the
    /// cell is unchanged and not recomputed.
    interior: Vec<(f64, f64)>,
    /// The pre-filter of the crossing check (derived from `interior`, not saved).
    fast: RangeFilter,
    /// Scratch: the grains the pre-filter flagged.
    flagged: Vec<u32>,
    /// (left, right) crossings per species within the measurement window.
    pub crossings: Vec<(u64, u64)>,
    dt: f64,
    /// The last crossing check: its step, how many checks so far, and the cell changes it
    /// found, (grain, old cell, new cell) in grain order (an event detector that checks at
    /// the same steps takes these instead of checking again: `Events::observe_after`).
    pub(crate) checked_at: Option<u64>,
    pub(crate) checks: u64,
    pub(crate) moves: Vec<super::events::CellMove>,
}

impl Drift {
    pub fn new(world: &World) -> Self {
        let boundaries = block_boundaries(&world.scene.run);
        let ns = world.scene.species.len();
        let species = world.grains.species.clone();
        let mut counts = vec![0; ns];
        for &s in &species {
            counts[s as usize] += 1;
        }
        Drift {
            boundaries,
            x0: vec![0.0; world.grains.len()],
            velocities: Vec::new(),
            species,
            counts,
            next_block: 0,
            stride: crossing_stride(world.dt),
            cell: Vec::new(),
            interior: Vec::new(),
            fast: RangeFilter::default(),
            flagged: Vec::new(),
            crossings: vec![(0, 0); ns],
            dt: world.dt,
            checked_at: None,
            checks: 0,
            moves: Vec::new(),
        }
    }

    /// Blocks completed so far.
    pub fn blocks_done(&self) -> usize {
        self.velocities.len()
    }

    /// (mean, standard error) of ⟨v⟩ over the completed blocks, per species.
    pub fn result(&self) -> Vec<(f64, f64)> {
        (0..self.counts.len())
            .map(|s| mean_se(&self.velocities.iter().map(|b| b[s]).collect::<Vec<_>>()))
            .collect()
    }

    fn set_fast(&mut self, world: &World, g: usize) {
        self.fast.set(g, self.interior[g], world.grains.image[g], world.width());
    }

    /// Steps between crossing checks.
    pub(crate) fn stride(&self) -> u64 {
        self.stride
    }

    /// Each grain's cell at the last crossing check (empty before the window starts).
    pub(crate) fn cells(&self) -> &[i64] {
        &self.cell
    }

}

impl Observer for Drift {
    fn observe(&mut self, world: &World) {
        let step = world.step;
        let start = self.boundaries[0];
        if step < start {
            return;
        }
        if step == start {
            self.x0.clear();
            self.x0.extend(world.grains.x_unwrapped_all(world.width()));
            self.cell = world.grains.x_unwrapped_all(world.width()).map(|x| world.profile.cell_of(x)).collect();
            self.interior = self.cell.iter().map(|&c| world.profile.cell_interior(c)).collect();
            self.fast.clear();
            self.next_block = 1;
            return;
        }
        if (step - start) % self.stride == 0 || step == *self.boundaries.last().unwrap() {
            let prof = &world.profile;
            if self.interior.len() != self.cell.len() {
                self.interior = self.cell.iter().map(|&c| prof.cell_interior(c)).collect();
                self.fast.clear();
            }
            if !self.fast.covers(self.cell.len()) {
                let n = self.cell.len();
                self.fast.resize(n);
                for g in 0..n {
                    self.set_fast(world, g);
                }
            }
            // Most checks find every grain inside its cell: one vectorised pass says so, and
            // names the few grains the exact test below needs to look at (any other is inside
            // its interior at the image its range was set for: the test would do nothing).
            self.checked_at = Some(step);
            self.checks += 1;
            self.moves.clear();
            let mut flagged = std::mem::take(&mut self.flagged);
            // (Over the grains it tracks: none before its window has started.)
            let n = self.cell.len().min(world.grains.len());
            self.fast.flagged_into(&world.grains.x[..n], &world.grains.image[..n], &mut flagged);
            let (gx, image, width) = (&world.grains.x, &world.grains.image, world.width());
            for &g in &flagged {
                let g = g as usize;
                let x = gx[g] + image[g] as f64 * width;
                let (lo, hi) = self.interior[g];
                if lo <= x && x <= hi {
                    if image[g] != self.fast.image(g) {
                        self.set_fast(world, g);
                    }
                    continue;
                }
                let c = prof.cell_of(x);
                let old = self.cell[g];
                if c != old {
                    self.moves.push((g as u32, old, c));
                    let e = &mut self.crossings[self.species[g] as usize];
                    if c > old { e.1 += (c - old) as u64 } else { e.0 += (old - c) as u64 }
                    self.cell[g] = c;
                    self.interior[g] = prof.cell_interior(c);
                    self.set_fast(world, g);
                }
            }
            self.flagged = flagged;
        }
        if self.next_block < self.boundaries.len() && step == self.boundaries[self.next_block] {
            let span = (step - self.boundaries[self.next_block - 1]) as f64 * self.dt;
            let mut sum = vec![0.0; self.counts.len()];
            for (g, x) in world.grains.x_unwrapped_all(world.width()).enumerate() {
                sum[self.species[g] as usize] += x - self.x0[g];
                self.x0[g] = x;
            }
            self.velocities
                .push(sum.iter().zip(&self.counts).map(|(s, &c)| s / (c as f64 * span)).collect());
            self.next_block += 1;
        }
    }

    fn save_state(&self, e: &mut crate::persist::Enc) {
        e.put(&self.x0);
        e.put(&self.velocities);
        e.put(&self.next_block);
        e.put(&self.cell);
        e.put(&self.crossings);
    }

    fn load_state(&mut self, world: &World, d: &mut crate::persist::Dec) -> crate::persist::DecResult<()> {
        let ng = world.grains.len();
        d.into(&mut self.x0)?;
        d.into(&mut self.velocities)?;
        d.into(&mut self.next_block)?;
        d.into(&mut self.cell)?;
        self.interior.clear();
        self.fast.clear();
        d.into(&mut self.crossings)?;
        let ns = self.counts.len();
        if self.x0.len() != ng
            || !(self.cell.is_empty() || self.cell.len() == ng)
            || self.crossings.len() != ns
            || self.velocities.iter().any(|b| b.len() != ns)
            || self.next_block > self.boundaries.len()
        {
            return Err("drift state of another scene".into());
        }
        Ok(())
    }
}
