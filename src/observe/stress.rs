//! Shear stress across a channel: the Irving–Kirkwood profile `tau_xy(y)` of the fluid (the drag
//! on the walls is [`WallShearStress`](super::WallShearStress)).
//!
//! The pressure tensor of a slab `[y, y + dy)` of a box `L` long (Irving & Kirkwood, J. Chem.
//! Phys. 18, 817 (1950); slab form of Todd, Evans & Daivis, Phys. Rev. E 52, 1627 (1995)) is
//!
//! ```text
//! P_xy = 1/(L dy) [ sum_{i in slab} m_i v_ix v_iy  +  sum_{i<j} f_ij x_ij,y F_ij,x ]
//! ```
//!
//! with `x_ij = r_i - r_j`, `F_ij` the force on `i` from `j`, and `f_ij` the fraction of the
//! straight line from `r_j` to `r_i` that lies in the slab. The shear stress is
//! `tau_xy = -P_xy`: positive when the fluid above a plane drags the fluid below it towards +x,
//! so `tau_xy = eta du/dy` in a Newtonian fluid. DPD pair forces are central, so
//! `x_ij,y F_ij,x = x_ij,x F_ij,y`. The pair term uses the conservative and dissipative forces of
//! eqs 7–8 at the sampled velocities; the random force is left out because its mean
//! contribution is zero (`zeta_ij` is independent of the positions) and it only adds noise.
//!
//! Momentum balance checks both observables: in plane Poiseuille flow driven by a force `F` per
//! particle, `d tau_xy / dy = -rho F`, and each wall carries half the total body force; in plane
//! Couette flow `tau_xy` is the same everywhere and equals the wall's drag per unit length.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result, require_positive};
use crate::math::Real;
use crate::simulation::Simulation;

use super::{Observer, Schedule};

/// One bin of a [`ShearStressProfile`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StressBin {
    /// Bin centre (`r_c`).
    pub y: Real,
    /// Kinetic part `-<sum m v_x v_y> / (L dy)` (`kT / r_c^2`).
    pub kinetic: Real,
    /// Pair (configurational) part `-<sum f x_y F_x> / (L dy)` (`kT / r_c^2`).
    pub configurational: Real,
    /// `tau_xy`, the sum of both (`kT / r_c^2`).
    pub total: Real,
}

/// The time-averaged shear stress `tau_xy(y)` over `[y_min, y_max)` in bins, sampled by
/// [`Simulation::sample_shear_stress`](crate::Simulation::sample_shear_stress).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShearStressProfile {
    y_min: Real,
    bin_width: Real,
    width: Real,
    kinetic: Vec<Real>,
    configurational: Vec<Real>,
    samples: u64,
    #[serde(default)]
    schedule: Schedule,
}

impl ShearStressProfile {
    /// A profile over `y in [y_min, y_max)` of a box `width` long in x, in bins of
    /// `1 / bins_per_length` (`r_c`), rounded to a whole number of bins.
    pub fn new(y_min: Real, y_max: Real, width: Real, bins_per_length: Real) -> Result<Self> {
        require_positive("stress bins per length", bins_per_length)?;
        require_positive("stress profile width", width)?;
        if !(y_min.is_finite() && y_max.is_finite() && y_max > y_min) {
            return Err(Error::invalid(
                "stress profile range",
                format!("[{y_min}, {y_max})"),
                "must be a finite, non-empty interval",
            ));
        }
        let bins = ((y_max - y_min) * bins_per_length).round().max(1.0) as usize;
        Ok(Self {
            y_min,
            bin_width: (y_max - y_min) / bins as Real,
            width,
            kinetic: vec![0.0; bins],
            configurational: vec![0.0; bins],
            samples: 0,
            schedule: Schedule::default(),
        })
    }

    /// The same profile, sampled on `schedule` when run as an [`Observer`] (default: every
    /// step).
    pub fn with_schedule(mut self, schedule: Schedule) -> Self {
        self.schedule = schedule;
        self
    }

    /// Snapshots taken.
    pub fn samples(&self) -> u64 {
        self.samples
    }

    /// The averaged profile, one entry per bin.
    pub fn bins(&self) -> Vec<StressBin> {
        let scale = -1.0 / (self.width * self.bin_width * self.samples.max(1) as Real);
        (0..self.kinetic.len())
            .map(|b| {
                let (k, c) = (self.kinetic[b] * scale, self.configurational[b] * scale);
                StressBin {
                    y: self.y_min + (b as Real + 0.5) * self.bin_width,
                    kinetic: k,
                    configurational: c,
                    total: k + c,
                }
            })
            .collect()
    }

