//! The parts of the step beyond the fluid that a distributed run needs: the global reduction
//! of the forces' `prepare` stage (the adaptive near-wall force's density counts) and the rank
//! grids of a box with Lees–Edwards sliding images.
//!
//! **Reduction.** A rank's halo, seen as a [`GlobalReduction`], owns the particles of its own
//! cells and sums counts over every rank by an all-gather, adding the ranks' integers (exact, so
//! the order does not matter): one process' counts on every rank, every step.
//!
//! **Sliding images.** Across the sliding boundary the top row of cells meets the row-0 cells
//! whose images, displaced by the offset `delta`, come within a cell of it: which cells those are
//! changes as `delta` grows, so on a grid with several rank columns the rank a top-row cell
//! meets changes during the run. With a single column of ranks (ranks stacked along y, each
//! spanning all of x) the top rank holds the whole of row 0 in its halo and the bottom rank the
//! whole top row, whatever `delta` is: the neighbours stay fixed, and the stencil applies the
//! shift `(delta + m L_x, L_y)` and the image velocity `U` to the plain copies the halo carries
//! (positions in the box and velocities as the wrap left them), as in one process. Sliding runs
//! are therefore restricted to such grids.

use crate::distributed::comm::Communicator;
use crate::distributed::decomposition::RankGrid;
use crate::distributed::halo::Halo;
use crate::error::{Error, Result};
use crate::forces::reduction::GlobalReduction;
use crate::system::System;

impl<C: Communicator> GlobalReduction for Halo<C> {
    fn owns(&self, system: &System, k: usize) -> bool {
        let cell = system
            .cell_list
            .grid()
            .cell_of(system.particles.position[k]);
        self.layout.owner(cell) == self.layout.me()
    }

    fn sum_counts(&mut self, counts: &mut [u64]) -> Result<()> {
        let data = counts.iter().flat_map(|c| c.to_le_bytes()).collect();
        let all = self.comm.all_gather(data)?;
        counts.fill(0);
        for (rank, part) in all.iter().enumerate() {
            if part.len() != 8 * counts.len() {
                return Err(Error::Communication {
                    rank: self.layout.me(),
                    operation: "sum counts",
                    reason: format!(
                        "rank {rank} sent {} bytes for {} counts",
                        part.len(),
                        counts.len()
                    ),
                });
            }
            for (c, b) in counts.iter_mut().zip(part.chunks_exact(8)) {
                let mut w = [0u8; 8];
                w.copy_from_slice(b);
                *c += u64::from_le_bytes(w);
            }
        }
        Ok(())
    }
}

impl RankGrid {
    /// The grid of `ranks` ranks for a box with Lees–Edwards sliding images over `nx x ny`
    /// cells: a single column, `1 x ranks`, when every rank gets at least two rows of cells.
    /// Each rank then spans all of x, so the top and bottom ranks hold the whole rows the
    /// sliding stencils reach whatever the offset (see "Distributed runs" in
    /// `docs/architecture.md`).
    pub fn for_sliding_ranks(ranks: usize, (nx, ny): (usize, usize)) -> Result<Self> {
        let g = Self::new(1, ranks.max(1))?;
        if !g.fits((nx, ny)) {
            return Err(Error::invalid(
                "ranks",
                ranks,
                format!(
                    "a box with sliding images is decomposed into a single column of ranks, and \
                     {ranks} ranks would leave fewer than 2 of the {ny} rows of cells to a rank"
                ),
            ));
        }
        Ok(g)
    }

    /// Refuses a grid with more than one column of ranks for a box with sliding images: the
    /// rank that holds the cells a top-row cell meets across the sliding boundary would change
    /// with the offset.
    pub(crate) fn check_sliding(&self) -> Result<()> {
        if self.columns == 1 {
            return Ok(());
        }
        Err(Error::invalid(
            "rank grid",
            format!("{} x {}", self.columns, self.rows),
            "a box with Lees–Edwards sliding images runs on a single column of ranks (1 x N): \
             with several columns, which rank holds the cells a top-row cell meets across the \
             sliding boundary changes with the offset",
        ))
    }
}
