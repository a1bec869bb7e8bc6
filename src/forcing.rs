//! Body forces that drive a flow.
//!
//! The paper drives its channel flow with a constant body force `F_p` on every particle; the
//! wall-free *reverse Poiseuille* flow (Backer et al., J. Chem. Phys. 122, 154503 (2005)) drives
//! the two halves of a periodic box in opposite directions to measure viscosity without walls.

use serde::{Deserialize, Serialize};

use crate::error::{Result, require_finite_vector};
use crate::math::{Real, Vector};

/// A body force on every mobile particle (units `kT / r_c` per particle). In a scene file
/// `body_force = { uniform = [fx, fy] }` or `{ reverse_poiseuille = [fx, fy] }`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BodyForce {
    /// The same force `F` on every particle.
    Uniform(Vector),
    /// `+F` on particles with `y < Ly/2`, `-F` on the others (reverse Poiseuille flow).
    ReversePoiseuille(Vector),
}

impl BodyForce {
    /// Validates that the force is finite.
    pub fn validate(&self) -> Result<()> {
        match self {
            BodyForce::Uniform(f) | BodyForce::ReversePoiseuille(f) => {
                require_finite_vector("body force", *f).map(|_| ())
            }
        }
    }

    /// The force on a particle at `position` in a box of height `height`.
    #[inline]
    pub fn at(&self, position: Vector, height: Real) -> Vector {
        match *self {
            BodyForce::Uniform(f) => f,
            BodyForce::ReversePoiseuille(f) => {
                if position.y < 0.5 * height {
                    f
                } else {
                    -f
                }
            }
        }
    }
}

/// A mean flow added to the thermal velocities of every mobile particle when the simulation is
/// built, so that a run can start from a developed flow instead of spending the viscous time
/// `rho H^2 / eta` developing it. In a scene file: `initial_flow = { poiseuille = { mean_velocity,
/// y_lower, y_upper } }` or `initial_flow = { couette = { lower_velocity, upper_velocity,
/// y_lower, y_upper } }`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum InitialFlow {
    /// Plane Poiseuille flow along x between `y_lower` and `y_upper` with mean velocity
    /// `mean_velocity`: `u(y) = 6 U (y - y_lower)(y_upper - y) / H^2` (zero outside).
    Poiseuille {
        /// Mean velocity `U` (`r_c / t_DPD`).
        mean_velocity: Real,
        /// Lower wall interface (`r_c`).
        y_lower: Real,
        /// Upper wall interface (`r_c`).
        y_upper: Real,
    },
    /// Plane Couette flow: `u(y)` linear from `lower_velocity` at `y_lower` to `upper_velocity`
    /// at `y_upper` (clamped outside).
    Couette {
        /// Velocity of the lower wall (`r_c / t_DPD`, along x).
        lower_velocity: Real,
        /// Velocity of the upper wall.
        upper_velocity: Real,
        /// Lower wall interface (`r_c`).
        y_lower: Real,
        /// Upper wall interface (`r_c`).
        y_upper: Real,
    },
}

impl InitialFlow {
    /// Validates finite values and `y_upper > y_lower`.
    pub fn validate(&self) -> Result<()> {
        let (speed, y_lower, y_upper) = match *self {
            InitialFlow::Poiseuille {
                mean_velocity,
                y_lower,
                y_upper,
            } => (mean_velocity, y_lower, y_upper),
            InitialFlow::Couette {
                lower_velocity,
                upper_velocity,
                y_lower,
                y_upper,
            } => (lower_velocity + upper_velocity, y_lower, y_upper),
        };
        if !speed.is_finite() {
            return Err(crate::Error::invalid(
                "initial flow velocity",
                speed,
                "must be finite",
            ));
        }
        if !(y_lower.is_finite() && y_upper.is_finite() && y_upper > y_lower) {
            return Err(crate::Error::invalid(
                "initial flow bounds",
                format!("[{y_lower}, {y_upper}]"),
                "need finite y_lower < y_upper",
            ));
        }
        Ok(())
    }

    /// The flow velocity at `position`.
    pub fn at(&self, position: Vector) -> Vector {
        match *self {
            InitialFlow::Poiseuille {
                mean_velocity,
                y_lower,
                y_upper,
            } => {
                let h = y_upper - y_lower;
                let y = position.y;
                if y <= y_lower || y >= y_upper {
                    Vector::ZERO
                } else {
                    Vector::new(
                        6.0 * mean_velocity * (y - y_lower) * (y_upper - y) / (h * h),
                        0.0,
                    )
                }
            }
            InitialFlow::Couette {
                lower_velocity,
                upper_velocity,
                y_lower,
                y_upper,
            } => {
                let f = ((position.y - y_lower) / (y_upper - y_lower)).clamp(0.0, 1.0);
                Vector::new(lower_velocity + f * (upper_velocity - lower_velocity), 0.0)
            }
        }
    }
}
