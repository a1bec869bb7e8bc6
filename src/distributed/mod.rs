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
//! bounce-back, periodic axes, walls from geometry (fixed and moving bodies: the bounce-back and
//! the rigid motion of the frozen particles act particle by particle), the adaptive near-wall
//! force (its density counts summed over the ranks every step, exactly: integers),
//! Lees–Edwards sliding images on a single column of ranks (a grid with several columns is
//! refused naming it: which rank holds the cells a top-row cell meets across the sliding
//! boundary would change with the offset), and cells (membrane sub-steps, the membrane barrier,
//! contact, membrane viscosity): every rank holds every cell's beads and runs the cell stages on
//! all of them, a bead's force comes from the rank owning its cell, and the barrier runs on the
//! fluid near a membrane gathered from every rank in one process' order (`cells.rs`). User
//! parts are refused at
//! [`DistributedSimulation::new`] with a typed error naming the part.
//!
//! Ranks talk through a [`Communicator`]: [`ThreadComm`] (threads of one program, always
//! available) or, with the `mpi` feature, `MpiComm` (MPI processes started by `mpirun`).

mod cells;
mod collective;
mod comm;
mod decomposition;
mod halo;
mod launch;
#[cfg(feature = "mpi")]
mod mpi_comm;
mod reduce;
mod timed;
mod view;

pub use comm::{Communicator, ThreadComm, run_on_threads, thread_ranks};
pub use decomposition::RankGrid;
pub use launch::{Processes, Run};
#[cfg(feature = "mpi")]
pub use mpi_comm::MpiComm;
pub use timed::{CommStats, Timed};

use crate::boundary::MembraneBarrier;
use crate::cells::barrier::BarrierStats;
use crate::error::{Error, Result};
use crate::math::Vector;
use crate::particles::{ParticleId, SpeciesId};
use crate::simulation::{Observer, Simulation};
use collective::StepComm;
use decomposition::Decomposition;
use halo::Halo;
use view::PartStates;

/// Forces and boundaries a distributed run supports (each acts particle by particle, or is the
/// pair force the halo serves).
const SUPPORTED_FORCES: &[&str] = &[
    "dpd",
    "body-force",
    // Sums its density counts over the ranks (`reduce`).
    "near-wall-force",
    "wall-repulsion",
    "membrane",
    "membrane-contact",
    "membrane-viscosity",
];
const SUPPORTED_BOUNDARIES: &[&str] = &[
    "wall-bounce-back",
    "periodic-wrap",
    "geometry-walls",
    // On a single column of ranks (`reduce`).
    "lees-edwards",
    "membrane-barrier",
];

/// One rank's part of a simulation decomposed over ranks.
///
/// Every rank builds the same [`Simulation`] from the same scene (the build is deterministic)
/// and hands it here with its communicator; each keeps the particles of its own cells. Drive
/// every rank with the same calls in the same order: [`step`](Self::step), [`run`](Self::run)
/// and the gathers are collective.
pub struct DistributedSimulation<C: Communicator> {
    sim: Simulation,
    halo: Halo<StepComm<C>>,
    grid: RankGrid,
    /// The parts' states when the run was decomposed (the same on every rank).
    base: PartStates,
    /// The last whole-run view (rank 0).
    view: Option<Simulation>,
    /// The observers the simulation held: they look at the whole run on rank 0.
    observers: Vec<Box<dyn Observer>>,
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
    /// communicator's size ([`RankGrid::for_sliding_ranks`], a single column, for a box with
    /// Lees–Edwards sliding images).
    pub fn new(sim: Simulation, comm: C) -> Result<Self> {
        let dims = sim.system.cell_list.grid().dims();
        let grid = if sim.system.domain.sliding().is_some() {
            RankGrid::for_sliding_ranks(comm.size(), dims)?
        } else {
            RankGrid::for_ranks(comm.size(), dims)?
        };
        Self::with_grid(sim, comm, grid)
    }