    /// Mean of `tau_xy` over the bins with centres in `[y_from, y_to]` (`kT / r_c^2`; NaN if
    /// none).
    pub fn mean(&self, y_from: Real, y_to: Real) -> Real {
        let sel: Vec<Real> = self
            .bins()
            .into_iter()
            .filter(|b| b.y >= y_from && b.y <= y_to)
            .map(|b| b.total)
            .collect();
        sel.iter().sum::<Real>() / sel.len() as Real
    }

    /// Least-squares line `tau_xy = intercept + slope y` through the bins with centres in
    /// `[y_from, y_to]` (`slope = -rho F` in Poiseuille flow).
    pub fn fit_line(&self, y_from: Real, y_to: Real) -> Result<super::LineFit> {
        let pts: Vec<(Real, Real)> = self
            .bins()
            .into_iter()
            .filter(|b| b.y >= y_from && b.y <= y_to)
            .map(|b| (b.y, b.total))
            .collect();
        super::channel::fit_line_points(&pts)
    }

    pub(crate) fn add_kinetic(&mut self, y: Real, m_vx_vy: Real) {
        if let Some(b) = self.bin_of(y) {
            self.kinetic[b] += m_vx_vy;
        }
    }

    /// Spreads `value = x_ij,y F_ij,x` over the bins the segment `[y_a, y_b]` crosses, in
    /// proportion to the length in each; a segment along x goes to the bin it lies in.
    pub(crate) fn add_pair(&mut self, y_a: Real, y_b: Real, value: Real) {
        let (lo, hi) = if y_a <= y_b { (y_a, y_b) } else { (y_b, y_a) };
        let len = hi - lo;
        if len == 0.0 {
            if let Some(b) = self.bin_of(lo) {
                self.configurational[b] += value;
            }
            return;
        }
        let bins = self.kinetic.len() as isize;
        let first = ((lo - self.y_min) / self.bin_width).floor().max(0.0) as isize;
        let last = ((hi - self.y_min) / self.bin_width).floor() as isize;
        for b in first..=last.min(bins - 1) {
            let b_lo = self.y_min + b as Real * self.bin_width;
            let overlap = hi.min(b_lo + self.bin_width) - lo.max(b_lo);
            if overlap > 0.0 {
                self.configurational[b as usize] += value * overlap / len;
            }
        }
    }

    pub(crate) fn finish_sample(&mut self) {
        self.samples += 1;
    }

    fn bin_of(&self, y: Real) -> Option<usize> {
        let b = (y - self.y_min) / self.bin_width;
        (b >= 0.0 && b < self.kinetic.len() as Real).then_some(b as usize)
    }
}

/// Samples through [`Simulation::sample_shear_stress`] on its schedule.
impl Observer for ShearStressProfile {
    fn name(&self) -> &str {
        "shear_stress_profile"
    }
    fn every(&self) -> u64 {
        self.schedule.interval()
    }
    fn phase(&self) -> u64 {
        self.schedule.phase()
    }
    fn observe(&mut self, sim: &Simulation) -> Result<()> {
        sim.sample_shear_stress(self);
        Ok(())
    }
    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pair_terms_are_spread_by_the_length_in_each_bin() {
        // Bins of 0.25 over [0, 1); a box 2 long, one sample.
        let mut p = ShearStressProfile::new(0.0, 1.0, 2.0, 4.0).unwrap();
        p.add_pair(0.6, 0.1, 1.0); // 0.15, 0.25, 0.10 of 0.5 in bins 0, 1, 2
        p.add_pair(0.8, 0.8, 2.0); // along x: all in bin 3
        p.add_pair(1.2, 0.9, 3.0); // a third inside the range, in bin 3
        p.add_kinetic(0.3, 4.0);
        p.add_kinetic(-0.1, 9.0); // outside: dropped
        p.finish_sample();
        let c: Vec<f64> = p.configurational.clone();
        let expect = [0.3, 0.5, 0.2, 2.0 + 1.0];
        for (got, want) in c.iter().zip(expect) {
            assert!((got - want).abs() < 1e-12, "{c:?}");
        }
        // tau = -(sum) / (L dy): bin 1 holds the kinetic 4 and the pair 0.5.
        let b = p.bins();
        assert!((b[1].total + (4.0 + 0.5) / (2.0 * 0.25)).abs() < 1e-12);
        assert!((b[1].kinetic + 4.0 / 0.5).abs() < 1e-12);
    }
}
