//! Domain decomposition: one simulation spread over several ranks (MPI processes, or threads
//! standing in for them), bit-identical to one process.
//!
//! The cell list's cells are dealt out in blocks over a [`RankGrid`]; a rank keeps the
//! particles of its own cells. Each step, after the boundaries (the positions of `t + dt` are
//! known and wrapped), a rank sends the particles whose cell now belongs to a neighbour
//! (migration) and then copies of every particle within one cell of a neighbour's cells (the
//! halo). It then runs the same cell sort and the same half-stencil pair traversal as one
//! process over all cells it holds: a particle of its own cells meets every partner it would
//! meet in one process, in the same order (the traversal's order depends only on cells,
//! positions and ids; the pair noise only on the step and the two ids), so its force is the
//! same bit for bit. The halo is dropped after the forces; integration is per particle. The
//! fingerprint of the whole state after any number of steps is therefore that of one process,
//! for any rank grid and thread count (`tests/distributed.rs`).
//!
//! What runs distributed today: fluids, body forces, flat walls of frozen particles with
//! bounce-back, periodic axes, and cells (membrane sub-steps, the membrane barrier, contact,
//! membrane viscosity): every rank holds every cell's beads and runs the cell stages on all of
//! them, a bead's force comes from the rank owning its cell, and the barrier runs on the fluid
//! near a membrane gathered from every rank in one process' order (`cells.rs`). Lees–Edwards
//! sliding, the adaptive near-wall force, walls from geometry and user parts are refused at
//! [`DistributedSimulation::new`] with a typed error naming the part.
//!
//! Ranks talk through a [`Communicator`]: [`ThreadComm`] (threads of one program, always
//! available) or, with the `mpi` feature, `MpiComm` (MPI processes started by `mpirun`).

mod cells;
mod comm;
mod decomposition;
mod halo;
#[cfg(feature = "mpi")]
mod mpi_comm;

pub use comm::{Communicator, ThreadComm, run_on_threads, thread_ranks};
pub use decomposition::RankGrid;
#[cfg(feature = "mpi")]
pub use mpi_comm::MpiComm;

use crate::boundary::MembraneBarrier;
use crate::cells::barrier::BarrierStats;
use crate::error::{Error, Result};
use crate::math::Vector;
use crate::particles::{ParticleId, SpeciesId};
use crate::simulation::Simulation;
use decomposition::Decomposition;
use halo::Halo;

/// Forces and boundaries a distributed run supports (each acts particle by particle, or is the
/// pair force the halo serves).
const SUPPORTED_FORCES: &[&str] = &[
    "dpd",
    "body-force",
    "membrane",
    "membrane-contact",
    "membrane-viscosity",
];
const SUPPORTED_BOUNDARIES: &[&str] = &["wall-bounce-back", "periodic-wrap", "membrane-barrier"];

/// One rank's part of a simulation decomposed over ranks.
///
/// Every rank builds the same [`Simulation`] from the same scene (the build is deterministic)
/// and hands it here with its communicator; each keeps the particles of its own cells. Drive
/// every rank with the same calls in the same order: [`step`](Self::step), [`run`](Self::run)
/// and the gathers are collective.
pub struct DistributedSimulation<C: Communicator> {
    sim: Simulation,
    halo: Halo<C>,
    grid: RankGrid,
}

impl<C: Communicator> std::fmt::Debug for DistributedSimulation<C> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DistributedSimulation")
            .field("rank", &self.halo.layout.me())
            .field("grid", &self.grid)
            .field("local", &self.sim)
            .finish()
    }
}

/// Every particle of a distributed run, in id order (gathered on rank 0).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GatheredParticles {
    /// Stable ids, ascending.
    pub id: Vec<ParticleId>,
    /// Species.
    pub species: Vec<SpeciesId>,
    /// Positions (`r_c`).
    pub position: Vec<Vector>,
    /// Velocities (`r_c / t_DPD`).
    pub velocity: Vec<Vector>,
    /// Forces of the last evaluation (`kT / r_c`).
    pub force: Vec<Vector>,
    /// The rank that owns each particle (0 for one process).
    pub rank: Vec<usize>,
}

impl<C: Communicator> DistributedSimulation<C> {
    /// This rank's part of `sim`, over the rank grid [`RankGrid::for_ranks`] chooses for the
    /// communicator's size.
    pub fn new(sim: Simulation, comm: C) -> Result<Self> {
        let grid = RankGrid::for_ranks(comm.size(), sim.system.cell_list.grid().dims())?;
        Self::with_grid(sim, comm, grid)
    }

