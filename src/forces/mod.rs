//! Forces: the [`Force`] trait every force of a step implements, and the built-in forces.
//!
//! A simulation holds a list of forces, in the order the builder was given them (the DPD pair
//! force first, then the body force, the near-wall force, the membranes, then the user's). Each
//! step, after the boundaries and the cell sort, every force adds its contribution to the
//! per-particle force array `f(t + dt)`; the integrator's closing kick then uses the sum.
//! [`Simulation::effects`](crate::Simulation::effects), the stage timings, the work counters,
//! the time-step limits and the stability guard's checks are all read from this list.
//!
//! Built in: [`DpdForce`] (the pair forces of eqs 7-12), [`BodyForce`](crate::forcing::BodyForce),
//! [`NearWallForce`](crate::boundary::NearWallForce) (the adaptive wall force),
//! [`MembraneForces`] (the cells' spring, area and bending forces, sub-stepped), and for users
//! [`ExternalForce`] (forces on chosen particles, changeable between steps) and [`PairForce`]
//! (any [`PairEvaluator`](crate::pairs::PairEvaluator) over the pair traversal).
//!
//! # Writing a force
//!
//! ```
//! use dpd_rbc::prelude::*;
//! use dpd_rbc::forces::Force;
//! use dpd_rbc::system::System;
//!
//! /// A harmonic trap `F = -k (r - c)` on every mobile particle.
//! #[derive(Debug)]
//! struct Trap { k: f64, centre: Vector }
//!
//! impl Force for Trap {
//!     fn name(&self) -> &'static str { "trap" }
//!     fn add_forces(&mut self, system: &System, force: &mut [Vector]) -> dpd_rbc::Result<()> {
//!         let p = system.particles();
//!         for (k, r) in p.positions().iter().enumerate() {
//!             if system.is_mobile(p.species()[k]) {
//!                 force[k] -= (*r - self.centre) * self.k;
//!             }
//!         }
//!         Ok(())
//!     }
//! }
//!
//! let mut species = SpeciesTable::new();
//! let fluid = species.add(Species::new("fluid"));
//! let mut sim = Simulation::builder()
//!     .domain(Domain::periodic(8.0, 8.0)?)
//!     .species(species)
//!     .interactions(InteractionMatrix::uniform(PairParams::new(25.0, 4.5)))
//!     .fill(fluid, 3.0)
//!     .force(Trap { k: 0.1, centre: Vector::splat(4.0) })
//!     .build()?;
//! sim.run(10)?;
//! assert!(sim.has_effect(Effect::Custom("trap")));
//! assert!(sim.force::<Trap>().is_some());
//! # Ok::<(), dpd_rbc::Error>(())
//! ```

mod body;
mod contact;
mod dpd;
mod external;
mod membrane;
mod membrane_viscosity;
mod pair;
pub(crate) mod reduction;

pub use body::BodyForcing;
pub use contact::MembraneContact;
pub use dpd::DpdForce;
pub use external::ExternalForce;
pub use membrane::MembraneForces;
pub use membrane_viscosity::{MembraneViscosity, ring_temperature};
pub use pair::PairForce;

use std::any::Any;
use std::fmt::Debug;

use crate::effects::{Effect, Stage, WorkCounters};
use crate::error::Result;
use crate::guard::EffectLimit;
use crate::math::Vector;
use crate::system::System;

/// A force of the step.
///
/// Contract:
/// - [`add_forces`](Force::add_forces) **adds** the force on every particle it acts on to
///   `force` (storage order, `kT / r_c`), for the positions of `system` and the velocities of
///   [`System::force_velocities`], at time `system.time()`. It must not depend on the storage
///   order beyond summation order (identify particles by id), must not change with the thread
///   count, and must leave particles it does not act on untouched. Pair forces conserve
///   momentum pair by pair (`+F` on `i`, exactly `-F` on `j`).
/// - [`advance`](Force::advance) is for forces integrated on a clock of their own, faster than
///   the step (the membranes' r-RESPA sub-steps): it runs after the integrator's drift and
///   before the boundaries, and may move the particles it owns.
/// - [`prepare`](Force::prepare) runs after the cell sort, before any force of the step: a
///   force that learns from the state (the adaptive wall force) samples it here, so that
///   re-evaluating the forces of one state (as the builder and a benchmark do) is idempotent.
/// - [`limits`](Force::limits) reports the force's stiffness as time-step limits (refused at
///   build time when enforced and exceeded); [`check`](Force::check) is its part of the
///   stability guard, run on guarded steps after the closing kick.
pub trait Force: Any + Send + Sync + Debug {
    /// A short, stable name (`"dpd"`, `"body-force"`, ...), used in errors and checkpoints.
    fn name(&self) -> &'static str;

    /// The effects this force brings into the scene (default: one custom effect, its name).
    fn effects(&self) -> Vec<Effect> {
        vec![Effect::Custom(self.name())]
    }

    /// The stage its time is booked to (default: a custom stage, its name).
    fn stage(&self) -> Stage {
        Stage::Custom(self.name())
    }

    /// `true` if [`add_forces`](Force::add_forces) overwrites every particle's force instead
    /// of adding (only meaningful for the first force: it then saves the engine a clearing
    /// pass). Default `false`.
    fn overwrites(&self) -> bool {
        false
    }

    /// `true` if the force is internal to the system (pair forces, membrane forces): it adds
    /// no net momentum. Default `false`.
    fn conserves_momentum(&self) -> bool {
        false
    }

    /// `true` if the force addresses particles by id ([`System::index_of`] must be current).
    fn needs_particle_index(&self) -> bool {
        false
    }

    /// Checks the force against the built scene (a cutoff beyond the pair search's, an id the
    /// scene lacks); run once by the builder. Default: nothing to check.
    fn validate(&self, system: &System) -> Result<()> {
        let _ = system;
        Ok(())
    }

    /// Integrates the particles this force owns on its own clock (see the trait docs).
    fn advance(&mut self, system: &mut System) -> Result<()> {
        let _ = system;
        Ok(())
    }

    /// Samples the state before the forces of the step (see the trait docs).
    fn prepare(&mut self, system: &System) -> Result<()> {
        let _ = system;
        Ok(())
    }

    /// Adds this force to `force` (see the trait docs).
    fn add_forces(&mut self, system: &System, force: &mut [Vector]) -> Result<()>;

    /// Time-step limits of this force in `system` at step `dt` (default none).
    fn limits(&self, system: &System, dt: f64) -> Result<Vec<EffectLimit>> {
        let _ = (system, dt);
        Ok(Vec::new())
    }

    /// This force's stability checks on a guarded step; `hint` is the scene's time-step
    /// summary, for error messages (default none).
    fn check(&self, system: &System, hint: &str) -> Result<()> {
        let _ = (system, hint);
        Ok(())
    }

    /// Adds the work done since the build to `counters` (default none).
    fn count_work(&self, counters: &mut WorkCounters) {
        let _ = counters;
    }

    /// The force's own state for a checkpoint (default: none, the force is stateless).
    fn save_state(&self) -> Option<serde_json::Value> {
        None
    }

    /// Restores what [`save_state`](Force::save_state) saved.
    fn load_state(&mut self, state: serde_json::Value) -> Result<()> {
        let _ = state;
        Ok(())
    }
}
