//! The particles that cross between ranks: migration of those whose cell changed owner, and
//! the halo of copies within one cell of a rank's own cells.

use crate::distributed::comm::Communicator;
use crate::distributed::decomposition::Decomposition;
use crate::error::{Error, Result};
use crate::math::Vector;
use crate::particles::{ParticleId, Particles, SpeciesId};
use crate::simulation::Exchange;
use crate::system::System;

/// A particle on the wire: id and species in one word, then position, velocity and (when the
/// integrator predicts one) the predicted velocity, every float as its IEEE-754 bits.
const BASE_WORDS: usize = 5;

/// The exchanges of one step with the neighbours: migration, then the halo.
pub(crate) const EXCHANGES_PER_STEP: usize = 2;

/// This rank's side of the particle traffic.
pub(crate) struct Halo<C> {
    pub(crate) comm: C,
    pub(crate) layout: Decomposition,
    /// Whether the particles carry a predicted velocity.
    pub(crate) predicted: bool,
    /// Whether every rank holds every membrane bead (a scene with cells): beads then neither
    /// migrate nor enter the halo, and stay when it is dropped (`distributed::cells`).
    pub(crate) beads: bool,
}

impl<C: Communicator> Halo<C> {
    fn words(&self) -> usize {
        BASE_WORDS + if self.predicted { 2 } else { 0 }
    }

    fn encode(&self, p: &Particles, k: usize, out: &mut Vec<u8>) {
        let word = u64::from(p.id[k].0) | (u64::from(p.species[k].0) << 32);
        out.extend_from_slice(&word.to_le_bytes());
        let mut put = |v: Vector| {
            out.extend_from_slice(&v.x.to_bits().to_le_bytes());
            out.extend_from_slice(&v.y.to_bits().to_le_bytes());
        };
        put(p.position[k]);
        put(p.velocity[k]);
        if self.predicted {
            put(p.predicted_velocity[k]);
        }
    }

    fn decode_into(&self, data: &[u8], p: &mut Particles) -> Result<usize> {
        let size = 8 * self.words();
        if !data.len().is_multiple_of(size) {
            return Err(Error::Communication {
                rank: self.layout.me(),
                operation: "decode",
                reason: format!(
                    "{} bytes is not a whole number of {size}-byte particles",
                    data.len()
                ),
            });
        }
        let word = |r: &[u8], i: usize| {
            let mut b = [0u8; 8];
            b.copy_from_slice(&r[8 * i..8 * i + 8]);
            u64::from_le_bytes(b)
        };
        let vector = |r: &[u8], i: usize| {
            Vector::new(f64::from_bits(word(r, i)), f64::from_bits(word(r, i + 1)))
        };
        for r in data.chunks_exact(size) {
            let head = word(r, 0);
            p.push_moving(
                ParticleId(head as u32),
                SpeciesId((head >> 32) as u16),
                vector(r, 1),
                vector(r, 3),
                self.predicted.then(|| vector(r, 5)),
            );
        }
        // The start-of-step positions were read by the barrier already; arrivals only need
        // the slots (the next step copies them from the positions).
        if !p.previous_position.is_empty() {
            p.previous_position.resize(p.len(), Vector::ZERO);
        }
        Ok(data.len() / size)
    }

    /// Sends `buffers[k]` to neighbour `k` and appends what the neighbours send.
    fn swap(&mut self, buffers: Vec<Vec<u8>>, p: &mut Particles) -> Result<()> {
        let neighbours = self.layout.neighbours().to_vec();
        let outgoing = neighbours.iter().copied().zip(buffers).collect();
        for data in self.comm.exchange(outgoing, &neighbours)? {
            self.decode_into(&data, p)?;
        }
        Ok(())
    }

    fn neighbour_index(&self, rank: usize) -> Option<usize> {
        self.layout.neighbours().binary_search(&rank).ok()
    }
}

