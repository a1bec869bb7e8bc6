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
pub(crate) use stress::{StressInput, sample_shear_stress};
