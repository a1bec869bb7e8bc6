//! Shape of cells over time: a series of [`CellSnapshot`]s (centroid, velocity, area and
//! perimeter errors, extents, inclination, symmetry, concavities, shape class; see
//! [`crate::cells::observe`]) of chosen cells, with the centroid followed across the periodic
//! side of the box so that the distance a cell travelled along the flow is continuous.

use serde::{Deserialize, Serialize};

use crate::cells::observe::{CellSnapshot, ShapeClass};
use crate::error::{Error, Result, require_positive};
use crate::math::{Real, Vector};
use crate::simulation::Simulation;

use super::{BlockAverage, Observer, Schedule};

/// One cell at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ShapeSample {
    /// Simulated time (`t_DPD`).
    pub time: Real,
    /// The cell's measures, with `centroid.x` unwrapped along a periodic x axis (`r_c`).
    pub snapshot: CellSnapshot,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Track {
    cell: usize,
    samples: Vec<ShapeSample>,
    /// Unwrapped centroid x of the first sample (`r_c`).
    x0: Real,
    /// Centroid x of the last sample as measured (before unwrapping).
    last_x: Real,
    /// What unwrapping adds to the measured x: a whole number of box lengths.
    shift: Real,
}

/// Records [`Simulation::cell_snapshot`] of chosen cells on its schedule, the symmetry error
/// taken about the line `y = axis` (the channel's centerline).
///
/// Along a periodic x axis of length `L_x` the measured centroid jumps by `L_x` when the cell
/// crosses the side; each sample adds the whole number of box lengths
/// `-L_x round((x_k - x_{k-1}) / L_x)` that undoes the jump, so the recorded `x` is continuous
/// as long as a cell moves less than `L_x / 2` between samples. The travel of a cell is its
/// recorded `x` less the first one (`r_c`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellShapeTracker {
    schedule: Schedule,
    axis: Real,
    tracks: Vec<Track>,
}

impl CellShapeTracker {
    /// Tracks the cells with the indices `cells` (into [`Simulation::cells`]), sampling on
    /// `schedule` when run as an [`Observer`]; `axis` is the y of the symmetry line (`r_c`,
    /// finite).
    pub fn new(cells: &[usize], axis: Real, schedule: Schedule) -> Result<Self> {
        if !axis.is_finite() {
            return Err(Error::invalid("shape tracker axis", axis, "must be finite"));
        }
        Ok(Self {
            schedule,
            axis,
            tracks: cells
                .iter()
                .map(|&cell| Track {
                    cell,
                    samples: Vec::new(),
                    x0: 0.0,
                    last_x: 0.0,
                    shift: 0.0,
                })
                .collect(),
        })
    }

    /// Records every tracked cell now (what [`Observer::observe`] does; call it once before a
    /// run to include the initial state). Fails if a cell does not exist or its membrane is
    /// degenerate.
    pub fn sample(&mut self, sim: &Simulation) -> Result<()> {
        let length = sim.domain().size().x;
        let periodic_x = sim.domain().periodic_axes()[0];
        let time = sim.time();
        for t in &mut self.tracks {
            let mut snapshot = sim.cell_snapshot(t.cell, self.axis)?;
            let x = snapshot.centroid.x;
            if t.samples.is_empty() {
                t.x0 = x;
            } else {
                if periodic_x {
                    t.shift -= length * ((x - t.last_x) / length).round();
                }
                snapshot.centroid.x += t.shift;
            }
            t.last_x = x;
            t.samples.push(ShapeSample { time, snapshot });
        }
        Ok(())
    }

    fn track(&self, cell: usize) -> Option<&Track> {
        self.tracks.iter().find(|t| t.cell == cell)
    }

    /// The tracked cells' indices.
    pub fn cells(&self) -> Vec<usize> {
        self.tracks.iter().map(|t| t.cell).collect()
    }

    /// The samples of cell `cell` in time order (empty if it is not tracked).
    pub fn samples(&self, cell: usize) -> &[ShapeSample] {
        self.track(cell).map_or(&[], |t| &t.samples)
    }

    /// The latest sample of cell `cell`.
    pub fn last(&self, cell: usize) -> Option<&ShapeSample> {
        self.samples(cell).last()
    }

