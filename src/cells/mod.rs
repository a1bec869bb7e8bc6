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
pub mod geometry;
pub mod observe;
pub mod rotation;

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::domain::Domain;
use crate::error::{Error, Result, require_positive};
use crate::math::{Real, Vector};
use crate::membrane::{
    AreaTerm, BendingTerm, EnergyTerm, MembraneModel, MembraneTerm, ModelTerm, SpringTerm,
    UserTerm, ring,
};
use crate::particles::{ParticleId, SpeciesId};

/// Membrane moduli in units of `kT` (paper: `k_s = 1000`, `k_a = 6000`, `k_b = 50`, `theta0 = 0`).
/// A modulus of zero removes its term from the scene.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MembraneParams {
    /// Spring modulus `k_s` of eq 2 (kT).
    pub k_spring: Real,
    /// Area modulus `k_a` of eq 3 (kT).
    pub k_area: Real,
    /// Bending modulus `k_b` of eq 4 (kT).
    pub k_bending: Real,
    /// Spontaneous angle `theta0` of eq 4 (radians).
    pub theta0_rad: Real,
}

impl MembraneParams {
    /// The paper's values.
    pub fn paper() -> Self {
        Self {
            k_spring: 1000.0,
            k_area: 6000.0,
            k_bending: 50.0,
            theta0_rad: 0.0,
        }
    }
}

/// Largest phase `omega_max h` of the stiffest membrane mode per sub-step `h` that
/// [`Substeps::Auto`] allows. Velocity-Verlet alone is stable below 2. The value was set when
/// the paper's channel went unstable within 200 steps at 0.5 (6 sub-steps of dt = 0.01); that
/// was the barrier's energy injection, since fixed, and 6 and 4 sub-steps now run the 40 um
/// (`cargo run --release --example parachute -- --substeps N`, docs/accuracy.md). 0.15 is kept
/// as a margin: the membrane stage is about 4 % of the paper's step.
pub const AUTO_SUBSTEP_PHASE: Real = 0.15;

/// How many membrane sub-steps to take per fluid step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Substeps {
    /// The smallest `n` with `omega_max dt / n <= 0.15` (see `AUTO_SUBSTEP_PHASE`).
    Auto,
    /// Exactly `n >= 1` sub-steps.
    Fixed(u32),
}

/// Cytosol filling a cell.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Cytosol {
    /// Its species (give it its own `gamma` in the interaction matrix for the viscosity contrast).
    pub species: SpeciesId,
    /// Number density (per `r_c^2`), usually the plasma's.
    pub density: Real,
}

/// A cell to place in the scene.
///
/// Serialisable with its built-in membrane parameters; user terms
/// ([`extra_terms`](Self::extra_terms)) are skipped, so a scene with user terms is built in Rust,
/// not from a scene file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellConfig {
    /// Bead positions of the shape (r_c), counterclockwise, any origin; the deflation result or
    /// a CSV of bead coordinates.
    pub shape: Vec<Vector>,
    /// Where the shape's area centroid goes (r_c).
    pub centroid: Vector,
    /// Angle of the shape's long axis to the x axis (radians, counterclockwise): the shape is
    /// first aligned (centroid at the origin, long principal axis along x), then rotated.
    pub orientation_rad: Real,
    /// Species of the membrane beads.
    pub membrane: SpeciesId,
    /// Cytosol inside, if any.
    pub cytosol: Option<Cytosol>,
    /// Membrane moduli.
    pub params: MembraneParams,
    /// Rest length `l0` of the springs (r_c); `None`: the shape's perimeter over N.
    pub rest_length: Option<Real>,
    /// Reference area `A0` (r_c^2); `None`: the shape's area.
    pub reference_area: Option<Real>,
    /// Membrane sub-steps per fluid step.
    pub substeps: Substeps,
    /// User membrane terms, evaluated after the built-in spring, area and bending terms, each
    /// built for `shape.len()` beads. Not serialised (see the type's docs).
    #[serde(skip)]
    pub extra_terms: Vec<UserTerm>,
}

impl CellConfig {
    /// A cell of `shape` centred at `centroid`, membrane species `membrane`, the paper's moduli,
    /// automatic sub-steps, no cytosol.
    pub fn new(shape: Vec<Vector>, centroid: Vector, membrane: SpeciesId) -> Self {
        Self {
            shape,
            centroid,
            orientation_rad: 0.0,
            membrane,
            cytosol: None,
            params: MembraneParams::paper(),
            rest_length: None,
            reference_area: None,
            substeps: Substeps::Auto,
            extra_terms: Vec::new(),
        }
    }

    /// The same cell filled with cytosol.
    pub fn with_cytosol(mut self, species: SpeciesId, density: Real) -> Self {
        self.cytosol = Some(Cytosol { species, density });
        self
    }

    /// The same cell with its long axis at `angle_rad` to x (`pi/2`: standing across a flow
    /// along x).
    pub fn rotated(mut self, angle_rad: Real) -> Self {
        self.orientation_rad = angle_rad;
        self
    }

