//! Cells in a distributed run: every rank holds every cell's beads and runs the cell stages
//! (membrane sub-steps, contact, membrane viscosity, the guard's membrane checks) on all of
//! them, the same on every rank; what one rank alone knows crosses in canonical order.
//!
//! - **Pair forces on beads.** A bead's DPD partners are the particles of the 3 x 3 cell-list
//!   cells around its own, which only the rank owning that cell holds (its halo). That rank's
//!   force on the bead (pair force, then the bead-only forces in list order, exactly as one
//!   process sums them) is sent to every rank after the forces ([`Halo::share_bead_forces`]).
//! - **The membrane barrier.** It follows the fluid particles in storage order, and each
//!   bounce reads and changes the velocities of the two beads hit, so the order of the
//!   bounces off one cell decides the beads' (and the particles') velocities to the last bit.
//!   Each rank picks its fluid particles whose path meets a membrane's box (the only ones the
//!   barrier reads, [`candidates`]), every rank gathers all of them, sorts them by
//!   the key of one process' storage order `(cell-list cell at the start of the step, id)`,
//!   runs the barrier on them and every bead, and keeps the results of its own particles and
//!   of the beads ([`Halo::distributed_barrier`]). Every rank counts the same barrier events.

use crate::boundary::MembraneBarrier;
use crate::cells::Cell;
use crate::cells::barrier::{self, BarrierInput};
use crate::cells::cell_bins::CellBins;
use crate::distributed::comm::Communicator;
use crate::distributed::halo::Halo;
use crate::error::{Error, Result};
use crate::math::Vector;
use crate::math::bounding_box;
use crate::particles::{ParticleId, SpeciesId};
use crate::system::System;

/// Little-endian `u64` words of a message.
fn words(data: &[u8]) -> impl Iterator<Item = u64> + '_ {
    data.chunks_exact(8).map(|b| {
        let mut w = [0u8; 8];
        w.copy_from_slice(b);
        u64::from_le_bytes(w)
    })
}

fn put(out: &mut Vec<u8>, v: Vector) {
    out.extend_from_slice(&v.x.to_bits().to_le_bytes());
    out.extend_from_slice(&v.y.to_bits().to_le_bytes());
}

fn vector(w: &[u64], i: usize) -> Vector {
    Vector::new(f64::from_bits(w[i]), f64::from_bits(w[i + 1]))
}

/// `true` if particle `k` is a membrane bead.
pub(crate) fn is_bead(system: &System, k: usize) -> bool {
    system.is_membrane[system.particles.species[k].index()]
}

impl<C: Communicator> Halo<C> {
    fn malformed(&self, operation: &'static str, bytes: usize, size: usize) -> Error {
        Error::Communication {
            rank: self.layout.me(),
            operation,
            reason: format!("{bytes} bytes is not a whole number of {size}-byte records"),
        }
    }

    /// `true` if this rank owns the cell-list cell of particle `k` now.
    pub(crate) fn owns_cell_of(&self, system: &System, k: usize) -> bool {
        let c = system
            .cell_list
            .grid()
            .cell_of(system.particles.position[k]);
        self.layout.owner(c) == self.layout.me()
    }

    /// After the forces: every bead's force as the rank owning its cell computed it, on every
    /// rank (the others summed a partial neighbourhood).
    pub(crate) fn share_bead_forces(&mut self, system: &mut System) -> Result<()> {
        if self.comm.size() == 1 {
            return Ok(());
        }
        let mut data = Vec::new();
        for k in 0..system.particles.len() {
            if is_bead(system, k) && self.owns_cell_of(system, k) {
                data.extend_from_slice(&u64::from(system.particles.id[k].0).to_le_bytes());
                put(&mut data, system.particles.force[k]);
            }
        }
        let all = self.comm.all_gather(data)?;
        for part in all {
            if !part.len().is_multiple_of(24) {
                return Err(self.malformed("bead forces", part.len(), 24));
            }
            let w: Vec<u64> = words(&part).collect();
            for r in w.chunks_exact(3) {
                let id = ParticleId(r[0] as u32);
                let k = system.index_of(id).ok_or_else(|| Error::Communication {
                    rank: self.layout.me(),
                    operation: "bead forces",
                    reason: format!("bead {} is not held here", id.0),
                })?;
                system.particles.force[k] = vector(r, 1);
            }
        }
        Ok(())
    }