    /// Distance cell `cell` travelled along x from its first sample to its latest (`r_c`; 0
    /// before two samples or if it is not tracked).
    pub fn travel(&self, cell: usize) -> Real {
        self.track(cell)
            .and_then(|t| t.samples.last().map(|s| s.snapshot.centroid.x - t.x0))
            .unwrap_or(0.0)
    }

    /// What unwrapping adds to cell `cell`'s measured x now: a whole number of box lengths
    /// (`r_c`).
    pub fn unwrap_shift(&self, cell: usize) -> Real {
        self.track(cell).map_or(0.0, |t| t.shift)
    }

    /// Cell `cell`'s bead chain now ([`Simulation::cell_beads`]), moved by its
    /// [`unwrap_shift`](Self::unwrap_shift) into the frame of the recorded centroids (`r_c`).
    pub fn unwrapped_beads(&self, sim: &Simulation, cell: usize) -> Result<Vec<Vector>> {
        let shift = Vector::new(self.unwrap_shift(cell), 0.0);
        let beads = sim
            .cell_beads(cell)
            .ok_or(Error::invalid("cell", cell, "no such cell"))?;
        Ok(beads.iter().map(|b| *b + shift).collect())
    }

    /// One measure of cell `cell` over its samples, `f` picking it from each snapshot, as a
    /// [`BlockAverage`] (mean and standard error).
    pub fn block_average(&self, cell: usize, f: impl Fn(&CellSnapshot) -> Real) -> BlockAverage {
        let mut b = BlockAverage::new();
        for s in self.samples(cell) {
            b.push(f(&s.snapshot));
        }
        b
    }

    /// The plateau of cell `cell`'s rear concavity: its mean over the last quarter of the
    /// samples (`r_c`; NaN without samples).
    pub fn rear_concavity_plateau(&self, cell: usize) -> Real {
        let s = self.samples(cell);
        let tail = &s[s.len() * 3 / 4..];
        tail.iter().map(|s| s.snapshot.rear_concavity).sum::<Real>() / tail.len() as Real
    }

    /// The travel (`r_c`) at which cell `cell` became a parachute: the first sample from which
    /// the class stays [`ShapeClass::Parachute`] to the end and the rear concavity has reached
    /// 90 % of its [plateau](Self::rear_concavity_plateau). `None` if the last sample is not a
    /// parachute.
    pub fn parachute_established_at(&self, cell: usize) -> Option<Real> {
        let x0 = self.track(cell)?.x0;
        let plateau = self.rear_concavity_plateau(cell);
        let mut established = None;
        for s in self.samples(cell).iter().rev() {
            if s.snapshot.shape != ShapeClass::Parachute {
                break;
            }
            if s.snapshot.rear_concavity >= 0.9 * plateau {
                established = Some(s.snapshot.centroid.x - x0);
            }
        }
        established
    }

    /// The share of cell `cell`'s samples classified `class` in consecutive windows of
    /// `window` (`r_c`) of travel: `floor(travel / window)` whole windows (at least one), a
    /// remainder joining the last. Near a class boundary the class alternates, and one final
    /// sample says little. Empty if the cell is not tracked; `window` must be positive.
    pub fn class_fraction_by_travel(
        &self,
        cell: usize,
        class: ShapeClass,
        window: Real,
    ) -> Result<Vec<Real>> {
        require_positive("class fraction window", window)?;
        let Some(t) = self.track(cell) else {
            return Ok(Vec::new());
        };
        let travel = self.travel(cell);
        let windows = (travel / window).floor().max(1.0) as usize;
        let mut counts = vec![(0usize, 0usize); windows];
        for s in &t.samples {
            let d = s.snapshot.centroid.x - t.x0;
            let w = ((d / window).floor().max(0.0) as usize).min(windows - 1);
            counts[w].1 += 1;
            if s.snapshot.shape == class {
                counts[w].0 += 1;
            }
        }
        Ok(counts
            .iter()
            .map(|&(p, n)| p as Real / n.max(1) as Real)
            .collect())
    }
}

impl Observer for CellShapeTracker {
    fn name(&self) -> &str {
        "cell_shape"
    }
    fn every(&self) -> u64 {
        self.schedule.interval()
    }
    fn phase(&self) -> u64 {
        self.schedule.phase()
    }
    fn observe(&mut self, sim: &Simulation) -> Result<()> {
        self.sample(sim)
    }
    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}
