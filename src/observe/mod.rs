//! Observables: running averages with error bars, the radial distribution function, and
//! velocity/density profiles across a channel with their Poiseuille and Couette fits, and the
//! shear stress across a channel and on its walls.
//!
//! Instantaneous thermodynamic observables (kinetic temperature, virial pressure, momentum)
//! are methods of [`Simulation`](crate::Simulation); this module holds what accumulates over
//! many samples.

mod channel;
mod rdf;
mod stats;
mod stress;

pub use channel::{ChannelProfile, LineFit, ParabolaFit, ProfileBin};
pub use rdf::RadialDistribution;
pub use stats::BlockAverage;
pub use stress::{ShearStressProfile, StressBin, WallShearStress};

/// Something that looks at a running simulation every [`every`](Observer::every) steps: a
/// measurement (a profile, a time series, block averages) or a writer of frames.
///
/// Contract: [`observe`](Observer::observe) is called after each step whose count is a
/// multiple of `every()` (by [`Simulation::run_with`](crate::Simulation::run_with), or by the
/// step itself for observers given to the builder); it reads the simulation and changes only
/// itself. [`finish`](Observer::finish) is called once at the end of a run that wants final
/// results written. Observers may run on a thread of the pool, hence `Send`.
pub trait Observer: std::any::Any + Send {
    /// A short name (for messages).
    fn name(&self) -> &str;
    /// The interval in steps (at least 1).
    fn every(&self) -> u64;
    /// Looks at the state after a step whose count is a multiple of `every()`.
    fn observe(&mut self, sim: &crate::Simulation) -> crate::Result<()>;
    /// Finishes a run (default: nothing).
    fn finish(&mut self, sim: &crate::Simulation) -> crate::Result<()> {
        let _ = sim;
        Ok(())
    }
}
pub(crate) use stress::{StressInput, sample_shear_stress};
