//! Which side of a cell's membrane the particles are on: an independent check of the barrier
//! that keeps the cytosol in and the plasma out.

use serde::{Deserialize, Serialize};

use crate::cells::geometry::point_in_polygon;
use crate::error::{Error, Result};
use crate::math::Vector;
use crate::particles::SpeciesId;
use crate::simulation::Simulation;

use super::{Observer, Schedule};

/// Particles on the wrong side of a cell's membrane at one instant.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct SideCounts {
    /// Particles of the inner species (the cytosol) outside the membrane.
    pub inner_outside: usize,
    /// Particles of the outer species (the plasma) inside the membrane.
    pub outer_inside: usize,
}

/// Counts, on its schedule, the particles of an inner species outside a cell and of an outer
/// species inside it, by a point-in-polygon test of each particle's nearest periodic image
/// (about the bead mean) against the bead chain ([`Simulation::cell_beads`]). Both counts are
/// zero while the membrane barrier holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellSides {
    schedule: Schedule,
    cell: usize,
    inner: SpeciesId,
    outer: SpeciesId,
    last: Option<SideCounts>,
    worst: SideCounts,
}

impl CellSides {
    /// Checks cell `cell` (an index into [`Simulation::cells`]) with `inner` the species that
    /// belongs inside and `outer` the one that belongs outside, on `schedule` when run as an
    /// [`Observer`].
    pub fn new(cell: usize, inner: SpeciesId, outer: SpeciesId, schedule: Schedule) -> Self {
        Self {
            schedule,
            cell,
            inner,
            outer,
            last: None,
            worst: SideCounts::default(),
        }
    }

    /// The counts now, without recording them. Fails if the cell does not exist.
    pub fn count(&self, sim: &Simulation) -> Result<SideCounts> {
        let beads =
            sim.cell_beads(self.cell)
                .ok_or(Error::invalid("cell", self.cell, "no such cell"))?;
        let centre = beads.iter().copied().sum::<Vector>() / beads.len() as f64;
        let d = sim.domain();
        let p = sim.particles();
        let mut c = SideCounts::default();
        for k in 0..p.len() {
            let r = centre + d.minimum_image(p.positions()[k] - centre);
            let is_in = point_in_polygon(&beads, r);
            if p.species()[k] == self.inner && !is_in {
                c.inner_outside += 1;
            }
            if p.species()[k] == self.outer && is_in {
                c.outer_inside += 1;
            }
        }
        Ok(c)
    }

    /// Counts now and records the counts (what [`Observer::observe`] does).
    pub fn sample(&mut self, sim: &Simulation) -> Result<SideCounts> {
        let c = self.count(sim)?;
        self.worst.inner_outside = self.worst.inner_outside.max(c.inner_outside);
        self.worst.outer_inside = self.worst.outer_inside.max(c.outer_inside);
        self.last = Some(c);
        Ok(c)
    }

    /// The counts of the latest sample.
    pub fn last(&self) -> Option<SideCounts> {
        self.last
    }

    /// The largest of each count over the samples.
    pub fn worst(&self) -> SideCounts {
        self.worst
    }
}

impl Observer for CellSides {
    fn name(&self) -> &str {
        "cell_sides"
    }
    fn every(&self) -> u64 {
        self.schedule.interval()
    }
    fn phase(&self) -> u64 {
        self.schedule.phase()
    }
    fn observe(&mut self, sim: &Simulation) -> Result<()> {
        self.sample(sim).map(|_| ())
    }
    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}