    /// The membrane barrier over every rank's fluid, in one process' order (see the module
    /// docs); the counters of `b` grow by the whole run's events, the same on every rank.
    pub(crate) fn distributed_barrier(
        &mut self,
        b: &mut MembraneBarrier,
        system: &mut System,
    ) -> Result<()> {
        let n_cells = system.cells.len();
        let idx: Vec<Vec<usize>> = (0..n_cells).map(|c| system.bead_indices(c)).collect();
        let predicted = !system.particles.predicted_velocity.is_empty();
        let record = if predicted { 10 } else { 8 };
        // This rank's candidates: (key, storage index), in storage order.
        let mine: Vec<usize> = {
            let (cells, input) = BarrierInput::of_system(system, &idx);
            candidates(cells, &input)
        };
        let grid = system.cell_list.grid();
        let key = |p: &crate::particles::Particles, k: usize| -> u64 {
            ((grid.cell_of(p.previous_position[k]) as u64) << 32) | u64::from(p.id[k].0)
        };
        let mut data = Vec::with_capacity(mine.len() * record * 8);
        {
            let p = &system.particles;
            for &k in &mine {
                data.extend_from_slice(&key(p, k).to_le_bytes());
                data.extend_from_slice(&u64::from(p.species[k].0).to_le_bytes());
                put(&mut data, p.previous_position[k]);
                put(&mut data, p.position[k]);
                put(&mut data, p.velocity[k]);
                if predicted {
                    put(&mut data, p.predicted_velocity[k]);
                }
            }
        }
        let all = if self.comm.size() == 1 {
            vec![data]
        } else {
            self.comm.all_gather(data)?
        };
        let me = self.layout.me();
        // (key, rank, record) of every candidate of the run.
        let mut rows: Vec<(u64, usize, Vec<u64>)> = Vec::new();
        for (rank, part) in all.iter().enumerate() {
            if !part.len().is_multiple_of(record * 8) {
                return Err(self.malformed("barrier", part.len(), record * 8));
            }
            let w: Vec<u64> = words(part).collect();
            for r in w.chunks_exact(record) {
                rows.push((r[0], rank, r.to_vec()));
            }
        }
        rows.sort_unstable_by_key(|r| r.0);
        // The barrier's arrays: the candidates in key order, then every bead.
        let beads: Vec<usize> = idx.iter().flatten().copied().collect();
        let n = rows.len() + beads.len();
        let mut position = Vec::with_capacity(n);
        let mut velocity = Vec::with_capacity(n);
        let mut pred = Vec::with_capacity(if predicted { n } else { 0 });
        let mut previous = Vec::with_capacity(n);
        let mut species = Vec::with_capacity(n);
        let mut id = Vec::with_capacity(n);
        for (k, _, r) in &rows {
            id.push(ParticleId(*k as u32));
            species.push(SpeciesId(r[1] as u16));
            previous.push(vector(r, 2));
            position.push(vector(r, 4));
            velocity.push(vector(r, 6));
            if predicted {
                pred.push(vector(r, 8));
            }
        }
        {
            let p = &system.particles;
            for &k in &beads {
                id.push(p.id[k]);
                species.push(p.species[k]);
                previous.push(p.previous_position[k]);
                position.push(p.position[k]);
                velocity.push(p.velocity[k]);
                if predicted {
                    pred.push(p.predicted_velocity[k]);
                }
            }
        }
        let mut next = rows.len();
        let bead_index: Vec<Vec<usize>> = idx
            .iter()
            .map(|ring| {
                let start = next;
                next += ring.len();
                (start..next).collect()
            })
            .collect();
        let mut input = BarrierInput {
            domain: &system.domain,
            dt: system.dt,
            position: &mut position,
            velocity: &mut velocity,
            predicted: &mut pred,
            previous: &previous,
            species: &species,
            id: &id,
            inv_mass: &system.inv_mass,
            is_membrane: &system.is_membrane,
            bead_index: &bead_index,
        };
        b.run(&system.cells, &mut input);
        // Back into storage: this rank's candidates (matched by key) and the beads.
        let p = &mut system.particles;
        let mut own: Vec<(u64, usize)> = mine.iter().map(|&k| (key(p, k), k)).collect();
        own.sort_unstable();
        let mut own = own.into_iter();
        for (j, (_, rank, _)) in rows.iter().enumerate() {
            if *rank != me {
                continue;
            }
            let Some((_, k)) = own.next() else { break };
            p.position[k] = position[j];
            p.velocity[k] = velocity[j];
            if predicted {
                p.predicted_velocity[k] = pred[j];
            }
        }
        for (j, &k) in beads.iter().enumerate() {
            let t = rows.len() + j;
            p.velocity[k] = velocity[t];
            if predicted {
                p.predicted_velocity[k] = pred[t];
            }
        }
        Ok(())
    }
}

/// The fluid particles (storage indices, ascending) whose path over the step meets the box of a
/// cell's membrane: the only ones [`barrier::apply`] reads or changes (it lists the cells near a path and
/// tests each box the same way; every other particle it passes over). A distributed run
/// gathers exactly these from every rank to run the barrier on them in one order.
pub(crate) fn candidates(cells: &[Cell], input: &BarrierInput<'_>) -> Vec<usize> {
    let boxes: Vec<(Vector, Vector, Vector)> = input
        .bead_index
        .iter()
        .map(|idx| {
            let (old, new, _) = barrier::bead_chains(input, idx);
            let (lo, hi) = bounding_box(old.iter().chain(new.iter()).copied());
            (lo, hi, 0.5 * (lo + hi))
        })
        .collect();
    let d = *input.domain;
    let dt = input.dt;
    let plain: Vec<(Vector, Vector)> = boxes.iter().map(|&(lo, hi, _)| (lo, hi)).collect();
    let bins = (cells.len() > 1 && d.sliding().is_none())
        .then(|| CellBins::new(&d, &plain, barrier::BIN_SIDE, barrier::BIN_MARGIN));
    let all: Vec<usize> = (0..cells.len()).collect();
    let mut out = Vec::new();
    for i in 0..input.position.len() {
        let sp = input.species[i].index();
        if input.inv_mass[sp] == 0.0 || input.is_membrane[sp] {
            continue;
        }
        let p0_raw = input.previous[i];
        let dp = d.minimum_image(input.position[i] - p0_raw);
        let listed: &[usize] = match &bins {
            Some(b) if dp.abs().max_element() < barrier::BIN_MARGIN => b.at(p0_raw),
            _ => &all,
        };
        let near = listed.iter().any(|&c| {
            let (lo, hi, origin) = boxes[c];
            let off = d.minimum_image(p0_raw - origin) - (p0_raw - origin);
            let p0 = p0_raw + off;
            let u = d.image_velocity_between(p0, p0_raw);
            let p1 = if u != Vector::ZERO {
                p0 + dp + u * dt
            } else {
                p0 + dp
            };
            !(p0.max(p1).cmplt(lo).any() || p0.min(p1).cmpgt(hi).any())
        });
        if near {
            out.push(i);
        }
    }
    out
}
