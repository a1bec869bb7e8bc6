//! Forces on chosen particles, set by the user between steps.

use serde::{Deserialize, Serialize};

use super::Force;
use crate::effects::{Effect, Stage};
use crate::error::{Error, Result, require_finite_vector};
use crate::math::{Real, Vector};
use crate::particles::ParticleId;
use crate::system::System;

/// Constant forces on chosen particles (`kT / r_c`), addressed by id, changeable between steps
/// through [`Simulation::force_mut`](crate::Simulation::force_mut): the optical tweezers of a
/// red-cell stretching test, a tether, a probe dragged through the fluid.
///
/// A group's force `F` is shared equally by its particles (`F / n` each), as a bead glued to a
/// patch of membrane spreads its pull. Forces on frozen particles move nothing and are refused.
///
/// ```
/// use dpd_rbc::forces::ExternalForce;
/// use dpd_rbc::prelude::*;
///
/// let mut pull = ExternalForce::new();
/// pull.set_group("left", vec![ParticleId(0), ParticleId(1)], Vector::new(-2.0, 0.0))?;
/// assert_eq!(pull.group_force("left"), Some(Vector::new(-2.0, 0.0)));
/// # Ok::<(), dpd_rbc::Error>(())
/// ```
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ExternalForce {
    groups: Vec<Group>,
}

/// Particles pulled together by one total force.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Group {
    name: String,
    particles: Vec<ParticleId>,
    force: Vector,
}

impl ExternalForce {
    /// No forces yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Sets group `name` to the particles `particles` pulled by the total force `force`
    /// (replacing a group of that name). Refuses an empty group or a non-finite force.
    pub fn set_group(
        &mut self,
        name: &str,
        particles: Vec<ParticleId>,
        force: Vector,
    ) -> Result<()> {
        if particles.is_empty() {
            return Err(Error::invalid(
                "external force group",
                name,
                "has no particles",
            ));
        }
        require_finite_vector("external force", force)?;
        let group = Group {
            name: name.to_string(),
            particles,
            force,
        };
        match self.groups.iter_mut().find(|g| g.name == name) {
            Some(g) => *g = group,
            None => self.groups.push(group),
        }
        Ok(())
    }

    /// Changes the total force of group `name`.
    pub fn set_force(&mut self, name: &str, force: Vector) -> Result<()> {
        require_finite_vector("external force", force)?;
        let g = self
            .groups
            .iter_mut()
            .find(|g| g.name == name)
            .ok_or_else(|| Error::invalid("external force group", name, "no such group"))?;
        g.force = force;
        Ok(())
    }

    /// The total force of group `name`.
    pub fn group_force(&self, name: &str) -> Option<Vector> {
        self.groups.iter().find(|g| g.name == name).map(|g| g.force)
    }

    /// The particles of group `name`.
    pub fn group_particles(&self, name: &str) -> Option<&[ParticleId]> {
        self.groups
            .iter()
            .find(|g| g.name == name)
            .map(|g| &g.particles[..])
    }

    /// The sum of every group's force (`kT / r_c`): what the fluid and walls must take up.
    pub fn total(&self) -> Vector {
        self.groups.iter().map(|g| g.force).sum()
    }
}

impl Force for ExternalForce {
    fn name(&self) -> &'static str {
        "external-force"
    }

    fn effects(&self) -> Vec<Effect> {
        vec![Effect::ExternalForce]
    }

    fn stage(&self) -> Stage {
        Stage::ExternalForce
    }

    fn needs_particle_index(&self) -> bool {
        true
    }

    fn add_forces(&mut self, system: &System, force: &mut [Vector]) -> Result<()> {
        for g in &self.groups {
            let share = g.force / g.particles.len() as Real;
            for &id in &g.particles {
                let k = system.index_of(id).ok_or_else(|| {
                    Error::invalid(
                        "external force particle",
                        id,
                        format!(
                            "group `{}` names a particle the scene does not have",
                            g.name
                        ),
                    )
                })?;
                if !system.is_mobile(system.particles.species[k]) {
                    return Err(Error::invalid(
                        "external force particle",
                        id,
                        format!("group `{}` pulls a frozen particle", g.name),
                    ));
                }
                force[k] += share;
            }
        }
        Ok(())
    }

    fn save_state(&self) -> Option<serde_json::Value> {
        serde_json::to_value(self).ok()
    }

    fn load_state(&mut self, state: serde_json::Value) -> Result<()> {
        let saved: Self =
            serde_json::from_value(state).map_err(|e| Error::part_state(self.name(), e))?;
        // The same rules as `set_group`: each pull is shared among a non-empty group.
        for g in &saved.groups {
            if g.particles.is_empty() || !g.force.is_finite() {
                return Err(Error::part_state(
                    self.name(),
                    format!("group `{}` is empty or its force is not finite", g.name),
                ));
            }
        }
        *self = saved;
        Ok(())
    }
}
