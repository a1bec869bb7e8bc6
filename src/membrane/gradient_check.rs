//! A public checker of analytic forces against central differences of the energy, usable on any
//! [`EnergyTerm`], including terms defined outside this crate.

use super::error::{MembraneError, positive};
use super::term::EnergyTerm;
use crate::math::{Real, Vector, cross};
use serde::{Deserialize, Serialize};

/// Options of [`check_gradient`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GradientCheckOptions {
    /// Finite-difference step `h` in r_c. `None` picks `relative_step` times the mean distance
    /// between consecutive beads.
    pub step: Option<Real>,
    /// Step relative to the mean bond length when `step` is `None` (default 1e-5).
    pub relative_step: Real,
    /// Lower bound of the error scale, in kT / r_c (default 1e-12): keeps the relative error
    /// finite when all forces vanish.
    pub force_floor: Real,
}

impl Default for GradientCheckOptions {
    fn default() -> Self {
        Self {
            step: None,
            relative_step: 1e-5,
            force_floor: 1e-12,
        }
    }
}

/// Result of [`check_gradient`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GradientReport {
    /// Largest `|F_analytic - F_numeric|` over every coordinate, divided by the error scale
    /// `max(largest |force component| (analytic or numeric), force_floor)`.
    pub worst_relative_error: Real,
    /// Bead index of the worst coordinate.
    pub worst_bead: usize,
    /// Axis of the worst coordinate (0 = x, 1 = y).
    pub worst_axis: usize,
    /// The error scale used (kT / r_c).
    pub force_scale: Real,
    /// Largest `|F_analytic - F_numeric|` over every coordinate (kT / r_c).
    pub worst_absolute_error: Real,
    /// The absolute force error a correct term can show from rounding alone (kT / r_c):
    /// `1.5 energy_noise / step + eps curvature l`, the rounding of the extrapolated central
    /// differences plus that of the analytic forces (`l` the mean bond length). It does not
    /// depend on the energy's value, which at an exact minimum can be ~0 while the terms
    /// summed to it are not (bending on a regular polygon with `theta0 = 2 pi / N`: E ~ 1e-28,
    /// summands ~ k_b kT). See [`GradientReport::passes`].
    pub noise: Real,
    /// Rounding level of one energy evaluation (kT), measured: the root mean square over all
    /// coordinates of the fourth difference `E(-2h) - 4 E(-h) + 6 E(0) - 4 E(h) + E(2h)` (whose
    /// smooth part, `h^4 d^4E/dx^4`, is negligible at the default step) over `sqrt(70)`, its
    /// standard deviation for independent errors of unit size; at least `eps max|E|`. A
    /// non-smooth energy (a kink within `2h` of a bead) raises it.
    pub energy_noise: Real,
    /// Largest `|d^2E/dx^2|` over every coordinate (kT / r_c^2), from the second differences: the
    /// force a displacement of one bond length causes is about `curvature l`.
    pub curvature: Real,
    /// The finite-difference step used (r_c).
    pub step: Real,
    /// Energy at the given positions (kT).
    pub energy: Real,
    /// `|E returned by add_forces - E from energy|` (kT): the two paths must agree.
    pub energy_mismatch: Real,
    /// Net analytic force `sum_k F_k` (kT / r_c); zero for a translation-invariant term.
    pub net_force: Vector,
    /// Net analytic torque about the origin `sum_k cross(r_k, F_k)` (kT); zero for a
    /// rotation-invariant term with zero net force.
    pub net_torque: Real,
}

impl GradientReport {
    /// Whether the analytic forces agree with the differences: every coordinate's error is
    /// within a relative part and the rounding floor,
    /// `worst_absolute_error <= tol force_scale + 10 noise`. The factor 10 covers the largest of
    /// the 2N coordinates' rounding errors (a few standard deviations) with a margin; a wrong
    /// sign or factor shows as an error of the size of the forces themselves.
    pub fn passes(&self, tol: Real) -> bool {
        self.worst_absolute_error <= tol * self.force_scale + 10.0 * self.noise
    }
}

