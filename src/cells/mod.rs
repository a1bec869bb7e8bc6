//! Red blood cells coupled to the DPD fluid (paper eq 6), with the cytosol kept inside.
//!
//! A cell is a ring of membrane beads, particles of a membrane species. They feel the fluids
//! through the DPD pair forces of the interaction matrix and their own membrane forces: the
//! paper's spring, area and bending terms and any user terms added with
//! [`CellConfig::with_term`] ([`crate::membrane::MembraneModel`]); the sum drives them through
//! eq 6.
//!
//! **Stiffness.** With the paper's moduli the bond modes oscillate at `omega_max` of about 290 per
//! `t_DPD`, too fast for the fluid's `dt = 0.01` (`omega dt < 2` is needed for stability). The
//! membrane forces are therefore integrated with `n` sub-steps of `dt / n` inside every fluid step
//! (r-RESPA: Tuckerman, Berne & Martyna, J. Chem. Phys. 97, 1990 (1992)), while the DPD forces stay
//! at `dt`. Only the beads move in the inner loop, so the cost is O(n N_beads) per step.
//!
//! **Impermeability.** Fluid particles never cross a membrane: [`barrier`] sweeps every moving
//! segment against every moving particle near the cell, bounces crossing particles back and hands
//! their momentum to the segment's beads, then checks each side independently by point in polygon.
//!
//! **Placement.** [`CellConfig`] places a shape at a centroid and orientation; fluid particles
//! inside it are removed and the inside is filled with cytosol at the requested density.

pub mod barrier;
pub(crate) mod cell_bins;
mod config;
pub mod geometry;
pub mod observe;
pub mod packing;
pub mod rotation;
mod segment_grid;

pub use config::{AUTO_SUBSTEP_PHASE, CellConfig, CellShape, Cytosol, MembraneParams, Substeps};

use serde::{Deserialize, Serialize};

use crate::domain::Domain;
use crate::error::{Error, Result};
use crate::math::{Real, Vector};
use crate::membrane::{EnergyTerm, MembraneModel, ring};
use crate::particles::{ParticleId, SpeciesId};

/// The state of a cell that a checkpoint stores.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct CellState {
    /// Bead ids in ring order.
    pub beads: Vec<ParticleId>,
    /// Sorted ids of its cytosol particles.
    pub cytosol_ids: Vec<ParticleId>,
    /// Membrane forces of the last sub-step, ring order (kT / r_c).
    pub membrane_force: Vec<Vector>,
}

/// A cell in a running simulation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    pub(crate) beads: Vec<ParticleId>,
    pub(crate) model: MembraneModel,
    pub(crate) substeps: u32,
    pub(crate) membrane: SpeciesId,
    /// Sorted ids of this cell's cytosol particles.
    pub(crate) cytosol_ids: Vec<ParticleId>,
    pub(crate) cytosol: Option<Cytosol>,
    /// Membrane forces of the last sub-step, in ring order (kT / r_c).
    pub(crate) membrane_force: Vec<Vector>,
    pub(crate) reference_area: Real,
    pub(crate) reference_perimeter: Real,
}

impl Cell {
    /// Bead ids in ring order (counterclockwise).
    pub fn beads(&self) -> &[ParticleId] {
        &self.beads
    }

    /// The membrane forces of the last sub-step, in ring order (`kT / r_c`): the force the
    /// next step's first sub-step kicks the beads with.
    pub fn membrane_forces(&self) -> &[Vector] {
        &self.membrane_force
    }

    /// The membrane energy model.
    pub fn model(&self) -> &MembraneModel {
        &self.model
    }

    /// Sub-steps per fluid step.
    pub fn substeps(&self) -> u32 {
        self.substeps
    }

    /// Names of the cell's user membrane terms, in evaluation order.
    pub fn user_term_names(&self) -> Vec<String> {
        self.model
            .user_terms()
            .map(|t| t.name().to_string())
            .collect()
    }

    /// The cytosol species, if the cell has cytosol.
    pub fn cytosol_species(&self) -> Option<SpeciesId> {
        self.cytosol.map(|c| c.species)
    }

    /// Number of cytosol particles the cell holds.
    pub fn cytosol_count(&self) -> usize {
        self.cytosol_ids.len()
    }

