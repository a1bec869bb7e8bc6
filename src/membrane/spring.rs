//! Spring (stretch/compression) energy of the ring's bonds, the paper's eq. 2.

use super::error::{MembraneError, positive};
use super::ring::{bond, check_finite_forces, check_forces, check_positions, next};
use super::term::{EnergyTerm, MembraneTerm};
use crate::math::{Real, Vector};
use serde::{Deserialize, Serialize};

/// Harmonic bond springs, eq. 2: `E_s = (k_s kT / 2) sum_k ((l_k - l0) / l0)^2`.
///
/// `k_s` is dimensionless (in units of kT), `l0` the rest length in r_c, `l_k = |r_{k+1} - r_k|`.
/// Forces: with the bond tension `T_k = dE_s/dl_k = k_s kT (l_k - l0) / l0^2` (kT / r_c) and
/// unit tangent `t_k`, bead `k` receives `+T_k t_k` and bead `k + 1` receives `-T_k t_k`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpringTerm {
    n: usize,
    k_s: Real,
    l0: Real,
    kt: Real,
}

impl SpringTerm {
    /// Springs for a ring of `n >= 3` beads with modulus `k_s > 0` (kT units; 0 is refused, leave
    /// the term out instead), rest length `l0 > 0` (r_c) and thermal energy `kt > 0`.
    pub fn new(n: usize, k_s: Real, l0: Real, kt: Real) -> Result<Self, MembraneError> {
        if n < 3 {
            return Err(MembraneError::TooFewBeads { n });
        }
        Ok(Self {
            n,
            k_s: positive("k_s", k_s)?,
            l0: positive("l0", l0)?,
            kt: positive("kt", kt)?,
        })
    }

    /// Number of beads N.
    pub fn n_beads(&self) -> usize {
        self.n
    }
    /// Spring modulus `k_s` (dimensionless, in kT).
    pub fn k_s(&self) -> Real {
        self.k_s
    }
    /// Rest length `l0` (r_c).
    pub fn l0(&self) -> Real {
        self.l0
    }
    /// Thermal energy kT.
    pub fn kt(&self) -> Real {
        self.kt
    }

    /// Bond tension `T = dE_s/dl = k_s kT (l - l0) / l0^2` (kT / r_c) of a bond of length `l`.
    pub fn tension(&self, l: Real) -> Real {
        self.k_s * self.kt * (l - self.l0) / (self.l0 * self.l0)
    }
}

impl EnergyTerm for SpringTerm {
    fn name(&self) -> &str {
        "spring"
    }

    fn energy(&self, pos: &[Vector]) -> Result<Real, MembraneError> {
        check_positions(pos, self.n)?;
        let mut sum = 0.0;
        for k in 0..self.n {
            let (_, l) = bond(pos, k)?;
            let s = (l - self.l0) / self.l0;
            sum += s * s;
        }
        Ok(0.5 * self.k_s * self.kt * sum)
    }

    fn add_forces(&self, pos: &[Vector], forces: &mut [Vector]) -> Result<Real, MembraneError> {
        check_positions(pos, self.n)?;
        check_forces(forces, self.n)?;
        let mut sum = 0.0;
        for k in 0..self.n {
            let (b, l) = bond(pos, k)?;
            let s = (l - self.l0) / self.l0;
            sum += s * s;
            let f = (self.tension(l) / l) * b;
            forces[k] += f;
            forces[next(k, self.n)] -= f;
        }
        check_finite_forces(forces)?;
        Ok(0.5 * self.k_s * self.kt * sum)
    }
}

impl MembraneTerm for SpringTerm {
    fn n_beads(&self) -> usize {
        self.n
    }

    /// `4 k_s kT / l0^2`: each bond is a spring of stiffness `k_s kT / l0^2`, and the chain's
    /// stiffest mode (neighbours moving apart, alternating) has four times that. Uses the
    /// term's own `l0`, not `spacing`.
    fn stiffness(&self, _spacing: Real) -> Real {
        4.0 * self.k_s * self.kt / (self.l0 * self.l0)
    }
}