    /// The same cell with other moduli.
    pub fn with_params(mut self, params: MembraneParams) -> Self {
        self.params = params;
        self
    }

    /// The same cell with a fixed number of sub-steps.
    pub fn with_substeps(mut self, substeps: Substeps) -> Self {
        self.substeps = substeps;
        self
    }

    /// The same cell with the user membrane term `term` added after the terms it has. The term
    /// must be built for `shape.len()` beads (building the scene fails with
    /// [`MembraneError::TermBeadCount`](crate::membrane::MembraneError::TermBeadCount)
    /// otherwise); its [`stiffness`](MembraneTerm::stiffness) joins the automatic sub-step count
    /// and the time-step limit. Positions handed to it are the cell's beads in ring order,
    /// unwrapped into one continuous chain, in the box frame (r_c).
    pub fn with_term(mut self, term: Arc<dyn MembraneTerm>) -> Self {
        self.extra_terms.push(UserTerm(term));
        self
    }

    /// Bead positions placed in the box frame (not wrapped).
    pub fn placed_beads(&self) -> Result<Vec<Vector>> {
        // `align` checks the ring (simple, counterclockwise), centres it on its area centroid and
        // turns its long axis along x.
        let (aligned, _, _) = crate::membrane::shape::align(&self.shape)?;
        let (s, c) = self.orientation_rad.sin_cos();
        Ok(aligned
            .iter()
            .map(|&d| self.centroid + Vector::new(c * d.x - s * d.y, s * d.x + c * d.y))
            .collect())
    }

    /// The membrane model of this cell (eqs 1–4) at `kt`, then the user terms, with the full
    /// ring check off (the stability guard runs it every few steps instead of every sub-step).
    /// A user term built for another bead count than the shape's is
    /// [`MembraneError::TermBeadCount`](crate::membrane::MembraneError::TermBeadCount); a cell
    /// with all moduli zero and no user term is an error too (no energy).
    pub fn model(&self, kt: Real) -> Result<MembraneModel> {
        let n = self.shape.len();
        let l0 = match self.rest_length {
            Some(l) => require_positive("rest_length", l)?,
            None => ring::perimeter(&self.shape)? / n as Real,
        };
        let a0 = match self.reference_area {
            Some(a) => require_positive("reference_area", a)?,
            None => ring::signed_area(&self.shape)?,
        };
        let p = self.params;
        // A zero modulus leaves its term out of the scene; kT = 0 scenes use kT = 1 as the
        // energy unit of the moduli.
        let kt = if kt > 0.0 { kt } else { 1.0 };
        let spring = (p.k_spring != 0.0)
            .then(|| SpringTerm::new(n, p.k_spring, l0, kt))
            .transpose()?;
        let area = (p.k_area != 0.0)
            .then(|| AreaTerm::new(n, p.k_area, a0, kt))
            .transpose()?;
        let bending = (p.k_bending != 0.0)
            .then(|| BendingTerm::new(n, p.k_bending, p.theta0_rad, kt))
            .transpose()?;
        let terms = [
            spring.map(ModelTerm::Spring),
            area.map(ModelTerm::Area),
            bending.map(ModelTerm::Bending),
        ]
        .into_iter()
        .flatten()
        .chain(self.extra_terms.iter().cloned().map(ModelTerm::User));
        let mut model = MembraneModel::from_terms(terms.collect())?;
        // The first term sets the model's bead count; hold every term to the shape's.
        if let Some(t) = model.terms().iter().find(|t| t.as_term().n_beads() != n) {
            return Err(crate::membrane::MembraneError::TermBeadCount {
                term: t.as_term().name().to_string(),
                expected: n,
                got: t.as_term().n_beads(),
            }
            .into());
        }
        model.check_simple = false;
        Ok(model)
    }
}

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
    /// the placed shape) and the cytosol `cytosol_ids` (sorted), at step `dt` with bead mass
    /// `mass`: its model, sub-steps and references, and zero membrane forces.
    pub(crate) fn from_config(
        config: &CellConfig,
        model: &MembraneModel,
        beads: &[Vector],
        bead_ids: Vec<ParticleId>,
        cytosol_ids: Vec<ParticleId>,
        dt: Real,
        mass: Real,
    ) -> Result<Cell> {
        let substeps = Cell::substeps_for(config, model, dt, mass)?;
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

    /// The number of sub-steps for `config` at `dt` with bead mass `mass`.
    pub(crate) fn substeps_for(
        config: &CellConfig,
        model: &MembraneModel,
        dt: Real,
        mass: Real,
    ) -> Result<u32> {
        match config.substeps {
            Substeps::Fixed(0) => Err(Error::invalid("substeps", 0, "must be >= 1")),
            Substeps::Fixed(n) => Ok(n),
            Substeps::Auto => {
                let n = (model.omega_max(mass) * dt / AUTO_SUBSTEP_PHASE).ceil();
                if n.is_nan() || n > 1.0e6 {
                    return Err(Error::invalid(
                        "substeps",
                        n,
                        "more than 10^6 sub-steps per step: dt or the moduli are out of any useful range",
                    ));
                }
                Ok(n.max(1.0) as u32)
            }
        }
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