    /// This rank's part of `sim` over `grid` (its rank count must be the communicator's).
    pub fn with_grid(mut sim: Simulation, comm: C, grid: RankGrid) -> Result<Self> {
        if grid.ranks() != comm.size() {
            return Err(Error::invalid(
                "rank grid",
                format!("{} x {}", grid.columns, grid.rows),
                format!("the communicator has {} ranks", comm.size()),
            ));
        }
        for name in sim.force_names() {
            if !SUPPORTED_FORCES.contains(&name) {
                return Err(unsupported("force", name));
            }
        }
        for name in sim.boundary_names() {
            if !SUPPORTED_BOUNDARIES.contains(&name) {
                return Err(unsupported("boundary", name));
            }
        }
        if sim.system.domain.sliding().is_some() {
            return Err(unsupported("boundary", "lees-edwards"));
        }
        let dims = sim.system.cell_list.grid().dims();
        let layout =
            Decomposition::new(grid, dims, sim.system.domain.periodic_axes(), comm.rank())?;
        let predicted = sim.scene.integrator().needs_prediction();
        let mut halo = Halo {
            comm,
            layout,
            predicted,
            beads: !sim.system.cells.is_empty(),
        };
        {
            use crate::simulation::Exchange;
            // The build placed every particle: keep this rank's.
            halo.drop_halo(&mut sim.system);
        }
        Ok(Self { sim, halo, grid })
    }

    /// The rank grid.
    pub fn grid(&self) -> RankGrid {
        self.grid
    }

    /// This rank.
    pub fn rank(&self) -> usize {
        self.halo.layout.me()
    }

    /// Number of ranks.
    pub fn ranks(&self) -> usize {
        self.grid.ranks()
    }

    /// This rank's simulation: its own particles (between steps, no halo), its clock, its
    /// parts and timings. Its observables are this rank's share, not the whole run's.
    pub fn local(&self) -> &Simulation {
        &self.sim
    }

    /// Advances one step on every rank (collective).
    pub fn step(&mut self) -> Result<()> {
        self.run_steps(1)
    }

    /// Advances `steps` steps (collective), stopping at the first error.
    pub fn run(&mut self, steps: u64) -> Result<()> {
        self.sim.check_steps(steps)?;
        self.run_steps(steps)?;
        self.sim.check_finished(steps)
    }

    fn run_steps(&mut self, steps: u64) -> Result<()> {
        let Self { sim, halo, .. } = self;
        let shares_pool = halo.comm.shares_thread_pool();
        let mut steps_on = |sim: &mut Simulation| -> Result<()> {
            for _ in 0..steps {
                sim.advance_with(Some(&mut *halo))?;
            }
            Ok(())
        };
        if shares_pool {
            steps_on(sim)
        } else {
            sim.in_pool(steps_on)
        }
    }

    /// Every particle of the run, in id order, on rank 0 (`None` on the others; collective).
    pub fn gather(&mut self) -> Result<Option<GatheredParticles>> {
        let p = &self.sim.system.particles;
        let mut data = Vec::with_capacity(p.len() * 56);
        for k in 0..p.len() {
            if !self.holds_as_owner(k) {
                continue;
            }
            let word = u64::from(p.id[k].0) | (u64::from(p.species[k].0) << 32);
            data.extend_from_slice(&word.to_le_bytes());
            for v in [p.position[k], p.velocity[k], p.force[k]] {
                data.extend_from_slice(&v.x.to_bits().to_le_bytes());
                data.extend_from_slice(&v.y.to_bits().to_le_bytes());
            }
        }
        let all = self.halo.comm.all_gather(data)?;
        if self.rank() != 0 {
            return Ok(None);
        }
        let mut rows: Vec<(u64, [f64; 6], usize)> = Vec::new();
        for (rank, part) in all.iter().enumerate() {
            for r in part.chunks_exact(56) {
                let w = |i: usize| {
                    let mut b = [0u8; 8];
                    b.copy_from_slice(&r[8 * i..8 * i + 8]);
                    u64::from_le_bytes(b)
                };
                rows.push((
                    w(0),
                    std::array::from_fn(|i| f64::from_bits(w(i + 1))),
                    rank,
                ));
            }
        }
        rows.sort_unstable_by_key(|(head, _, _)| *head as u32);
        let mut g = GatheredParticles::default();
        for (head, v, rank) in rows {
            g.id.push(ParticleId(head as u32));
            g.species.push(SpeciesId((head >> 32) as u16));
            g.position.push(Vector::new(v[0], v[1]));
            g.velocity.push(Vector::new(v[2], v[3]));
            g.force.push(Vector::new(v[4], v[5]));
            g.rank.push(rank);
        }
        Ok(Some(g))
    }

