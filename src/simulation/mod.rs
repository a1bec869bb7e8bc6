//! The [`Simulation`] and its [`SimulationBuilder`].
//!
//! A scene is what the builder was told; [`SimulationBuilder::build`] validates it and returns
//! a `Simulation` holding exactly those parts. Downstream code then drives it with
//! [`Simulation::step`] or [`Simulation::run`] and reads particles and observables between
//! steps.
//!
//! One step runs the simulation's parts in a fixed order (see `docs/architecture.md`):
//!
//! 1. **Integrator, first half**: `v += dt/2 f/m`, `r += dt v`, predicted `v~` (Groot–Warren).
//! 2. **Fast forces**: each force's [`advance`](crate::forces::Force::advance) (the membranes'
//!    r-RESPA sub-steps).
//! 3. **Boundaries**, in list order: membrane barrier, wall bounce-back, the user's, periodic
//!    wrap.
//! 4. **Cell list**: sort particles by `(cell, id)`.
//! 5. **Forces** at `t + dt`, in list order (DPD pairs with `v~` and the noise of step `n + 1`,
//!    body force, near-wall force, the user's).
//! 6. **Integrator, second half**: `v += dt/2 f/m`.
//! 7. **Stability guard**: the integrator's particle test and every part's checks stop the run
//!    with [`Error::Unstable`]; see [`crate::guard`].
//! 8. **Observers** held by the simulation.
//!
//! At build time the time step is checked against the stiffest effects of the scene
//! ([`Simulation::stability_report`]); a `dt` beyond any stable range is refused.

mod access;
mod builder;
mod cell_resolution;
mod estimate;
mod placement;
mod thermo;
mod validated;
mod walls;

pub use builder::SimulationBuilder;
pub(crate) use estimate::expected_counts;

use std::any::Any;
use std::time::Instant;

use crate::boundary::Boundary;
use crate::effects::{Effect, Stage, Timings};
use crate::error::{Error, Result};
use crate::forces::Force;
use crate::forces::reduction::GlobalReduction;
use crate::guard::{GoodState, StabilityReport};
use crate::integrator::Integrator;
use crate::math::{Real, Vector};
use crate::system::System;

/// A running simulation: the [`System`] and the parts that advance it.
pub struct Simulation {
    pub(crate) system: System,
    pub(crate) integrator: Box<dyn Integrator>,
    pub(crate) forces: Vec<Box<dyn Force>>,
    pub(crate) boundaries: Vec<Box<dyn Boundary>>,
    pub(crate) observers: Vec<Box<dyn Observer>>,
    /// Largest displacement per step before the guard stops the run (`r_c`).
    pub(crate) max_displacement: Real,
    pub(crate) guard_interval: u64,
    pub(crate) good: Option<GoodState>,
    pub(crate) report: StabilityReport,
    pub(crate) timings: Timings,
    /// Steps taken since the build (or the load).
    pub(crate) steps_taken: u64,
    /// Whether a boundary reads the positions at the start of the step.
    pub(crate) needs_previous: bool,
    /// What the builder was told (for checkpoints).
    pub(crate) scene: crate::scene::Scene,
}

impl std::fmt::Debug for Simulation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Simulation")
            .field("step", &self.system.step)
            .field("particles", &self.system.particles.len())
            .field("cells", &self.system.cells.len())
            .field("forces", &self.force_names())
            .field("boundaries", &self.boundary_names())
            .field(
                "observers",
                &self.observers.iter().map(|o| o.name()).collect::<Vec<_>>(),
            )
            .finish()
    }
}

impl Simulation {
    /// A new builder.
    pub fn builder() -> SimulationBuilder {
        SimulationBuilder::default()
    }

    /// Advances one time step (see the module docs for the stage order).
    pub fn step(&mut self) -> Result<()> {
        self.in_pool(Self::advance)
    }

    /// Advances `steps` time steps, stopping at the first error. A run that ends on a state
    /// holding a NaN or infinite value is [`Error::Unstable`] even with the guard off.
    pub fn run(&mut self, steps: u64) -> Result<()> {
        self.check_steps(steps)?;
        self.in_pool(|sim| -> Result<()> {
            for _ in 0..steps {
                sim.advance()?;
            }
            Ok(())
        })?;
        self.check_finished(steps)
    }

