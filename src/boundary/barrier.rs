//! The membranes as a [`Boundary`] of the step: no fluid particle crosses one.

use serde::{Deserialize, Serialize};

use super::Boundary;
use crate::cells::barrier::{self, BarrierInput, BarrierStats};
use crate::effects::{Effect, Stage};
use crate::error::{Error, Result};
use crate::system::System;

/// Every cell's membrane as an impermeable moving polygon (see `cells::barrier`): each fluid
/// path near a cell is swept against the segments' motion over the step, a crossing is
/// reflected by an elastic collision with the segment's material point (momentum and kinetic
/// energy kept), and an independent point-in-polygon test then checks each side (a violation
/// is a *leak*, counted and repaired). A path is followed through its bounces off every
/// membrane it meets, so fluid between two close membranes stays outside both; beads of one
/// cell found inside another cell's membrane are counted too
/// ([`BarrierStats::bead_crossings`]). Counters are kept per cell. Runs first among the
/// boundaries, on the positions the drift and the membrane sub-steps produced, before any wrap.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct MembraneBarrier {
    stats: BarrierStats,
    per_cell: Vec<BarrierStats>,
}

/// What a checkpoint keeps: the totals (as before per-cell counters existed) and the per-cell
/// counters.
#[derive(Serialize, Deserialize)]
struct Saved {
    #[serde(flatten)]
    stats: BarrierStats,
    #[serde(default)]
    per_cell: Vec<BarrierStats>,
}

impl MembraneBarrier {
    /// Counters since the build (crossings bounced, leaks found), summed over the cells.
    pub fn stats(&self) -> BarrierStats {
        self.stats
    }

    /// Counters since the build of each cell (index of [`System::cells`]).
    pub fn per_cell(&self) -> &[BarrierStats] {
        &self.per_cell
    }
}

impl MembraneBarrier {
    /// Runs the barrier of `cells` on the particles of `input` (in its order) and adds the
    /// step's counters (a distributed run calls it on the particles it gathered).
    pub(crate) fn run(&mut self, cells: &[crate::cells::Cell], input: &mut BarrierInput<'_>) {
        let mut step = vec![BarrierStats::default(); cells.len()];
        barrier::apply(cells, input, &mut step);
        self.per_cell.resize(cells.len(), BarrierStats::default());
        for (total, s) in self.per_cell.iter_mut().zip(step) {
            *total += s;
            self.stats += s;
        }
    }
}

impl Boundary for MembraneBarrier {
    fn name(&self) -> &'static str {
        "membrane-barrier"
    }

    fn effects(&self) -> Vec<Effect> {
        vec![Effect::MembraneBarrier]
    }

    fn stage(&self) -> Stage {
        Stage::Barrier
    }

    fn needs_previous_positions(&self) -> bool {
        true
    }

    fn needs_particle_index(&self) -> bool {
        true
    }

    fn apply(&mut self, system: &mut System) -> Result<()> {
        let cells = system.cells.len();
        let idx: Vec<Vec<usize>> = (0..cells).map(|c| system.bead_indices(c)).collect();
        let (cell_list, mut input) = BarrierInput::of_system(system, &idx);
        self.run(cell_list, &mut input);
        Ok(())
    }

    fn save_state(&self) -> Option<serde_json::Value> {
        serde_json::to_value(Saved {
            stats: self.stats,
            per_cell: self.per_cell.clone(),
        })
        .ok()
    }

    fn load_state(&mut self, state: serde_json::Value) -> Result<()> {
        let s: Saved =
            serde_json::from_value(state).map_err(|e| Error::part_state(self.name(), e))?;
        self.stats = s.stats;
        self.per_cell = s.per_cell;
        Ok(())
    }
}
