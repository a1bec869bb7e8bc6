//! Area constraint energy, the paper's eq. 3 (with one total area, as DESIGN.md mends it).

use super::error::{MembraneError, positive};
use super::ring::{bond, check_finite_forces, check_forces, check_positions, next, prev, shoelace};
use super::term::{EnergyTerm, MembraneTerm};
use crate::math::{Real, Vector};
use serde::{Deserialize, Serialize};

/// Area penalty, eq. 3: `E_a = (k_a kT / 2) ((A - A0) / A0)^2`.
///
/// `A = (1/2) sum_k cross(r_k, r_{k+1})` is the signed enclosed area (r_c^2; equal to the paper's
/// `sum (r_k . n_k) l_k / 2`, positive for a counterclockwise ring), `A0 > 0` the target area.
/// Gradient: `dA/dr_k = (1/2) (d.y, -d.x)` with `d = r_{k+1} - r_{k-1}` (outward for a
/// counterclockwise ring), so `F_k = p (1/2) (d.y, -d.x)` with the pressure
/// `p = -dE_a/dA = -k_a kT (A - A0) / A0^2` (kT / r_c^2, positive when the ring is too small).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AreaTerm {
    n: usize,
    k_a: Real,
    a0: Real,
    kt: Real,
}

impl AreaTerm {
    /// Area term for `n >= 3` beads, modulus `k_a > 0` (kT units), target area `a0 > 0` (r_c^2),
    /// thermal energy `kt > 0`.
    pub fn new(n: usize, k_a: Real, a0: Real, kt: Real) -> Result<Self, MembraneError> {
        if n < 3 {
            return Err(MembraneError::TooFewBeads { n });
        }
        Ok(Self {
            n,
            k_a: positive("k_a", k_a)?,
            a0: positive("a0", a0)?,
            kt: positive("kt", kt)?,
        })
    }

    /// Number of beads N.
    pub fn n_beads(&self) -> usize {
        self.n
    }
    /// Area modulus `k_a` (kT).
    pub fn k_a(&self) -> Real {
        self.k_a
    }
    /// Target area `A0` (r_c^2).
    pub fn a0(&self) -> Real {
        self.a0
    }
    /// Thermal energy kT.
    pub fn kt(&self) -> Real {
        self.kt
    }

    /// Change the target area `A0` (r_c^2, finite and > 0), as the deflation protocol does.
    pub fn set_a0(&mut self, a0: Real) -> Result<(), MembraneError> {
        self.a0 = positive("a0", a0)?;
        Ok(())
    }

    /// Pressure `p = -dE_a/dA = -k_a kT (A - A0) / A0^2` (kT / r_c^2) at enclosed area `area`.
    pub fn pressure(&self, area: Real) -> Real {
        -self.k_a * self.kt * (area - self.a0) / (self.a0 * self.a0)
    }

    fn checked_area(&self, pos: &[Vector]) -> Result<Real, MembraneError> {
        check_positions(pos, self.n)?;
        // Coincident consecutive beads make the ring degenerate even if the area is defined.
        for k in 0..self.n {
            bond(pos, k)?;
        }
        Ok(shoelace(pos))
    }

    fn energy_of(&self, area: Real) -> Real {
        let s = (area - self.a0) / self.a0;
        0.5 * self.k_a * self.kt * s * s
    }
}

impl EnergyTerm for AreaTerm {
    fn name(&self) -> &str {
        "area"
    }

    fn energy(&self, pos: &[Vector]) -> Result<Real, MembraneError> {
        Ok(self.energy_of(self.checked_area(pos)?))
    }

    fn add_forces(&self, pos: &[Vector], forces: &mut [Vector]) -> Result<Real, MembraneError> {
        check_forces(forces, self.n)?;
        let area = self.checked_area(pos)?;
        let half_p = 0.5 * self.pressure(area);
        for k in 0..self.n {
            let d = pos[next(k, self.n)] - pos[prev(k, self.n)];
            forces[k] += half_p * Vector::new(d.y, -d.x);
        }
        check_finite_forces(forces)?;
        Ok(self.energy_of(area))
    }
}

impl MembraneTerm for AreaTerm {
    fn n_beads(&self) -> usize {
        self.n
    }

    /// `4 k_a kT l^2 / A0^2 + 1` (kT / r_c^2) with `l = spacing`: four times the curvature of
    /// eq. 3 along one bead's own area gradient (`|dA/dr_k| ~ l`), plus 1 kT / r_c^2 for the
    /// pressure term `p d^2A/dr^2`. The collective breathing mode, `N k_a kT l^2 / A0^2` (about
    /// 32 kT / r_c^2 for the paper's cell), is not covered; it is below 1e-3 of the springs'
    /// `4 k_s kT / l0^2`, and the estimate is kept so that sub-step counts stay as they were.
    fn stiffness(&self, spacing: Real) -> Real {
        self.k_a * self.kt * (spacing * spacing) / (self.a0 * self.a0) * 4.0 + 1.0
    }
}
