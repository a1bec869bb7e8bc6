//! Observables: the [`Observer`] trait that a run calls every `k` steps, and the observers
//! that measure a running [`Simulation`] through its public API.
//!
//! | observer | measures |
//! |---|---|
//! | [`Thermodynamics`] | kinetic temperature, the temperature with the local mean flow subtracted, virial pressure, total momentum and its drift, each as a [`BlockAverage`] |
//! | [`ChannelProfile`] | `u_x(y)` and `rho(y)` across a channel, with parabola (Poiseuille) and line (Couette) fits |
//! | [`ShearStressProfile`] | the Irving–Kirkwood shear stress `tau_xy(y)` |
//! | [`WallShearStress`] | the tangential drag of the fluid on each wall |
//! | [`RadialDistribution`] | the pair distribution `g(r)` |
//! | [`CellShapeTracker`] | a time series of [`cell_snapshot`](Simulation::cell_snapshot)s of chosen cells (centroid, area and perimeter errors, inclination, shape class) |
//! | [`CellRotation`] | tumbling and tank-treading of a cell ([`RotationTracker`](crate::cells::rotation::RotationTracker)) and its ring's shape |
//! | [`CellSides`] | inner particles outside a cell and outer particles inside it |
//! | [`Writer`](crate::output::Writer) | frames (XYZ, VTK, CSV) |
//!
//! [`Simulation::run_with`] steps a simulation and calls the observers that are due; a caller
//! can also call [`Observer::observe`] itself. Instantaneous observables (kinetic temperature,
//! virial pressure, momentum) are methods of [`Simulation`]; the observers accumulate them.

use std::any::Any;

use crate::error::Result;
use crate::simulation::Simulation;

mod cell_rotation;
mod cell_shape;
mod channel;
mod rdf;
mod schedule;
mod sides;
mod stats;
mod stress;
mod thermo;
mod wall;

pub use cell_rotation::{CellRotation, RingShape};
pub use cell_shape::{CellShapeTracker, ShapeSample};
pub use channel::{ChannelProfile, LineFit, ParabolaFit, ProfileBin};
pub use rdf::RadialDistribution;
pub use schedule::Schedule;
pub use sides::{CellSides, SideCounts};
pub use stats::BlockAverage;
pub use stress::{ShearStressProfile, StressBin};
pub(crate) use stress::{StressInput, sample_shear_stress};
pub use thermo::{Thermodynamics, flow_subtracted_temperature};
pub use wall::WallShearStress;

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
    /// [`every`](Observer::every). See [`Schedule`].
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