    /// The number of particles on every rank together (collective).
    pub fn particle_count(&mut self) -> Result<usize> {
        let n = (0..self.sim.system.particles.len())
            .filter(|&k| self.holds_as_owner(k))
            .count() as u64;
        let all = self.halo.comm.all_gather(n.to_le_bytes().to_vec())?;
        let mut total = 0u64;
        for part in all {
            let mut b = [0u8; 8];
            b.copy_from_slice(part.get(..8).unwrap_or(&[0; 8]));
            total += u64::from_le_bytes(b);
        }
        Ok(total as usize)
    }
}

impl<C: Communicator> DistributedSimulation<C> {
    /// `true` if this rank reports particle `k` in the gathers: every particle it holds but a
    /// bead outside its own cells (every rank holds every bead; the owner of its cell reports
    /// it).
    fn holds_as_owner(&self, k: usize) -> bool {
        let s = &self.sim.system;
        !self.halo.beads || !cells::is_bead(s, k) || self.halo.owns_cell_of(s, k)
    }

    /// The membrane barrier's counters of each cell since the build, for the whole run
    /// (collective; `None` without a barrier). Every rank runs the barrier on every particle
    /// near a membrane (see the module docs), so each holds the run's counters once: they are
    /// checked equal over the ranks and returned once, not summed (which would count every
    /// event once per rank).
    pub fn barrier_stats(&mut self) -> Result<Option<Vec<BarrierStats>>> {
        let mine = self
            .sim
            .boundary::<MembraneBarrier>()
            .map(|b| b.per_cell().to_vec());
        let mut data = Vec::new();
        if let Some(stats) = &mine {
            for s in stats {
                for w in [
                    s.candidates,
                    s.sweeps,
                    s.bounces,
                    s.sticks,
                    s.leaks,
                    s.bead_crossings,
                ] {
                    data.extend_from_slice(&w.to_le_bytes());
                }
            }
        }
        let all = self.halo.comm.all_gather(data)?;
        if all.iter().any(|d| *d != all[0]) {
            return Err(Error::Communication {
                rank: self.rank(),
                operation: "barrier counters",
                reason: "the ranks' barrier counters differ".into(),
            });
        }
        Ok(mine)
    }

    /// Every cell's membrane force (ring order, `kT / r_c`) at the end of the last sub-step,
    /// for the whole run (collective). Every rank sub-steps every cell the same way: the
    /// forces are checked bit-equal over the ranks and returned once.
    pub fn membrane_forces(&mut self) -> Result<Vec<Vec<Vector>>> {
        let forces: Vec<Vec<Vector>> = self
            .sim
            .system
            .cells
            .iter()
            .map(|c| c.membrane_forces().to_vec())
            .collect();
        let mut data = Vec::new();
        for v in forces.iter().flatten() {
            data.extend_from_slice(&v.x.to_bits().to_le_bytes());
            data.extend_from_slice(&v.y.to_bits().to_le_bytes());
        }
        let all = self.halo.comm.all_gather(data)?;
        if all.iter().any(|d| *d != all[0]) {
            return Err(Error::Communication {
                rank: self.rank(),
                operation: "membrane forces",
                reason: "the ranks' membrane forces differ".into(),
            });
        }
        Ok(forces)
    }
}

impl GatheredParticles {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.id.len()
    }

    /// `true` if there are none.
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }

    /// Every particle of one process' `sim`, in id order (to compare with a distributed run).
    pub fn of(sim: &Simulation) -> Self {
        let p = sim.particles();
        let mut order: Vec<usize> = (0..p.len()).collect();
        order.sort_unstable_by_key(|&k| p.ids()[k]);
        Self {
            id: order.iter().map(|&k| p.ids()[k]).collect(),
            species: order.iter().map(|&k| p.species()[k]).collect(),
            position: order.iter().map(|&k| p.positions()[k]).collect(),
            velocity: order.iter().map(|&k| p.velocities()[k]).collect(),
            force: order.iter().map(|&k| p.forces()[k]).collect(),
            rank: vec![0; p.len()],
        }
    }

    /// FNV-1a 64 over the particle count and, per particle in id order, id, species index,
    /// position, velocity and force (every float as its IEEE-754 bits; not the owner rank):
    /// equal states, equal numbers.
    pub fn fingerprint(&self) -> u64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        let mut eat = |w: u64| {
            for b in w.to_le_bytes() {
                h ^= u64::from(b);
                h = h.wrapping_mul(0x0100_0000_01b3);
            }
        };
        eat(self.len() as u64);
        for k in 0..self.len() {
            eat(u64::from(self.id[k].0));
            eat(u64::from(self.species[k].0));
            for v in [self.position[k], self.velocity[k], self.force[k]] {
                eat(v.x.to_bits());
                eat(v.y.to_bits());
            }
        }
        h
    }
}

fn unsupported(kind: &'static str, name: &str) -> Error {
    Error::invalid(
        kind,
        name,
        "not yet supported by a distributed run (fluids, body forces, flat walls, periodic axes and cells are)",
    )
}
