//! Bending energy of adjacent bonds, the paper's eq. 4 (with the bending modulus `k_b`, as
//! DESIGN.md mends the paper's `k_spring`).

use super::error::{MembraneError, finite, positive};
use super::ring::{bond, check_finite_forces, check_forces, check_positions, next, prev};
use super::term::{EnergyTerm, MembraneTerm};
use crate::math::{Real, Vector, cross};
use serde::{Deserialize, Serialize};

/// Bending, eq. 4: `E_b = k_b kT sum_k [1 - cos(theta_k - theta0)]`.
///
/// `theta_k` is the angle between the normals of the bonds meeting at bead `k` (the paper's
/// elements alpha = bond `k - 1` and beta = bond `k`), with `cos theta = n_a . n_b` and
/// `sin theta = cross(n_a, n_b)`. This is exactly the paper's rule `sin theta = +-|n_a x n_b|`,
/// positive when `(n_a - n_b) . (r_a - r_b) >= 0`: with the normals of
/// [`super::ring`] one finds `(n_a - n_b) . (r_a - r_b) = (l_a + l_b)/2 cross(t_a, t_b)`, which has
/// the sign of `cross(n_a, n_b)` (see `docs/membrane.md`). The expanded form
/// `1 - cos theta cos theta0 - sin theta sin theta0` is a polynomial in the unit tangents, hence
/// smooth wherever no bond has zero length, with no branch cut at `theta = +-pi`.
///
/// Units: `k_b` in kT, `theta0_rad` in radians (0 in the paper: a flat membrane is unstressed;
/// > 0 is a spontaneous curvature that favours convex corners of a counterclockwise ring).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BendingTerm {
    n: usize,
    k_b: Real,
    theta0_rad: Real,
    cos0: Real,
    sin0: Real,
    kt: Real,
}

impl BendingTerm {
    /// Bending for `n >= 3` beads, modulus `k_b > 0` (kT), reference angle `theta0_rad`
    /// (radians, finite) and thermal energy `kt > 0`.
    pub fn new(n: usize, k_b: Real, theta0_rad: Real, kt: Real) -> Result<Self, MembraneError> {
        if n < 3 {
            return Err(MembraneError::TooFewBeads { n });
        }
        let theta0_rad = finite("theta0_rad", theta0_rad)?;
        Ok(Self {
            n,
            k_b: positive("k_b", k_b)?,
            theta0_rad,
            cos0: theta0_rad.cos(),
            sin0: theta0_rad.sin(),
            kt: positive("kt", kt)?,
        })
    }

    /// Number of beads N.
    pub fn n_beads(&self) -> usize {
        self.n
    }
    /// Bending modulus `k_b` (kT).
    pub fn k_b(&self) -> Real {
        self.k_b
    }
    /// Reference angle `theta0` (radians).
    pub fn theta0_rad(&self) -> Real {
        self.theta0_rad
    }
    /// Thermal energy kT.
    pub fn kt(&self) -> Real {
        self.kt
    }
}

impl EnergyTerm for BendingTerm {
    fn name(&self) -> &str {
        "bending"
    }

    fn energy(&self, pos: &[Vector]) -> Result<Real, MembraneError> {
        check_positions(pos, self.n)?;
        let n = self.n;
        let (b_last, l_last) = bond(pos, n - 1)?;
        let mut ta = b_last / l_last;
        let mut sum = 0.0;
        for k in 0..n {
            let (bb, lb) = bond(pos, k)?;
            let tb = bb / lb;
            sum += 1.0 - (ta.dot(tb) * self.cos0 + cross(ta, tb) * self.sin0);
            ta = tb;
        }
        Ok(self.k_b * self.kt * sum)
    }

    fn add_forces(&self, pos: &[Vector], forces: &mut [Vector]) -> Result<Real, MembraneError> {
        check_positions(pos, self.n)?;
        check_forces(forces, self.n)?;
        let n = self.n;
        let kk = self.k_b * self.kt;
        let (b_last, l_last) = bond(pos, n - 1)?;
        let (mut ta, mut la) = (b_last / l_last, l_last);
        let mut sum = 0.0;
        for k in 0..n {
            let (bb, lb) = bond(pos, k)?;
            let tb = bb / lb;
            let c = ta.dot(tb);
            let s = cross(ta, tb);
            sum += 1.0 - (c * self.cos0 + s * self.sin0);
            // dc/db_a = (t_b - c t_a)/l_a, dc/db_b = (t_a - c t_b)/l_b,
            // ds/db_a = (R-(t_b) - s t_a)/l_a, ds/db_b = (R+(t_a) - s t_b)/l_b,
            // with R-(v) = (v.y, -v.x), R+(v) = (-v.y, v.x).
            let dc_da = (tb - c * ta) / la;
            let dc_db = (ta - c * tb) / lb;
            let ds_da = (Vector::new(tb.y, -tb.x) - s * ta) / la;
            let ds_db = (Vector::new(-ta.y, ta.x) - s * tb) / lb;
            // E_k = kk (1 - c cos0 - s sin0): dE/db = -kk (cos0 dc/db + sin0 ds/db).
            let ga = -kk * (self.cos0 * dc_da + self.sin0 * ds_da);
            let gb = -kk * (self.cos0 * dc_db + self.sin0 * ds_db);
            // b_a = r_k - r_{k-1}, b_b = r_{k+1} - r_k; F = -dE/dr.
            forces[prev(k, n)] += ga;
            forces[k] -= ga - gb;
            forces[next(k, n)] -= gb;
            ta = tb;
            la = lb;
        }
        check_finite_forces(forces)?;
        Ok(kk * sum)
    }
}

impl MembraneTerm for BendingTerm {
    fn n_beads(&self) -> usize {
        self.n
    }

    /// `16 k_b kT / l^2` (kT / r_c^2) with `l = spacing`: the stiffest mode is a zigzag, which
    /// at amplitude `u` bends every corner by `4 u / l` and so costs
    /// `(k_b kT / 2) (4 u / l)^2 = (1/2) (16 k_b kT / l^2) u^2` per bead.
    fn stiffness(&self, spacing: Real) -> Real {
        16.0 * self.k_b * self.kt / (spacing * spacing)
    }
}
