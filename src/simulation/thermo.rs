//! Thermodynamic observables of the current state: kinetic energy and temperature, virial
//! pressure, total momentum.

use super::Simulation;
use crate::math::{Real, Vector};

impl Simulation {
    /// Number of mobile particles.
    pub fn mobile_count(&self) -> usize {
        let p = &self.system.particles;
        p.species
            .iter()
            .filter(|s| self.inverse_mass(**s) != 0.0)
            .count()
    }

    /// `true` if the dynamics conserve total momentum (fully periodic, every force internal
    /// ([`Force::conserves_momentum`](crate::forces::Force::conserves_momentum)), nothing
    /// frozen): the temperature then has two fewer degrees of freedom.
    pub fn conserves_momentum(&self) -> bool {
        self.system.domain.is_fully_periodic()
            && self.forces.iter().all(|f| f.conserves_momentum())
            && self.system.species.iter().all(|(_, s)| s.mobile)
    }

    /// Kinetic energy `sum m v^2 / 2` of the mobile particles (`kT`).
    pub fn kinetic_energy(&self) -> Real {
        let p = &self.system.particles;
        (0..p.len())
            .filter_map(|k| {
                let im = self.inverse_mass(p.species[k]);
                (im != 0.0).then(|| 0.5 * p.velocity[k].length_squared() / im)
            })
            .sum()
    }

    /// Kinetic temperature `sum m v^2 / N_f` with `N_f = 2 N` degrees of freedom in 2-D, less
    /// two when total momentum is conserved (see [`conserves_momentum`](Self::conserves_momentum)).
    pub fn kinetic_temperature(&self) -> Real {
        let n = self.mobile_count() as Real;
        let dof = if self.conserves_momentum() {
            2.0 * n - 2.0
        } else {
            2.0 * n
        };
        if dof <= 0.0 {
            return 0.0;
        }
        2.0 * self.kinetic_energy() / dof
    }

    /// Virial pressure of the 2-D fluid, `P = (sum m v^2 / 2 + sum_{i<j} r_ij . F^C_ij / 2) / A`
    /// (units `kT / r_c^2`), from the conservative force only (the dissipative and random
    /// contributions average to zero in equilibrium; [`pair_sums`](Self::pair_sums) has both
    /// when tracked). Costs a pair pass unless the virial is tracked
    /// ([`SimulationBuilder::track_virial`](crate::SimulationBuilder::track_virial)).
    pub fn pressure(&self) -> Real {
        (self.kinetic_energy() + 0.5 * self.conservative_virial()) / self.system.domain.area()
    }

    /// Total momentum `sum m v` of the mobile particles.
    pub fn total_momentum(&self) -> Vector {
        let p = &self.system.particles;
        (0..p.len())
            .filter_map(|k| {
                let im = self.inverse_mass(p.species[k]);
                (im != 0.0).then(|| p.velocity[k] / im)
            })
            .sum()
    }
}
