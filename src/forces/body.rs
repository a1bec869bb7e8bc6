//! The body force that drives a flow, as a [`Force`] of the step.

use super::Force;
use crate::effects::{Effect, Stage, WorkCounters};
use crate::error::{Error, Result};
use crate::forcing::BodyForce;
use crate::math::Vector;
use crate::system::System;

/// A [`BodyForce`] acting on every mobile particle each step (`kT / r_c` per particle).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyForcing {
    force: BodyForce,
    applications: u64,
}

impl BodyForcing {
    /// The part for `force`.
    pub fn new(force: BodyForce) -> Self {
        Self {
            force,
            applications: 0,
        }
    }

    /// The force it applies.
    pub fn body_force(&self) -> BodyForce {
        self.force
    }
}

impl Force for BodyForcing {
    fn name(&self) -> &'static str {
        "body-force"
    }

    fn effects(&self) -> Vec<Effect> {
        vec![Effect::BodyForce]
    }

    fn stage(&self) -> Stage {
        Stage::BodyForce
    }

    fn add_forces(&mut self, system: &System, force: &mut [Vector]) -> Result<()> {
        let p = &system.particles;
        let height = system.domain.size().y;
        let mut applied = 0u64;
        for ((f, r), s) in force.iter_mut().zip(&p.position).zip(&p.species) {
            if system.inv_mass[s.index()] != 0.0 {
                *f += self.force.at(*r, height);
                applied += 1;
            }
        }
        self.applications += applied;
        Ok(())
    }

    fn count_work(&self, counters: &mut WorkCounters) {
        counters.body_force_applications += self.applications;
    }

    fn save_state(&self) -> Option<serde_json::Value> {
        Some(self.applications.into())
    }

    fn load_state(&mut self, state: serde_json::Value) -> Result<()> {
        self.applications = state
            .as_u64()
            .ok_or_else(|| Error::part_state(self.name(), "not a count"))?;
        Ok(())
    }
}