/// Compare `term.add_forces` with the central-difference gradient over every coordinate of
/// every bead.
///
/// For each coordinate the central differences `D(h) = (E(x + h) - E(x - h)) / (2h)` at
/// steps `h` and `2h` (with `2h` the distance between the two perturbed coordinates as stored,
/// so that the rounding of `x +- h` does not enter) are combined by Richardson extrapolation,
/// `dE/dx ~ (4 D(h) - D(2h)) / 3` (truncation error `O(h^4)`), so what remains is rounding.
///
/// Error model: with energy evaluations in error by up to `sigma` (kT), the extrapolation is
/// in error by up to `(4/3) (2 sigma) / (2h) + (1/3) (2 sigma) / (4h) = 1.5 sigma / h`;
/// `sigma` is measured from the same evaluations
/// ([`GradientReport::energy_noise`]), because it is set by the sizes of the numbers the term
/// adds up, not by the energy's value. The analytic forces carry rounding of about `eps` times
/// the force scale `curvature l`. Their sum is [`GradientReport::noise`], the floor of
/// [`GradientReport::passes`]. Costs `8 N` energy evaluations.
///
/// A correct term on a smooth configuration reports a relative error around 1e-8 or less with
/// the default step. At an exact minimum every force vanishes, so a wrong sign or factor of
/// the forces cannot show there: check a perturbed configuration too. Errors of the term
/// itself (degenerate positions) are passed through.
pub fn check_gradient<T: EnergyTerm + ?Sized>(
    term: &T,
    pos: &[Vector],
    options: &GradientCheckOptions,
) -> Result<GradientReport, MembraneError> {
    let n = pos.len();
    if n == 0 {
        return Err(MembraneError::TooFewBeads { n });
    }
    let mut perimeter = 0.0;
    for k in 0..n {
        perimeter += (pos[(k + 1) % n] - pos[k]).length();
    }
    let mean_bond = perimeter / n as Real;
    let step = match options.step {
        Some(h) => positive("step", h)?,
        None => {
            positive("relative_step", options.relative_step)?;
            positive("step", options.relative_step * mean_bond)?
        }
    };
    let floor = positive("force_floor", options.force_floor)?;

    let energy = term.energy(pos)?;
    let mut analytic = vec![Vector::ZERO; n];
    let e2 = term.add_forces(pos, &mut analytic)?;
    let mut numeric = vec![Vector::ZERO; n];
    let mut work = pos.to_vec();
    let mut e_max = energy.abs();
    let (mut fourth_sq, mut curvature): (Real, Real) = (0.0, 0.0);
    for k in 0..n {
        for axis in 0..2 {
            let x0 = work[k][axis];
            // e[j] = E at x0 + (j - 2) h, j = 0..5 (e[2] = E(x0)).
            let mut e = [energy; 5];
            let mut x = [x0; 5];
            for j in [0usize, 1, 3, 4] {
                x[j] = x0 + (j as Real - 2.0) * step;
                work[k][axis] = x[j];
                e[j] = term.energy(&work)?;
                e_max = e_max.max(e[j].abs());
            }
            work[k][axis] = x0;
            if x[3] <= x[1] || x[4] <= x[0] {
                return Err(MembraneError::InvalidParameter {
                    name: "step",
                    value: step,
                    reason: "below the rounding of a coordinate: x + h rounds to x",
                });
            }
            let d1 = (e[3] - e[1]) / (x[3] - x[1]);
            let d2 = (e[4] - e[0]) / (x[4] - x[0]);
            // Richardson extrapolation of the two central differences: O(h^4) truncation.
            numeric[k][axis] = -(4.0 * d1 - d2) / 3.0;
            let fourth = e[0] - 4.0 * e[1] + 6.0 * e[2] - 4.0 * e[3] + e[4];
            fourth_sq += fourth * fourth;
            let h = 0.5 * (x[3] - x[1]);
            curvature = curvature.max(((e[3] - 2.0 * e[2] + e[1]) / (h * h)).abs());
        }
    }
    let energy_noise = (Real::EPSILON * e_max).max((fourth_sq / (70.0 * (2 * n) as Real)).sqrt());
    let noise = 1.5 * energy_noise / step + Real::EPSILON * curvature * mean_bond;
    let mut scale: Real = floor;
    for k in 0..n {
        scale = scale.max(analytic[k].abs().max_element());
        scale = scale.max(numeric[k].abs().max_element());
    }
    let (mut worst, mut worst_bead, mut worst_axis) = (0.0, 0, 0);
    for k in 0..n {
        for axis in 0..2 {
            let err = (analytic[k][axis] - numeric[k][axis]).abs();
            if err > worst || err.is_nan() {
                worst = err;
                worst_bead = k;
                worst_axis = axis;
            }
        }
    }
    let net_force = analytic.iter().copied().sum();
    let net_torque = pos.iter().zip(&analytic).map(|(r, f)| cross(*r, *f)).sum();
    Ok(GradientReport {
        worst_relative_error: worst / scale,
        worst_absolute_error: worst,
        noise,
        energy_noise,
        curvature,
        worst_bead,
        worst_axis,
        force_scale: scale,
        step,
        energy,
        energy_mismatch: (e2 - energy).abs(),
        net_force,
        net_torque,
    })
}