    /// This rank's part of `sim` over `grid` (its rank count must be the communicator's; a box
    /// with Lees–Edwards sliding images needs a single column of ranks, `1 x N`).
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
            grid.check_sliding()?;
        }
        let dims = sim.system.cell_list.grid().dims();
        let layout =
            Decomposition::new(grid, dims, sim.system.domain.periodic_axes(), comm.rank())?;
        sim.system.cell_list.set_foreign(layout.foreign().to_vec());
        let predicted = sim.scene.integrator().needs_prediction();
        let comm = StepComm::new(comm, layout.neighbours(), halo::EXCHANGES_PER_STEP);
        let mut halo = Halo {
            comm,
            layout,
            predicted,
            beads: !sim.system.cells.is_empty(),
        };
        let base = view::part_states(&sim);
        let observers = std::mem::take(&mut sim.observers);
        {
            use crate::simulation::Exchange;
            // The build placed every particle: keep this rank's.
            halo.drop_halo(&mut sim.system);
        }
        Ok(Self {
            sim,
            halo,
            grid,
            base,
            observers,
            view: None,
        })
    }

    /// This rank's part of the run saved in the checkpoint `path` (by one process or by
    /// [`save`](Self::save) of a run on any number of ranks), over the rank grid
    /// [`RankGrid::for_ranks`] chooses: every rank reads the file. Continuing it gives the
    /// trajectory of the run that saved it, bit for bit.
    pub fn load(path: impl AsRef<std::path::Path>, comm: C) -> Result<Self> {
        Self::new(Simulation::load(path)?, comm)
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

    /// This rank's communicator (e.g. a [`Timed`] one's counts).
    pub fn communicator(&self) -> &C {
        &self.halo.comm.inner
    }

    /// This rank's communicator, for collective calls of the caller's own between steps
    /// (every rank must make them in the same order).
    pub fn communicator_mut(&mut self) -> &mut C {
        &mut self.halo.comm.inner
    }

    /// This rank's simulation: its own particles (between steps, no halo), its clock, its
    /// parts and timings. Its observables are this rank's share, not the whole run's.
    pub fn local(&self) -> &Simulation {
        &self.sim
    }

    /// Rank 0's `value` on every rank (collective): a quantity rank 0's observers measured that
    /// decides how every rank goes on (how far a cell has travelled, say).
    pub fn from_root(&mut self, value: f64) -> Result<f64> {
        let all = self
            .halo
            .comm
            .all_gather(value.to_bits().to_le_bytes().to_vec())?;
        let bytes: [u8; 8] = all
            .first()
            .and_then(|b| b.get(..8))
            .and_then(|b| b.try_into().ok())
            .ok_or_else(|| Error::Communication {
                rank: self.rank(),
                operation: "from-root",
                reason: "rank 0 sent no value".into(),
            })?;
        Ok(f64::from_bits(u64::from_le_bytes(bytes)))
    }

    /// Changes the time step on this rank ([`Simulation::set_dt`]; call it on every rank).
    pub fn set_dt(&mut self, dt: f64) -> Result<()> {
        self.sim.set_dt(dt)
    }

    /// Restarts the stage timings of this rank's simulation.
    pub fn reset_timings(&mut self) {
        self.sim.reset_timings();
    }

    /// Advances one step on every rank (collective).
    pub fn step(&mut self) -> Result<()> {
        self.run_steps(1, &mut [])
    }

    /// Advances `steps` steps (collective), stopping at the first error.
    pub fn run(&mut self, steps: u64) -> Result<()> {
        self.sim.check_steps(steps)?;
        self.run_steps(steps, &mut [])?;
        self.sim.check_finished(steps)
    }

    /// Advances `steps` steps (collective), calling after each step every observer that is
    /// due then with the whole run (rank 0 only; the others skip the call but take part in the
    /// gather), and each observer's `finish` after the last step, as
    /// [`Simulation::run_with`] does in one process. Every rank passes the same observers'
    /// schedules (build the same observers on every rank). An observer's error stops every
    /// rank.
    pub fn run_with(&mut self, steps: u64, observers: &mut [&mut dyn Observer]) -> Result<()> {
        self.sim.check_steps(steps)?;
        self.run_steps(steps, observers)?;
        self.sim.check_finished(steps)?;
        let step = self.sim.system.step;
        let outcome = match self.global()? {
            Some(view) => observers.iter_mut().try_for_each(|o| o.finish(view)),
            None => Ok(()),
        };
        self.halo.comm.agree(outcome, step, "observer")
    }

    /// The whole run as the [`Simulation`] one process would hold now, on rank 0 (`None` on
    /// the others; collective). Every particle crosses bit for bit; the parts' states are
    /// combined over the ranks (see the `view` notes in the module docs). The view is a copy:
    /// changing it changes nothing in the run.
    pub fn global(&mut self) -> Result<Option<&Simulation>> {
        let last = self.view.take();
        let gathered = view::gather_view(&self.sim, &self.base, &mut self.halo.comm, last);
        let outcome = gathered.map(|v| self.view = v);
        let step = self.sim.system.step;
        self.halo.comm.agree(outcome, step, "gather")?;
        Ok(self.view.as_ref())
    }

    /// The whole run as one process' [`Simulation`] on rank 0, taken out of the run (`None`
    /// on the others; collective, see [`global`](Self::global)).
    pub fn into_global(mut self) -> Result<Option<Simulation>> {
        self.global()?;
        Ok(self.view.take())
    }

    /// Saves the whole run to `path` on rank 0, in the file one process writes
    /// ([`Simulation::save`]): it loads into one process or into any number of ranks
    /// ([`load`](Self::load)). Collective: every rank returns rank 0's outcome.
    pub fn save(&mut self, path: impl AsRef<std::path::Path>) -> Result<()> {
        let written = match self.global()? {
            Some(view) => view.save(path).map_err(|e| e.to_string()),
            None => Ok(()),
        };
        let status = match &written {
            Ok(()) => vec![0],
            Err(e) => std::iter::once(1).chain(e.bytes()).collect(),
        };
        let all = self.halo.comm.all_gather(status)?;
        match all.first().and_then(|s| s.split_first()) {
            Some((0, _)) | None => Ok(()),
            Some((_, reason)) => Err(Error::Communication {
                rank: self.rank(),
                operation: "save",
                reason: format!(
                    "rank 0 could not write the checkpoint: {}",
                    String::from_utf8_lossy(reason)
                ),
            }),
        }
    }

    fn run_steps(&mut self, steps: u64, extra: &mut [&mut dyn Observer]) -> Result<()> {
        let Self {
            sim,
            halo,
            base,
            observers,
            view,
            ..
        } = self;
        let shares_pool = halo.comm.shares_thread_pool();
        let mut steps_on = |sim: &mut Simulation| -> Result<()> {
            for _ in 0..steps {
                halo.comm.begin_step();
                let outcome = sim.advance_with(Some(&mut *halo));
                let step = sim.system.step;
                halo.comm.end_step(outcome, step)?;
                let due = |o: &dyn Observer| o.is_due(step);
                if observers.iter().any(|o| due(o.as_ref())) || extra.iter().any(|o| due(&**o)) {
                    let gathered = view::gather_view(sim, base, &mut halo.comm, view.take());
                    let outcome = gathered
                        .map(|v| *view = v)
                        .and_then(|()| match view.as_ref() {
                            Some(v) => observers
                                .iter_mut()
                                .filter(|o| o.is_due(step))
                                .try_for_each(|o| o.observe(v))
                                .and_then(|()| {
                                    extra
                                        .iter_mut()
                                        .filter(|o| o.is_due(step))
                                        .try_for_each(|o| o.observe(v))
                                }),
                            None => Ok(()),
                        });
                    halo.comm.agree(outcome, step, "observer")?;
                }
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
                for w in s.counts() {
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
        "not yet supported by a distributed run (fluids, body forces, flat walls, walls from geometry, the near-wall force, Lees–Edwards images, periodic axes and cells are)",
    )
}
