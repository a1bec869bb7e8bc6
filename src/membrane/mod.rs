//! The red blood cell membrane: a closed ring of N beads with spring, area and bending energies
//! (the paper's eqs. 1-5, with DESIGN.md's mends), each a [`MembraneTerm`] with analytic forces
//! `F = -dE/dr` and a stiffness estimate, summed in a [`MembraneModel`] that also takes terms
//! defined outside this crate ([`UserTerm`]); a public gradient checker, shape descriptors, a
//! FIRE minimiser and the deflation protocol that turns a circle into the biconcave cell (the
//! paper's Figure 2).
//!
//! Units: lengths in r_c (1 um), energies in kT (the `kt` parameter of each term), forces in
//! kT / r_c. Positions are slices in ring order (see [`ring`] for the orientation convention:
//! counterclockwise, outward normals).
//!
//! ```
//! use dpd_rbc::membrane::{EnergyTerm, MembraneModel, ring};
//! use dpd_rbc::math::Vector;
//! let pos = ring::regular_polygon(80, 3.05, Vector::ZERO, 0.0).unwrap();
//! let model = MembraneModel::paper(80, 1.0, 1000.0, 0.2395, 6000.0, 29.2, 50.0, 0.0).unwrap();
//! let mut f = vec![Vector::ZERO; 80];
//! let e = model.add_forces(&pos, &mut f).unwrap();
//! assert!(e.is_finite());
//! ```

pub mod area;
pub mod bending;
pub mod energy;
pub mod error;
pub mod gradient_check;
pub mod minimize;
pub mod ring;
pub mod shape;
pub mod spring;
pub mod term;

pub use area::AreaTerm;
pub use bending::BendingTerm;
pub use energy::{EnergyBreakdown, MembraneModel, ModelTerm, TermEnergy};
pub use error::MembraneError;
pub use gradient_check::{GradientCheckOptions, GradientReport, check_gradient};
pub use minimize::{DeflatedShape, DeflationProtocol, FireOptions, FireReport, minimize_fire};
pub use ring::Ring;
pub use shape::{ShapeDescriptors, describe};
pub use spring::SpringTerm;
pub use term::{EnergyTerm, MembraneTerm, UserTerm};