    /// Refuses a run of `steps` that would take the step counter past its maximum.
    pub(crate) fn check_steps(&self, steps: u64) -> Result<()> {
        if self.system.step.checked_add(steps).is_none() {
            return Err(Error::invalid(
                "steps",
                steps,
                format!(
                    "the step counter ({}) would overflow its maximum {}",
                    self.system.step,
                    u64::MAX
                ),
            ));
        }
        Ok(())
    }

    /// The closing check of a run of `steps` (none for zero steps).
    pub(crate) fn check_finished(&self, steps: u64) -> Result<()> {
        if steps == 0 {
            return Ok(());
        }
        crate::guard::check_finite_state(&self.system, self.guard_interval)
    }

    /// Runs `f` on a worker thread of the pool when there is more than one thread: the step's
    /// parallel stages then start from inside the pool instead of each handing work over from
    /// the caller's thread and waking it afterwards (two thread wake-ups per stage).
    pub(crate) fn in_pool<R: Send>(&mut self, f: impl FnOnce(&mut Self) -> R + Send) -> R {
        #[cfg(feature = "parallel")]
        if crate::parallel::thread_count() > 1 && rayon::current_thread_index().is_none() {
            return rayon::scope(|_| f(self));
        }
        f(self)
    }

    /// One time step, on whatever thread calls it.
    fn advance(&mut self) -> Result<()> {
        self.advance_with(None)
    }

    /// One time step; `exchange` (a distributed run's halo) runs after the boundaries and
    /// after the forces.
    pub(crate) fn advance_with(&mut self, mut exchange: Option<&mut dyn Exchange>) -> Result<()> {
        self.check_steps(1)?;
        let t0 = Instant::now();
        if self.needs_previous {
            let p = &mut self.system.particles;
            p.previous_position.copy_from_slice(&p.position);
        }
        self.integrator.first_half(&mut self.system);
        self.timings.add(Stage::Integrate, t0.elapsed());
        for f in &mut self.forces {
            let t = Instant::now();
            let r = f.advance(&mut self.system);
            self.timings.add(f.stage(), t.elapsed());
            r.map_err(|e| with_hint(e, &self.report))?;
        }
        for b in &mut self.boundaries {
            let t = Instant::now();
            let r = match exchange.as_deref_mut() {
                Some(x) if x.spans_ranks(b.as_ref()) => {
                    x.apply_boundary(&mut **b, &mut self.system)
                }
                _ => b.apply(&mut self.system),
            };
            self.timings.add(b.stage(), t.elapsed());
            r.map_err(|e| with_hint(e, &self.report))?;
        }
        self.system.step += 1;
        if let Some(x) = exchange.as_deref_mut() {
            let t = Instant::now();
            let r = x.fill_halo(&mut self.system);
            self.timings
                .add(Stage::Custom("halo-exchange"), t.elapsed());
            r?;
        }
        let t = Instant::now();
        self.system.sort_by_cell();
        self.timings.add(Stage::CellList, t.elapsed());
        for f in &mut self.forces {
            let t = Instant::now();
            let r = match exchange.as_deref_mut() {
                Some(x) => prepare_reduced(f.as_mut(), &self.system, x.reduction()),
                None => f.prepare(&self.system),
            };
            self.timings.add(f.stage(), t.elapsed());
            r?;
        }
        self.evaluate_forces()?;
        if let Some(x) = exchange {
            let t = Instant::now();
            x.share_forces(&mut self.system)?;
            x.drop_halo(&mut self.system);
            self.timings
                .add(Stage::Custom("halo-exchange"), t.elapsed());
        }
        let t2 = Instant::now();
        let guarded =
            self.guard_interval > 0 && self.system.step.is_multiple_of(self.guard_interval);
        // On a guarded step the closing kick also runs the guard's particle test.
        let particles_fine = self
            .integrator
            .second_half(&mut self.system, guarded.then_some(self.max_displacement));
        self.timings.add(Stage::Integrate, t2.elapsed());
        self.steps_taken += 1;
        if guarded {
            let t3 = Instant::now();
            let r = self.check_stability(particles_fine);
            if let (true, Some(good)) = (r.is_ok(), self.good.as_mut()) {
                let p = &self.system.particles;
                good.record(self.system.step, &p.id, &p.position, &p.velocity);
            }
            self.timings.add(Stage::StabilityGuard, t3.elapsed());
            r?;
        }
        if !self.observers.is_empty() {
            let mut observers = std::mem::take(&mut self.observers);
            let r = observers.iter_mut().try_for_each(|o| {
                if o.is_due(self.system.step) {
                    o.observe(self)
                } else {
                    Ok(())
                }
            });
            self.observers = observers;
            r?;
        }
        Ok(())
    }