impl<C: Communicator> Exchange for Halo<C> {
    fn fill_halo(&mut self, system: &mut System) -> Result<()> {
        let n_neighbours = self.layout.neighbours().len();
        if n_neighbours == 0 {
            return Ok(());
        }
        let me = self.layout.me();
        let old_len = system.particles.len();
        // Only particles that were in a border cell at the last sort can have left this rank's
        // cells or come within a cell of a neighbour's: `(index, cell now)` of each.
        let candidates: Vec<(usize, usize)> = {
            let list = &system.cell_list;
            let grid = list.grid();
            let pos = &system.particles.position;
            let starts = list.cell_starts();
            if starts.len() == grid.cell_count() + 1
                && starts[grid.cell_count()] as usize == old_len
            {
                self.layout
                    .border()
                    .iter()
                    .flat_map(|&c| list.cell_range(c as usize))
                    .map(|k| (k, grid.cell_of(pos[k])))
                    .collect()
            } else {
                (0..old_len).map(|k| (k, grid.cell_of(pos[k]))).collect()
            }
        };
        let candidates = if self.beads {
            let bead = &system.is_membrane;
            let species = &system.particles.species;
            candidates
                .into_iter()
                .filter(|&(k, _)| !bead[species[k].index()])
                .collect()
        } else {
            candidates
        };
        // Migration: a particle whose cell now belongs to a neighbour is sent to it. It moved
        // less than a cell, so it lies in this rank's halo and stays here as a copy until the
        // halo is dropped: the new owner does not send it back. Anything that moved further is
        // a run gone unstable.
        let mut buffers = vec![Vec::new(); n_neighbours];
        {
            let p = &system.particles;
            for &(k, c) in &candidates {
                let owner = self.layout.owner(c);
                if owner == me {
                    continue;
                }
                let Some(to) = self.neighbour_index(owner) else {
                    return Err(Error::Unstable {
                        step: system.step,
                        particle: p.id[k],
                        quantity: "position",
                        value: p.position[k].length(),
                        hint: format!(
                            "it moved from rank {me} to rank {owner}, more than a cell in one \
                             step; reduce dt"
                        ),
                    });
                };
                self.encode(p, k, &mut buffers[to]);
            }
        }
        // The arrivals from neighbour `k` are `arrived[k]..arrived[k + 1]`.
        let mut arrived = vec![old_len];
        let neighbours = self.layout.neighbours().to_vec();
        let outgoing = neighbours.iter().copied().zip(buffers).collect();
        for data in self.comm.exchange(outgoing, &neighbours)? {
            self.decode_into(&data, &mut system.particles)?;
            arrived.push(system.particles.len());
        }
        // Halo: every particle of this rank's cells within a cell of a neighbour's cells,
        // copied to it (but an arrival not back to where it came from).
        let mut buffers = vec![Vec::new(); n_neighbours];
        {
            let grid = system.cell_list.grid();
            let p = &system.particles;
            for &(k, c) in &candidates {
                if self.layout.owner(c) == me {
                    for &to in self.layout.halo_targets(c) {
                        self.encode(p, k, &mut buffers[to as usize]);
                    }
                }
            }
            for (from, w) in arrived.windows(2).enumerate() {
                for k in w[0]..w[1] {
                    let c = grid.cell_of(p.position[k]);
                    for &to in self.layout.halo_targets(c) {
                        if to as usize != from {
                            self.encode(p, k, &mut buffers[to as usize]);
                        }
                    }
                }
            }
        }
        self.swap(buffers, &mut system.particles)?;
        Ok(())
    }

    fn reduction(&mut self) -> &mut dyn crate::forces::reduction::GlobalReduction {
        self
    }

    fn drop_halo(&mut self, system: &mut System) {
        if self.layout.neighbours().is_empty() {
            return;
        }
        if self.beads {
            let me = self.layout.me();
            let layout = &self.layout;
            let bead = &system.is_membrane;
            system.cell_list.keep_cells_or(
                &mut system.particles,
                |c| layout.owner(c) == me,
                |p, k| bead[p.species[k].index()],
            );
        } else {
            system
                .cell_list
                .keep_cell_runs(&mut system.particles, self.layout.owned_runs());
        }
        if system.track_index {
            system.rebuild_index();
        }
    }

    fn spans_ranks(&self, boundary: &dyn crate::boundary::Boundary) -> bool {
        self.beads && boundary.name() == "membrane-barrier"
    }

    fn apply_boundary(
        &mut self,
        boundary: &mut dyn crate::boundary::Boundary,
        system: &mut System,
    ) -> Result<()> {
        let any: &mut dyn std::any::Any = boundary;
        match any.downcast_mut::<crate::boundary::MembraneBarrier>() {
            Some(b) => self.distributed_barrier(b, system),
            None => Err(Error::invalid(
                "boundary",
                "membrane-barrier",
                "a distributed run needs the built-in membrane barrier",
            )),
        }
    }

    fn share_forces(&mut self, system: &mut System) -> Result<()> {
        if self.beads {
            self.share_bead_forces(system)
        } else {
            Ok(())
        }
    }
}
