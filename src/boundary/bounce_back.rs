//! The walls' bounce-back as a [`Boundary`] of the step.

use serde::{Deserialize, Serialize};

use super::{Boundary, WallGeometry};
use crate::effects::{Effect, Stage, WorkCounters};
use crate::error::{Error, Result};
use crate::math::Vector;
use crate::system::System;

/// Puts every mobile particle that crossed a wall interface back into the channel and reflects
/// its velocity (see the [module docs](super)); counts the reflections, the particles found
/// more than a channel height outside (lost: clamped back, zero in a sound run) and the
/// momentum handed to each wall.
#[derive(Debug, Clone, PartialEq)]
pub struct WallBounceBack {
    geometry: WallGeometry,
    totals: BounceTotals,
}

/// Totals since the build (checkpointed).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
struct BounceTotals {
    reflected: u64,
    lost: u64,
    impulse: [Vector; 2],
}

impl WallBounceBack {
    /// The bounce-back of a channel with the interfaces of `geometry`.
    pub fn new(geometry: WallGeometry) -> Self {
        Self {
            geometry,
            totals: BounceTotals::default(),
        }
    }

    /// The interfaces and wall velocities.
    pub fn geometry(&self) -> &WallGeometry {
        &self.geometry
    }

    /// Particles found more than a channel height outside the fluid region since the build.
    pub fn lost_particles(&self) -> u64 {
        self.totals.lost
    }

    /// Momentum `sum m (v - v')` handed to the lower and upper wall since the build
    /// (`m r_c / t_DPD`).
    pub fn impulses(&self) -> [Vector; 2] {
        self.totals.impulse
    }
}

impl Boundary for WallBounceBack {
    fn name(&self) -> &'static str {
        "wall-bounce-back"
    }

    fn effects(&self) -> Vec<Effect> {
        vec![Effect::WallBounceBack]
    }

    fn stage(&self) -> Stage {
        Stage::WallBounceBack
    }

    fn apply(&mut self, system: &mut System) -> Result<()> {
        let p = &mut system.particles;
        let inv_mass = &system.inv_mass;
        let species = &p.species;
        let c = self.geometry.bounce_back(
            |k| inv_mass[species[k].index()],
            &mut p.position,
            &mut p.velocity,
            &mut p.predicted_velocity,
        );
        self.totals.reflected += c.reflected;
        self.totals.lost += c.lost;
        self.totals.impulse[0] += c.impulse[0];
        self.totals.impulse[1] += c.impulse[1];
        Ok(())
    }

    fn count_work(&self, counters: &mut WorkCounters) {
        counters.wall_reflections += self.totals.reflected;
    }

    fn save_state(&self) -> Option<serde_json::Value> {
        serde_json::to_value(self.totals).ok()
    }

    fn load_state(&mut self, state: serde_json::Value) -> Result<()> {
        self.totals =
            serde_json::from_value(state).map_err(|e| Error::part_state(self.name(), e))?;
        Ok(())
    }
}