    /// Re-evaluates every force of the current state (idempotent: same step, same noise).
    pub(crate) fn recompute_forces(&mut self) -> Result<()> {
        let t = Instant::now();
        self.system.sort_by_cell();
        self.timings.add(Stage::CellList, t.elapsed());
        self.evaluate_forces()
    }

    /// Evaluates every force of the current step into the force array, in list order (the
    /// particles sorted by cell).
    fn evaluate_forces(&mut self) -> Result<()> {
        let mut force = std::mem::take(&mut self.system.particles.force);
        if !self.forces.first().is_some_and(|f| f.overwrites()) {
            force.fill(Vector::ZERO);
        }
        let mut result = Ok(());
        for f in &mut self.forces {
            let t = Instant::now();
            result = f.add_forces(&self.system, &mut force);
            self.timings.add(f.stage(), t.elapsed());
            if result.is_err() {
                break;
            }
        }
        self.system.particles.force = force;
        result
    }

    /// Membrane forces of the initial configuration (the inner loop starts from them).
    pub(crate) fn init_membrane_forces(&mut self) -> Result<()> {
        for c in 0..self.system.cells.len() {
            let chain = self.system.cell_chain(c).unwrap_or_default();
            self.system.cells[c].eval_membrane(&chain)?;
        }
        Ok(())
    }

    /// The guard's checks; `particles_fine` is the particle test the closing kick ran. If it
    /// failed, the worst particle is searched; then every part's checks.
    fn check_stability(&self, particles_fine: bool) -> Result<()> {
        let hint = self.report.hint();
        if !particles_fine {
            crate::guard::find_bad_particle(
                &self.system,
                self.max_displacement,
                &self.report,
                self.scene.body_force.as_ref(),
            )?;
        }
        for f in &self.forces {
            f.check(&self.system, &hint)?;
        }
        for b in &self.boundaries {
            b.check(&self.system, &hint)?;
        }
        Ok(())
    }

    /// The time-step limits of the scene at step `dt`, from every force.
    pub(crate) fn compute_report(&self, dt: Real) -> Result<StabilityReport> {
        let mut limits = Vec::new();
        for f in &self.forces {
            limits.extend(f.limits(&self.system, dt)?);
        }
        Ok(StabilityReport {
            dt,
            density: self.system.density(),
            limits,
        })
    }

    /// The effects this scene holds, read from its parts: the integrator, each boundary, the
    /// cell list, each force, and the stability guard when it is on.
    pub fn effects(&self) -> Vec<Effect> {
        let mut effects = vec![Effect::Integrator];
        for b in &self.boundaries {
            effects.extend(b.effects());
        }
        effects.push(Effect::CellList);
        for f in &self.forces {
            effects.extend(f.effects());
        }
        if self.guard_interval > 0 {
            effects.push(Effect::StabilityGuard);
        }
        effects
    }

    /// `true` if the scene holds `effect`.
    pub fn has_effect(&self, effect: Effect) -> bool {
        self.effects().contains(&effect)
    }
}

/// What a distributed run does inside the step of its local simulation (crate-private: the
/// public face is the `distributed` module's `DistributedSimulation`).
pub(crate) trait Exchange {
    /// After the boundaries: sends away the particles this rank no longer owns, takes in the
    /// ones it now owns, and adds copies of the neighbours' particles within a cell of its own
    /// (the halo), so that the forces on its own particles are those of one process.
    fn fill_halo(&mut self, system: &mut System) -> Result<()>;
    /// After the forces: removes the halo, leaving the particles this rank owns.
    fn drop_halo(&mut self, system: &mut System);
    /// The global reduction the forces' `prepare` stage uses while the halo is in place (see
    /// [`crate::forces::reduction`]).
    fn reduction(&mut self) -> &mut dyn GlobalReduction;
    /// `true` if `boundary` acts across ranks and runs by [`apply_boundary`](Self::apply_boundary)
    /// (default: none does).
    fn spans_ranks(&self, boundary: &dyn Boundary) -> bool {
        let _ = boundary;
        false
    }
    /// Runs a boundary that acts across ranks in place of its own `apply`.
    fn apply_boundary(&mut self, boundary: &mut dyn Boundary, system: &mut System) -> Result<()> {
        boundary.apply(system)
    }
    /// After the forces, before the halo is dropped: completes the forces of particles that
    /// this rank holds but whose pair forces another rank computed (default: nothing).
    fn share_forces(&mut self, system: &mut System) -> Result<()> {
        let _ = system;
        Ok(())
    }
}