    /// `true` if particle `id` is cytosol of this cell.
    pub fn owns(&self, id: ParticleId) -> bool {
        self.cytosol_ids.binary_search(&id).is_ok()
    }

    /// Reference area `A0` (r_c^2) and reference perimeter `N l0` (r_c).
    pub fn references(&self) -> (Real, Real) {
        (self.reference_area, self.reference_perimeter)
    }

    /// The cell `config` describes, with the beads `bead_ids` placed at `beads` (ring order,
    /// the placed shape) and the cytosol `cytosol_ids` (sorted), with `substeps` sub-steps
    /// ([`substeps_for`](Self::substeps_for)): its model and references, and zero membrane
    /// forces.
    pub(crate) fn from_config(
        config: &CellConfig,
        model: &MembraneModel,
        beads: &[Vector],
        bead_ids: Vec<ParticleId>,
        cytosol_ids: Vec<ParticleId>,
        substeps: u32,
    ) -> Result<Cell> {
        let n = beads.len();
        Ok(Cell {
            beads: bead_ids,
            reference_area: model.area().map_or(ring::signed_area(beads)?, |a| a.a0()),
            reference_perimeter: model
                .spring()
                .map_or(ring::perimeter(beads)?, |s| s.l0() * n as Real),
            model: model.clone(),
            substeps,
            membrane: config.membrane,
            cytosol_ids,
            cytosol: config.cytosol,
            membrane_force: vec![Vector::ZERO; n],
        })
    }

    /// What a checkpoint keeps of the cell: its particles and the membrane forces of its last
    /// sub-step (everything else follows from its configuration).
    pub(crate) fn state(&self) -> CellState {
        CellState {
            beads: self.beads.clone(),
            cytosol_ids: self.cytosol_ids.clone(),
            membrane_force: self.membrane_force.clone(),
        }
    }

    /// The number of sub-steps of cell `k` for `config` at `dt` with bead mass `mass`, at most
    /// `max_substeps` ([`Limits::max_substeps`](crate::limits::Limits::max_substeps)).
    pub(crate) fn substeps_for(
        k: usize,
        config: &CellConfig,
        model: &MembraneModel,
        dt: Real,
        mass: Real,
        max_substeps: u64,
    ) -> Result<u32> {
        let n = match config.substeps {
            Substeps::Fixed(0) => return Err(Error::invalid("substeps", 0, "must be >= 1")),
            Substeps::Fixed(n) => n as Real,
            Substeps::Auto => {
                let n = (model.omega_max(mass) * dt / AUTO_SUBSTEP_PHASE).ceil();
                if n.is_nan() {
                    return Err(Error::invalid(
                        "substeps",
                        n,
                        "the membrane's highest frequency is not a number",
                    ));
                }
                n.max(1.0)
            }
        };
        crate::limits::Limits::check(
            format!("membrane sub-steps per step of cell {k}"),
            n,
            max_substeps,
            "max_substeps",
        )?;
        Ok(n as u32)
    }

    /// Evaluates the membrane forces at `pos` (ring order) into `self.membrane_force`.
    pub(crate) fn eval_membrane(
        &mut self,
        pos: &[Vector],
    ) -> std::result::Result<Real, crate::membrane::MembraneError> {
        self.membrane_force
            .iter_mut()
            .for_each(|f| *f = Vector::ZERO);
        self.model.add_forces(pos, &mut self.membrane_force)
    }
}

impl Cell {
    /// Bead positions in ring order as one continuous chain (unwrapped across periodic sides).
    pub(crate) fn gather_chain(
        &self,
        domain: &Domain,
        position: &[Vector],
        bead_index: &[usize],
    ) -> Vec<Vector> {
        let mut pos: Vec<Vector> = Vec::with_capacity(bead_index.len());
        for (k, &i) in bead_index.iter().enumerate() {
            let p = if k == 0 {
                position[i]
            } else {
                pos[k - 1] + domain.minimum_image(position[i] - position[bead_index[k - 1]])
            };
            pos.push(p);
        }
        pos
    }
}

pub(crate) fn bead_of(e: &crate::membrane::MembraneError) -> usize {
    use crate::membrane::MembraneError as M;
    match e {
        M::NonFinitePosition { bead, .. } => *bead,
        M::ZeroLengthBond { bond, .. } => *bond,
        M::SelfIntersection { bond_a, .. } => *bond_a,
        _ => 0,
    }
}
