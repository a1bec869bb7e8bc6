//! The drag of the fluid on the walls of a channel.
//!
//! The force per unit length on a wall of a box `L` long is the time average of the DPD forces
//! on its frozen particles plus the momentum that bounce-back hands it per unit time, over `L`:
//!
//! ```text
//! f_w = ( <sum_{i in wall} F_i> + (J_w(t_1) - J_w(t_0)) / (t_1 - t_0) ) / L
//! ```
//!
//! (`kT / r_c^2`), with `J_w` the wall's accumulated bounce-back impulse
//! ([`Simulation::wall_impulses`]). The fluid's shear stress at the lower wall is
//! `tau_xy = f_lower,x`, at the upper wall `tau_xy = -f_upper,x`; momentum balance makes the two
//! walls together carry the body force on the fluid in Poiseuille flow, and each the same
//! `tau_xy` in Couette flow.

use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::math::{Real, Vector};
use crate::simulation::Simulation;

use super::{Observer, Schedule};

/// The tangential drag of the fluid on each wall, averaged over samples taken by
/// [`Simulation::sample_wall_forces`]: the DPD forces on the wall particles plus the momentum
/// that bounce-back hands the walls (see the module docs). As an [`Observer`] it samples on its
/// schedule (default: every step); without walls nothing is sampled.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct WallShearStress {
    sum_force: [Vector; 2],
    samples: u64,
    first: Option<(Real, [Vector; 2])>,
    last: Option<(Real, [Vector; 2])>,
    length: Real,
    #[serde(default)]
    schedule: Schedule,
}

impl WallShearStress {
    /// An empty meter, sampling every step when run as an [`Observer`].
    pub fn new() -> Self {
        Self::default()
    }

    /// The same meter, sampling on `schedule` when run as an [`Observer`].
    pub fn with_schedule(mut self, schedule: Schedule) -> Self {
        self.schedule = schedule;
        self
    }

    pub(crate) fn add(
        &mut self,
        time: Real,
        length: Real,
        forces: [Vector; 2],
        impulse: [Vector; 2],
    ) {
        self.sum_force[0] += forces[0];
        self.sum_force[1] += forces[1];
        self.samples += 1;
        self.length = length;
        if self.first.is_none() {
            self.first = Some((time, impulse));
        }
        self.last = Some((time, impulse));
    }

    /// Samples taken.
    pub fn samples(&self) -> u64 {
        self.samples
    }

    /// Mean force per unit length on the lower and upper wall (`kT / r_c^2`): the DPD part
    /// averaged over the samples, the bounce-back part as the momentum handed over between the
    /// first and last sample divided by the time between them. `tau_xy` at the lower wall is
    /// `lower.x`; at the upper wall it is `-upper.x`.
    pub fn per_length(&self) -> [Vector; 2] {
        let n = self.samples.max(1) as Real;
        let mut out = [self.sum_force[0] / n, self.sum_force[1] / n];
        if let (Some((t0, j0)), Some((t1, j1))) = (self.first, self.last)
            && t1 > t0
        {
            for w in 0..2 {
                out[w] += (j1[w] - j0[w]) / (t1 - t0);
            }
        }
        let l = if self.length > 0.0 { self.length } else { 1.0 };
        [out[0] / l, out[1] / l]
    }

    /// The mean x drag per unit length of the two walls, `(f_lower,x + f_upper,x) / 2`
    /// (`kT / r_c^2`): in Poiseuille flow driven by `F` per particle each wall carries half the
    /// body force, so this is `N F / (2 L)`.
    pub fn mean_drag(&self) -> Real {
        let [lower, upper] = self.per_length();
        0.5 * (lower.x + upper.x)
    }

    /// The fluid's shear stress at the walls, the mean of both walls' `tau_xy`,
    /// `(f_lower,x - f_upper,x) / 2` (`kT / r_c^2`): the uniform `tau_xy` of Couette flow.
    pub fn shear_stress(&self) -> Real {
        let [lower, upper] = self.per_length();
        0.5 * (lower.x - upper.x)
    }
}

impl Observer for WallShearStress {
    fn name(&self) -> &str {
        "wall_shear_stress"
    }
    fn every(&self) -> u64 {
        self.schedule.interval()
    }
    fn phase(&self) -> u64 {
        self.schedule.phase()
    }
    fn observe(&mut self, sim: &Simulation) -> Result<()> {
        sim.sample_wall_forces(self);
        Ok(())
    }
    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn drag_combines_forces_and_impulse_rate() {
        // Two samples one time unit apart: mean DPD force (1, 0) / (3, 0) on the walls, impulses
        // growing by (2, 0) and (-4, 0); box 2 long.
        let mut m = WallShearStress::new();
        m.add(
            1.0,
            2.0,
            [Vector::new(0.5, 0.0), Vector::new(2.0, 0.0)],
            [Vector::ZERO, Vector::ZERO],
        );
        m.add(
            2.0,
            2.0,
            [Vector::new(1.5, 0.0), Vector::new(4.0, 0.0)],
            [Vector::new(2.0, 0.0), Vector::new(-4.0, 0.0)],
        );
        let [lower, upper] = m.per_length();
        // (1 + 2) / 2 and (3 - 4) / 2; every value is a dyadic fraction, so exact up to the
        // last bit (tolerance: one ulp of the result).
        assert_relative_eq!(lower.x, 1.5, max_relative = Real::EPSILON);
        assert_relative_eq!(upper.x, -0.5, max_relative = Real::EPSILON);
        assert_relative_eq!(m.mean_drag(), 0.5, max_relative = Real::EPSILON);
        assert_relative_eq!(m.shear_stress(), 1.0, max_relative = Real::EPSILON);
    }
}
