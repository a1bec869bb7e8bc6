//! One program, one process or many: the same experiment code runs alone or under `mpirun`.

use std::path::Path;

#[cfg(feature = "mpi")]
use crate::distributed::DistributedSimulation;
use crate::error::Result;
use crate::simulation::{Observer, Simulation};

/// The processes a program runs on: one, or (with the `mpi` feature, when started by
/// `mpirun -np N` with `N > 1`) the MPI ranks of `MPI_COMM_WORLD`. Make one at the start of
/// `main` and hand every simulation to [`run`](Self::run).
pub enum Processes {
    /// One process.
    One,
    /// MPI ranks.
    #[cfg(feature = "mpi")]
    Mpi(crate::distributed::MpiComm),
}

impl std::fmt::Debug for Processes {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Processes({} of {})", self.rank(), self.count())
    }
}

impl Processes {
    /// The processes this program was started on: MPI's world when built with the `mpi`
    /// feature and started on more than one process, else one. Call it once per program (MPI
    /// is initialised once per process; a second call is an
    /// [`Error::Communication`](crate::error::Error::Communication)) and run every simulation
    /// on what it returns.
    pub fn from_environment() -> Result<Self> {
        #[cfg(feature = "mpi")]
        {
            use crate::distributed::Communicator;
            let comm = crate::distributed::MpiComm::init()?;
            if comm.size() > 1 {
                return Ok(Self::Mpi(comm));
            }
        }
        Ok(Self::One)
    }

    /// This process' rank (0 alone).
    pub fn rank(&self) -> usize {
        match self {
            Self::One => 0,
            #[cfg(feature = "mpi")]
            Self::Mpi(c) => crate::distributed::Communicator::rank(c),
        }
    }

    /// Number of processes.
    pub fn count(&self) -> usize {
        match self {
            Self::One => 1,
            #[cfg(feature = "mpi")]
            Self::Mpi(c) => crate::distributed::Communicator::size(c),
        }
    }

    /// `true` on the process that prints summaries and writes files (rank 0).
    pub fn is_root(&self) -> bool {
        self.rank() == 0
    }

    /// `sim` run on these processes: itself alone, or decomposed over the ranks
    /// ([`DistributedSimulation::new`](crate::distributed::DistributedSimulation::new)). Every
    /// rank passes the same simulation.
    pub fn run(&mut self, sim: Simulation) -> Result<Run<'_>> {
        match self {
            Self::One => Ok(Run(Inner::One(Box::new(sim), std::marker::PhantomData))),
            #[cfg(feature = "mpi")]
            Self::Mpi(c) => Ok(Run(Inner::Ranks(Box::new(DistributedSimulation::new(
                sim, c,
            )?)))),
        }
    }
}

/// A simulation on the processes of a [`Processes`]: the calls of [`Simulation`] a program
/// drives it with, the same alone and on ranks. On ranks, every call is collective.
#[derive(Debug)]
pub struct Run<'a>(Inner<'a>);

#[derive(Debug)]
enum Inner<'a> {
    One(Box<Simulation>, std::marker::PhantomData<&'a mut ()>),
    #[cfg(feature = "mpi")]
    Ranks(Box<DistributedSimulation<&'a mut crate::distributed::MpiComm>>),
}

impl Run<'_> {
    /// [`Simulation::run`].
    pub fn run(&mut self, steps: u64) -> Result<()> {
        match &mut self.0 {
            Inner::One(s, _) => s.run(steps),
            #[cfg(feature = "mpi")]
            Inner::Ranks(d) => d.run(steps),
        }
    }

    /// [`Simulation::run_with`]: the observers look at the whole run (on rank 0 only).
    pub fn run_with(&mut self, steps: u64, observers: &mut [&mut dyn Observer]) -> Result<()> {
        match &mut self.0 {
            Inner::One(s, _) => s.run_with(steps, observers),
            #[cfg(feature = "mpi")]
            Inner::Ranks(d) => d.run_with(steps, observers),
        }
    }

    /// The whole run as one process' [`Simulation`] (on rank 0; `None` on the other ranks).
    pub fn view(&mut self) -> Result<Option<&Simulation>> {
        match &mut self.0 {
            Inner::One(s, _) => Ok(Some(s)),
            #[cfg(feature = "mpi")]
            Inner::Ranks(d) => d.global(),
        }
    }

    /// The whole run as one process' [`Simulation`], taken out of the run (rank 0; `None` on
    /// the other ranks; collective).
    pub fn into_view(self) -> Result<Option<Simulation>> {
        match self.0 {
            Inner::One(s, _) => Ok(Some(*s)),
            #[cfg(feature = "mpi")]
            Inner::Ranks(d) => d.into_global(),
        }
    }

    /// This process' own simulation (its share of the particles on ranks): its clock and
    /// stage timings.
    pub fn local(&self) -> &Simulation {
        match &self.0 {
            Inner::One(s, _) => s,
            #[cfg(feature = "mpi")]
            Inner::Ranks(d) => d.local(),
        }
    }

    /// Rank 0's `value` on every process (itself alone): a quantity rank 0's observers
    /// measured that decides how every rank goes on ([`DistributedSimulation::from_root`](crate::distributed::DistributedSimulation::from_root)).
    pub fn from_root(&mut self, value: f64) -> Result<f64> {
        match &mut self.0 {
            Inner::One(..) => Ok(value),
            #[cfg(feature = "mpi")]
            Inner::Ranks(d) => d.from_root(value),
        }
    }

    /// [`Simulation::set_dt`] (on every rank).
    pub fn set_dt(&mut self, dt: f64) -> Result<()> {
        match &mut self.0 {
            Inner::One(s, _) => s.set_dt(dt),
            #[cfg(feature = "mpi")]
            Inner::Ranks(d) => d.set_dt(dt),
        }
    }

    /// Restarts the stage timings of this process' simulation.
    pub fn reset_timings(&mut self) {
        match &mut self.0 {
            Inner::One(s, _) => s.reset_timings(),
            #[cfg(feature = "mpi")]
            Inner::Ranks(d) => d.reset_timings(),
        }
    }

    /// [`Simulation::save`]: the file one process writes, from rank 0.
    pub fn save(&mut self, path: impl AsRef<Path>) -> Result<()> {
        match &mut self.0 {
            Inner::One(s, _) => s.save(path),
            #[cfg(feature = "mpi")]
            Inner::Ranks(d) => d.save(path),
        }
    }
}