/// A force's `prepare` in a distributed run: a force that sums over particles takes the sum
/// over every rank through `global` (today the adaptive near-wall force, found by its type:
/// the hook is crate-private, not part of the public `Force` trait); any other prepares as in
/// one process.
fn prepare_reduced(
    force: &mut dyn Force,
    system: &System,
    global: &mut dyn GlobalReduction,
) -> Result<()> {
    let any: &mut dyn Any = force;
    if let Some(wall) = any.downcast_mut::<crate::boundary::NearWallForce>() {
        return wall.prepare_reduced(system, global);
    }
    force.prepare(system)
}

/// An [`Error::Unstable`] from a part, with the scene's time-step summary added to its hint.
fn with_hint(e: Error, report: &StabilityReport) -> Error {
    match e {
        Error::Unstable {
            step,
            particle,
            quantity,
            value,
            hint,
        } => Error::Unstable {
            step,
            particle,
            quantity,
            value,
            hint: format!("{hint}; {}", report.hint()),
        },
        other => other,
    }
}

/// Something that looks at a running simulation every [`every`](Observer::every) steps.
///
/// The contract:
/// - [`observe`](Observer::observe) is called after each step `n` for which
///   [`is_due(n)`](Observer::is_due) holds: `n >= phase()` and `(n - phase())` a multiple of
///   `every()` (with the default phase 0, after every step whose count is a multiple of
///   `every()`); it reads the state through the simulation's public API and must not change
///   the trajectory;
/// - [`finish`](Observer::finish) is called once at the end of a run (after the last step of
///   [`Simulation::run_with`], when every step succeeded);
/// - an error from either stops the run and is returned;
/// - observers are [`Send`]: the step, and the observers with it, may run on a pool thread;
/// - [`as_any`](Observer::as_any) returns `self`, so that a holder of `dyn Observer`s can hand
///   back the concrete type (`observer.as_any().downcast_ref::<ChannelProfile>()`).
pub trait Observer: Send {
    /// A short name for reports (`"channel_profile"`, ...).
    fn name(&self) -> &str;
    /// The interval in steps (at least 1).
    fn every(&self) -> u64;
    /// The first step the observer is due at; 0 (the default) makes it due at the multiples of
    /// [`every`](Observer::every). See [`Schedule`](crate::prelude::Schedule).
    fn phase(&self) -> u64 {
        0
    }
    /// `true` if the observer is due after step `step` (see the trait docs).
    fn is_due(&self, step: u64) -> bool {
        let phase = self.phase();
        step >= phase && (step - phase).is_multiple_of(self.every().max(1))
    }
    /// Looks at the state after a step it is due at.
    fn observe(&mut self, sim: &Simulation) -> Result<()>;
    /// Called once at the end of a run (default: nothing).
    fn finish(&mut self, sim: &Simulation) -> Result<()> {
        let _ = sim;
        Ok(())
    }
    /// `self`, for downcasting to the concrete observer.
    fn as_any(&self) -> &dyn Any;
}

impl Simulation {
    /// Advances `steps` steps, calling after each step every observer that is due then (see
    /// [`Observer`]; in the order given), and each observer's [`finish`](Observer::finish) after
    /// the last step. Stops at the first error of a step or an observer.
    pub fn run_with(&mut self, steps: u64, observers: &mut [&mut dyn Observer]) -> Result<()> {
        self.check_steps(steps)?;
        for _ in 0..steps {
            self.step()?;
            let n = self.step_count();
            for o in observers.iter_mut() {
                if o.is_due(n) {
                    o.observe(self)?;
                }
            }
        }
        self.check_finished(steps)?;
        for o in observers.iter_mut() {
            o.finish(self)?;
        }
        Ok(())
    }
}
