//! Rotation of a cell in shear flow, observed: the inclination of its long axis, the phase of a
//! tagged bead and the deformation index, recorded by a
//! [`RotationTracker`](crate::cells::rotation::RotationTracker) (which turns them into tumbling
//! and tank-treading frequencies and a regime), and the shape of its ring over an analysis
//! window.

use serde::{Deserialize, Serialize};

use crate::cells::rotation::{RotationSummary, RotationTracker};
use crate::error::{Error, Result};
use crate::math::Real;
use crate::membrane::describe;
use crate::simulation::Simulation;

use super::{Observer, Schedule};

/// Mean shape of a cell's ring over the samples of a [`CellRotation`]'s window.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RingShape {
    /// Mean reduced area `4 pi A / L^2` (1 for a circle).
    pub reduced_area: Real,
    /// Mean perimeter over the perimeter at the first sample (of the whole run, not the
    /// window).
    pub perimeter_ratio: Real,
    /// Fraction of the samples with a concave region.
    pub concave_fraction: Real,
    /// Samples in the window.
    pub samples: u64,
}

/// Records a cell's orientation on its schedule ([`RotationTracker::record`]: inclination
/// `theta` of the long axis, phase `phi` of bead 0 about the centroid, deformation index
/// `D = (L - W) / (L + W)`), from which [`summary`](Self::summary) gives the tank-treading
/// frequency `|d(phi - theta)/dt| / (2 pi)` and the tumbling frequency `|d theta/dt| / pi`
/// (per `t_DPD`; see [`crate::cells::rotation`]). From the step
/// [`with_window_from`](Self::with_window_from) on it also averages the ring's shape
/// ([`RingShape`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellRotation {
    schedule: Schedule,
    cell: usize,
    tracker: RotationTracker,
    window_from: u64,
    first_perimeter: Option<Real>,
    sum_reduced_area: Real,
    sum_perimeter_ratio: Real,
    sum_concave: Real,
    window_samples: u64,
}

impl CellRotation {
    /// Tracks cell `cell` (an index into [`Simulation::cells`]) on `schedule`; the ring-shape
    /// window starts at step 0.
    pub fn new(cell: usize, schedule: Schedule) -> Self {
        Self {
            schedule,
            cell,
            tracker: RotationTracker::new(),
            window_from: 0,
            first_perimeter: None,
            sum_reduced_area: 0.0,
            sum_perimeter_ratio: 0.0,
            sum_concave: 0.0,
            window_samples: 0,
        }
    }

    /// Averages the ring's shape over the samples at steps `>= step` only (the transient of a
    /// run left out).
    pub fn with_window_from(mut self, step: u64) -> Self {
        self.window_from = step;
        self
    }

    /// Records the cell now (what [`Observer::observe`] does). Fails if the cell does not
    /// exist or its ring is degenerate.
    pub fn sample(&mut self, sim: &Simulation) -> Result<()> {
        let beads =
            sim.cell_beads(self.cell)
                .ok_or(Error::invalid("cell", self.cell, "no such cell"))?;
        self.tracker.record(sim.time(), &beads)?;
        let d = describe(&beads)?;
        let p0 = *self.first_perimeter.get_or_insert(d.perimeter);
        if sim.step_count() >= self.window_from {
            self.sum_reduced_area += d.reduced_area;
            self.sum_perimeter_ratio += d.perimeter / p0;
            self.sum_concave += if d.concave { 1.0 } else { 0.0 };
            self.window_samples += 1;
        }
        Ok(())
    }

    /// The tracked cell's index.
    pub fn cell(&self) -> usize {
        self.cell
    }

    /// The recorded time series.
    pub fn tracker(&self) -> &RotationTracker {
        &self.tracker
    }

    /// Regime, inclination and frequencies over the samples after the first `skip` fraction
    /// of them ([`RotationTracker::summary`]).
    pub fn summary(&self, skip: Real) -> RotationSummary {
        self.tracker.summary(skip)
    }

    /// The ring's mean shape over the window (zeros before any sample in it).
    pub fn ring_shape(&self) -> RingShape {
        let n = self.window_samples.max(1) as Real;
        RingShape {
            reduced_area: self.sum_reduced_area / n,
            perimeter_ratio: self.sum_perimeter_ratio / n,
            concave_fraction: self.sum_concave / n,
            samples: self.window_samples,
        }
    }
}

impl Observer for CellRotation {
    fn name(&self) -> &str {
        "cell_rotation"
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
